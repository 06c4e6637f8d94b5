//! The Sweep section: one or two parameters with their ranges, a metric and
//! a horizon; Run starts the sweep behind the window (from the scenario's
//! start with the values in force), Cancel stops it; the map fills in as
//! cells finish, a hover shows a cell's summary, a click applies its values
//! to the live flock as one edit (refused like any other if invalid now).

use std::sync::Arc;

use crate::render::colormap::viridis_srgb;
use crate::runner::{SimCommand, SimSnapshot};
use crate::sim::Ending;
use crate::sweep::background::SweepJob;
use crate::sweep::{AxisSpec, Metric, Spacing, Sweep};
use crate::ui::number::format_exact;
use crate::ui::{UiAction, UiState};

/// The section's state.
#[derive(Clone, Debug)]
pub struct SweepPanel {
    /// The first axis (columns of the map).
    pub first: AxisSpec,
    /// The second axis (rows), when on.
    pub second: Option<AxisSpec>,
    /// The map's metric.
    pub metric: Metric,
    /// Simulated seconds per cell.
    pub t_end_secs: f64,
    /// The sweep running or last run.
    pub job: Option<Arc<SweepJob>>,
    /// The cell whose values were applied last (marked on the map).
    pub applied: Option<usize>,
    /// The directory typed to open a sweep that runs elsewhere (a cluster's).
    pub open_dir: String,
}

impl Default for SweepPanel {
    fn default() -> Self {
        Self {
            first: AxisSpec {
                key: "gains.alpha".to_owned(),
                from: 0.2,
                to: 2.0,
                count: 12,
                spacing: Spacing::Linear,
            },
            second: Some(AxisSpec {
                key: "gains.beta".to_owned(),
                from: 0.002,
                to: 0.05,
                count: 12,
                spacing: Spacing::Log,
            }),
            metric: Metric::ConvergedAt,
            t_end_secs: 300.0,
            job: None,
            applied: None,
            open_dir: String::new(),
        }
    }
}

/// A sweep the panel asks the window to start.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRequest {
    /// The axes, rows first then columns (the last axis runs fastest).
    pub axes: Vec<AxisSpec>,
    /// Simulated seconds per cell.
    pub t_end_secs: f64,
    /// The map's metric.
    pub metric: Metric,
}

/// The parameters a panel axis may vary: every declared live number (not
/// whole numbers), and the obstacles' centres and radii.
pub fn axis_names(obstacle_count: usize) -> Vec<String> {
    let mut names: Vec<String> = crate::sweep::axis::sweepable_keys()
        .map(str::to_owned)
        .collect();
    for k in 1..=obstacle_count {
        for field in ["x", "y", "radius"] {
            names.push(format!("obstacles.{k}.{field}"));
        }
    }
    names
}

fn axis_ui(ui: &mut egui::Ui, id: &str, axis: &mut AxisSpec, names: &[String]) {
    ui.horizontal(|ui| {
        let label = ui.label("parameter");
        egui::ComboBox::from_id_salt(id)
            .selected_text(axis.key.clone())
            .show_ui(ui, |ui| {
                for name in names {
                    ui.selectable_value(&mut axis.key, name.clone(), name);
                }
            })
            .response
            .labelled_by(label.id);
        let mut log = axis.spacing == Spacing::Log;
        if ui.checkbox(&mut log, "log").changed() {
            axis.spacing = if log { Spacing::Log } else { Spacing::Linear };
        }
    });
    ui.horizontal(|ui| {
        let name = ui.label("from");
        ui.add(egui::DragValue::new(&mut axis.from).speed(0.01))
            .labelled_by(name.id);
        let name = ui.label("to");
        ui.add(egui::DragValue::new(&mut axis.to).speed(0.01))
            .labelled_by(name.id);
        let name = ui.label("values");
        ui.add(egui::DragValue::new(&mut axis.count).range(1..=200))
            .labelled_by(name.id);
    });
}

