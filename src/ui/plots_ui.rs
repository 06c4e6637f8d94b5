//! Live plots (the paper's Figs. 5 and 7, live): L, the selected boid's θ,
//! v, ω, σ, η, and the flock's formation error and clearances; in the panel,
//! or larger in a resizable window of their own.

use egui_plot::{GridMark, Line, Plot, PlotPoints};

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

/// One plot with its key above the data (never over it).
fn plot(
    ui: &mut egui::Ui,
    id: &str,
    y_label: &str,
    height: f32,
    log_axis: bool,
    lines: &[(&str, &Series)],
) {
    ui.horizontal_wrapped(|ui| {
        ui.weak(y_label);
        for ((name, _), color) in lines.iter().zip(LINE_COLORS) {
            ui.colored_label(color, format!("— {name}"));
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
        for ((name, series), color) in lines.iter().zip(LINE_COLORS) {
            plot_ui.line(Line::new(*name, PlotPoints::from(series.points().to_vec())).color(color));
        }
    });
}

/// Every plot, each `height` points high.
fn all_plots(ui: &mut egui::Ui, state: &UiState, height: f32, id_prefix: &str) {
    let history = &state.history;
    let flock = &history.flock;
    let id = |name: &str| format!("{id_prefix}_{name}");
    plot(
        ui,
        &id("l"),
        "L (log axis)",
        height,
        true,
        &[("L", &flock.log_lyapunov)],
    );
    let empty = Series::default();
    let boid = history.boid(state.selected);
    let series = |pick: fn(&crate::ui::history::BoidSeries) -> &Series| boid.map_or(&empty, pick);
    ui.label(format!("boid {} (select with a click)", state.selected + 1));
    plot(
        ui,
        &id("theta"),
        "θ (rad)",
        height,
        false,
        &[("θ", series(|b| &b.theta))],
    );
    plot(
        ui,
        &id("v"),
        "velocities",
        height,
        false,
        &[("v", series(|b| &b.v)), ("ω", series(|b| &b.omega))],
    );
    plot(
        ui,
        &id("sigma"),
        "accelerations",
        height,
        false,
        &[("σ", series(|b| &b.sigma)), ("η", series(|b| &b.eta))],
    );
    plot(
        ui,
        &id("flock"),
        "flock",
        height,
        false,
        &[
            ("formation error", &flock.formation_error),
            ("obstacle clearance", &flock.obstacle_clearance),
            ("boid clearance", &flock.boid_clearance),
        ],
    );
}

/// The plots: in the panel, and in their own resizable window when asked.
pub fn plots_ui(ui: &mut egui::Ui, state: &mut UiState) {
    egui::CollapsingHeader::new("Plots")
        .default_open(false)
        .show(ui, |ui| {
            ui.checkbox(&mut state.plots_window, "in a window");
            if !state.plots_window {
                all_plots(ui, state, 95.0, "panel");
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
                    all_plots(ui, state, height, "window");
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
