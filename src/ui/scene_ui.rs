//! The Scene section: the initial flock. A new empty world, the flock's
//! size (new boids in their formation slots behind the leader), each boid's
//! start (x, y, θ, v, ω), add and remove. A scene edit is a load of the
//! edited scenario (`sim::scene_edit`): the runner validates it as a file is
//! and refuses it with the loader's words, changing nothing; accepted, the
//! run restarts from t = 0 and the what-if predicts the new run at once.

use crate::runner::{SimCommand, SimSnapshot};
use crate::sim::problem::Validity;
use crate::sim::scene_edit;
use crate::sim::state::BoidState;
use crate::sim::{Scenario, SimParams};
use crate::ui::number::{NumberRule, number_field};
use crate::ui::{Level, UiAction, UiState};

/// Boids whose start rows the section lists (the selected one is listed too).
pub const LISTED_BOIDS: usize = 40;

/// Above this many boids the window runs slower than real time on a machine
/// like this one (swarm-1000 ran at 0.75× with its field at 1/4 resolution).
pub const LIVE_BOIDS: usize = 500;

/// The scenario a scene edit starts from: the scene and events as loaded,
/// with the values in force.
pub fn scenario_in_force(snapshot: &SimSnapshot, params: &SimParams) -> Option<Scenario> {
    let loaded = snapshot.values.scenario.as_deref()?;
    Some(Scenario {
        scene: loaded.scene.clone(),
        params: params.clone(),
        events: loaded.events.clone(),
    })
}

/// Asks the runner to load `edited` (a scene edit); says so when the flock is
/// larger than runs live.
pub fn load_edit(state: &mut UiState, edited: Scenario, actions: &mut Vec<UiAction>) {
    load_edit_of(state, edited, false, actions);
}

/// [`load_edit`] of a drag's frame (`dragging`: the edits of one drag are one
/// undo step).
pub fn load_edit_of(
    state: &mut UiState,
    edited: Scenario,
    dragging: bool,
    actions: &mut Vec<UiAction>,
) {
    if !state.scene_edit_is_new(&edited) {
        // The same edit again (egui's next pass of the same commit, or a
        // refused edit retyped): sent once, refused once.
        return;
    }
    let n = edited.scene.boids.len();
    if n > LIVE_BOIDS {
        state.message(
            format!(
                "{n} boids: more than this machine runs live at 1× (above {LIVE_BOIDS}; \
                 swarm-1000 ran at 0.75×); `flockfield simulate` runs it at full speed"
            ),
            Level::Note,
        );
    }
    state.scene_edit_sent(dragging);
    actions.push(UiAction::Sim(SimCommand::Load(Box::new(edited))));
}

/// The Scene section.
pub fn scene_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    // The header stands from the first frame (the panel's layout does not
    // wait for the simulation's first snapshot).
    egui::CollapsingHeader::new("Scene (the start)")
        .default_open(false)
        .show(ui, |ui| {
            let Some(scenario) = scenario_in_force(snapshot, &state.params) else {
                ui.weak("waiting for the simulation…");
                return;
            };
            ui.horizontal(|ui| {
                if ui
                    .button("New scene")
                    .on_hover_text("an empty world: one leader, Table 1's gains, no obstacles")
                    .clicked()
                {
                    load_edit(state, scene_edit::new_scene(), actions);
                }
                let name = ui.label("boids");
                let mut count = scenario.scene.boids.len();
                let response = ui
                    .add(egui::DragValue::new(&mut count).range(1..=crate::sim::params::MAX_BOIDS))
                    .labelled_by(name.id)
                    .on_hover_text("new boids start at rest in their slots behind the leader");
                if count != scenario.scene.boids.len() && !response.dragged() {
                    load_edit(state, scene_edit::resize(&scenario, count), actions);
                }
            });
            ui.checkbox(&mut state.view.scene_handles, "edit in the view (E)")
                .on_hover_text(
                    "drag a boid's start, its heading dot, its slot's square (the formation \
                     becomes custom), a disk's rim (its radius) or its velocity dot (at its \
                     centre at rest); Shift+drag draws a wall; B adds a boid at the pointer, \
                     Delete removes the selected one; hold Ctrl to snap to the 0.5 grid and 15°",
                );
            if let Some(edited) = start_rows(ui, state, &scenario) {
                load_edit(state, edited, actions);
            }
            ui.weak("a change here restarts the run from t = 0");
        });
}

