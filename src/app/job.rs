//! Work the window hands to a thread of its own (a recording's video, a web
//! report): the window polls it each frame and says what came of it.

use std::path::Path;
use std::thread::JoinHandle;

use crate::report::{self, ReportOptions};
use crate::sim::Scenario;

/// A background job that writes files, and the line to show when it ends.
#[derive(Debug)]
pub struct FileJob {
    what: String,
    handle: Option<JoinHandle<Result<String, String>>>,
}

impl FileJob {
    /// Runs `work` on a thread named `thread`; `what` names the job in its
    /// messages ("recording clip.mp4"). `work` returns the line to show.
    pub fn spawn(
        thread: &str,
        what: String,
        work: impl FnOnce() -> Result<String, String> + Send + 'static,
    ) -> Result<Self, String> {
        let handle = std::thread::Builder::new()
            .name(thread.to_owned())
            .spawn(work)
            .map_err(|error| format!("cannot start {what}: {error}"))?;
        Ok(Self {
            what,
            handle: Some(handle),
        })
    }

    /// What it is, e.g. "recording clip.mp4".
    pub fn what(&self) -> &str {
        &self.what
    }

    /// `None` while it runs; then what to tell the user (once).
    pub fn poll(&mut self) -> Option<Result<String, String>> {
        if !self.handle.as_ref()?.is_finished() {
            return None;
        }
        Some(self.join())
    }

    /// Waits for it to end (tests, and a window closing).
    pub fn wait(mut self) -> Result<String, String> {
        self.join()
    }

    fn join(&mut self) -> Result<String, String> {
        let Some(handle) = self.handle.take() else {
            return Err(format!("{} already reported", self.what));
        };
        match handle.join() {
            Ok(Ok(message)) => Ok(message),
            Ok(Err(message)) => Err(format!("{} failed: {message}", self.what)),
            Err(_) => Err(format!("{} failed: its thread panicked", self.what)),
        }
    }
}

/// The panel's "web report": `flockfield report` of `scenario` (the scene
/// from t = 0 with the values in force) into `dir`, on its own thread.
pub fn report(scenario: &Scenario, dir: &Path) -> Result<FileJob, String> {
    let valid = scenario
        .validate()
        .map_err(|problems| format!("cannot report on these values:\n{problems}"))?;
    let dir = dir.to_owned();
    let source = format!("{} (from the window)", scenario.scene.name);
    FileJob::spawn(
        "report",
        format!("the report in {}", dir.display()),
        move || {
            let outcome = report::run(&valid, &source, &ReportOptions::default(), &dir)
                .map_err(|error| error.to_string())?;
            let mut line = format!(
                "wrote {} ({} files)",
                outcome.page.display(),
                outcome.files.len()
            );
            if let Some(why) = outcome.recording.stop() {
                line.push_str(&format!(
                    "; the run stopped at t = {:.3} s: {why}",
                    outcome.recording.end_secs()
                ));
            }
            if let Some(why) = outcome.no_animation {
                line.push_str(&format!("; no GIF: {why}"));
            }
            Ok(line)
        },
    )
}
