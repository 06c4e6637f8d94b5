//! The panel's editing sections: run controls, undo/redo, formation, gains
//! and limits, body and integrator, obstacles, view. Every number's row is
//! drawn from its declaration in `sim::params::spec` (label, range, rule,
//! tooltip), so a new parameter gets its row by being declared there. Numbers
//! are [`number_field`]s: typed values apply on Enter or when the field loses
//! focus and are checked against the model's rule (refused with a note, never
//! clamped); drags and sliders apply live within the panel's range.

use std::ops::RangeInclusive;
use std::path::PathBuf;

use crate::config::BUILTIN_SCENARIOS;
use crate::render::colormap::Colormap;
use crate::runner::{RunMode, SPEED_SLIDER_RANGE, SimCommand, SimSnapshot};
use crate::scene::{FieldMode, Outside, Style, ViewSettings};
use crate::sim::params::FormationRotate;
use crate::sim::params::spec::{self, ParamSpec, Section, Slot};
use crate::sim::params::{
    OBSTACLE_RADIUS_RANGE, Obstacle, PerBoid, PerPair, WALL_HALF_THICKNESS_RANGE, Wall,
};
use crate::sim::parking::ParkingMode;
use crate::sim::problem::Validity;
use crate::sim::{Attraction, FormationPreset, FormationSpec, Method, SimParams};
use crate::ui::dialogs::DialogPurpose;
use crate::ui::number::{NumberRule, labelled_number_field, number_field};
use crate::ui::{Level, UiAction, UiState};

/// Play/pause, step, reset, speed, scenarios, save, screenshot.
pub fn run_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    egui::CollapsingHeader::new("Run")
        .default_open(true)
        .show(ui, |ui| {
            playback_rows(ui, state, snapshot, actions);
            file_rows(ui, state, actions);
        });
}

/// Play/pause, step and reset; the speed; the built-in scenarios.
fn playback_rows(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    ui.horizontal(|ui| {
        let running = snapshot.status.mode == RunMode::Running;
        if ui.button(if running { "Pause" } else { "Play" }).clicked() {
            actions.push(UiAction::Sim(SimCommand::Pause(running)));
        }
        if ui.button("Step").clicked() {
            actions.push(UiAction::Sim(SimCommand::StepOnce));
        }
        if ui.button("Reset").clicked() {
            actions.push(UiAction::Sim(SimCommand::Reset));
        }
        if ui
            .button("?")
            .on_hover_text("keys, mouse and what the colours mean (F1)")
            .clicked()
        {
            state.help_open = !state.help_open;
        }
    });
    let mut speed = state.speed;
    let response = ui.add(
        egui::Slider::new(&mut speed, SPEED_SLIDER_RANGE)
            .logarithmic(true)
            .text("speed (sim-s per s)"),
    );
    if response.changed() {
        state.speed = speed;
        actions.push(UiAction::Sim(SimCommand::SetSpeed(speed)));
    }
    ui.horizontal(|ui| {
        let name = ui.label("scenario");
        // Tall enough for every built-in: a list that scrolled reopened where it
        // was left, under a click meant for another scenario.
        let row = ui.spacing().interact_size.y + ui.spacing().item_spacing.y;
        egui::ComboBox::from_id_salt("scenario")
            .height(row * (BUILTIN_SCENARIOS.len() as f32 + 1.0))
            .selected_text(snapshot.values.scenario_name.clone())
            .show_ui(ui, |ui| {
                for builtin in BUILTIN_SCENARIOS {
                    if ui
                        .selectable_label(
                            snapshot.values.scenario_name == builtin.name,
                            builtin.name,
                        )
                        .clicked()
                    {
                        actions.push(UiAction::Open(PathBuf::from(builtin.name)));
                    }
                }
            })
            .response
            .labelled_by(name.id);
    });
    swarm_row(ui, state, actions);
}

/// "swarm [N] [layout] Generate": a well-posed flock of N boids (`sim::swarm`).
fn swarm_row(ui: &mut egui::Ui, state: &mut UiState, actions: &mut Vec<UiAction>) {
    use crate::sim::swarm::SwarmLayout;
    ui.horizontal_wrapped(|ui| {
        let name = ui.label("swarm");
        ui.add(
            egui::DragValue::new(&mut state.swarm.boids)
                .range(1..=crate::sim::params::MAX_BOIDS)
                .suffix(" boids"),
        )
        .labelled_by(name.id)
        .on_hover_text(
            "a flock of this many boids, each at rest in its slot, r_v apart at rest, \
             two disks and the target scaled with it",
        );
        let layout_name = ui.label("as");
        egui::ComboBox::from_id_salt("swarm layout")
            .selected_text(state.swarm.layout.name())
            .show_ui(ui, |ui| {
                for layout in SwarmLayout::ALL {
                    ui.selectable_value(&mut state.swarm.layout, layout, layout.name());
                }
            })
            .response
            .labelled_by(layout_name.id);
        if ui.button("Generate").clicked() {
            actions.push(UiAction::Generate(state.swarm));
        }
    });
}

