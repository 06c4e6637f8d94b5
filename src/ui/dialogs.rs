//! The platform's file dialogs for Open, Save, Render PNG and Record.
//!
//! The dialog is `rfd`'s XDG desktop portal backend (D-Bus, no GTK to build
//! against), which falls back to `zenity` where no portal answers. It runs on
//! a thread of its own, so the window keeps drawing while it is open; its
//! answer comes back through [`FileDialogs::poll`] and becomes the same
//! [`UiAction`] the path field's button sends. Where neither a portal nor
//! `zenity` can be reached (CI, Xvfb without a session bus) there is no "…"
//! button and the path field is the only way, as before.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crossbeam_channel::{Receiver, Sender};

use super::UiAction;

/// What a dialog chooses a file for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    /// A scenario to load.
    Open,
    /// Where to save the scenario with the values in force.
    Save,
    /// Where to render the current view as a PNG.
    Screenshot,
    /// Where to record a video (`.mp4` or `.gif`).
    Record,
}

impl DialogPurpose {
    /// The dialog's title.
    pub fn title(self) -> &'static str {
        match self {
            Self::Open => "Open a scenario",
            Self::Save => "Save the scenario",
            Self::Screenshot => "Render the view to a PNG",
            Self::Record => "Record a video",
        }
    }

    /// The file-type filters offered, first the default: (name, extensions).
    pub fn filters(self) -> &'static [(&'static str, &'static [&'static str])] {
        match self {
            Self::Open | Self::Save => &[("Scenario (TOML)", &["toml"])],
            Self::Screenshot => &[("PNG image", &["png"])],
            Self::Record => &[("MP4 video", &["mp4"]), ("Animated GIF", &["gif"])],
        }
    }

    /// Whether the dialog picks an existing file (else it names a new one).
    pub fn picks_existing(self) -> bool {
        self == Self::Open
    }

    /// The action the chosen file leads to: what the path field's button sends.
    pub fn action(self, path: PathBuf) -> UiAction {
        match self {
            Self::Open => UiAction::Open(path),
            Self::Save => UiAction::Save(path),
            Self::Screenshot => UiAction::Screenshot(path),
            Self::Record => UiAction::Record(path),
        }
    }
}

/// Whether a file dialog can be shown here: a D-Bus session bus (where the
/// desktop portal lives) or `zenity` on the `PATH`. `FLOCKFIELD_FILE_DIALOGS=0`
/// turns the dialogs off, `=1` on.
pub fn dialogs_available() -> bool {
    match std::env::var("FLOCKFIELD_FILE_DIALOGS").as_deref() {
        Ok("0") => return false,
        Ok("1") => return true,
        _ => {}
    }
    if cfg!(not(any(target_os = "linux", target_os = "freebsd"))) {
        // Windows and macOS always have their native dialogs.
        return true;
    }
    let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty());
    bus || on_path("zenity")
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

/// A dialog's answer.
#[derive(Debug, PartialEq, Eq)]
pub struct DialogAnswer {
    /// What the dialog was opened for.
    pub purpose: DialogPurpose,
    /// The file chosen; `None` when the dialog was cancelled or could not open.
    pub path: Option<PathBuf>,
}

/// Called from the dialog's thread when it closes (the window asks for a redraw).
pub type Waker = Arc<dyn Fn() + Send + Sync>;

/// Opens dialogs on their own threads, one at a time, and hands back their answers.
pub struct FileDialogs {
    sender: Sender<DialogAnswer>,
    receiver: Receiver<DialogAnswer>,
    open: Option<DialogPurpose>,
    wake: Waker,
}

impl FileDialogs {
    /// Dialogs whose closing calls `wake`.
    pub fn new(wake: Waker) -> Self {
        // One dialog at a time: one answer at most waits.
        let (sender, receiver) = crossbeam_channel::bounded(1);
        Self {
            sender,
            receiver,
            open: None,
            wake,
        }
    }

    /// The dialog open now, if any.
    pub fn open_now(&self) -> Option<DialogPurpose> {
        self.open
    }

