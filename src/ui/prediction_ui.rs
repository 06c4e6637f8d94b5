//! The what-if section: prediction on/off and its horizon and budget, how far
//! the newest prediction got, the predicted outcome (B) beside the pinned
//! run (A) with their differences, pin/clear/save A, and the legend of the
//! scene's markers.

use crate::quantity::{self as q, Quantity};
use crate::runner::predict::{PredictedOutcome, Status};
use crate::runner::{Prediction, PredictionSettings, SimCommand, SimSnapshot};
use crate::scene::marker_colors;
use crate::sim::Ending;
use crate::sim::metrics::PassageSide;
use crate::sim::state::{BOID_DIM, BoidState};
use crate::sim::{Scenario, SceneConfig};
use crate::ui::number::{format_difference, format_quantity, format_quantity_below};
use crate::ui::params_ui::path_row;
use crate::ui::{UiAction, UiState};

/// One row of the outcome table: a label and a number (or text) per run.
struct Row {
    /// What the row shows (its label and unit).
    quantity: Quantity,
    value: fn(&Prediction) -> Option<f64>,
    /// What the run says when it has no value: "no split", "not rejoined".
    absent: fn(&Prediction) -> &'static str,
    /// The value the recorded run already had at the prediction's start (a
    /// moment behind it), shown as such instead of "no split".
    recorded: fn(&Prediction) -> Option<f64>,
    /// Whether the row applies to the scene (no wall row without walls).
    applies: fn(&Prediction) -> bool,
    /// The limit the value stays below (v_max for max |v|): the value is shown
    /// with the digits that keep it off the limit.
    limit: fn(&Prediction) -> Option<f64>,
}

fn no_limit(_: &Prediction) -> Option<f64> {
    None
}

fn always(_: &Prediction) -> bool {
    true
}

fn not_reached(_: &Prediction) -> &'static str {
    "not reached"
}

fn nothing(_: &Prediction) -> &'static str {
    "—"
}

/// The numeric rows, in order.
const ROWS: [Row; 10] = [
    Row {
        quantity: q::CONVERGED_AT,
        value: |p| p.outcome.converged_at,
        absent: |_| "not converged",
        recorded: |p| p.start.metrics.converged_since,
        applies: always,
        limit: no_limit,
    },
    Row {
        quantity: q::SPLIT_AT,
        value: |p| p.outcome.moments.split_at,
        absent: |_| "no split",
        recorded: |p| p.start.metrics.moments.split_at,
        applies: always,
        limit: no_limit,
    },
    Row {
        quantity: q::REJOINED_AT,
        value: |p| p.outcome.moments.rejoined_at,
        absent: |p| {
            let split = p
                .outcome
                .moments
                .split_at
                .or(p.start.metrics.moments.split_at);
            if split.is_none() {
                "no split"
            } else {
                "not rejoined"
            }
        },
        recorded: |p| p.start.metrics.moments.rejoined_at,
        applies: always,
        limit: no_limit,
    },
    Row {
        quantity: q::ARRIVED_AT,
        value: |p| p.outcome.moments.arrived_at,
        absent: not_reached,
        recorded: |p| p.start.metrics.moments.arrived_at,
        applies: always,
        limit: no_limit,
    },
    Row {
        quantity: q::MIN_OBSTACLE_CLEARANCE,
        value: |p| p.outcome.obstacle_approach.map(|a| a.clearance),
        absent: nothing,
        recorded: |_| None,
        applies: |p| p.outcome.obstacle_approach.is_some(),
        limit: no_limit,
    },
    Row {
        quantity: q::MIN_WALL_CLEARANCE,
        value: |p| p.outcome.wall_approach.map(|a| a.clearance),
        absent: nothing,
        recorded: |_| None,
        applies: |p| p.outcome.wall_approach.is_some(),
        limit: no_limit,
    },
    Row {
        quantity: q::MIN_BOID_CLEARANCE,
        value: |p| p.outcome.boid_approach.map(|a| a.clearance),
        absent: nothing,
        recorded: |_| None,
        applies: always,
        limit: no_limit,
    },
    Row {
        quantity: q::MAX_ABS_V,
        value: |p| Some(p.outcome.max_abs_v),
        absent: nothing,
        recorded: |_| None,
        applies: always,
        limit: |p| Some(p.params.speed_limits()[0]),
    },
    Row {
        quantity: q::MAX_ABS_OMEGA,
        value: |p| Some(p.outcome.max_abs_omega),
        absent: nothing,
        recorded: |_| None,
        applies: always,
        limit: |p| Some(p.params.speed_limits()[1]),
    },
    Row {
        quantity: q::FINAL_LEADER_DISTANCE,
        value: |p| Some(p.outcome.final_leader_distance).filter(|d| d.is_finite()),
        absent: nothing,
        recorded: |_| None,
        applies: always,
        limit: no_limit,
    },
];