/// The path rows: open, save, render, record (or the recording's stop), report.
fn file_rows(ui: &mut egui::Ui, state: &mut UiState, actions: &mut Vec<UiAction>) {
    let dialogs = DialogButtons::of(state);
    let rows = [
        (
            "open file…",
            &mut state.paths.open,
            "Open",
            DialogPurpose::Open,
        ),
        (
            "save scenario",
            &mut state.paths.save,
            "Save",
            DialogPurpose::Save,
        ),
        (
            "render PNG",
            &mut state.paths.screenshot,
            "Render",
            DialogPurpose::Screenshot,
        ),
    ];
    for (label, path, button, purpose) in rows {
        dialogs.row(ui, label, path, button, purpose, actions);
    }
    match state.window.recording_since {
        None => dialogs.row(
            ui,
            "record video",
            &mut state.paths.record,
            "Record",
            DialogPurpose::Record,
            actions,
        ),
        Some(since) => {
            ui.horizontal(|ui| {
                ui.label(format!(
                    "recording {} since t = {since:.1} s",
                    state.paths.record
                ));
                if ui.button("Stop").clicked() {
                    actions.push(UiAction::StopRecording);
                }
            });
        }
    }
    // `flockfield report` of these values, from t = 0, into a folder.
    path_row(ui, "web report", &mut state.paths.report, "Write", |dir| {
        actions.push(UiAction::Report(dir));
    });
}

/// The "…" buttons that open the platform's file dialog at the end of a path
/// row; none where no dialog can be shown (the path field stays the way).
#[derive(Clone, Copy)]
struct DialogButtons {
    available: bool,
    open: Option<DialogPurpose>,
}

impl DialogButtons {
    fn of(state: &UiState) -> Self {
        Self {
            available: state.window.file_dialogs,
            open: state.window.dialog_open,
        }
    }

    /// A path row whose button sends `purpose`'s action for the typed path,
    /// and whose "…" (where a dialog can be shown) opens the dialog instead.
    fn row(
        self,
        ui: &mut egui::Ui,
        label: &str,
        path: &mut String,
        button: &str,
        purpose: DialogPurpose,
        actions: &mut Vec<UiAction>,
    ) {
        let mut chosen = None;
        let browse = path_row_with(
            ui,
            label,
            path,
            button,
            |p| chosen = Some(p),
            |ui| {
                if !self.available {
                    return false;
                }
                let hover = match self.open {
                    None => format!("{} (the system's file dialog)", purpose.title()),
                    Some(open) => format!("a dialog is open: {}", open.title()),
                };
                ui.add_enabled(self.open.is_none(), egui::Button::new("…"))
                    .on_hover_text(hover.clone())
                    .on_disabled_hover_text(hover)
                    .clicked()
            },
        );
        if let Some(path) = chosen {
            actions.push(purpose.action(path));
        }
        if browse {
            actions.push(UiAction::Browse(purpose));
        }
    }
}

pub(crate) fn path_row(
    ui: &mut egui::Ui,
    label: &str,
    path: &mut String,
    button: &str,
    on_click: impl FnMut(PathBuf),
) {
    path_row_with(ui, label, path, button, on_click, |_| false);
}

/// A path row with something more at its end (the dialog's button).
fn path_row_with(
    ui: &mut egui::Ui,
    label: &str,
    path: &mut String,
    button: &str,
    mut on_click: impl FnMut(PathBuf),
    end: impl FnOnce(&mut egui::Ui) -> bool,
) -> bool {
    ui.horizontal(|ui| {
        let name = ui.label(label);
        // The buttons from the right, the field in all that is left between:
        // a narrow panel shortens the field instead of widening the panel.
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            let ended = end(ui);
            let clicked = ui.button(button).clicked();
            let width = (ui.available_width() - ui.spacing().item_spacing.x).max(40.0);
            ui.add(egui::TextEdit::singleline(path).desired_width(width))
                .labelled_by(name.id);
            // After the field took this frame's keys: a click right after
            // typing acts on all that was typed.
            if clicked && !path.trim().is_empty() {
                on_click(PathBuf::from(path.trim()));
            }
            ended
        })
        .inner
    })
    .inner
}

