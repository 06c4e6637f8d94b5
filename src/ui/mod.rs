//! The egui panel. It never touches the simulation: it reads the newest
//! snapshot and returns [`UiAction`]s (simulation commands and app requests).
//!
//! How it works: [`UiState`] keeps an editable copy of the live parameters.
//! Each frame it adopts the snapshot's parameters when they changed there (a
//! load, a reset, an accepted edit); a committed widget edit sends the whole
//! edited copy as `SetParams`; a refused edit re-adopts the snapshot's values,
//! so the panel never shows a value that is not in force. Every accepted edit
//! pushes the values it replaced on an undo stack (Ctrl+Z / Ctrl+Shift+Z);
//! loading a scenario starts the stacks over.

pub mod dialogs;
pub mod frame_times;
pub mod help_ui;
pub mod history;
pub mod messages;
pub mod number;
pub mod params_ui;
pub mod plots_ui;
pub mod prediction_ui;
pub mod scene_ui;
pub mod status_ui;
pub mod sweep_ui;
pub mod timeline_ui;

use std::path::PathBuf;
use std::sync::Arc;

use crate::runner::{DEFAULT_SPEED, Prediction, SimCommand, SimEvent, SimSnapshot};
use crate::scene::ViewSettings;
use crate::sim::SimParams;

pub use history::PlotHistory;
pub use messages::{Level, Messages};

/// What the panel asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum UiAction {
    /// A command for the simulation thread.
    Sim(SimCommand),
    /// Load a scenario file or built-in name.
    Open(PathBuf),
    /// Load a generated swarm (`flockfield generate --boids N --layout L`).
    Generate(crate::sim::swarm::SwarmSpec),
    /// Save the current scenario (tuned values) to a TOML file.
    Save(PathBuf),
    /// Render the current view to a PNG file.
    Screenshot(PathBuf),
    /// Fit the camera to the scene again.
    FitCamera,
    /// Save the pinned run (A) as a scenario file: its start state and values.
    SavePinned(PathBuf),
    /// Stop drawing the future a branch left behind.
    ClearAbandoned,
    /// Presentation mode on or off: no panel, status line, timeline or colour bar.
    Presentation(bool),
    /// Start a sweep from the scenario's start with the values in force.
    StartSweep(sweep_ui::SweepRequest),
    /// Stop the running sweep.
    CancelSweep,
    /// Start recording a video into this file (`.mp4` or `.gif`).
    Record(PathBuf),
    /// Stop recording: render the video.
    StopRecording,
    /// Write `flockfield report` of the scenario with the values in force
    /// (from t = 0) into this folder.
    Report(PathBuf),
    /// Open the platform's file dialog for this purpose (see [`dialogs`]).
    Browse(dialogs::DialogPurpose),
}

/// Edits kept for undo.
const UNDO_DEPTH: usize = 100;

/// Which way the edit in flight moves through the undo history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Travel {
    Undo,
    Redo,
}

/// The panel's state between frames.
pub struct UiState {
    /// The editable copy of the live parameters.
    pub params: SimParams,
    synced: Option<Arc<SimParams>>,
    synced_generation: u64,
    synced_scenario: String,
    /// The scenario as loaded when last synced (a scene edit replaces it).
    synced_loaded: Option<Arc<crate::sim::Scenario>>,
    /// The edits behind and ahead of the values in force.
    edits: UndoHistory,
    /// The help (keys and colours) is open.
    pub help_open: bool,
    /// A hint over the scene and the egui time it goes at.
    pub hint: Option<(String, f64)>,
    /// How the scene is drawn.
    pub view: ViewSettings,
    /// Requested speed (sim-seconds per second).
    pub speed: f64,
    /// The boid whose field and plots show (0-based).
    pub selected: usize,
    /// Keep the leader centred.
    pub follow_leader: bool,
    /// Plot history.
    pub history: PlotHistory,
    /// The status line's messages.
    pub messages: Messages,
    /// The plots in their own resizable window.
    pub plots_window: bool,
    /// The "swarm" row: how many boids and their layout.
    pub swarm: crate::sim::swarm::SwarmSpec,
    /// Colour range fixed by the user (log10), if any.
    pub fixed_range: Option<[f32; 2]>,
    /// The pinned run (A) to compare predictions with.
    pub pinned: Option<Arc<Prediction>>,
    /// The time the timeline's drag sent last (no repeats while the pointer rests).
    pub last_seek: Option<f64>,
    /// The time a right-click on the timeline chose, for its menu.
    pub timeline_menu_secs: Option<f64>,
    /// The scheduled event (its `[[events]]` index) a timeline drag moves.
    pub timeline_event_drag: Option<usize>,
    /// The time span the timeline bar shows, for the run (generation) it was
    /// set for: it only grows, so the markers do not jump after an edit.
    pub timeline_span: Option<(u64, f64, f64)>,
    /// The rows the status line's numbers took, for the width (points) they
    /// were laid out in.
    pub status_rows: (f32, usize),
    /// The Sweep section.
    pub sweep: sweep_ui::SweepPanel,
    /// The path fields of the File section.
    pub paths: PathFields,
    /// What the window measured and holds, written back for the panel to show.
    pub window: WindowReadings,
}

