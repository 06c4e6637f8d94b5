//! The one kittest harness of these tests: the panel (with or without the
//! status line) or the window's whole egui, on a runner's snapshot, and the
//! pointer as a mouse moves it (kittest's `click` goes through accesskit).

use egui_kittest::Harness;
use flockfield::app::painter::{Chrome, window_ui};
use flockfield::runner::SimSnapshot;
use flockfield::ui::{UiAction, UiState, panel_ui, status_ui};

/// What a harness holds: the panel's state, the snapshot it shows, and the
/// actions it asked for since they were last taken.
pub struct Panel {
    pub state: UiState,
    pub snapshot: SimSnapshot,
    pub actions: Vec<UiAction>,
}

/// What a harness draws each frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Draws {
    /// The side panel alone.
    Panel,
    /// The panel, then the status line under it.
    PanelAndStatus,
    /// The window's egui (status line, timeline, panel, help, hints) as `chrome` shows it.
    Window(Chrome),
}

/// A `size` harness drawing `draws` on `snapshot`, its state synced to it;
/// a whole window gets the window's fonts.
pub fn build(snapshot: SimSnapshot, size: egui::Vec2, draws: Draws) -> Harness<'static, Panel> {
    let mut state = UiState::default();
    state.sync(&snapshot);
    // A whole window gets the window's fonts before it draws: they are set
    // in the builder's first pass and take effect from the next (the builder
    // runs passes at once), which is the first that draws.
    let mut fonts_pending = matches!(draws, Draws::Window(_));
    Harness::builder().with_size(size).build_ui_state(
        move |ui, panel: &mut Panel| {
            if std::mem::take(&mut fonts_pending) {
                flockfield::ui::install_fonts(ui.ctx());
                ui.ctx().request_repaint();
                return;
            }
            let actions = match draws {
                Draws::Panel => panel_ui(ui, &mut panel.state, &panel.snapshot),
                Draws::PanelAndStatus => {
                    let actions = panel_ui(ui, &mut panel.state, &panel.snapshot);
                    status_ui::status_ui(ui, &mut panel.state, &panel.snapshot);
                    actions
                }
                Draws::Window(chrome) => window_ui(ui, &mut panel.state, &panel.snapshot, chrome).0,
            };
            panel.actions.extend(actions);
        },
        Panel {
            state,
            snapshot,
            actions: Vec::new(),
        },
    )
}

/// A press and release of the primary button at `at`, the pointer moved
/// there first, queued for the next frame.
pub fn click_at(harness: &mut Harness<'_, Panel>, at: egui::Pos2) {
    harness.event(egui::Event::PointerMoved(at));
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::default(),
        });
    }
}

/// The pointer moved to `at`, pressed and released there, a frame after
/// each step (as a person's click: egui sees the press start a drag and
/// end it in place).
pub fn press_and_release_at<State>(harness: &mut Harness<'_, State>, at: egui::Pos2) {
    harness.hover_at(at);
    harness.run();
    harness.drag_at(at);
    harness.run();
    harness.drop_at(at);
    harness.run();
}

/// Every message the panel shows, oldest first.
pub fn messages(harness: &Harness<'_, Panel>) -> Vec<String> {
    harness
        .state()
        .state
        .messages
        .iter()
        .map(|m| m.text.clone())
        .collect()
}
