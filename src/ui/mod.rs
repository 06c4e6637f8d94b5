//! The egui panel. It never touches the simulation: it reads the newest
//! snapshot and returns [`UiAction`]s (simulation commands and app requests).
//!
//! How it works: [`UiState`] keeps an editable copy of the live parameters.
//! Each frame it adopts the snapshot's parameters when they changed there (a
//! load, a reset, an accepted edit); a widget change sends the whole edited
//! copy as `SetParams`; a refused edit re-adopts the snapshot's values, so the
//! panel never shows a value that is not in force.

pub mod params_ui;
pub mod stats_ui;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;

use crate::render::ViewSettings;
use crate::runner::{DEFAULT_SPEED, SimCommand, SimEvent, SimSnapshot};
use crate::sim::SimParams;

pub use stats_ui::History;

/// What the panel asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum UiAction {
    /// A command for the simulation thread.
    Sim(SimCommand),
    /// Load a scenario file or built-in name.
    Open(PathBuf),
    /// Save the current scenario (tuned values) to a TOML file.
    Save(PathBuf),
    /// Render the current view to a PNG file.
    Screenshot(PathBuf),
    /// Fit the camera to the scene again.
    FitCamera,
}

/// Messages kept for the status area.
const MESSAGE_CAPACITY: usize = 8;

/// The panel's state between frames.
pub struct UiState {
    /// The editable copy of the live parameters.
    pub params: SimParams,
    synced: Option<Arc<SimParams>>,
    /// How the scene is drawn.
    pub view: ViewSettings,
    /// Requested speed (sim-seconds per second).
    pub speed: f64,
    /// The boid whose field and plots show (0-based).
    pub selected: usize,
    /// Keep the leader centred.
    pub follow_leader: bool,
    /// Plot history.
    pub history: History,
    /// Recent messages (refusals, errors, confirmations), newest last.
    pub messages: VecDeque<String>,
    /// Path field of "open".
    pub open_path: String,
    /// Path field of "save scenario".
    pub save_path: String,
    /// Path field of "render PNG".
    pub screenshot_path: String,
    /// Colour range fixed by the user (log10), if any.
    pub fixed_range: Option<[f32; 2]>,
    /// Frames per second of the window, for the status line.
    pub frames_per_sec: f64,
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            params: SimParams::default(),
            synced: None,
            view: ViewSettings::default(),
            speed: DEFAULT_SPEED,
            selected: 0,
            follow_leader: false,
            history: History::default(),
            messages: VecDeque::new(),
            open_path: String::new(),
            save_path: "scenario.toml".to_owned(),
            screenshot_path: "flockfield.png".to_owned(),
            fixed_range: None,
            frames_per_sec: 0.0,
        }
    }
}

impl UiState {
    /// Adopts the snapshot's parameters if they changed there, and records history.
    pub fn sync(&mut self, snapshot: &SimSnapshot) {
        if let Some(params) = &snapshot.params
            && self
                .synced
                .as_ref()
                .is_none_or(|synced| !Arc::ptr_eq(synced, params))
        {
            self.params = (**params).clone();
            self.synced = Some(params.clone());
        }
        self.selected = self.selected.min(snapshot.boids.len().saturating_sub(1));
        self.speed = snapshot.speed;
        self.history.record(snapshot, self.selected);
    }

    /// Shows an event; a refused edit puts the panel back on the values in force.
    pub fn event(&mut self, event: &SimEvent) {
        if let SimEvent::Refused(_) = event
            && let Some(synced) = &self.synced
        {
            self.params = (**synced).clone();
        }
        self.message(event.to_string());
    }

    /// Adds a message to the status area.
    pub fn message(&mut self, text: impl Into<String>) {
        if self.messages.len() == MESSAGE_CAPACITY {
            self.messages.pop_front();
        }
        self.messages.push_back(text.into());
    }
}

/// The whole side panel's contents; returns what the user asked for.
pub fn panel_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) -> Vec<UiAction> {
    let mut actions = Vec::new();
    egui::ScrollArea::vertical().show(ui, |ui| {
        params_ui::run_ui(ui, state, snapshot, &mut actions);
        let before = state.params.clone();
        params_ui::formation_ui(ui, state, snapshot);
        params_ui::gains_ui(ui, state);
        params_ui::obstacles_ui(ui, state);
        params_ui::body_and_integrator_ui(ui, state);
        if state.params != before {
            actions.push(UiAction::Sim(SimCommand::SetParams(Box::new(
                state.params.clone(),
            ))));
        }
        params_ui::view_ui(ui, state, snapshot, &mut actions);
        stats_ui::plots_ui(ui, state);
    });
    actions
}
