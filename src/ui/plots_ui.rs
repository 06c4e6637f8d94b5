//! Live plots (the paper's Figs. 5 and 7, live): L, the selected boid's θ,
//! v, ω, σ, η, and the flock's formation error and clearances; in the panel,
//! or larger in a resizable window of their own.

use egui_plot::{GridMark, Line, LineStyle, Plot, PlotPoints, VLine};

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
    log_axis: bool,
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
    let mut plot = Plot::new(id)
        .height(height)
        .x_axis_formatter(|mark, _| axis_label(mark))
        .allow_scroll(false);
    plot = if log_axis {
        // The series holds log10 values: label the axis in powers of ten.
        plot.y_axis_formatter(|mark, _| format!("1e{:.0}", mark.value))
    } else {
        plot.y_axis_formatter(|mark, _| axis_label(mark))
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
        true,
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
            false,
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
        false,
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
        false,
        &[line("θ", 0)],
        &[],
    );
    plot(
        ui,
        &id("v"),
        "velocities",
        height,
        false,
        &[line("v", 1), line("ω", 2)],
        &[],
    );
    plot(
        ui,
        &id("sigma"),
        "accelerations",
        height,
        false,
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
                all_plots(ui, state, prediction, marks, 95.0, "panel");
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
}