/// Undo, redo and "reset values": the way back for a person tuning by hand.
pub fn edit_history_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    let (undo, redo) = state.undo_depth();
    ui.horizontal(|ui| {
        if ui
            .add_enabled(undo > 0, egui::Button::new("Undo"))
            .on_hover_text("Ctrl+Z: the values before the last accepted edit")
            .clicked()
            && let Some(command) = state.undo()
        {
            actions.push(UiAction::Sim(command));
        }
        if ui
            .add_enabled(redo > 0, egui::Button::new("Redo"))
            .on_hover_text("Ctrl+Shift+Z")
            .clicked()
            && let Some(command) = state.redo()
        {
            actions.push(UiAction::Sim(command));
        }
        let scenario = snapshot.values.scenario_params.as_deref();
        let differs = scenario.is_some_and(|scenario| *scenario != state.params);
        if ui
            .add_enabled(differs, egui::Button::new("Reset values"))
            .on_hover_text(
                "Every value back to the scenario's (the flock keeps moving; R resets it)",
            )
            .clicked()
            && let Some(scenario) = scenario
        {
            actions.push(UiAction::Sim(SimCommand::SetParams(Box::new(
                scenario.clone(),
            ))));
        }
    });
}

/// Preset buttons (with `custom` among them), every preset's size row, and
/// the (a_i, b_i) table. The layout never changes while typing: rows that do
/// not apply to the preset in force are shown greyed, not removed.
pub fn formation_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) {
    let counts = Counts::of(state);
    let mut notes = Vec::new();
    egui::CollapsingHeader::new("Formation")
        .default_open(true)
        .show(ui, |ui| {
            let offsets_in_force: Vec<[f64; 2]> = snapshot
                .values
                .model
                .as_deref()
                .map(|model| model.offsets.iter().skip(1).copied().collect())
                .unwrap_or_default();
            let formation = &mut state.params.formation;
            ui.horizontal_wrapped(|ui| {
                for preset in FormationPreset::ALL {
                    let selected = formation.preset == preset;
                    let response = ui.selectable_label(selected, preset.name());
                    if !response.clicked() || selected {
                        continue;
                    }
                    if preset == FormationPreset::Custom {
                        // The offsets in force become the custom table.
                        *formation = FormationSpec::custom(offsets_in_force.clone());
                    } else {
                        formation.preset = preset;
                        formation.offsets.clear();
                        formation.angles_deg = None;
                    }
                }
            });
            ui.horizontal(|ui| {
                let name = ui.label("turns");
                let rotate = &mut state.params.formation.rotate;
                egui::ComboBox::from_id_salt("formation.rotate")
                    .selected_text(rotate.name())
                    .show_ui(ui, |ui| {
                        for choice in FormationRotate::ALL {
                            ui.selectable_value(rotate, choice, choice.name());
                        }
                    })
                    .response
                    .labelled_by(name.id)
                    .on_hover_text(
                        "fixed: the paper's offsets; formation: turned by a formation heading ψ \
                         that descends L towards the leader's final heading; leader_heading: \
                         turned by the leader's heading (stalls, see the README)",
                    );
            });
            let preset = state.params.formation.preset;
            let rotate = state.params.formation.rotate;
            for param in spec::LIVE
                .iter()
                .filter(|param| param.section == Section::Formation)
            {
                let applies = match param.key {
                    "formation.radius" => preset == FormationPreset::Circle,
                    "formation.columns" => preset == FormationPreset::Grid,
                    "formation.rotate_stiffness" | "formation.rotate_rate" => {
                        rotate == FormationRotate::Formation
                    }
                    _ => !matches!(preset, FormationPreset::Circle | FormationPreset::Custom),
                };
                if param.key == "formation.columns" && !applies {
                    continue;
                }
                ui.add_enabled_ui(applies, |ui| {
                    param_ui(ui, param, &mut state.params, counts, &mut notes);
                });
            }
            offsets_ui(ui, &mut state.params, &offsets_in_force, &mut notes);
        });
    for note in notes {
        state.message(note, Level::Refusal);
    }
}

