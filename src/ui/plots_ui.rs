//! Live plots (the paper's Figs. 5 and 7, live): L, the selected boid's θ,
//! v, ω, σ, η, and the flock's formation error and clearances; in the panel,
//! or larger in a resizable window of their own.

use egui_plot::{AxisHints, GridInput, GridMark, Line, LineStyle, Plot, PlotPoints, VLine};

use crate::numbers::round_step;
use crate::runner::{EventKind, Prediction};

use crate::ui::UiState;
use crate::ui::history::Series;

/// Colours of the lines of one plot, in order (also their key's).
const LINE_COLORS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(110, 190, 255),
    egui::Color32::from_rgb(255, 170, 70),
    egui::Color32::from_rgb(140, 230, 140),
];

/// Axis labels with as many decimals as the grid's step needs (no
/// 0.7426 / 0.7427 for a step of 1e-4 around 0.74: "0.7426" has the digits
/// that differ, and a step of 1 shows none).
fn axis_label(mark: GridMark) -> String {
    let decimals = (-mark.step_size.abs().log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{:.*}", decimals, mark.value);
    if text.starts_with("-0") && text.trim_start_matches(['-', '0', '.']).is_empty() {
        text.trim_start_matches('-').to_owned()
    } else {
        text
    }
}

/// Points between two time labels on the x axis at least (fully drawn
/// from the end of the range on; egui_plot's 60 to 80 faded them in the panel).
pub const X_LABEL_SPACING: std::ops::RangeInclusive<f32> = 32.0..=36.0;

/// A plot's height in the panel (points): its area, below the key and
/// above the t axis, is about 80 points.
pub const PANEL_PLOT_HEIGHT: f32 = 120.0;

/// Points between the plot's thinnest grid lines at least (egui_plot's default).
pub const GRID_SPACING_MIN: f32 = 8.0;
/// Points between two value labels on the y axis at least: a label is about
/// 14 points high, so an 80-point plot shows three or more.
pub const Y_LABEL_SPACING: std::ops::RangeInclusive<f32> = 16.0..=22.0;

/// The multiples of `step` within `bounds`, each with `step` as its size.
fn multiples(step: f64, (low, high): (f64, f64), marks: &mut Vec<GridMark>) {
    if !(step.is_finite() && step > 0.0 && (high - low) / step < 10_000.0) {
        return;
    }
    let mut k = (low / step).ceil();
    while k * step <= high {
        marks.push(GridMark {
            value: k * step,
            step_size: step,
        });
        k += 1.0;
    }
}

/// Keeps one mark per value, the one of the largest step (its thickest line).
fn dedup_marks(mut marks: Vec<GridMark>) -> Vec<GridMark> {
    marks.sort_by(|a, b| {
        a.value
            .total_cmp(&b.value)
            .then(b.step_size.total_cmp(&a.step_size))
    });
    marks.dedup_by(|later, kept| (later.value - kept.value).abs() <= 1e-9 * kept.step_size);
    marks
}

/// Grid marks at steps of 1, 2 or 5 × 10^k (three of them, finest first):
/// egui_plot's default steps by ten, which left an 80-point plot of θ with
/// the one label "0".
pub fn linear_marks(input: GridInput) -> Vec<GridMark> {
    if !(input.base_step_size.is_finite() && input.base_step_size > 0.0) {
        return Vec::new();
    }
    let fine = round_step(input.base_step_size);
    let middle = round_step(fine * 1.5);
    let coarse = round_step(middle * 1.5);
    let mut marks = Vec::new();
    for step in [fine, middle, coarse] {
        multiples(step, input.bounds, &mut marks);
    }
    dedup_marks(marks)
}

/// Grid marks of an axis in log10 units: whole decades (every 1, 2 or 5 of
/// them when they are close), and 2 and 5 within a decade (then 3, 4, 6 …)
/// when there is room, so a span of less than a decade still has labels.
pub fn log_marks(input: GridInput) -> Vec<GridMark> {
    if !(input.base_step_size.is_finite() && input.base_step_size > 0.0) {
        return Vec::new();
    }
    let (low, high) = input.bounds;
    let mut marks = Vec::new();
    if high - low < 1.0 {
        // Less than a decade: round values at linear steps, where they fall.
        let (from, to) = (10f64.powf(low), 10f64.powf(high));
        let fine = round_step(from * (10f64.powf(input.base_step_size) - 1.0));
        let middle = round_step(fine * 1.5);
        for step in [fine, middle, round_step(middle * 1.5)] {
            let mut values = Vec::new();
            multiples(step, (from, to), &mut values);
            marks.extend(
                values
                    .into_iter()
                    .filter(|m| m.value > 0.0)
                    .map(|m| GridMark {
                        value: m.value.log10(),
                        step_size: (1.0 + step / m.value).log10(),
                    }),
            );
        }
        return dedup_marks(marks);
    }
    let decades = round_step(input.base_step_size.max(1.0));
    let middle = round_step(decades * 1.5);
    for step in [decades, middle, round_step(middle * 1.5)] {
        multiples(step, input.bounds, &mut marks);
    }
    let within: &[(f64, &[f64])] = &[(0.3, &[2.0, 5.0]), (0.1, &[3.0, 4.0, 6.0, 7.0, 8.0, 9.0])];
    for &(size, factors) in within {
        if input.base_step_size > size || (high - low) > 40.0 {
            continue;
        }
        let mut decade = low.floor();
        while decade <= high {
            for factor in factors {
                let value = decade + f64::log10(*factor);
                if (low..=high).contains(&value) {
                    marks.push(GridMark {
                        value,
                        step_size: size,
                    });
                }
            }
            decade += 1.0;
        }
    }
    dedup_marks(marks)
}

/// The label of a mark on a log10 axis: the value it stands for, as every
/// number is written (`100`, `150`, `1e6`, `1e-4`; three significant digits).
pub fn log_axis_label(mark: GridMark) -> String {
    crate::ui::number::format_significant(10f64.powf(mark.value), 3)
}

/// How a plot's y axis reads its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YAxis {
    /// The values as they are.
    Linear,
    /// The series holds log10 values, labelled with the values they stand for.
    Log10,
}