/// The Sweep section.
pub fn sweep_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    egui::CollapsingHeader::new("Sweep (map the gains)")
        .default_open(false)
        .show(ui, |ui| {
            let obstacles = snapshot.values.params.as_ref().map_or(0, |p| p.obstacles.len());
            let names = axis_names(obstacles);
            let panel = &mut state.sweep;
            ui.label("columns");
            axis_ui(ui, "sweep_first", &mut panel.first, &names);
            let mut two = panel.second.is_some();
            ui.checkbox(&mut two, "rows: a second parameter");
            if two && panel.second.is_none() {
                panel.second = SweepPanel::default().second;
            } else if !two {
                panel.second = None;
            }
            if let Some(second) = &mut panel.second {
                axis_ui(ui, "sweep_second", second, &names);
            }
            ui.horizontal(|ui| {
                let name = ui.label("metric");
                egui::ComboBox::from_id_salt("sweep_metric")
                    .selected_text(panel.metric.quantity().titled())
                    .show_ui(ui, |ui| {
                        for metric in Metric::ALL {
                            ui.selectable_value(&mut panel.metric, metric, metric.quantity().titled())
                                .on_hover_text(format!("--metric {}", metric.name()));
                        }
                    })
                    .response
                    .labelled_by(name.id);
                let name = ui.label("t end (s)");
                ui.add(egui::DragValue::new(&mut panel.t_end_secs).range(1.0..=3600.0))
                    .labelled_by(name.id);
            });
            let running = panel
                .job
                .as_ref()
                .and_then(|job| job.with_view(|view| !view.finished))
                .unwrap_or(false);
            ui.horizontal(|ui| {
                if ui
                    .add_enabled(!running, egui::Button::new("Run sweep"))
                    .on_hover_text("every cell is a whole run from the scenario's start with the values in force and the cell's values")
                    .clicked()
                {
                    let mut axes = vec![panel.first.clone()];
                    if let Some(second) = &panel.second {
                        axes.insert(0, second.clone());
                    }
                    actions.push(UiAction::StartSweep(SweepRequest {
                        axes,
                        t_end_secs: panel.t_end_secs,
                        metric: panel.metric,
                    }));
                }
                if ui.add_enabled(running, egui::Button::new("Cancel")).clicked() {
                    actions.push(UiAction::CancelSweep);
                }
            });
            open_dir_ui(ui, state);
            let panel = &mut state.sweep;
            let Some(job) = panel.job.clone() else {
                return;
            };
            map_ui(ui, state, &job, actions);
        });
}

/// A sweep running elsewhere (a planned Slurm array's directory, a shard's,
/// a merged one): typed, opened and reloaded; the map shows the cells its
/// files hold so far.
fn open_dir_ui(ui: &mut egui::Ui, state: &mut UiState) {
    let source = state.sweep.job.as_ref().and_then(|job| job.source.clone());
    let mut open = None;
    ui.horizontal(|ui| {
        let name = ui.label("sweep dir");
        let field = ui
            .add(egui::TextEdit::singleline(&mut state.sweep.open_dir).desired_width(120.0))
            .labelled_by(name.id)
            .on_hover_text("a planned sweep's directory (sweep --plan slurm), or a shard's");
        let entered = field.lost_focus() && ui.input(|input| input.key_pressed(egui::Key::Enter));
        if ui
            .button("Open sweep")
            .on_hover_text("draw the cells its files hold so far")
            .clicked()
            || entered
        {
            open = Some(std::path::PathBuf::from(state.sweep.open_dir.trim()));
        }
        if let Some(source) = &source
            && ui
                .button("Reload")
                .on_hover_text(format!("read {} again", source.display()))
                .clicked()
        {
            open = Some(source.clone());
        }
    });
    let Some(dir) = open.filter(|dir| !dir.as_os_str().is_empty()) else {
        return;
    };
    match SweepJob::read_dir(&dir) {
        Ok(job) => {
            state.sweep.metric = job.sweep.metric;
            state.sweep.job = Some(job);
            state.sweep.applied = None;
        }
        Err(error) => state.message(
            format!("cannot open the sweep: {error}"),
            crate::ui::Level::Error,
        ),
    }
}