/// The (a_i, b_i) table of the offsets in force; a committed edit turns the formation custom.
fn offsets_ui(
    ui: &mut egui::Ui,
    params: &mut SimParams,
    in_force: &[[f64; 2]],
    notes: &mut Vec<String>,
) {
    let mut offsets = in_force.to_vec();
    let mut edited = false;
    let drag = -1e3..=1e3;
    egui::CollapsingHeader::new("offsets (a_i, b_i)").show(ui, |ui| {
        egui::Grid::new("offsets").num_columns(3).show(ui, |ui| {
            for (index, offset) in offsets.iter_mut().enumerate() {
                ui.label(format!("boid {}", index + 2));
                for (axis, value) in ["a", "b"].iter().zip(offset.iter_mut()) {
                    let name = format!("{axis}_{}", index + 2);
                    let rule = NumberRule {
                        name: &name,
                        valid: &Validity::Finite,
                        drag: &drag,
                        mixed: false,
                    };
                    ui.horizontal(|ui| {
                        let (_, edit) = labelled_number_field(ui, &name, value, rule);
                        edited |= edit.changed;
                        notes.extend(edit.refused);
                    });
                }
                ui.end_row();
            }
        });
    });
    if edited {
        params.formation = FormationSpec::custom(offsets);
    }
}

/// How many boids and obstacles the per-boid and per-pair rows cover.
#[derive(Clone, Copy, Debug)]
pub struct Counts {
    /// Boids in the flock.
    pub boids: usize,
    /// Obstacles.
    pub obstacles: usize,
}

impl Counts {
    /// The counts of the flock the panel shows.
    pub fn of(state: &UiState) -> Self {
        Self {
            boids: state.history.boid_count().max(1),
            obstacles: state.params.obstacles.len(),
        }
    }
}

/// The rule of `param`'s numbers, named `name` in messages.
fn rule_of<'a>(param: &'a ParamSpec, name: &'a str, mixed: bool) -> NumberRule<'a> {
    NumberRule {
        name,
        valid: &param.valid,
        drag: &param.panel.range,
        mixed,
    }
}

/// The row(s) of one parameter, drawn from its spec: a number field (with a
/// slider beside it for the parameters that have one), or "all" plus a
/// per-boid list for a per-boid or per-pair gain. Every field is labelled
/// with `param.label` (tests find it by that name); refused typed values add
/// a note.
pub fn param_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    params: &mut SimParams,
    counts: Counts,
    notes: &mut Vec<String>,
) {
    let hover = param.describe();
    match param.slot {
        Slot::Scalar { get_mut, .. } => {
            let value = get_mut(params);
            ui.horizontal(|ui| {
                let name = ui.label(param.label);
                let (response, edit) = number_field(ui, value, rule_of(param, param.label, false));
                response.labelled_by(name.id).on_hover_text(&hover);
                notes.extend(edit.refused);
                if param.panel.slider {
                    // The slider's travel is the panel range; typing goes beyond it.
                    let mut slid =
                        value.clamp(*param.panel.range.start(), *param.panel.range.end());
                    let slider = egui::Slider::new(&mut slid, param.panel.range.clone())
                        .logarithmic(param.panel.logarithmic)
                        .show_value(false);
                    if ui.add(slider).on_hover_text(&hover).changed() {
                        *value = slid;
                    }
                }
            });
        }
        Slot::Count { get_mut, .. } => {
            let value = get_mut(params);
            let range = param.panel.range.clone();
            let (low, high) = (*range.start() as usize, *range.end() as usize);
            // egui's slider clamps the value it is given: it gets a copy, so that a
            // file's count beyond the travel (a swarm's 32 columns) is shown, not cut.
            let mut slid = (*value).clamp(low, high);
            let within = slid == *value;
            let text = if within {
                param.label.to_owned()
            } else {
                format!("{} = {value} (beyond the slider)", param.label)
            };
            let slider = egui::Slider::new(&mut slid, low..=high)
                .show_value(within)
                .text(text);
            if ui.add(slider).on_hover_text(hover).changed() {
                *value = slid;
            }
        }
        Slot::PerBoid { get_mut, .. } => {
            per_boid_ui(ui, param, get_mut(params), counts.boids, &hover, notes);
        }
        Slot::PerPair { get_mut, .. } => {
            per_pair_ui(ui, param, get_mut(params), counts.boids, &hover, notes);
        }
    }
}

/// The "(all)" row of a per-boid or per-pair value (`mixed` when the boids
/// differ); returns the value typed or dragged for all.
fn all_row_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    shared: Option<f64>,
    hover: &str,
    notes: &mut Vec<String>,
) -> Option<f64> {
    let mut all = shared.unwrap_or(param.default.scalar());
    let label = format!("{} (all)", param.label);
    ui.horizontal(|ui| {
        let name = ui.label(&label);
        let (response, edit) = number_field(ui, &mut all, rule_of(param, &label, shared.is_none()));
        response.labelled_by(name.id).on_hover_text(hover);
        notes.extend(edit.refused);
        edit.changed.then_some(all)
    })
    .inner
}