/// What an undo step puts back: the values in force, or a whole scenario
/// (a scene edit: the start, the values and the events before it).
#[derive(Clone, Debug)]
enum UndoStep {
    Values(Arc<SimParams>),
    Scene(Arc<crate::sim::Scenario>),
}

impl UndoStep {
    /// The command that puts it back.
    fn command(&self) -> SimCommand {
        match self {
            Self::Values(params) => SimCommand::SetParams(Box::new((**params).clone())),
            Self::Scene(scenario) => SimCommand::Load(Box::new((**scenario).clone())),
        }
    }
}

/// The undo and redo stacks, and which drag each step came from.
#[derive(Default)]
struct UndoHistory {
    undo: Vec<UndoStep>,
    redo: Vec<UndoStep>,
    travel: Option<Travel>,
    /// A scene edit (or the undo of one) was sent: the load it causes is a
    /// step of this history, not a new scenario.
    scene_edit_sent: bool,
    /// The scene edit sent last, until the scenario in force changes.
    last_scene_edit: Option<crate::sim::Scenario>,
    /// Drags begun in the panel so far: each is one gesture, one undo step.
    drags: u64,
    /// The drag the edits now being sent come from (`None`: typed, a click).
    edit_drag: Option<u64>,
    /// The drag the newest undo step came from.
    undo_drag: Option<u64>,
}

/// The path fields of the File section and the what-if's "save A as".
#[derive(Clone, Debug, PartialEq)]
pub struct PathFields {
    /// "open".
    pub open: String,
    /// "save scenario".
    pub save: String,
    /// "render PNG".
    pub screenshot: String,
    /// "record video".
    pub record: String,
    /// The folder of "web report".
    pub report: String,
    /// "save A as".
    pub pinned: String,
}

impl Default for PathFields {
    fn default() -> Self {
        Self {
            open: String::new(),
            save: "scenario.toml".to_owned(),
            screenshot: "flockfield.png".to_owned(),
            record: "flockfield.mp4".to_owned(),
            report: "report".to_owned(),
            pinned: "pinned.toml".to_owned(),
        }
    }
}

/// What the window measured and holds, for the panel and the status line.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowReadings {
    /// Frames per second of the window.
    pub frames_per_sec: f64,
    /// The heat map's resolution divisor the window chose (1: every pixel).
    pub field_scale: u32,
    /// The heat map is drawn on every this-many-th frame (1: every frame; a
    /// large flock's field at its coarsest still below 15 frames/s).
    pub field_every: u32,
    /// Where the window's frames spent their time over the last second.
    pub frame_breakdown: Option<frame_times::FrameBreakdown>,
    /// The sim time a recording in progress started at.
    pub recording_since: Option<f64>,
    /// Whether the platform's file dialog can be shown ("…" beside the path fields).
    pub file_dialogs: bool,
    /// The file dialog open now, if any (its "…" buttons wait).
    pub dialog_open: Option<dialogs::DialogPurpose>,
    /// Where a placement under the pointer lands (world), while the scene
    /// editor's handles are on and the pointer is over the scene: the status
    /// line shows it, so a start can be put on a chosen point by hand.
    pub pointer_place: Option<[f64; 2]>,
}