/// The map of the running or finished sweep.
fn map_ui(ui: &mut egui::Ui, state: &mut UiState, job: &SweepJob, actions: &mut Vec<UiAction>) {
    let sweep = &job.sweep;
    let metric = state.sweep.metric;
    if !progress_ui(ui, job) {
        return;
    }
    let total = sweep.cell_count();
    let text_height = ui.text_style_height(&egui::TextStyle::Small);
    let (outer, map) = MapLayout::allocate(ui, sweep, text_height);
    let response = ui.interact(
        map.rect,
        ui.make_persistent_id("sweep map"),
        egui::Sense::click(),
    );
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Grid, true, "sweep map"));
    let painter = ui.painter_at(outer);
    let values: Vec<f64> = job
        .with_view(|v| {
            v.points
                .iter()
                .flatten()
                .filter_map(|p| p.metric(metric))
                .collect()
        })
        .unwrap_or_default();
    let (low, high) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    paint_cells(&painter, job, &map, metric, (low, high));
    if let Some(cell) = state.sweep.applied.filter(|&cell| cell < total) {
        painter.rect_stroke(
            map.cell_rect(sweep, cell).expand(1.0),
            0.0,
            egui::Stroke::new(2.0, egui::Color32::WHITE),
            egui::StrokeKind::Outside,
        );
    }
    axes_ui(ui, &painter, map.rect, &sweep.axes, text_height);
    let range = if values.is_empty() {
        "no cell has a value".to_owned()
    } else {
        format!(
            "{} … {}",
            crate::sweep::picture::label(low),
            crate::sweep::picture::label(high)
        )
    };
    ui.small(format!(
        "{}: {range} (dark red: stopped, grey: no value; white frame: applied)",
        metric.quantity().titled(),
    ));
    let hovered = response.hover_pos().and_then(|pos| map.cell_at(pos));
    let clicked = if response.clicked() {
        response
            .interact_pointer_pos()
            .and_then(|pos| map.cell_at(pos))
    } else {
        None
    };
    if let Some(cell) = hovered {
        response.clone().on_hover_text(cell_text(job, cell));
    }
    if let Some(cell) = clicked {
        if job.source.is_some() {
            load_cell(state, sweep, cell, actions);
        } else {
            apply_cell(state, sweep, cell, actions);
        }
    }
}

impl MapLayout {
    /// Room for the map of `sweep` with its axes inside the panel: tick labels on
    /// the left and below, the names and units beside them, and room for the scroll
    /// bar. Returns the whole rect and the cells' layout (the cells alone take clicks).
    fn allocate(ui: &mut egui::Ui, sweep: &Sweep, text_height: f32) -> (egui::Rect, Self) {
        let columns = sweep.axes.last().map_or(1, |a| a.spec.count);
        let rows = if sweep.axes.len() >= 2 {
            sweep.axes[0].spec.count
        } else {
            1
        };
        let left_margin = 46.0;
        let bottom_margin = 2.0 * text_height + 6.0;
        let scroll_bar = ui.spacing().scroll.bar_width + ui.spacing().scroll.bar_outer_margin + 4.0;
        let outer_width = (ui.available_width() - scroll_bar).max(80.0);
        let width = (outer_width - left_margin).max(40.0);
        let cell_w = width / columns as f32;
        let cell_h = (cell_w).clamp(6.0, 24.0);
        let (outer, _) = ui.allocate_exact_size(
            egui::vec2(outer_width, cell_h * rows as f32 + bottom_margin),
            egui::Sense::hover(),
        );
        let map = Self {
            rect: egui::Rect::from_min_size(
                outer.min + egui::vec2(left_margin, 0.0),
                egui::vec2(width, cell_h * rows as f32),
            ),
            cell: egui::vec2(cell_w, cell_h),
            rows,
            columns,
        };
        (outer, map)
    }
}

/// The sweep's progress: cells done and their rate, a bar while it runs,
/// its error. `false` before the job has a view.
fn progress_ui(ui: &mut egui::Ui, job: &SweepJob) -> bool {
    let Some((done, wall, finished, cancelled, error)) =
        job.with_view(|v| (v.done, v.wall, v.finished, v.cancelled, v.error.clone()))
    else {
        return false;
    };
    let total = job.sweep.cell_count();
    let pace = crate::sweep::pace_text(done as f64 / wall.as_secs_f64().max(1e-9));
    let status = if let Some(source) = &job.source {
        format!(
            "{done} of {total} cells done in {} (Reload for more)",
            source.display()
        )
    } else if cancelled {
        format!("cancelled: {done} of {total} cells")
    } else if finished {
        format!("{total} cells in {:.1} s ({pace})", wall.as_secs_f64())
    } else {
        format!("{done} of {total} cells ({pace})")
    };
    ui.label(status);
    if !finished {
        ui.add(egui::ProgressBar::new(done as f32 / total.max(1) as f32).desired_height(6.0));
    }
    if let Some(error) = error {
        ui.colored_label(egui::Color32::from_rgb(255, 110, 110), error);
    }
    true
}

/// Where the map's cells are: the last axis along x, the first (of two) up y.
struct MapLayout {
    rect: egui::Rect,
    cell: egui::Vec2,
    rows: usize,
    columns: usize,
}