/// One row per boid under a collapsed "per boid" header; true when one was edited.
fn per_boid_rows_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    values: &mut [f64],
    notes: &mut Vec<String>,
) -> bool {
    egui::CollapsingHeader::new(format!("{} per boid", param.label))
        .show(ui, |ui| {
            let mut changed = false;
            for (index, v) in values.iter_mut().enumerate() {
                let name = format!("{} boid {}", param.label, index + 1);
                ui.horizontal(|ui| {
                    let (_, edit) =
                        labelled_number_field(ui, &name, v, rule_of(param, &name, false));
                    changed |= edit.changed;
                    notes.extend(edit.refused);
                });
            }
            changed
        })
        .body_returned
        .unwrap_or(false)
}

fn per_boid_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    value: &mut PerBoid,
    boids: usize,
    hover: &str,
    notes: &mut Vec<String>,
) {
    if let Some(all) = all_row_ui(ui, param, value.uniform(boids), hover, notes) {
        *value = PerBoid::All(all);
    }
    let fallback = param.default.scalar();
    let mut values: Vec<f64> = (0..boids)
        .map(|index| value.get(index).unwrap_or(fallback))
        .collect();
    if per_boid_rows_ui(ui, param, &mut values, notes) {
        *value = PerBoid::Each(values);
    }
}

fn per_pair_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    value: &mut PerPair,
    boids: usize,
    hover: &str,
    notes: &mut Vec<String>,
) {
    let shared = match value {
        PerPair::All(v) => Some(*v),
        PerPair::PerBoid(values) => PerBoid::Each(values.clone()).uniform(boids),
        PerPair::Each(rows) => {
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            PerBoid::Each(flat).uniform(boids)
        }
    };
    if let Some(all) = all_row_ui(ui, param, shared, hover, notes) {
        *value = PerPair::All(all);
    }
    if let PerPair::Each(_) = value {
        ui.weak(format!(
            "{}: a table in the file; setting (all) replaces it",
            param.label
        ));
        return;
    }
    let fallback = shared.unwrap_or(param.default.scalar());
    let mut values = match value {
        PerPair::PerBoid(values) => values.clone(),
        _ => vec![fallback; boids],
    };
    if per_boid_rows_ui(ui, param, &mut values, notes) {
        *value = PerPair::PerBoid(values);
    }
}

/// The attraction form, then every gain, limit and the target (from their specs).
pub fn gains_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let counts = Counts::of(state);
    let mut notes = Vec::new();
    egui::CollapsingHeader::new("Gains and limits")
        .default_open(true)
        .show(ui, |ui| {
            let params = &mut state.params;
            ui.horizontal(|ui| {
                ui.label("attraction");
                for form in Attraction::ALL {
                    ui.selectable_value(&mut params.attraction, form, form.name());
                }
            });
            ui.horizontal(|ui| {
                ui.label("parking").on_hover_text(
                    "paper: the paper's scheme, which parks facing the way the flock arrived; \
                     slide: every target starts slide d back along its final heading and slides \
                     into its slot, so the flock parks facing t_i3 (README, \"The final-orientation finding\")",
                );
                for mode in ParkingMode::ALL {
                    ui.selectable_value(&mut params.parking, mode, mode.name());
                }
            });
            for section in [Section::Gains, Section::Target] {
                for param in spec::LIVE.iter().filter(|param| param.section == section) {
                    param_ui(ui, param, params, counts, &mut notes);
                }
            }
        });
    for note in notes {
        state.message(note, Level::Refusal);
    }
}

/// Body dimensions and the integrator (collapsed: they are rarely tuned live).
pub fn body_and_integrator_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let counts = Counts::of(state);
    let mut notes = Vec::new();
    egui::CollapsingHeader::new("Body and integrator")
        .default_open(false)
        .show(ui, |ui| {
            let params = &mut state.params;
            for param in spec::LIVE
                .iter()
                .filter(|param| param.section == Section::Body)
            {
                param_ui(ui, param, params, counts, &mut notes);
            }
            ui.horizontal(|ui| {
                ui.label("method");
                for method in Method::ALL {
                    ui.selectable_value(&mut params.integrator.method, method, method.name());
                }
            });
            for param in spec::LIVE
                .iter()
                .filter(|param| param.section == Section::Integrator)
            {
                param_ui(ui, param, params, counts, &mut notes);
            }
        });
    for note in notes {
        state.message(note, Level::Refusal);
    }
}