/// The y labels a plot `points` high over `bounds` shows (as egui_plot
/// draws them: a mark's step at least the label spacing apart).
pub fn y_tick_labels(bounds: (f64, f64), points: f32, axis: YAxis) -> Vec<String> {
    let per_point = (bounds.1 - bounds.0) / f64::from(points);
    let input = GridInput {
        bounds,
        base_step_size: per_point * f64::from(GRID_SPACING_MIN),
    };
    let log_axis = axis == YAxis::Log10;
    let marks = if log_axis {
        log_marks(input)
    } else {
        linear_marks(input)
    };
    marks
        .into_iter()
        .filter(|mark| (mark.step_size / per_point) as f32 > *Y_LABEL_SPACING.start())
        .map(|mark| {
            if log_axis {
                log_axis_label(mark)
            } else {
                axis_label(mark)
            }
        })
        .collect()
}

/// One line of a plot: its recorded past (up to the state shown) and its
/// predicted future (drawn dashed).
struct PlotLine<'a> {
    name: &'a str,
    past: &'a [[f64; 2]],
    future: Vec<[f64; 2]>,
}

/// One plot with its key above the data (never over it).
fn plot(
    ui: &mut egui::Ui,
    id: &str,
    y_label: &str,
    height: f32,
    axis: YAxis,
    lines: &[PlotLine<'_>],
    marks: &[Mark],
) {
    ui.horizontal_wrapped(|ui| {
        ui.weak(y_label);
        for (line, color) in lines.iter().zip(LINE_COLORS) {
            ui.colored_label(color, format!("— {}", line.name));
        }
        if lines.iter().any(|line| !line.future.is_empty()) {
            ui.weak("(- - predicted)");
        }
    });
    let y_axis = AxisHints::new_y().label_spacing(Y_LABEL_SPACING);
    let mut plot = Plot::new(id)
        .height(height)
        .grid_spacing(GRID_SPACING_MIN..=300.0)
        .x_grid_spacer(linear_marks)
        .custom_x_axes(vec![
            AxisHints::new_x()
                .label("t (s)")
                .label_spacing(X_LABEL_SPACING)
                .formatter(|mark, _| axis_label(mark)),
        ])
        .allow_scroll(false);
    plot = if axis == YAxis::Log10 {
        // The series holds log10 values: label the axis in powers of ten.
        plot.y_grid_spacer(log_marks)
            .custom_y_axes(vec![y_axis.formatter(|mark, _| log_axis_label(mark))])
    } else {
        plot.y_grid_spacer(linear_marks)
            .custom_y_axes(vec![y_axis.formatter(|mark, _| axis_label(mark))])
    };
    plot.show(ui, |plot_ui| {
        for mark in marks {
            plot_ui.vline(
                VLine::new(mark.text.clone(), mark.time_secs)
                    .color(mark.color)
                    .style(LineStyle::dashed_loose()),
            );
        }
        for (line, color) in lines.iter().zip(LINE_COLORS) {
            plot_ui.line(Line::new(line.name, PlotPoints::from(line.past.to_vec())).color(color));
            if !line.future.is_empty() {
                plot_ui.line(
                    Line::new(line.name, PlotPoints::from(line.future.clone()))
                        .color(color.gamma_multiply(0.8))
                        .style(LineStyle::dashed_dense()),
                );
            }
        }
    });
}

/// Points of a predicted series from `from_secs` on, at most ~600.
fn future(
    prediction: Option<&Prediction>,
    from_secs: f64,
    values: impl Fn(&Prediction) -> Option<&[f64]>,
) -> Vec<[f64; 2]> {
    let Some(prediction) = prediction else {
        return Vec::new();
    };
    let Some(values) = values(prediction) else {
        return Vec::new();
    };
    let times = &prediction.series.times;
    let first = times.partition_point(|&t| t < from_secs);
    let stride = (times.len().saturating_sub(first) / 600).max(1);
    times
        .iter()
        .zip(values)
        .skip(first)
        .step_by(stride)
        .filter(|(_, v)| v.is_finite())
        .map(|(&t, &v)| [t, v])
        .collect()
}

/// A moment marked on a plot: a handover or a scheduled event (L is a new
/// function from there on, so its value jumps).
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// When (s).
    pub time_secs: f64,
    /// What, in words (the plot's legend shows it).
    pub text: String,
    /// The timeline's colour of its kind.
    pub color: egui::Color32,
}