/// A run's value in a row: the number with its unit, or what the row says
/// when there is none.
fn cell_text(row: &Row, run: Option<&Prediction>) -> String {
    let Some(run) = run else {
        return "—".to_owned();
    };
    match ((row.value)(run), (row.recorded)(run)) {
        (Some(value), _) if value.is_finite() => match (row.limit)(run) {
            Some(limit) => format_quantity_below(value, limit, row.quantity.unit),
            None => format_quantity(value, row.quantity.unit),
        },
        (_, Some(before)) => format!("{} (before)", format_quantity(before, row.quantity.unit)),
        _ => (row.absent)(run).to_owned(),
    }
}

/// `+1.25` / `-0.5`, `0`, or blank when either side has no value.
fn difference(b: Option<f64>, a: Option<f64>) -> String {
    match (b, a) {
        (Some(b), Some(a)) if b.is_finite() && a.is_finite() => {
            format_difference(b - a, b.abs().max(a.abs()))
        }
        (Some(_), None) => "new".to_owned(),
        (None, Some(_)) => "gone".to_owned(),
        _ => String::new(),
    }
}

/// Where the tightest approaches happen, for the table's notes.
fn approaches_text(outcome: &PredictedOutcome) -> Vec<String> {
    let mut lines = Vec::new();
    if let Some(a) = outcome.obstacle_approach {
        lines.push(format!(
            "tightest to an obstacle: boid {} by obstacle {} at t = {:.1} s, ({:.1}, {:.1})",
            a.boid + 1,
            a.other + 1,
            a.time_secs,
            a.position[0],
            a.position[1]
        ));
    }
    if let Some(a) = outcome.wall_approach {
        lines.push(format!(
            "tightest to a wall: boid {} by wall {} at t = {:.1} s, ({:.1}, {:.1})",
            a.boid + 1,
            a.other + 1,
            a.time_secs,
            a.position[0],
            a.position[1]
        ));
    }
    if let Some(a) = outcome.boid_approach {
        lines.push(format!(
            "tightest of two boids: {} and {} at t = {:.1} s, ({:.1}, {:.1})",
            a.boid + 1,
            a.other + 1,
            a.time_secs,
            a.position[0],
            a.position[1]
        ));
    }
    lines
}

/// `left 1,2,5 · right 3,4 · between 6` from the passages (sides of the route).
pub fn passages_text(outcome: &PredictedOutcome) -> String {
    let mut groups: Vec<(&str, Vec<String>)> = vec![
        ("left", Vec::new()),
        ("right", Vec::new()),
        ("between", Vec::new()),
    ];
    for passage in &outcome.passages {
        if passage.time_secs.is_none() {
            continue;
        }
        let slot = match passage.side {
            PassageSide::Left => 0,
            PassageSide::Right => 1,
            PassageSide::Gap => 2,
            PassageSide::DidNotPass => continue,
        };
        groups[slot].1.push(passage.boid.to_string());
    }
    let parts: Vec<String> = groups
        .into_iter()
        .filter(|(_, boids)| !boids.is_empty())
        .map(|(side, boids)| format!("{side} {}", boids.join(",")))
        .collect();
    if parts.is_empty() {
        "no boid crosses the obstacles' line".to_owned()
    } else {
        parts.join(" · ")
    }
}

fn ending_text(prediction: &Prediction) -> &'static str {
    match prediction.status {
        Status::Running => "running…",
        Status::Ended(Ending::Converged) => "converged",
        Status::Ended(Ending::Stalled) => "stalled",
        Status::Ended(Ending::Unfinished) => "horizon",
        Status::Budget => "budget ran out",
        Status::Ended(Ending::Error) => "stopped",
        Status::Cancelled => "cancelled",
    }
}

/// The what-if section of the panel.
pub fn prediction_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    egui::CollapsingHeader::new("What-if (prediction, A/B)")
        .default_open(true)
        .show(ui, |ui| {
            settings_ui(ui, snapshot.status.prediction_settings, actions);
            let prediction = snapshot.status.prediction.as_deref();
            progress_ui(ui, snapshot);
            buttons_ui(ui, state, snapshot, actions);
            outcome_table(ui, prediction, state.pinned.as_deref());
            if state.pinned.is_some() {
                path_row(ui, "save A as", &mut state.paths.pinned, "Save A", |path| {
                    actions.push(UiAction::SavePinned(path));
                });
            }
            legend(ui);
        });
}