/// Number fields in a row, each after its short label ("x", "h", "target x";
/// "from x" then "y" for "from y": a field shares the words before its last
/// with the one before it) and named in full ("obstacle 2 x", "wall 1 from
/// y") for screen readers, tests and refusal messages; refusals go to `notes`.
fn short_labelled_fields<'v>(
    ui: &mut egui::Ui,
    owner: &str,
    fields: impl IntoIterator<Item = (&'static str, &'v mut f64, Validity, &'v RangeInclusive<f64>)>,
    notes: &mut Vec<String>,
) {
    let mut previous: Option<&str> = None;
    for (axis, value, valid, drag) in fields {
        let name = format!("{owner} {axis}");
        let prefix = axis.rsplit_once(' ').map(|(prefix, _)| prefix);
        let shown = match (prefix, previous.and_then(|p| p.rsplit_once(' '))) {
            (Some(prefix), Some((before, _))) if prefix == before => {
                axis.rsplit_once(' ').map_or(axis, |(_, last)| last)
            }
            _ => axis,
        };
        previous = Some(axis);
        let rule = NumberRule {
            name: &name,
            valid: &valid,
            drag,
            mixed: false,
        };
        let label = ui.label(shown);
        let (response, edit) = number_field(ui, value, rule);
        response.labelled_by(label.id);
        notes.extend(edit.refused);
    }
}

/// A moving obstacle's path in words (`None` for a fixed one).
fn path_in_words(obstacle: &Obstacle) -> Option<String> {
    let from = format!("from ({}, {})", obstacle.x, obstacle.y);
    match (obstacle.velocity, obstacle.bounce_to, obstacle.orbit) {
        (Some(v), None, _) => Some(format!(
            "{from} at velocity ({}, {}); edit its path in the file",
            v[0], v[1]
        )),
        (Some(v), Some(to), _) => Some(format!(
            "back and forth {from} to ({}, {}) at speed {:.3}; edit its path in the file",
            to[0],
            to[1],
            v[0].hypot(v[1])
        )),
        (None, _, Some(orbit)) => Some(format!(
            "round ({}, {}), radius {}, one turn in {} s, {from}; edit its path in the file",
            orbit.centre[0], orbit.centre[1], orbit.radius, orbit.period
        )),
        _ => None,
    }
}

/// Obstacles: centre and radius (a moving one's start, its path moving with
/// it), add and remove.
pub fn obstacles_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let mut notes = Vec::new();
    egui::CollapsingHeader::new("Obstacles")
        .default_open(false)
        .show(ui, |ui| {
            let obstacles = &mut state.params.obstacles;
            let mut remove = None;
            let coordinate = -1e6..=1e6;
            // A table: the axis names once above their columns (each field is
            // named "obstacle 2 x" all the same).
            egui::Grid::new("obstacles").num_columns(5).show(ui, |ui| {
                ui.label("");
                let header = ["x", "y", "r"].map(|axis| ui.label(axis).id);
                ui.end_row();
                for (index, obstacle) in obstacles.iter_mut().enumerate() {
                    ui.label(format!("{}", index + 1));
                    let before = [obstacle.x, obstacle.y];
                    let fields = [
                        ("x", &mut obstacle.x, Validity::Finite, &coordinate),
                        ("y", &mut obstacle.y, Validity::Finite, &coordinate),
                        (
                            "r",
                            &mut obstacle.radius,
                            Validity::Positive,
                            &OBSTACLE_RADIUS_RANGE,
                        ),
                    ];
                    for ((axis, value, valid, drag), label) in fields.into_iter().zip(header) {
                        let name = format!("obstacle {} {axis}", index + 1);
                        let rule = NumberRule {
                            name: &name,
                            valid: &valid,
                            drag,
                            mixed: false,
                        };
                        let (response, edit) = number_field(ui, value, rule);
                        response.labelled_by(label);
                        notes.extend(edit.refused);
                    }
                    let start = [obstacle.x, obstacle.y];
                    if start != before {
                        // A moving disk's path moves with its start.
                        [obstacle.x, obstacle.y] = before;
                        *obstacle = obstacle.moved_to(start);
                    }
                    ui.horizontal(|ui| {
                        if ui.small_button("remove").clicked() {
                            remove = Some(index);
                        }
                        if let Some(path) = path_in_words(obstacle) {
                            ui.weak("moves").on_hover_text(path);
                        }
                    });
                    ui.end_row();
                }
            });
            if let Some(index) = remove {
                obstacles.remove(index);
            }
            if ui.button("add obstacle").clicked() {
                let (x, y) = (state.params.target.x - 10.0, state.params.target.y + 8.0);
                state.params.obstacles.push(Obstacle::fixed(x, y, 1.5));
            }
        });
    for note in notes {
        state.message(note, Level::Refusal);
    }
}

