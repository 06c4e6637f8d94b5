//! Live plots (the paper's Figs. 5 and 7, live) and the status line.
//!
//! How it works: [`History`] keeps one bounded series per quantity. When a
//! series is full it drops every other point and doubles the interval between
//! recorded samples, so a run of hours keeps constant memory and still spans
//! from t = 0.

use egui_plot::{Legend, Line, Plot, PlotPoints};

use crate::runner::SimSnapshot;
use crate::ui::UiState;

/// Points per series before decimation.
pub const SERIES_CAPACITY: usize = 2048;
/// Smallest interval between recorded samples (sim seconds).
const FIRST_INTERVAL_SECS: f64 = 0.02;

/// One decimated time series.
#[derive(Clone, Debug, Default)]
pub struct Series {
    points: Vec<[f64; 2]>,
}

impl Series {
    fn push(&mut self, t: f64, value: f64) {
        if value.is_finite() {
            self.points.push([t, value]);
        }
    }

    fn halve(&mut self) {
        let kept: Vec<[f64; 2]> = self.points.iter().step_by(2).copied().collect();
        self.points = kept;
    }

    /// The points (t, value).
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }
}

/// Bounded plot history of the selected boid and the flock.
#[derive(Clone, Debug)]
pub struct History {
    generation: u64,
    selected: usize,
    boid_count: usize,
    interval_secs: f64,
    last_secs: f64,
    /// log10 L(t).
    pub log_lyapunov: Series,
    /// θ of the selected boid.
    pub theta: Series,
    /// v of the selected boid.
    pub v: Series,
    /// ω of the selected boid.
    pub omega: Series,
    /// σ of the selected boid.
    pub sigma: Series,
    /// η of the selected boid.
    pub eta: Series,
    /// Formation error of the flock.
    pub formation_error: Series,
    /// Smallest obstacle clearance so far.
    pub min_obstacle_clearance: Series,
    /// Smallest boid clearance so far.
    pub min_boid_clearance: Series,
}

impl Default for History {
    fn default() -> Self {
        Self {
            generation: u64::MAX,
            selected: 0,
            boid_count: 0,
            interval_secs: FIRST_INTERVAL_SECS,
            last_secs: f64::NEG_INFINITY,
            log_lyapunov: Series::default(),
            theta: Series::default(),
            v: Series::default(),
            omega: Series::default(),
            sigma: Series::default(),
            eta: Series::default(),
            formation_error: Series::default(),
            min_obstacle_clearance: Series::default(),
            min_boid_clearance: Series::default(),
        }
    }
}

impl History {
    fn series_mut(&mut self) -> [&mut Series; 9] {
        [
            &mut self.log_lyapunov,
            &mut self.theta,
            &mut self.v,
            &mut self.omega,
            &mut self.sigma,
            &mut self.eta,
            &mut self.formation_error,
            &mut self.min_obstacle_clearance,
            &mut self.min_boid_clearance,
        ]
    }

    /// Number of boids of the last recorded snapshot.
    pub fn boid_count(&self) -> usize {
        self.boid_count
    }

    /// Points held in the longest series.
    pub fn len(&self) -> usize {
        self.log_lyapunov.points.len().max(self.theta.points.len())
    }

    /// Whether nothing is recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Records a snapshot (starting over after a reset, a load or a new selection).
    pub fn record(&mut self, snapshot: &SimSnapshot, selected: usize) {
        if snapshot.generation != self.generation || selected != self.selected {
            *self = Self {
                generation: snapshot.generation,
                selected,
                ..Self::default()
            };
        }
        self.boid_count = snapshot.boids.len();
        let t = snapshot.sim_time_secs;
        if t < self.last_secs + self.interval_secs {
            return;
        }
        self.last_secs = t;
        let Some(boid) = snapshot.boids.get(selected) else {
            return;
        };
        let metrics = snapshot.metrics.as_ref();
        let values = [
            snapshot.lyapunov.max(1e-300).log10(),
            boid.state.theta,
            boid.state.v,
            boid.state.omega,
            boid.sigma,
            boid.eta,
            metrics.map_or(f64::NAN, |m| m.formation_error),
            metrics.map_or(f64::NAN, |m| m.min_obstacle_clearance),
            metrics.map_or(f64::NAN, |m| m.min_boid_clearance),
        ];
        let mut full = false;
        for (series, value) in self.series_mut().into_iter().zip(values) {
            series.push(t, value);
            full |= series.points.len() >= SERIES_CAPACITY;
        }
        if full {
            for series in self.series_mut() {
                series.halve();
            }
            self.interval_secs *= 2.0;
        }
    }
}

fn plot(ui: &mut egui::Ui, id: &str, y_label: &str, log_axis: bool, lines: &[(&str, &Series)]) {
    let mut plot = Plot::new(id)
        .height(95.0)
        .legend(Legend::default())
        .y_axis_label(y_label)
        .allow_scroll(false);
    if log_axis {
        // The series holds log10 values: label the axis in powers of ten.
        plot = plot.y_axis_formatter(|mark, _| format!("1e{:.0}", mark.value));
    }
    plot.show(ui, |plot_ui| {
        for (name, series) in lines {
            plot_ui.line(Line::new(*name, PlotPoints::from(series.points().to_vec())));
        }
    });
}

/// The plots of the selected boid and of the flock.
pub fn plots_ui(ui: &mut egui::Ui, state: &UiState) {
    let history = &state.history;
    egui::CollapsingHeader::new("Plots")
        .default_open(false)
        .show(ui, |ui| {
            ui.label(format!("boid {} (select with a click)", state.selected + 1));
            plot(
                ui,
                "plot_l",
                "L (log axis)",
                true,
                &[("L", &history.log_lyapunov)],
            );
            plot(ui, "plot_theta", "θ", false, &[("θ", &history.theta)]);
            plot(
                ui,
                "plot_v",
                "v, ω",
                false,
                &[("v", &history.v), ("ω", &history.omega)],
            );
            plot(
                ui,
                "plot_sigma",
                "σ, η",
                false,
                &[("σ", &history.sigma), ("η", &history.eta)],
            );
            plot(
                ui,
                "plot_clearance",
                "flock",
                false,
                &[
                    ("formation error", &history.formation_error),
                    ("min obstacle clearance", &history.min_obstacle_clearance),
                    ("min boid clearance", &history.min_boid_clearance),
                ],
            );
        });
}

/// The status line: time, rates, clearances, formation error, the newest message.
pub fn status_ui(ui: &mut egui::Ui, state: &UiState, snapshot: &SimSnapshot) {
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("t = {:.2} s", snapshot.sim_time_secs));
        ui.separator();
        ui.label(format!("{:.0} steps/s", snapshot.steps_per_sec));
        ui.separator();
        ui.label(format!("{:.0} frames/s", state.frames_per_sec));
        ui.separator();
        ui.label(format!("L = {:.4}", snapshot.lyapunov));
        if let Some(metrics) = &snapshot.metrics {
            ui.separator();
            ui.label(format!(
                "min clearance: obstacle {:.3}, boid {:.3}",
                metrics.min_obstacle_clearance, metrics.min_boid_clearance
            ));
            ui.separator();
            ui.label(format!("formation error {:.3}", metrics.formation_error));
        }
    });
    if let Some(error) = &snapshot.error {
        ui.colored_label(
            egui::Color32::from_rgb(255, 110, 110),
            format!("stopped: {error} (reset or edit to go on)"),
        );
    }
    if let Some(message) = state.messages.back() {
        ui.colored_label(egui::Color32::from_rgb(255, 200, 90), message);
    }
}