impl MapLayout {
    /// The cell under `pos`, if any.
    fn cell_at(&self, pos: egui::Pos2) -> Option<usize> {
        if !self.rect.contains(pos) {
            return None;
        }
        let column = (((pos.x - self.rect.left()) / self.cell.x) as usize).min(self.columns - 1);
        let row_from_top = (((pos.y - self.rect.top()) / self.cell.y) as usize).min(self.rows - 1);
        let row = self.rows - 1 - row_from_top;
        Some(row * self.columns + column)
    }

    /// The rectangle of `cell` (a pixel of gap to its neighbours).
    fn cell_rect(&self, sweep: &Sweep, cell: usize) -> egui::Rect {
        let indices = sweep.indices(cell);
        let column = *indices.last().unwrap_or(&0);
        let row = if sweep.axes.len() >= 2 { indices[0] } else { 0 };
        let min = egui::pos2(
            self.rect.left() + column as f32 * self.cell.x,
            self.rect.top() + (self.rows - 1 - row) as f32 * self.cell.y,
        );
        egui::Rect::from_min_size(min, egui::vec2(self.cell.x - 1.0, self.cell.y - 1.0))
    }
}

/// Every cell in the metric's colour (viridis over `low..high`), dark red
/// for a stopped run, grey without a value, dark before it ran.
fn paint_cells(
    painter: &egui::Painter,
    job: &SweepJob,
    map: &MapLayout,
    metric: Metric,
    (low, high): (f64, f64),
) {
    let span = if high > low { high - low } else { 1.0 };
    job.with_view(|view| {
        for cell in 0..job.sweep.cell_count() {
            let color = match view.points.get(cell).copied().flatten() {
                None => egui::Color32::from_gray(35),
                Some(point) => match point.metric(metric) {
                    Some(value) => {
                        let [r, g, b] = viridis_srgb(((value - low) / span) as f32)
                            .map(|c| (c.clamp(0.0, 1.0) * 255.0) as u8);
                        egui::Color32::from_rgb(r, g, b)
                    }
                    None if point.outcome == Ending::Error => egui::Color32::from_rgb(150, 50, 50),
                    None => egui::Color32::from_gray(80),
                },
            };
            painter.rect_filled(map.cell_rect(&job.sweep, cell), 0.0, color);
        }
    });
}

/// A cell's summary for its tooltip.
fn cell_text(job: &SweepJob, cell: usize) -> String {
    let sweep = &job.sweep;
    // "key = value, …" of the cell's axes.
    let values_line = |values: &[f64]| -> String {
        let values: Vec<String> = sweep
            .axes
            .iter()
            .zip(values)
            .map(|(axis, v)| format!("{} = {}", axis.spec.key, crate::sweep::picture::label(*v)))
            .collect();
        values.join(", ")
    };
    job.with_view(|view| match view.rows.get(cell).and_then(Option::as_ref) {
        Some(row) => {
            let s = &row.summary;
            format!(
                "{}\n{}; converged at {}; min clearances: obstacle {}, boid {}; leader {:.3} from its target; {} steps\nclick: apply these values",
                values_line(&row.values),
                row.outcome.name(),
                s.converged_at.map_or("—".to_owned(), |t| format!("{t:.1} s")),
                s.min_obstacle_clearance.map_or("—".to_owned(), |c| format!("{c:.3}")),
                s.min_boid_clearance.map_or("—".to_owned(), |c| format!("{c:.3}")),
                s.final_leader_distance,
                s.steps.accepted
            )
        }
        None => match view.points.get(cell).and_then(Option::as_ref) {
            // Read from a directory: the row's numbers, not its whole summary.
            Some(point) => {
                let metrics: Vec<String> = Metric::ALL
                    .iter()
                    .filter_map(|&metric| {
                        point
                            .metric(metric)
                            .map(|value| format!("{} {}", metric.name(), crate::sweep::picture::label(value)))
                    })
                    .collect();
                format!(
                    "{}\n{}; {}\nclick: load this cell's scenario",
                    values_line(&sweep.values(cell)),
                    point.outcome.name(),
                    metrics.join(", ")
                )
            }
            None => "not run yet".to_owned(),
        },
    })
    .unwrap_or_default()
}