/// Walls: end points and half-thickness, add and remove.
pub fn walls_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let mut notes = Vec::new();
    egui::CollapsingHeader::new("Walls")
        .default_open(false)
        .show(ui, |ui| {
            let walls = &mut state.params.walls;
            let mut remove = None;
            let coordinate = -1e6..=1e6;
            for (index, wall) in walls.iter_mut().enumerate() {
                // Two lines a wall (its ends, then its thickness and buttons):
                // five fields do not fit the panel's width on one.
                let owner = format!("wall {}", index + 1);
                let before = wall.from;
                ui.horizontal(|ui| {
                    ui.label(format!("{}", index + 1));
                    let [from_x, from_y] = &mut wall.from;
                    let fields = [
                        ("from x", from_x, Validity::Finite, &coordinate),
                        ("from y", from_y, Validity::Finite, &coordinate),
                    ];
                    short_labelled_fields(ui, &owner, fields, &mut notes);
                    if ui.small_button("remove").clicked() {
                        remove = Some(index);
                    }
                });
                ui.horizontal(|ui| {
                    ui.label("  ");
                    let [to_x, to_y] = &mut wall.to;
                    let fields = [
                        ("to x", to_x, Validity::Finite, &coordinate),
                        ("to y", to_y, Validity::Finite, &coordinate),
                    ];
                    short_labelled_fields(ui, &owner, fields, &mut notes);
                    let fields = [(
                        "h",
                        &mut wall.half_thickness,
                        Validity::Positive,
                        &WALL_HALF_THICKNESS_RANGE,
                    )];
                    short_labelled_fields(ui, &owner, fields, &mut notes);
                    // A moving wall's path moves with its `from`.
                    let delta = [wall.from[0] - before[0], wall.from[1] - before[1]];
                    if delta != [0.0, 0.0] {
                        if let Some(to) = wall.bounce_to.as_mut() {
                            *to = [to[0] + delta[0], to[1] + delta[1]];
                        }
                        if let Some(orbit) = wall.orbit.as_mut() {
                            orbit.centre = [orbit.centre[0] + delta[0], orbit.centre[1] + delta[1]];
                        }
                    }
                    if wall.velocity.is_some() || wall.orbit.is_some() {
                        ui.weak("moves").on_hover_text(
                            "it moves without turning (velocity, bounce_to or orbit in the file); \
                             these are its ends at t = 0",
                        );
                    }
                });
            }
            if let Some(index) = remove {
                walls.remove(index);
            }
            if ui.button("add wall").clicked() {
                // Short of the target, across the way in (a live edit: refused
                // if it would cross a boid's ring).
                let (x, y) = (state.params.target.x - 10.0, state.params.target.y + 8.0);
                state
                    .params
                    .walls
                    .push(Wall::fixed([x - 3.0, y], [x + 3.0, y], 0.25));
            }
        });
    for note in notes {
        state.message(note, Level::Refusal);
    }
}

/// Flocks 2, 3, … (shown only when the scenario has them): each flock's
/// boids and leader, and its target, edited live like flock 1's.
pub fn flocks_ui(ui: &mut egui::Ui, state: &mut UiState) {
    if state.params.flocks.is_empty() {
        return;
    }
    let mut notes = Vec::new();
    egui::CollapsingHeader::new("Flocks")
        .default_open(false)
        .show(ui, |ui| {
            ui.label(format!(
                "flock 1: led by boid {} to the Target above",
                state.params.leader
            ));
            let coordinate = -1e6..=1e6;
            for (index, flock) in state.params.flocks.iter_mut().enumerate() {
                let number = index + 2;
                let boids: Vec<String> = flock.boids.iter().map(ToString::to_string).collect();
                ui.label(format!(
                    "flock {number}: boids {}, led by boid {} ({})",
                    boids.join(", "),
                    flock.leader,
                    flock.formation.preset.name()
                ));
                ui.horizontal(|ui| {
                    let fields = [
                        (
                            "target x",
                            &mut flock.target.x,
                            Validity::Finite,
                            &coordinate,
                        ),
                        (
                            "target y",
                            &mut flock.target.y,
                            Validity::Finite,
                            &coordinate,
                        ),
                    ];
                    let owner = format!("flock {number}");
                    short_labelled_fields(ui, &owner, fields, &mut notes);
                });
            }
        });
    for note in notes {
        state.message(note, Level::Refusal);
    }
}

