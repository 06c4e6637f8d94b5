//! The panel's editing sections: run controls, formation, gains and limits,
//! body and integrator, obstacles, view. Every number's row is drawn from its
//! declaration in `sim::params::spec` (label, range, tooltip), so a new
//! parameter gets its row by being declared there.

use std::path::PathBuf;

use crate::config::BUILTIN_SCENARIOS;
use crate::render::FieldMode;
use crate::runner::{RunMode, SPEED_SLIDER_RANGE, SimCommand, SimSnapshot};
use crate::sim::params::spec::{self, ParamSpec, Section, Slot};
use crate::sim::params::{OBSTACLE_RADIUS_RANGE, Obstacle, PerBoid, PerPair};
use crate::sim::{Attraction, FormationPreset, FormationSpec, Method, SimParams};
use crate::ui::{UiAction, UiState};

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
            ui.horizontal(|ui| {
                let running = snapshot.mode == RunMode::Running;
                if ui.button(if running { "Pause" } else { "Play" }).clicked() {
                    actions.push(UiAction::Sim(SimCommand::Pause(running)));
                }
                if ui.button("Step").clicked() {
                    actions.push(UiAction::Sim(SimCommand::StepOnce));
                }
                if ui.button("Reset").clicked() {
                    actions.push(UiAction::Sim(SimCommand::Reset));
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
                egui::ComboBox::from_id_salt("scenario")
                    .selected_text(snapshot.scenario_name.clone())
                    .show_ui(ui, |ui| {
                        for builtin in BUILTIN_SCENARIOS {
                            if ui
                                .selectable_label(
                                    snapshot.scenario_name == builtin.name,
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
            path_row(ui, "open file…", &mut state.open_path, "Open", |path| {
                actions.push(UiAction::Open(path))
            });
            path_row(ui, "save scenario", &mut state.save_path, "Save", |path| {
                actions.push(UiAction::Save(path))
            });
            path_row(
                ui,
                "render PNG",
                &mut state.screenshot_path,
                "Render",
                |path| {
                    actions.push(UiAction::Screenshot(path));
                },
            );
        });
}

fn path_row(
    ui: &mut egui::Ui,
    label: &str,
    path: &mut String,
    button: &str,
    mut on_click: impl FnMut(PathBuf),
) {
    ui.horizontal(|ui| {
        let name = ui.label(label);
        ui.add(egui::TextEdit::singleline(path).desired_width(130.0))
            .labelled_by(name.id);
        if ui.button(button).clicked() && !path.trim().is_empty() {
            on_click(PathBuf::from(path.trim()));
        }
    });
}

/// Preset buttons with their parameters, and the (a_i, b_i) table.
pub fn formation_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) {
    let counts = Counts::of(state);
    egui::CollapsingHeader::new("Formation")
        .default_open(true)
        .show(ui, |ui| {
            let formation = &mut state.params.formation;
            ui.horizontal_wrapped(|ui| {
                for preset in FormationPreset::ALL {
                    if preset == FormationPreset::Custom {
                        continue;
                    }
                    if ui
                        .selectable_label(formation.preset == preset, preset.name())
                        .clicked()
                    {
                        formation.preset = preset;
                        formation.offsets.clear();
                        formation.angles_deg = None;
                    }
                }
            });
            let preset = formation.preset;
            for param in spec::LIVE
                .iter()
                .filter(|param| param.section == Section::Formation)
            {
                let shown = match param.key {
                    "formation.radius" => preset == FormationPreset::Circle,
                    "formation.columns" => preset == FormationPreset::Grid,
                    _ => !matches!(preset, FormationPreset::Circle | FormationPreset::Custom),
                };
                if shown {
                    param_ui(ui, param, &mut state.params, counts);
                }
            }
            // The table shows the offsets in force; editing one turns the formation custom.
            let Some(model) = snapshot.model.as_deref() else {
                return;
            };
            let mut offsets: Vec<[f64; 2]> = model.offsets.iter().skip(1).copied().collect();
            let mut edited = false;
            egui::CollapsingHeader::new("offsets (a_i, b_i)").show(ui, |ui| {
                egui::Grid::new("offsets").num_columns(3).show(ui, |ui| {
                    for (index, offset) in offsets.iter_mut().enumerate() {
                        ui.label(format!("boid {}", index + 2));
                        edited |= ui
                            .add(
                                egui::DragValue::new(&mut offset[0])
                                    .speed(0.05)
                                    .prefix("a "),
                            )
                            .changed();
                        edited |= ui
                            .add(
                                egui::DragValue::new(&mut offset[1])
                                    .speed(0.05)
                                    .prefix("b "),
                            )
                            .changed();
                        ui.end_row();
                    }
                });
            });
            if edited {
                state.params.formation = FormationSpec::custom(offsets);
            }
        });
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

/// The drag speed of a value in `range`: about 1/300 of its span.
fn drag_speed(range: &std::ops::RangeInclusive<f64>, value: f64) -> f64 {
    let span = (range.end() - range.start()).abs();
    if span.is_finite() && span < 1e3 {
        span / 300.0
    } else {
        (value.abs() * 0.01).max(0.01)
    }
}

/// A drag value for one number of `param`, within its panel range.
fn number_widget<'a>(param: &ParamSpec, value: &'a mut f64) -> egui::DragValue<'a> {
    let range = param.panel.range.clone();
    let speed = drag_speed(&range, *value);
    egui::DragValue::new(value)
        .range(range)
        .speed(speed)
        .max_decimals(6)
}

/// The row(s) of one parameter, drawn from its spec: a slider or drag value
/// for a number, "all" plus a per-boid list for a per-boid or per-pair gain.
/// Every widget is labelled with `param.label` (tests find it by that name).
pub fn param_ui(ui: &mut egui::Ui, param: &ParamSpec, params: &mut SimParams, counts: Counts) {
    let hover = param.describe();
    match param.slot {
        Slot::Scalar { get_mut, .. } => {
            let value = get_mut(params);
            if param.panel.slider {
                ui.add(
                    egui::Slider::new(value, param.panel.range.clone())
                        .logarithmic(param.panel.logarithmic)
                        .text(param.label),
                )
                .on_hover_text(hover);
            } else {
                ui.horizontal(|ui| {
                    let name = ui.label(param.label);
                    ui.add(number_widget(param, value))
                        .labelled_by(name.id)
                        .on_hover_text(hover);
                });
            }
        }
        Slot::Count { get_mut, .. } => {
            let value = get_mut(params);
            let range = param.panel.range.clone();
            let range = (*range.start() as usize)..=(*range.end() as usize);
            ui.add(egui::Slider::new(value, range).text(param.label))
                .on_hover_text(hover);
        }
        Slot::PerBoid { get_mut, .. } => {
            per_boid_ui(ui, param, get_mut(params), counts.boids, &hover);
        }
        Slot::PerPair { get_mut, .. } => {
            per_pair_ui(ui, param, get_mut(params), counts.boids, &hover);
        }
    }
}

/// The "(all)" row of a per-boid or per-pair value; true when edited.
fn all_row_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    all: &mut f64,
    hover: &str,
    note: Option<&str>,
) -> bool {
    ui.horizontal(|ui| {
        let name = ui.label(format!("{} (all)", param.label));
        let changed = ui
            .add(number_widget(param, all))
            .labelled_by(name.id)
            .on_hover_text(hover)
            .changed();
        if let Some(note) = note {
            ui.weak(note);
        }
        changed
    })
    .inner
}

/// One row per boid under a collapsed "per boid" header; true when one was edited.
fn per_boid_rows_ui(ui: &mut egui::Ui, param: &ParamSpec, values: &mut [f64]) -> bool {
    egui::CollapsingHeader::new(format!("{} per boid", param.label))
        .show(ui, |ui| {
            let mut changed = false;
            for (index, v) in values.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    changed |= ui.add(number_widget(param, v)).changed();
                    ui.label(format!("{} boid {}", param.label, index + 1));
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
) {
    let mut all = value.get(0).unwrap_or(param.default.scalar());
    if all_row_ui(ui, param, &mut all, hover, None) {
        *value = PerBoid::All(all);
    }
    let mut values: Vec<f64> = (0..boids)
        .map(|index| value.get(index).unwrap_or(all))
        .collect();
    if per_boid_rows_ui(ui, param, &mut values) {
        *value = PerBoid::Each(values);
    }
}

fn per_pair_ui(
    ui: &mut egui::Ui,
    param: &ParamSpec,
    value: &mut PerPair,
    boids: usize,
    hover: &str,
) {
    let mut all = match value {
        PerPair::All(v) => *v,
        PerPair::PerBoid(values) => values.first().copied().unwrap_or(param.default.scalar()),
        PerPair::Each(rows) => rows
            .first()
            .and_then(|r| r.first())
            .copied()
            .unwrap_or(param.default.scalar()),
    };
    let table = matches!(value, PerPair::Each(_));
    let note = table.then_some("(a table; editing replaces it)");
    if all_row_ui(ui, param, &mut all, hover, note) {
        *value = PerPair::All(all);
    }
    if table {
        return;
    }
    let mut values = match value {
        PerPair::PerBoid(values) => values.clone(),
        _ => vec![all; boids],
    };
    if per_boid_rows_ui(ui, param, &mut values) {
        *value = PerPair::PerBoid(values);
    }
}

/// The attraction form, then every gain, limit and the target (from their specs).
pub fn gains_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let counts = Counts::of(state);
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
            for section in [Section::Gains, Section::Target] {
                for param in spec::LIVE.iter().filter(|param| param.section == section) {
                    param_ui(ui, param, params, counts);
                }
            }
        });
}