/// Applies a cell as the sweep ran it: back to the start (a reset), then the
/// cell's values (the sweep's scenario with the cell's axes) as one edit, so
/// what follows is that cell's run; says so.
fn apply_cell(state: &mut UiState, sweep: &Sweep, cell: usize, actions: &mut Vec<UiAction>) {
    let params = sweep.cell_scenario(cell).params;
    let applied: Vec<String> = sweep
        .axes
        .iter()
        .zip(sweep.values(cell))
        .map(|(axis, value)| format!("{} = {}", axis_title(axis), format_exact(value)))
        .collect();
    state.sweep.applied = Some(cell);
    state.message(
        format!(
            "applied the sweep's cell from t = 0 (its run, as the sweep ran it): {}",
            applied.join(", ")
        ),
        crate::ui::Level::Info,
    );
    actions.push(UiAction::Sim(SimCommand::Reset));
    actions.push(UiAction::Sim(SimCommand::SetParams(Box::new(params))));
}

/// Loads a cell of a sweep read from a directory as its own scenario (that
/// sweep's scenario with the cell's values: the run it was), which may not be
/// the window's scenario.
fn load_cell(state: &mut UiState, sweep: &Sweep, cell: usize, actions: &mut Vec<UiAction>) {
    state.sweep.applied = Some(cell);
    state.message(
        format!(
            "loaded cell {cell} of the sweep of `{}` (its run from t = 0)",
            sweep.scenario.scenario.scene.name
        ),
        crate::ui::Level::Info,
    );
    actions.push(UiAction::Sim(SimCommand::Load(Box::new(
        sweep.cell_scenario(cell),
    ))));
}

/// An axis's name with its unit: "gains.alpha (α)", "obstacles.1.x (length)".
pub fn axis_title(axis: &crate::sweep::axis::Axis) -> String {
    let key = &axis.spec.key;
    match crate::sim::params::spec::find(key) {
        Some(spec) if spec.unit.is_empty() => format!("{key} ({})", spec.label),
        Some(spec) => format!("{key} ({}, {})", spec.label, spec.unit),
        None if key.starts_with("obstacles.") => format!("{key} (length)"),
        None => key.clone(),
    }
}

/// The map's axes: ticks at the first, middle and last values of each, the
/// x axis (the last) below with its name, the y axis (the first of two) on
/// the left with its name above its ticks.
fn axes_ui(
    ui: &egui::Ui,
    painter: &egui::Painter,
    rect: egui::Rect,
    axes: &[crate::sweep::axis::Axis],
    text_height: f32,
) {
    let font = egui::TextStyle::Small.resolve(ui.style());
    let color = ui.visuals().text_color();
    let stroke = egui::Stroke::new(1.0, color);
    let ticks = |count: usize| -> Vec<usize> {
        let mut ticks = vec![0, count / 2, count.saturating_sub(1)];
        ticks.dedup();
        ticks
    };
    if let Some(x_axis) = axes.last() {
        let cell = rect.width() / x_axis.spec.count.max(1) as f32;
        for k in ticks(x_axis.spec.count) {
            let x = rect.left() + (k as f32 + 0.5) * cell;
            painter.line_segment(
                [
                    egui::pos2(x, rect.bottom()),
                    egui::pos2(x, rect.bottom() + 3.0),
                ],
                stroke,
            );
            let galley = painter.layout_no_wrap(
                crate::sweep::picture::label(x_axis.value(k)),
                font.clone(),
                color,
            );
            let bounds = painter.clip_rect();
            let left = crate::ui::label_left(x, galley.size().x, (bounds.left(), bounds.right()));
            painter.galley(egui::pos2(left, rect.bottom() + 3.0), galley, color);
        }
        painter.text(
            egui::pos2(rect.center().x, rect.bottom() + 4.0 + text_height),
            egui::Align2::CENTER_TOP,
            format!("x: {}", axis_title(x_axis)),
            font.clone(),
            color,
        );
    }
    if axes.len() >= 2 {
        let y_axis = &axes[0];
        let cell = rect.height() / y_axis.spec.count.max(1) as f32;
        for k in ticks(y_axis.spec.count) {
            // Row k from the bottom.
            let y = rect.bottom() - (k as f32 + 0.5) * cell;
            painter.line_segment(
                [egui::pos2(rect.left() - 3.0, y), egui::pos2(rect.left(), y)],
                stroke,
            );
            painter.text(
                egui::pos2(rect.left() - 4.0, y),
                egui::Align2::RIGHT_CENTER,
                crate::sweep::picture::label(y_axis.value(k)),
                font.clone(),
                color,
            );
        }
        painter.text(
            egui::pos2(rect.left() - 44.0, rect.bottom() + 4.0 + text_height),
            egui::Align2::LEFT_TOP,
            format!("y: {}", y_axis.spec.key),
            font,
            color,
        );
    }
}