/// Field mode, colour range, contours, trails, circles, ghost targets, camera.
pub fn view_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    egui::CollapsingHeader::new("View")
        .default_open(true)
        .show(ui, |ui| {
            field_ui(ui, state);
            look_ui(ui, &mut state.view);
            ui.horizontal(|ui| {
                ui.checkbox(&mut state.follow_leader, "follow the leader");
                if ui.button("fit view").clicked() {
                    actions.push(UiAction::FitCamera);
                }
            });
            selected_boid_ui(ui, state, snapshot, actions);
        });
}

/// The field mode and the colour range (automatic, or fixed in log10).
fn field_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let label = |mode: FieldMode| match mode {
        FieldMode::Off => "off".to_owned(),
        FieldMode::Flock => "flock".to_owned(),
        FieldMode::Boid(0) => "leader".to_owned(),
        FieldMode::Boid(i) => format!("boid {}", i + 1),
    };
    let selected = state.selected;
    let view = &mut state.view;
    ui.horizontal(|ui| {
        let name = ui.label("field");
        egui::ComboBox::from_id_salt("field")
            .selected_text(label(view.field))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut view.field, FieldMode::Boid(selected), "selected boid");
                ui.selectable_value(&mut view.field, FieldMode::Flock, "flock");
                ui.selectable_value(&mut view.field, FieldMode::Off, "off");
            })
            .response
            .labelled_by(name.id);
    });
    let mut fixed = state.fixed_range.is_some();
    ui.checkbox(&mut fixed, "fixed colour range (log10)");
    if fixed {
        let range = state.fixed_range.get_or_insert([0.0, 4.0]);
        let [mut low, mut high] = *range;
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut low)
                    .speed(0.05)
                    .range(-12.0..=high - 0.1),
            );
            ui.label("to");
            ui.add(
                egui::DragValue::new(&mut high)
                    .speed(0.05)
                    .range(low + 0.1..=12.0),
            );
        });
        *range = [low, high];
    } else {
        state.fixed_range = None;
    }
}

/// The colour map, the style and what is drawn over the field.
fn look_ui(ui: &mut egui::Ui, view: &mut ViewSettings) {
    ui.horizontal_wrapped(|ui| {
        let name = ui.label("colour map");
        egui::ComboBox::from_id_salt("colormap")
            .selected_text(view.colormap.name())
            .show_ui(ui, |ui| {
                for map in Colormap::CHOICES {
                    ui.selectable_value(&mut view.colormap, map, map.name());
                }
            })
            .response
            .labelled_by(name.id);
        let name = ui.label("style");
        egui::ComboBox::from_id_salt("style")
            .selected_text(view.style.name())
            .show_ui(ui, |ui| {
                for style in [Style::Dark, Style::Paper] {
                    ui.selectable_value(&mut view.style, style, style.name());
                }
            })
            .response
            .labelled_by(name.id);
    });
    let mut hatch = view.outside == Outside::Hatch;
    if ui.checkbox(&mut hatch, "hatch outside D(L)").changed() {
        view.outside = if hatch { Outside::Hatch } else { Outside::Tint };
    }
    ui.horizontal(|ui| {
        ui.checkbox(&mut view.labels, "numbers");
        ui.checkbox(&mut view.legend, "legend");
    });
    ui.checkbox(&mut view.contours, "contours");
    ui.checkbox(&mut view.trails, "trails");
    ui.checkbox(&mut view.protective_circles, "r_v circles");
    ui.checkbox(&mut view.ghost_targets, "ghost targets");
    ui.checkbox(&mut view.colorbar, "colour bar");
}

/// The selected boid's number, and "make leader" for it.
fn selected_boid_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    let boids = snapshot.frame.boids.len();
    ui.horizontal(|ui| {
        let name = ui.label("selected boid");
        let mut number = state.selected + 1;
        if ui
            .add(egui::DragValue::new(&mut number).range(1..=boids.max(1)))
            .labelled_by(name.id)
            .changed()
        {
            state.selected = number - 1;
            if matches!(state.view.field, FieldMode::Boid(_)) {
                state.view.field = FieldMode::Boid(state.selected);
            }
        }
        let leads = snapshot.leader() == state.selected;
        let button = ui
            .add_enabled(!leads, egui::Button::new("make leader"))
            .on_hover_text(
                "hand the lead to the selected boid (key L): it takes over the \
                 target, the formation keeps its shape around it, the gains stay \
                 with each boid; L is a new function from then on",
            )
            .on_disabled_hover_text("the selected boid leads");
        if button.clicked() {
            actions.push(UiAction::Sim(SimCommand::Handover(state.selected)));
        }
    });
}