/// Body dimensions and the integrator (collapsed: they are rarely tuned live).
pub fn body_and_integrator_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let counts = Counts::of(state);
    egui::CollapsingHeader::new("Body and integrator")
        .default_open(false)
        .show(ui, |ui| {
            let params = &mut state.params;
            for param in spec::LIVE
                .iter()
                .filter(|param| param.section == Section::Body)
            {
                param_ui(ui, param, params, counts);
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
                param_ui(ui, param, params, counts);
            }
        });
}

/// Obstacles: centre and radius, add and remove.
pub fn obstacles_ui(ui: &mut egui::Ui, state: &mut UiState) {
    egui::CollapsingHeader::new("Obstacles")
        .default_open(false)
        .show(ui, |ui| {
            let obstacles = &mut state.params.obstacles;
            let mut remove = None;
            for (index, obstacle) in obstacles.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    ui.label(format!("{}", index + 1));
                    ui.add(
                        egui::DragValue::new(&mut obstacle.x)
                            .speed(0.1)
                            .prefix("x "),
                    );
                    ui.add(
                        egui::DragValue::new(&mut obstacle.y)
                            .speed(0.1)
                            .prefix("y "),
                    );
                    ui.add(
                        egui::DragValue::new(&mut obstacle.radius)
                            .range(OBSTACLE_RADIUS_RANGE)
                            .speed(0.02)
                            .prefix("r "),
                    );
                    if ui.button("remove").clicked() {
                        remove = Some(index);
                    }
                });
            }
            if let Some(index) = remove {
                obstacles.remove(index);
            }
            if ui.button("add obstacle").clicked() {
                let (x, y) = (state.params.target.x - 10.0, state.params.target.y + 8.0);
                state.params.obstacles.push(Obstacle { x, y, radius: 1.5 });
            }
        });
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
            let boids = snapshot.boids.len();
            let view = &mut state.view;
            let label = |mode: FieldMode| match mode {
                FieldMode::Off => "off".to_owned(),
                FieldMode::Flock => "flock".to_owned(),
                FieldMode::Boid(0) => "leader".to_owned(),
                FieldMode::Boid(i) => format!("boid {}", i + 1),
            };
            ui.horizontal(|ui| {
                let name = ui.label("field");
                egui::ComboBox::from_id_salt("field")
                    .selected_text(label(view.field))
                    .show_ui(ui, |ui| {
                        ui.selectable_value(
                            &mut view.field,
                            FieldMode::Boid(state.selected),
                            "selected boid",
                        );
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
            ui.checkbox(&mut view.contours, "contours");
            ui.checkbox(&mut view.trails, "trails");
            ui.checkbox(&mut view.protective_circles, "r_v circles");
            ui.checkbox(&mut view.ghost_targets, "ghost targets");
            ui.checkbox(&mut view.colorbar, "colour bar");
            ui.horizontal(|ui| {
                ui.checkbox(&mut state.follow_leader, "follow the leader");
                if ui.button("fit view").clicked() {
                    actions.push(UiAction::FitCamera);
                }
            });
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
            });
        });
}