impl Default for WindowReadings {
    fn default() -> Self {
        Self {
            frames_per_sec: 0.0,
            field_scale: 1,
            field_every: 1,
            frame_breakdown: None,
            recording_since: None,
            file_dialogs: false,
            dialog_open: None,
            pointer_place: None,
        }
    }
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            params: SimParams::default(),
            synced: None,
            synced_generation: u64::MAX,
            synced_scenario: String::new(),
            synced_loaded: None,
            edits: UndoHistory::default(),
            help_open: false,
            hint: None,
            // The window shows its legend from the start (what the colours are).
            view: ViewSettings {
                legend: true,
                ..ViewSettings::default()
            },
            speed: DEFAULT_SPEED,
            selected: 0,
            follow_leader: false,
            history: PlotHistory::default(),
            messages: Messages::default(),
            plots_window: false,
            swarm: crate::sim::swarm::SwarmSpec {
                boids: 100,
                layout: crate::sim::swarm::SwarmLayout::Lattice,
                seed: 1,
            },
            fixed_range: None,
            pinned: None,
            last_seek: None,
            timeline_menu_secs: None,
            timeline_event_drag: None,
            timeline_span: None,
            status_rows: (0.0, 1),
            sweep: sweep_ui::SweepPanel::default(),
            paths: PathFields::default(),
            window: WindowReadings::default(),
        }
    }
}

impl UiState {
    /// Adopts the snapshot's parameters if they changed there, and records history.
    pub fn sync(&mut self, snapshot: &SimSnapshot) {
        let previous_params = self.synced.clone();
        let scene_edit = self.edits.scene_edit_sent;
        if let Some(params) = &snapshot.values.params
            && self
                .synced
                .as_ref()
                .is_none_or(|synced| !Arc::ptr_eq(synced, params))
        {
            let loaded = snapshot.values.scenario_name != self.synced_scenario
                || (snapshot.frame.generation != self.synced_generation && self.synced.is_some());
            match (self.synced.take(), loaded) {
                (Some(previous), false) => {
                    self.remember(UndoStep::Values(previous));
                    self.messages.edit_accepted();
                }
                // A scene edit's load: its step is filed below, with the scene.
                (Some(_), true) if scene_edit => {}
                _ => {
                    // A new scenario (or a reset to the scenario's values): a new history.
                    self.edits.undo.clear();
                    self.edits.redo.clear();
                }
            }
            if !scene_edit {
                self.edits.travel = None;
            }
            self.params = (**params).clone();
            self.synced = Some(params.clone());
        }
        if let Some(loaded) = &snapshot.values.scenario
            && self
                .synced_loaded
                .as_ref()
                .is_none_or(|synced| !Arc::ptr_eq(synced, loaded))
        {
            if let (true, Some(before), Some(values)) =
                (scene_edit, self.synced_loaded.take(), previous_params)
            {
                // The scenario in force before the edit: its start and events
                // as loaded, with the values then in force.
                self.remember(UndoStep::Scene(Arc::new(crate::sim::Scenario {
                    scene: before.scene.clone(),
                    params: (*values).clone(),
                    events: before.events.clone(),
                })));
                self.messages.edit_accepted();
            }
            self.edits.scene_edit_sent = false;
            self.edits.last_scene_edit = None;
            self.edits.travel = None;
            self.synced_loaded = Some(loaded.clone());
        }
        if snapshot.values.scenario_name != self.synced_scenario
            && !self.synced_scenario.is_empty()
            && !scene_edit
        {
            // Another scenario: a pinned run of the old one compares with nothing here.
            self.pinned = None;
            // Another scenario: its leader is selected, and a boid's field is its leader's.
            self.selected = snapshot.leader();
            if matches!(self.view.field, crate::scene::FieldMode::Boid(_)) {
                self.view.field = crate::scene::FieldMode::Boid(self.selected);
            }
        }
        if snapshot.frame.generation != self.synced_generation && self.synced_generation != u64::MAX
        {
            // Another run (a load, a reset): the old run's stop is not this one's.
            self.messages.run_replaced();
        }
        self.synced_generation = snapshot.frame.generation;
        self.synced_scenario
            .clone_from(&snapshot.values.scenario_name);
        self.selected = self
            .selected
            .min(snapshot.frame.boids.len().saturating_sub(1));
        self.speed = snapshot.status.speed;
        self.history.record(snapshot);
    }