/// The start rows (x, y, θ, v, ω and remove) of the listed boids; the edited
/// scenario if one changed.
fn start_rows(ui: &mut egui::Ui, state: &mut UiState, scenario: &Scenario) -> Option<Scenario> {
    let boids = &scenario.scene.boids;
    let selected = state.selected;
    let listed: Vec<usize> = (0..boids.len())
        .filter(|&i| i < LISTED_BOIDS || i == selected)
        .collect();
    let coordinate = -1e6..=1e6;
    let angle = -std::f64::consts::TAU..=std::f64::consts::TAU;
    let speed = -10.0..=10.0;
    let mut edited = None;
    let mut notes = Vec::new();
    // In its own horizontal scroll: the table is wider than the panel at its
    // default width (widen the panel to see it whole). The bar has its own
    // row: a floating one covered the last boid's fields under the pointer.
    ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
    egui::ScrollArea::horizontal()
        .id_salt("scene boids scroll")
        .show(ui, |ui| {
            egui::Grid::new("scene boids")
                .num_columns(7)
                .show(ui, |ui| {
                    ui.label("");
                    for axis in ["x", "y", "θ", "v", "ω"] {
                        ui.label(axis);
                    }
                    ui.end_row();
                    for &index in &listed {
                        let boid = boids[index];
                        ui.label(format!("{}", index + 1));
                        let mut values = [boid.x, boid.y, boid.theta, boid.v, boid.omega];
                        let names = ["x", "y", "θ", "v", "ω"];
                        let drags = [&coordinate, &coordinate, &angle, &speed, &speed];
                        for (k, value) in values.iter_mut().enumerate() {
                            let name = format!("boid {} start {}", index + 1, names[k]);
                            let rule = NumberRule {
                                name: &name,
                                valid: &Validity::Finite,
                                drag: drags[k],
                                mixed: false,
                            };
                            let (response, edit) = number_field(ui, value, rule);
                            // Its own accessible name ("boid 2 start x"): the column's
                            // header is the same for every row.
                            ui.ctx().accesskit_node_builder(response.id, |node| {
                                node.set_label(name.clone());
                            });
                            notes.extend(edit.refused);
                        }
                        let [x, y, theta, v, omega] = values;
                        let moved = BoidState {
                            x,
                            y,
                            theta,
                            v,
                            omega,
                        };
                        if moved != boid {
                            edited = Some(scene_edit::set_boid(scenario, index, moved));
                        }
                        let removable = boids.len() > 1 && scenario.params.leader != index + 1;
                        if ui
                            .add_enabled(removable, egui::Button::new("remove").small())
                            .on_disabled_hover_text("the leader stays (hand the lead on first)")
                            .clicked()
                        {
                            edited = scene_edit::remove_boid(scenario, index);
                        }
                        ui.end_row();
                    }
                });
        });
    if boids.len() > listed.len() {
        ui.weak(format!(
            "boids 1–{LISTED_BOIDS} of {} listed; click a boid in the scene to list it",
            boids.len()
        ));
    }
    ui.horizontal(|ui| {
        if ui
            .button("add boid")
            .on_hover_text("at rest in its slot behind the leader")
            .clicked()
        {
            edited = Some(scene_edit::resize(scenario, boids.len() + 1));
        }
        if ui
            .button("add a flock")
            .on_hover_text(
                "a leader and four followers below the flock, with their own target \
                 (edit it in the Flocks section)",
            )
            .clicked()
        {
            edited = Some(scene_edit::add_flock(scenario, 4));
        }
    });
    for note in notes {
        state.message(note, Level::Refusal);
    }
    edited
}