/// How far the prediction got (a spinner and a bar while it runs), or why there is none.
fn progress_ui(ui: &mut egui::Ui, snapshot: &SimSnapshot) {
    match snapshot.status.prediction.as_deref() {
        Some(p) => {
            if !p.is_final() {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label(p.progress_text(snapshot.frame.sim_time_secs));
                });
                let span = p.end_secs - p.start_secs;
                let horizon = p.horizon_end_secs(snapshot.status.prediction_settings.horizon_secs)
                    - p.start_secs;
                ui.add(
                    egui::ProgressBar::new((span / horizon.max(1e-9)) as f32).desired_height(6.0),
                );
            } else {
                ui.label(format!(
                    "B: {}",
                    p.progress_text(snapshot.frame.sim_time_secs)
                ))
                .on_hover_text(format!("took {}", p.cost_text()));
            }
        }
        None if snapshot.status.prediction_settings.enabled => {
            ui.label("waiting for the first prediction…");
        }
        None => {
            ui.weak("prediction is off");
        }
    }
}

/// Pin B as A, clear A, clear the abandoned futures; presenter pacing and the
/// presentation mode.
fn buttons_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    let prediction = snapshot.status.prediction.as_deref();
    ui.horizontal(|ui| {
        if ui
            .add_enabled(prediction.is_some(), egui::Button::new("Pin B as A"))
            .on_hover_text("keep this prediction as A, to compare the next edits with")
            .clicked()
        {
            state.pinned = snapshot.status.prediction.clone();
        }
        if ui
            .add_enabled(state.pinned.is_some(), egui::Button::new("Clear A"))
            .clicked()
        {
            state.pinned = None;
        }
        if ui
            .button("Clear abandoned")
            .on_hover_text("stop drawing the future a branch left behind")
            .clicked()
        {
            actions.push(UiAction::ClearAbandoned);
        }
    });
    ui.horizontal(|ui| {
        let mut pacing = snapshot.status.pacing;
        if ui
            .checkbox(&mut pacing, "presenter pacing")
            .on_hover_text(
                "slow down while the flock splits and rejoins (as predicted), speed up in between",
            )
            .changed()
        {
            actions.push(UiAction::Sim(SimCommand::SetPacing(pacing)));
        }
        if snapshot.status.paced {
            ui.colored_label(egui::Color32::from_rgb(255, 80, 220), "slowed");
        }
        if ui
            .button("Presentation mode")
            .on_hover_text(
                "hide the panel, the status line and the colour bar (P brings them back)",
            )
            .clicked()
        {
            actions.push(UiAction::Presentation(true));
        }
    });
}

fn settings_ui(ui: &mut egui::Ui, settings: PredictionSettings, actions: &mut Vec<UiAction>) {
    let mut edited = settings;
    ui.checkbox(&mut edited.enabled, "predict after every change");
    ui.horizontal(|ui| {
        let name = ui.label("horizon (s)").on_hover_text(
            "how far past its start a prediction goes at most, or past the last scheduled \
             event ahead (so the convergence after it is met)",
        );
        ui.add(
            egui::DragValue::new(&mut edited.horizon_secs)
                .range(1.0..=3600.0)
                .speed(1.0),
        )
        .labelled_by(name.id);
        // 0 is none: the prediction goes on in the background to its horizon.
        let name = ui.label("budget (s)");
        let mut budget = edited.budget.map_or(0.0, |budget| budget.as_secs_f64());
        ui.add(
            egui::DragValue::new(&mut budget)
                .range(0.0..=600.0)
                .speed(0.05)
                .custom_formatter(|value, _| {
                    if value == 0.0 {
                        "none".to_owned()
                    } else {
                        crate::ui::number::format_number(value)
                    }
                }),
        )
        .labelled_by(name.id)
        .on_hover_text("wall time a prediction may take; none: it runs to its horizon in the background, showing its progress");
        edited.budget = (budget > 0.0).then(|| std::time::Duration::from_secs_f64(budget));
    });
    if edited != settings {
        actions.push(UiAction::Sim(SimCommand::SetPrediction(edited)));
    }
}

