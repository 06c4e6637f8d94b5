//! The panel's editing sections: run controls, formation, gains and limits,
//! obstacles, view. Slider and drag ranges come from the parameter
//! definitions (`sim::params`, `sim::formation`, `runner::command`).

use std::path::PathBuf;

use crate::config::BUILTIN_SCENARIOS;
use crate::render::FieldMode;
use crate::runner::{RunMode, SPEED_SLIDER_RANGE, SimCommand, SimSnapshot};
use crate::sim::formation::{RADIUS_RANGE, SPACING_RANGE};
use crate::sim::params::{
    DELTA_RANGE, GAIN_RANGE, OBSTACLE_RADIUS_RANGE, Obstacle, PerBoid, PerPair, RHO_MIN_RANGE,
    TARGET_RADIUS_RANGE, V_MAX_RANGE,
};
use crate::sim::{Attraction, FormationPreset, FormationSpec};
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
            match formation.preset {
                FormationPreset::Circle => {
                    ui.add(egui::Slider::new(&mut formation.radius, RADIUS_RANGE).text("radius κ"));
                }
                FormationPreset::Custom => {}
                _ => {
                    ui.add(
                        egui::Slider::new(&mut formation.spacing, SPACING_RANGE).text("spacing"),
                    );
                }
            }
            if formation.preset == FormationPreset::Grid {
                ui.add(egui::Slider::new(&mut formation.columns, 1..=12).text("columns"));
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
                *formation = FormationSpec::custom(offsets);
            }
        });
}

fn per_boid_ui(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut PerBoid,
    range: std::ops::RangeInclusive<f64>,
    boids: usize,
) {
    let mut all = match value {
        PerBoid::All(v) => *v,
        PerBoid::Each(values) => values.first().copied().unwrap_or(1.0),
    };
    ui.horizontal(|ui| {
        let name = ui.label(format!("{label} (all)"));
        let drag = egui::DragValue::new(&mut all)
            .range(range.clone())
            .speed(0.01)
            .max_decimals(6);
        if ui.add(drag).labelled_by(name.id).changed() {
            *value = PerBoid::All(all);
        }
    });
    egui::CollapsingHeader::new(format!("{label} per boid")).show(ui, |ui| {
        let mut values = match value {
            PerBoid::All(v) => vec![*v; boids],
            PerBoid::Each(values) => values.clone(),
        };
        let mut changed = false;
        for (index, v) in values.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                changed |= ui
                    .add(
                        egui::DragValue::new(v)
                            .range(range.clone())
                            .speed(0.01)
                            .max_decimals(6),
                    )
                    .changed();
                ui.label(format!("{label} boid {}", index + 1));
            });
        }
        if changed {
            *value = PerBoid::Each(values);
        }
    });
}

fn per_pair_ui(ui: &mut egui::Ui, label: &str, value: &mut PerPair, boids: usize) {
    let mut all = match value {
        PerPair::All(v) => *v,
        PerPair::PerBoid(values) => values.first().copied().unwrap_or(0.01),
        PerPair::Each(rows) => rows
            .first()
            .and_then(|r| r.first())
            .copied()
            .unwrap_or(0.01),
    };
    ui.horizontal(|ui| {
        let name = ui.label(format!("{label} (all)"));
        let drag = egui::DragValue::new(&mut all)
            .range(GAIN_RANGE)
            .speed(0.001)
            .max_decimals(6);
        if ui.add(drag).labelled_by(name.id).changed() {
            *value = PerPair::All(all);
        }
        if matches!(value, PerPair::Each(_)) {
            ui.weak("(a table; editing replaces it)");
        }
    });
    if let PerPair::Each(_) = value {
        return;
    }
    egui::CollapsingHeader::new(format!("{label} per boid")).show(ui, |ui| {
        let mut values = match value {
            PerPair::PerBoid(values) => values.clone(),
            _ => vec![all; boids],
        };
        let mut changed = false;
        for (index, v) in values.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                changed |= ui
                    .add(
                        egui::DragValue::new(v)
                            .range(GAIN_RANGE)
                            .speed(0.001)
                            .max_decimals(6),
                    )
                    .changed();
                ui.label(format!("{label} boid {}", index + 1));
            });
        }
        if changed {
            *value = PerPair::PerBoid(values);
        }
    });
}

/// α, β, γ, δ1, δ2, v_max, ρ_min, the attraction form, the leader's target.
pub fn gains_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let boids = state.history.boid_count().max(1);
    egui::CollapsingHeader::new("Gains and limits")
        .default_open(true)
        .show(ui, |ui| {
            let params = &mut state.params;
            ui.horizontal(|ui| {
                ui.label("attraction");
                ui.selectable_value(&mut params.attraction, Attraction::Quadratic, "quadratic");
                ui.selectable_value(&mut params.attraction, Attraction::Log, "log");
            });
            per_pair_ui(ui, "alpha", &mut params.gains.alpha, boids);
            per_pair_ui(ui, "beta", &mut params.gains.beta, boids);
            per_pair_ui(ui, "gamma", &mut params.gains.gamma, boids);
            per_boid_ui(ui, "delta1", &mut params.gains.delta1, DELTA_RANGE, boids);
            per_boid_ui(ui, "delta2", &mut params.gains.delta2, DELTA_RANGE, boids);
            ui.add(egui::Slider::new(&mut params.limits.v_max, V_MAX_RANGE).text("v_max"));
            ui.add(egui::Slider::new(&mut params.limits.rho_min, RHO_MIN_RANGE).text("rho_min"));
            ui.horizontal(|ui| {
                ui.label("target");
                ui.add(
                    egui::DragValue::new(&mut params.target.x)
                        .speed(0.1)
                        .prefix("x "),
                );
                ui.add(
                    egui::DragValue::new(&mut params.target.y)
                        .speed(0.1)
                        .prefix("y "),
                );
                ui.add(
                    egui::DragValue::new(&mut params.target.radius)
                        .range(TARGET_RADIUS_RANGE)
                        .speed(0.01)
                        .prefix("r "),
                );
            });
            let mut leader_theta = match &params.final_theta {
                PerBoid::All(v) => *v,
                PerBoid::Each(values) => values.first().copied().unwrap_or(0.0),
            };
            ui.horizontal(|ui| {
                let name = ui.label("final orientation t_i3 (rad)");
                if ui
                    .add(
                        egui::DragValue::new(&mut leader_theta)
                            .speed(0.01)
                            .range(-std::f64::consts::PI..=std::f64::consts::PI),
                    )
                    .labelled_by(name.id)
                    .changed()
                {
                    params.final_theta = PerBoid::All(leader_theta);
                }
            });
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