/// The marks of a recorded run's events: every handover and scheduled event.
pub fn marks_of(events: &[(f64, EventKind, String)]) -> Vec<Mark> {
    events
        .iter()
        .filter(|(_, kind, _)| matches!(kind, EventKind::Handover | EventKind::Scheduled))
        .map(|(time_secs, kind, text)| Mark {
            time_secs: *time_secs,
            text: text.clone(),
            color: crate::ui::timeline_ui::event_color(*kind),
        })
        .collect()
}

/// Every plot, each `height` points high.
fn all_plots(
    ui: &mut egui::Ui,
    state: &UiState,
    prediction: Option<&Prediction>,
    marks: &[Mark],
    height: f32,
    id_prefix: &str,
) {
    let history = &state.history;
    let until = history.until_secs;
    let flock = &history.flock;
    let id = |name: &str| format!("{id_prefix}_{name}");
    plot(
        ui,
        &id("l"),
        "L (log axis)",
        height,
        YAxis::Log10,
        &[PlotLine {
            name: "L",
            past: flock.log_lyapunov.until(until),
            future: future(prediction, until, |p| Some(&p.series.log_lyapunov)),
        }],
        marks,
    );
    // With a moving obstacle L may rise: dL/dt = −Σ δ v² + ∂L/∂t, both shown.
    if !flock.lyapunov_rate_motion.until(until).is_empty() {
        plot(
            ui,
            &id("l_rate"),
            "dL/dt and ∂L/∂t (moving obstacles)",
            height,
            YAxis::Linear,
            &[
                PlotLine {
                    name: "dL/dt",
                    past: flock.lyapunov_rate.until(until),
                    future: Vec::new(),
                },
                PlotLine {
                    name: "∂L/∂t",
                    past: flock.lyapunov_rate_motion.until(until),
                    future: Vec::new(),
                },
            ],
            marks,
        );
    }
    boid_plots(ui, state, prediction, height, &id);
    plot(
        ui,
        &id("flock"),
        "flock",
        height,
        YAxis::Linear,
        &[
            PlotLine {
                name: "formation error",
                past: flock.formation_error.until(until),
                future: future(prediction, until, |p| Some(&p.series.formation_error)),
            },
            PlotLine {
                name: "obstacle clearance",
                past: flock.obstacle_clearance.until(until),
                future: Vec::new(),
            },
            PlotLine {
                name: "boid clearance",
                past: flock.boid_clearance.until(until),
                future: Vec::new(),
            },
        ],
        marks,
    );
}