/// B (the newest prediction) beside A (pinned) with B − A, in the panel's
/// width: each column has its share of it, and a cell too long for its share
/// is cut with "…" (the whole text on hover) rather than widening the panel.
fn outcome_table(ui: &mut egui::Ui, b: Option<&Prediction>, a: Option<&Prediction>) {
    let Some(shown) = b.or(a) else {
        return;
    };
    // The row names get a larger share than the numbers.
    let shares: &[f32] = if a.is_some() {
        &[0.34, 0.22, 0.22, 0.22]
    } else {
        &[0.5, 0.5]
    };
    let columns = shares.len();
    let spacing = ui.spacing().item_spacing.x;
    let room = (ui.available_width() - spacing * (columns - 1) as f32).max(0.0);
    let widths: Vec<f32> = shares.iter().map(|share| (share * room).floor()).collect();
    let cell = |ui: &mut egui::Ui, column: usize, text: egui::WidgetText| {
        let width = widths[column];
        ui.allocate_ui_with_layout(
            egui::vec2(width, ui.spacing().interact_size.y),
            egui::Layout::left_to_right(egui::Align::Center),
            |ui| {
                ui.set_width(width);
                ui.add(egui::Label::new(text).truncate());
            },
        );
    };
    // One grid per shape: a grid remembers its columns' widths, and the
    // two-column table's would push the four-column one out of the panel.
    egui::Grid::new(("outcome", columns))
        .striped(true)
        .num_columns(columns)
        .min_col_width(0.0)
        .show(ui, |ui| {
            cell(ui, 0, egui::RichText::new("outcome").strong().into());
            cell(ui, 1, egui::RichText::new("B (now)").strong().into());
            if a.is_some() {
                cell(ui, 2, egui::RichText::new("A (pinned)").strong().into());
                cell(ui, 3, egui::RichText::new("B - A").strong().into());
            }
            ui.end_row();
            cell(ui, 0, "ends".into());
            cell(ui, 1, b.map_or("—", ending_text).into());
            if let Some(a) = a {
                cell(ui, 2, ending_text(a).into());
                cell(ui, 3, "".into());
            }
            ui.end_row();
            for row in ROWS
                .iter()
                .filter(|row| b.into_iter().chain(a).any(row.applies))
            {
                cell(ui, 0, row.quantity.label.into());
                cell(ui, 1, cell_text(row, b).into());
                if let Some(a) = a {
                    cell(ui, 2, cell_text(row, Some(a)).into());
                    cell(
                        ui,
                        3,
                        difference(b.and_then(row.value), (row.value)(a)).into(),
                    );
                }
                ui.end_row();
            }
        });
    let outcome = &shown.outcome;
    for line in approaches_text(outcome) {
        ui.small(line);
    }
    ui.small(format!("passages: {}", passages_text(outcome)));
    for event in &outcome.events_passed {
        ui.small(format!(
            "passes the scheduled event at t = {:.1} s: {}",
            event.time_secs, event.text
        ));
    }
    if let Some(a) = a
        && b.is_some()
    {
        ui.small(format!("A's passages: {}", passages_text(&a.outcome)));
    }
    if let Some(stall) = &outcome.stall {
        ui.colored_label(egui::Color32::from_rgb(255, 190, 90), stall.describe());
    }
    if let Some(message) = b.and_then(|b| b.stop.as_ref()) {
        ui.colored_label(egui::Color32::from_rgb(255, 120, 120), message.as_str());
    }
}

fn legend(ui: &mut egui::Ui) {
    let swatch = |ui: &mut egui::Ui, rgb: [u8; 3], text: &str| {
        // Each item whole: a narrow panel moves it to the next row, never splits it.
        ui.add(
            egui::Label::new(
                egui::RichText::new(text).color(egui::Color32::from_rgb(rgb[0], rgb[1], rgb[2])),
            )
            .extend(),
        );
    };
    ui.horizontal_wrapped(|ui| {
        ui.weak("markers:");
        swatch(ui, marker_colors::SPLIT, "(o) split");
        swatch(ui, marker_colors::REJOIN, "(o) rejoin");
        swatch(ui, marker_colors::ARRIVAL, "(•) arrival");
        swatch(ui, marker_colors::OBSTACLE_APPROACH, "x obstacle");
        swatch(ui, marker_colors::BOID_APPROACH, "x boids");
        swatch(ui, marker_colors::PINNED, "— A");
    });
}

/// The pinned run's events still to come after its start, from its start.
fn pinned_events(pinned: &Prediction) -> Vec<crate::sim::EventSpec> {
    pinned.schedule.specs_after(pinned.start_secs)
}

/// The pinned run as a scenario: its start state (as the scene's boids, from
/// t = 0 again) and the values it ran under.
pub fn pinned_scenario(scene: &SceneConfig, pinned: &Prediction) -> Scenario {
    let boids = (0..pinned.start.state.len() / BOID_DIM)
        .filter_map(|index| BoidState::read(&pinned.start.state, index))
        .collect();
    Scenario {
        scene: SceneConfig {
            name: format!("{} (A)", scene.name),
            description: format!(
                "pinned run: the state of {} at t = {:.3} s with the values then in force",
                scene.name, pinned.start_secs
            ),
            boids,
        },
        params: (*pinned.params).clone(),
        events: pinned_events(pinned),
    }
}