    /// Files the values an accepted edit replaced on the right stack.
    ///
    /// The edits of one drag are one step: the values before the drag.
    fn remember(&mut self, previous: UndoStep) {
        let stack = match self.edits.travel {
            Some(Travel::Undo) => {
                self.edits.undo_drag = None;
                &mut self.edits.redo
            }
            Some(Travel::Redo) => {
                self.edits.undo_drag = None;
                &mut self.edits.undo
            }
            None => {
                self.edits.redo.clear();
                if self.edits.edit_drag.is_some() && self.edits.edit_drag == self.edits.undo_drag {
                    return;
                }
                self.edits.undo_drag = self.edits.edit_drag;
                &mut self.edits.undo
            }
        };
        if stack.len() == UNDO_DEPTH {
            stack.remove(0);
        }
        stack.push(previous);
    }

    /// The command that undoes the newest accepted edit, if any.
    pub fn undo(&mut self) -> Option<SimCommand> {
        let previous = self.edits.undo.pop()?;
        self.edits.travel = Some(Travel::Undo);
        self.edits.scene_edit_sent = matches!(previous, UndoStep::Scene(_));
        Some(previous.command())
    }

    /// The command that redoes the newest undone edit, if any.
    pub fn redo(&mut self) -> Option<SimCommand> {
        let next = self.edits.redo.pop()?;
        self.edits.travel = Some(Travel::Redo);
        self.edits.scene_edit_sent = matches!(next, UndoStep::Scene(_));
        Some(next.command())
    }

    /// Whether `edited` differs from the scene edit sent last for the scenario
    /// in force (then it is remembered as sent).
    pub fn scene_edit_is_new(&mut self, edited: &crate::sim::Scenario) -> bool {
        if self.edits.last_scene_edit.as_ref() == Some(edited) {
            return false;
        }
        self.edits.last_scene_edit = Some(edited.clone());
        true
    }

    /// Whether a scene edit (or its undo) was sent and its load not yet seen.
    pub fn scene_edit_in_flight(&self) -> bool {
        self.edits.scene_edit_sent
    }

    /// A drag on the scene begins (one gesture, one undo step).
    pub fn begin_scene_drag(&mut self) {
        self.edits.drags += 1;
    }

    /// A scene edit is being sent (a load of the edited scenario): its load
    /// becomes one undo step, the scenario before it.
    pub fn scene_edit_sent(&mut self, dragging: bool) {
        self.edits.scene_edit_sent = true;
        self.edits.edit_drag = dragging.then_some(self.edits.drags);
    }

    /// Edits that can be undone and redone.
    pub fn undo_depth(&self) -> (usize, usize) {
        (self.edits.undo.len(), self.edits.redo.len())
    }

    /// Shows an event; a refused edit puts the panel back on the values in force.
    pub fn event(&mut self, event: &SimEvent) {
        let level = match event {
            SimEvent::Refused(_) => {
                if let Some(synced) = &self.synced {
                    self.params = (**synced).clone();
                }
                // An undo or redo that is refused moves nothing.
                self.edits.travel = None;
                self.edits.scene_edit_sent = false;
                Level::Refusal
            }
            SimEvent::Error(_) | SimEvent::Crashed(_) => {
                self.messages.push_of_run(event.to_string(), Level::Error);
                return;
            }
        };
        self.messages.push(event.to_string(), level);
    }

    /// Shows `text` over the scene for `secs` from the egui time `now`.
    pub fn show_hint(&mut self, text: impl Into<String>, now: f64, secs: f64) {
        self.hint = Some((text.into(), now + secs));
    }

    /// Adds a message to the status line.
    pub fn message(&mut self, text: impl Into<String>, level: Level) {
        self.messages.push(text, level);
    }

    /// The path field of the row a file dialog serves.
    pub fn path_field(&mut self, purpose: dialogs::DialogPurpose) -> &mut String {
        match purpose {
            dialogs::DialogPurpose::Open => &mut self.paths.open,
            dialogs::DialogPurpose::Save => &mut self.paths.save,
            dialogs::DialogPurpose::Screenshot => &mut self.paths.screenshot,
            dialogs::DialogPurpose::Record => &mut self.paths.record,
        }
    }
}