/// The selected boid's plots: θ, the velocities, the accelerations.
fn boid_plots(
    ui: &mut egui::Ui,
    state: &UiState,
    prediction: Option<&Prediction>,
    height: f32,
    id: &dyn Fn(&str) -> String,
) {
    let history = &state.history;
    let until = history.until_secs;
    let empty = Series::default();
    let selected = state.selected;
    let boid = history.boid(selected);
    let line = |name: &'static str, index: usize| {
        let series = boid.map_or(&empty, |b| b.all()[index]);
        PlotLine {
            name,
            past: series.until(until),
            future: future(prediction, until, |p| {
                p.series.boids.get(selected).map(|b| b[index].as_slice())
            }),
        }
    };
    ui.label(format!("boid {} (select with a click)", selected + 1));
    plot(
        ui,
        &id("theta"),
        "θ (rad)",
        height,
        YAxis::Linear,
        &[line("θ", 0)],
        &[],
    );
    plot(
        ui,
        &id("v"),
        "velocities",
        height,
        YAxis::Linear,
        &[line("v", 1), line("ω", 2)],
        &[],
    );
    plot(
        ui,
        &id("sigma"),
        "accelerations",
        height,
        YAxis::Linear,
        &[line("σ", 3), line("η", 4)],
        &[],
    );
}

/// The plots: in the panel, and in their own resizable window when asked.
pub fn plots_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    prediction: Option<&Prediction>,
    marks: &[Mark],
) {
    egui::CollapsingHeader::new("Plots")
        .default_open(false)
        .show(ui, |ui| {
            ui.checkbox(&mut state.plots_window, "in a window");
            if !state.plots_window {
                all_plots(ui, state, prediction, marks, PANEL_PLOT_HEIGHT, "panel");
            }
        });
    if state.plots_window {
        let mut open = true;
        egui::Window::new("Plots")
            .open(&mut open)
            .resizable(true)
            .default_size(egui::vec2(520.0, 640.0))
            .show(ui.ctx(), |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    let height = (ui.available_width() * 0.35).clamp(90.0, 320.0);
                    all_plots(ui, state, prediction, marks, height, "window");
                });
            });
        state.plots_window = open;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mark(value: f64, step_size: f64) -> GridMark {
        GridMark { value, step_size }
    }

    #[test]
    fn axis_labels_have_the_digits_the_grid_needs() {
        assert_eq!(axis_label(mark(0.7426, 1e-4)), "0.7426");
        assert_eq!(axis_label(mark(0.7427, 1e-4)), "0.7427");
        assert_eq!(axis_label(mark(20.0, 10.0)), "20");
        assert_eq!(axis_label(mark(2.5, 0.5)), "2.5");
        assert_eq!(axis_label(mark(-0.0, 0.1)), "0.0");
    }

    /// Bug: the panel's plots showed one label per axis ("1e0", "0"):
    /// egui_plot's steps of ten left one label on a plot 80 points high.
    /// Every plot's range as the paper's runs draw it shows three or more,
    /// distinct, on the linear and the log axis (even within one decade).
    #[test]
    fn bug_a_small_plot_showed_one_label_per_axis() {
        let cases = [
            ((-3.2, 0.8), YAxis::Linear),  // θ of a boid
            ((-1.0, 3.2), YAxis::Linear),  // v and ω
            ((-0.2, 14.0), YAxis::Linear), // formation error and clearances
            ((0.0, 1e-3), YAxis::Linear),  // a small signal
            ((1.7, 3.1), YAxis::Log10),    // L, 50 to 1260
            ((2.1, 2.5), YAxis::Log10),    // L within a decade
            ((-6.0, 3.0), YAxis::Log10),   // L over nine decades
        ];
        for (bounds, axis) in cases {
            let labels = y_tick_labels(bounds, 80.0, axis);
            let mut distinct = labels.clone();
            distinct.dedup();
            assert!(
                labels.len() >= 3 && distinct.len() == labels.len(),
                "{bounds:?} ({axis:?}) shows {labels:?}"
            );
        }
        assert_eq!(
            y_tick_labels((1.7, 3.1), 80.0, YAxis::Log10),
            ["100", "200", "500", "1000"].map(String::from)
        );
        assert_eq!(
            y_tick_labels((-3.2, 0.8), 80.0, YAxis::Linear),
            ["-3", "-2", "-1", "0"].map(String::from)
        );
    }
}