    /// Opens the dialog for `purpose`, starting in the folder of `current`
    /// with its file name filled in. Ignored while another dialog is open.
    pub fn request(&mut self, purpose: DialogPurpose, current: &str) {
        if self.open.is_some() {
            return;
        }
        self.open = Some(purpose);
        let sender = self.sender.clone();
        let wake = Arc::clone(&self.wake);
        let (directory, file_name) = start_of(current);
        let spawned = std::thread::Builder::new()
            .name("file-dialog".into())
            .spawn(move || {
                let mut dialog = rfd::FileDialog::new().set_title(purpose.title());
                for (name, extensions) in purpose.filters() {
                    dialog = dialog.add_filter(*name, extensions);
                }
                if let Some(directory) = directory {
                    dialog = dialog.set_directory(directory);
                }
                let path = if purpose.picks_existing() {
                    dialog.pick_file()
                } else {
                    if let Some(name) = file_name {
                        dialog = dialog.set_file_name(name);
                    }
                    dialog.save_file()
                };
                // The window may be gone; then nobody waits for the answer.
                let _ = sender.send(DialogAnswer { purpose, path });
                wake();
            });
        if spawned.is_err() {
            self.open = None;
            let _ = self.sender.try_send(DialogAnswer {
                purpose,
                path: None,
            });
        }
    }

    /// The answer of the dialog that closed since the last call, if any.
    pub fn poll(&mut self) -> Option<DialogAnswer> {
        let answer = self.receiver.try_recv().ok()?;
        self.open = None;
        Some(answer)
    }
}

/// The folder to start in and the file name to offer, from a path field.
fn start_of(current: &str) -> (Option<PathBuf>, Option<String>) {
    let current = current.trim();
    if current.is_empty() {
        return (std::env::current_dir().ok(), None);
    }
    let path = Path::new(current);
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => Some(parent.to_path_buf()),
        _ => std::env::current_dir().ok(),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    (directory, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_folder_and_name_come_from_the_path_field() {
        let (dir, name) = start_of("/tmp/runs/turn.toml");
        assert_eq!(dir, Some(PathBuf::from("/tmp/runs")));
        assert_eq!(name.as_deref(), Some("turn.toml"));
        let (dir, name) = start_of(" flockfield.mp4 ");
        assert_eq!(dir, std::env::current_dir().ok());
        assert_eq!(name.as_deref(), Some("flockfield.mp4"));
        let (dir, name) = start_of("");
        assert_eq!(dir, std::env::current_dir().ok());
        assert_eq!(name, None);
    }

    #[test]
    fn each_purpose_leads_to_its_action_and_offers_its_file_types() {
        let path = PathBuf::from("x");
        assert!(matches!(
            DialogPurpose::Open.action(path.clone()),
            UiAction::Open(p) if p == path
        ));
        assert!(matches!(
            DialogPurpose::Save.action(path.clone()),
            UiAction::Save(p) if p == path
        ));
        assert!(matches!(
            DialogPurpose::Screenshot.action(path.clone()),
            UiAction::Screenshot(p) if p == path
        ));
        assert!(matches!(
            DialogPurpose::Record.action(path.clone()),
            UiAction::Record(p) if p == path
        ));
        assert!(DialogPurpose::Open.picks_existing());
        assert!(!DialogPurpose::Record.picks_existing());
        assert_eq!(DialogPurpose::Record.filters()[0].1, &["mp4"]);
        assert_eq!(DialogPurpose::Record.filters()[1].1, &["gif"]);
        assert_eq!(DialogPurpose::Open.filters()[0].1, &["toml"]);
    }

    /// Where no dialog can open, the answer still comes back (no file), the
    /// window is woken, and the next request may open a dialog again.
    #[test]
    fn an_unavailable_dialog_answers_no_file_and_wakes_the_window() {
        if dialogs_available() && std::env::var_os("DISPLAY").is_some() {
            // A real dialog would open and wait for a person.
            return;
        }
        let woken = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = Arc::clone(&woken);
        let mut dialogs = FileDialogs::new(Arc::new(move || {
            counter.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        }));
        dialogs.request(DialogPurpose::Save, "runs/tuned.toml");
        assert_eq!(dialogs.open_now(), Some(DialogPurpose::Save));
        // A second request while one is open is ignored.
        dialogs.request(DialogPurpose::Open, "");
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
        let answer = loop {
            if let Some(answer) = dialogs.poll() {
                break answer;
            }
            assert!(
                std::time::Instant::now() < deadline,
                "the dialog never answered"
            );
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        assert_eq!(
            answer,
            DialogAnswer {
                purpose: DialogPurpose::Save,
                path: None
            }
        );
        assert_eq!(dialogs.open_now(), None);
        assert_eq!(woken.load(std::sync::atomic::Ordering::SeqCst), 1);
        assert!(dialogs.poll().is_none(), "one answer per dialog");
    }
}