/// Where a label `width` wide starts: centred under its tick at `tick_x`,
/// moved only as far as it takes to stay within `(left, right)` (the
/// timeline's time labels, the sweep map's x labels).
pub fn label_left(tick_x: f32, width: f32, (left, right): (f32, f32)) -> f32 {
    (tick_x - 0.5 * width).min(right - width).max(left)
}

/// The window's fonts: egui's own, then the arrows (← → ⇄ …) of DejaVu Sans,
/// which egui's lack (`assets/fonts`, its licence beside it), in both families.
pub fn install_fonts(ctx: &egui::Context) {
    const ARROWS: &str = "dejavu-arrows";
    let mut fonts = egui::FontDefinitions::default();
    fonts.font_data.insert(
        ARROWS.to_owned(),
        Arc::new(egui::FontData::from_static(include_bytes!(
            "../../assets/fonts/DejaVuSans-Arrows.ttf"
        ))),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .entry(family)
            .or_default()
            .push(ARROWS.to_owned());
    }
    ctx.set_fonts(fonts);
}

/// The whole side panel's contents; returns what the user asked for.
pub fn panel_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) -> Vec<UiAction> {
    let mut actions = Vec::new();
    if ui.ctx().drag_started_id().is_some() {
        state.edits.drags += 1;
    }
    undo_shortcuts(ui, state, &mut actions);
    egui::ScrollArea::vertical().show(ui, |ui| {
        params_ui::run_ui(ui, state, snapshot, &mut actions);
        scene_ui::scene_ui(ui, state, snapshot, &mut actions);
        prediction_ui::prediction_ui(ui, state, snapshot, &mut actions);
        let before = state.params.clone();
        params_ui::edit_history_ui(ui, state, snapshot, &mut actions);
        params_ui::formation_ui(ui, state, snapshot);
        params_ui::gains_ui(ui, state);
        params_ui::obstacles_ui(ui, state);
        params_ui::walls_ui(ui, state);
        params_ui::flocks_ui(ui, state);
        params_ui::body_and_integrator_ui(ui, state);
        if state.params != before {
            // A drag's edits are one undo step; any other edit is its own.
            let ctx = ui.ctx();
            let dragging = ctx.dragged_id().is_some() || ctx.drag_stopped_id().is_some();
            state.edits.edit_drag = dragging.then_some(state.edits.drags);
            actions.push(UiAction::Sim(SimCommand::SetParams(Box::new(
                state.params.clone(),
            ))));
        }
        params_ui::view_ui(ui, state, snapshot, &mut actions);
        sweep_ui::sweep_ui(ui, state, snapshot, &mut actions);
        let marks = snapshot
            .status
            .timeline
            .as_ref()
            .map(|timeline| plots_ui::marks_of(&timeline.events))
            .unwrap_or_default();
        plots_ui::plots_ui(ui, state, snapshot.status.prediction.as_deref(), &marks);
    });
    release_button_focus(ui);
    actions
}

/// After a click, the keyboard goes back to the scene unless a text field
/// took it: a button that kept the focus would take Space (egui presses a
/// focused button with it) instead of play/pause. Tab still moves the focus
/// through the panel (that is no click).
fn release_button_focus(ui: &egui::Ui) {
    let clicked = ui.input(|input| input.pointer.any_released());
    if clicked
        && !ui.ctx().egui_wants_keyboard_input()
        && let Some(id) = ui.memory(|memory| memory.focused())
    {
        ui.memory_mut(|memory| memory.surrender_focus(id));
    }
}

/// Ctrl+Z undoes, Ctrl+Shift+Z (or Ctrl+Y) redoes, unless a text field has
/// the keyboard (it undoes its own typing).
fn undo_shortcuts(ui: &mut egui::Ui, state: &mut UiState, actions: &mut Vec<UiAction>) {
    if ui.memory(|memory| memory.focused().is_some()) {
        return;
    }
    let undo = egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Z);
    let redo = egui::KeyboardShortcut::new(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    let redo_y = egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Y);
    // The longer shortcut first: Ctrl+Shift+Z also matches Ctrl+Z.
    let command = if ui.input_mut(|i| i.consume_shortcut(&redo) || i.consume_shortcut(&redo_y)) {
        state.redo()
    } else if ui.input_mut(|i| i.consume_shortcut(&undo)) {
        state.undo()
    } else {
        None
    };
    if let Some(command) = command {
        actions.push(UiAction::Sim(command));
    }
}
