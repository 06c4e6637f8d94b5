//! What a first-time user needs on screen: the keys and the mouse (F1 or
//! `?`, and the panel's `?` button), what the colours mean, and a short hint
//! over the scene (how to leave presentation mode).

use crate::ui::UiState;

/// The keys and the mouse, as the help lists them: (what to press, what it does).
/// The window's keys (`app::input::key_command`) are all here (a test).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play / pause"),
    ("S", "one integrator step (pauses)"),
    ("R", "reset to t = 0, keeping the values"),
    (
        "F",
        "the heat map: the selected boid's L → the flock's → off",
    ),
    ("H", "hide / show the panel"),
    ("P", "presentation mode (the scene alone) on / off"),
    ("L", "hand the lead to the selected boid"),
    (
        "E",
        "the scene editor on / off: drag a boid's start, its heading dot, a slot's square, a disk's rim or the dot of its velocity",
    ),
    ("B", "a boid at the pointer (the run restarts from t = 0)"),
    (
        "Delete",
        "remove the selected boid (the run restarts from t = 0)",
    ),
    (
        "Ctrl while dragging",
        "snap to the 0.5 grid and to 15° headings",
    ),
    ("Shift+drag (scene editor)", "draw a wall"),
    ("F1 or ?", "this help"),
    ("← / →", "previous / next keyframe (the timeline)"),
    ("Home / End", "the start / the newest state of the run"),
    ("Ctrl+Z / Ctrl+Shift+Z", "undo / redo an edit of the values"),
    ("click a boid", "select it (its field, its plots)"),
    (
        "drag an obstacle, a wall's end or the target",
        "move it (a live edit)",
    ),
    ("drag empty space / wheel", "pan / zoom"),
];

/// What the scene's colours mean.
pub const COLOURS: &[(&str, &str)] = &[
    (
        "orange body",
        "the leader; each follower has its own colour",
    ),
    (
        "small ring in a boid's colour",
        "its ghost target (where the formation wants it)",
    ),
    ("red disk", "the leader's target"),
    (
        "grey disk with a ring",
        "an obstacle; the ring is ro + r_v, the closest a boid's centre may come",
    ),
    (
        "the heat map",
        "L of the boid shown (log colour scale, the bar on the right)",
    ),
    (
        "dark discs around the boids (paper: light)",
        "outside the domain of L: another boid's protective circle, where L has no value",
    ),
    (
        "(o) split, (o) rejoin, (•) arrival",
        "the predicted moments (the timeline's markers)",
    ),
    (
        "dashed paths",
        "the predicted future (B); dimmed: the pinned run (A)",
    ),
];

/// Whether F1 or `?` was pressed this frame (no text field has the keyboard).
pub fn help_key_pressed(ctx: &egui::Context) -> bool {
    !ctx.egui_wants_keyboard_input()
        && ctx.input(|input| {
            input.key_pressed(egui::Key::F1)
                || input.key_pressed(egui::Key::Questionmark)
                || input
                    .events
                    .iter()
                    .any(|event| matches!(event, egui::Event::Text(text) if text == "?"))
        })
}

/// The help window, while open.
pub fn help_window(ctx: &egui::Context, state: &mut UiState) {
    if help_key_pressed(ctx) {
        state.help_open = !state.help_open;
    }
    let mut open = state.help_open;
    egui::Window::new("Keys and colours")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .default_width(460.0)
        .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
        .show(ctx, |ui| {
            table(ui, "help keys", SHORTCUTS);
            ui.separator();
            table(ui, "help colours", COLOURS);
            ui.separator();
            ui.weak("F1, ? or the window's × closes this.");
        });
    state.help_open = open;
}

fn table(ui: &mut egui::Ui, id: &str, rows: &[(&str, &str)]) {
    egui::Grid::new(id)
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for (what, does) in rows {
                ui.strong(*what);
                ui.label(*does);
                ui.end_row();
            }
        });
}

/// How presentation mode is left, shown when it begins.
pub const PRESENTATION_HINT: &str =
    "presentation mode: P brings the panel back (F1: keys and colours)";

/// How long [`PRESENTATION_HINT`] shows, seconds.
pub const PRESENTATION_HINT_SECS: f64 = 5.0;

/// The hint over the scene (e.g. how presentation mode is left), until it expires.
pub fn hint_ui(ctx: &egui::Context, state: &mut UiState) {
    let now = ctx.input(|input| input.time);
    let Some((text, until)) = state.hint.clone() else {
        return;
    };
    if now >= until {
        state.hint = None;
        return;
    }
    ctx.request_repaint_after(std::time::Duration::from_secs_f64(until - now));
    egui::Area::new(egui::Id::unique("flockfield hint"))
        .anchor(egui::Align2::CENTER_TOP, egui::vec2(0.0, 12.0))
        .interactable(false)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.label(text);
            });
        });
}
