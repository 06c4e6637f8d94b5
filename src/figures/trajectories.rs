//! The analogue of the paper's Figs. 4 and 6: the flock in panels at chosen
//! times, with the paths so far, the robots to scale, the obstacles with
//! their rings and the targets, in the paper style.
//!
//! How it works: every panel is a plotters chart over the same world
//! rectangle ([`Bounds`], the union of everything any panel shows), with
//! equal scales on x and y (the figure's height follows from its width and
//! the rectangle's aspect). Shapes are polygons in world coordinates, so the
//! robots (l_1 × l_2 bodies, four wheels, the front pair steered) and the
//! rings keep their true sizes in both back ends.

use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::figures::draw::{self, Figure};
use crate::figures::record::SampledRun;
use crate::scene::steering_angle;

/// A world rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// x from, to.
    pub x: [f64; 2],
    /// y from, to.
    pub y: [f64; 2],
}

impl Bounds {
    fn empty() -> Self {
        Self {
            x: [f64::INFINITY, f64::NEG_INFINITY],
            y: [f64::INFINITY, f64::NEG_INFINITY],
        }
    }

    fn include(&mut self, x: f64, y: f64, reach: f64) {
        if x.is_finite() && y.is_finite() && reach.is_finite() {
            self.x = [self.x[0].min(x - reach), self.x[1].max(x + reach)];
            self.y = [self.y[0].min(y - reach), self.y[1].max(y + reach)];
        }
    }

    /// Everything the recordings show: every position, obstacle ring, wall
    /// ring and target, with a margin.
    pub fn of(recordings: &[&SampledRun]) -> Self {
        let mut bounds = Self::empty();
        for recording in recordings {
            let body = recording.l1.hypot(recording.l2);
            let ring = recording.protective_radius;
            for sample in &recording.samples {
                for boid in &sample.boids {
                    bounds.include(boid.x, boid.y, body);
                }
                for obstacle in &sample.obstacles {
                    bounds.include(obstacle[0], obstacle[1], obstacle[2] + ring);
                }
                for wall in &sample.walls {
                    bounds.include(wall[0], wall[1], wall[4] + ring);
                    bounds.include(wall[2], wall[3], wall[4] + ring);
                }
            }
        }
        if bounds.x[0] >= bounds.x[1] || bounds.x[0].is_nan() {
            bounds.x = [-1.0, 1.0];
        }
        if bounds.y[0] >= bounds.y[1] || bounds.y[0].is_nan() {
            bounds.y = [-1.0, 1.0];
        }
        // Targets near the flock's ground are shown; one far away (a leader
        // sent to x = 1e6) would shrink the flock to a dot.
        let span = (bounds.x[1] - bounds.x[0]).max(bounds.y[1] - bounds.y[0]);
        let near = bounds;
        for recording in recordings {
            for sample in &recording.samples {
                for target in &sample.targets {
                    let (x, y) = (target[0], target[1]);
                    if x > near.x[0] - span
                        && x < near.x[1] + span
                        && y > near.y[0] - span
                        && y < near.y[1] + span
                    {
                        bounds.include(x, y, target[2]);
                    }
                }
            }
        }
        // Panels between a third and one and a half times as high as wide.
        let (width, height) = (bounds.x[1] - bounds.x[0], bounds.y[1] - bounds.y[0]);
        let grow = |range: [f64; 2], to: f64| {
            let middle = 0.5 * (range[0] + range[1]);
            [middle - 0.5 * to, middle + 0.5 * to]
        };
        if height < width / 3.0 {
            bounds.y = grow(bounds.y, width / 3.0);
        } else if height > 1.5 * width {
            bounds.x = grow(bounds.x, height / 1.5);
        }
        let margin = 0.04 * (bounds.x[1] - bounds.x[0]).max(bounds.y[1] - bounds.y[0]) + 0.5;
        Self {
            x: [bounds.x[0] - margin, bounds.x[1] + margin],
            y: [bounds.y[0] - margin, bounds.y[1] + margin],
        }
    }

    fn aspect(&self) -> f64 {
        (self.y[1] - self.y[0]) / (self.x[1] - self.x[0])
    }
}

/// One panel: a recording at one of its samples.
#[derive(Clone, Debug)]
pub struct Panel<'a> {
    /// The run.
    pub recording: &'a SampledRun,
    /// Which sample (index into its samples).
    pub sample: usize,
    /// The line under the panel, e.g. "(c) t = 12.3 s · split".
    pub caption: String,
}

/// Panels in a grid, with a title (and a note, e.g. why a run stopped).
#[derive(Clone, Debug)]
pub struct Trajectories<'a> {
    /// Above the panels.
    pub title: String,
    /// Under the title, if any.
    pub note: Option<String>,
    /// The note is a warning (a stop: drawn in red).
    pub warning: bool,
    /// The panels, row by row.
    pub panels: Vec<Panel<'a>>,
    /// Panels per row.
    pub columns: usize,
    /// Figure width in pixels.
    pub width: u32,
    /// The world rectangle every panel shows.
    pub bounds: Bounds,
}

/// Layout at scale 1 (pixels).
const CAPTION_PX: f64 = 26.0;
const MARGIN_PX: f64 = 8.0;
const Y_LABELS_PX: f64 = 46.0;
const X_LABELS_PX: f64 = 36.0;

impl Trajectories<'_> {
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1)).max(1)
    }

    fn cell_width(&self) -> f64 {
        (f64::from(self.width) / self.columns.max(1) as f64).floor()
    }

    fn detail(&self) -> f64 {
        draw::detail_scale(self.width)
    }

    fn cell_height(&self) -> f64 {
        let d = self.detail();
        let plot_width = self.cell_width() - d * (2.0 * MARGIN_PX + Y_LABELS_PX);
        (plot_width * self.bounds.aspect()).ceil()
            + d * (X_LABELS_PX + CAPTION_PX + 2.0 * MARGIN_PX)
    }

    fn header_height(&self) -> f64 {
        draw::header_height(self.note.is_some(), self.detail())
    }
}

impl Figure for Trajectories<'_> {
    fn size(&self) -> (u32, u32) {
        let height = self.header_height() + self.rows() as f64 * self.cell_height();
        (self.width, height.ceil() as u32)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: f64,
    ) -> Result<(), String> {
        let px = |value: f64| (value * scale).round() as i32;
        let (width, _) = area.dim_in_pixel();
        let detail = scale * self.detail();
        let body = draw::header(
            area,
            &self.title,
            self.note.as_deref(),
            self.warning,
            detail,
        )?;
        let (cell_width, cell_height) = (px(self.cell_width()), px(self.cell_height()));
        for (index, panel) in self.panels.iter().enumerate() {
            let (row, column) = (index / self.columns.max(1), index % self.columns.max(1));
            let (left, top) = (column as i32 * cell_width, row as i32 * cell_height);
            if left >= width as i32 {
                continue;
            }
            let cell = body.clone().shrink((left, top), (cell_width, cell_height));
            draw_panel(&cell, panel, &self.bounds, detail)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    panel: &Panel<'_>,
    bounds: &Bounds,
    scale: f64,
) -> Result<(), String> {
    let px = |value: f64| (value * scale).round() as i32;
    let (_, cell_height) = cell.dim_in_pixel();
    let (plot, caption) = cell.split_vertically(cell_height as i32 - px(CAPTION_PX));
    let ink = draw::ink();
    let mut chart = ChartBuilder::on(&plot)
        .margin(px(MARGIN_PX))
        .x_label_area_size(px(X_LABELS_PX))
        .y_label_area_size(px(Y_LABELS_PX))
        .build_cartesian_2d(bounds.x[0]..bounds.x[1], bounds.y[0]..bounds.y[1])
        .map_err(draw::error_text)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|v| crate::numbers::format_tick(*v))
        .y_label_formatter(&|v| crate::numbers::format_tick(*v))
        .x_desc("x")
        .y_desc("y")
        .x_labels(7)
        .y_labels(5)
        .label_style(draw::text_style(12.0, scale, ink))
        .axis_desc_style(draw::text_style(13.0, scale, ink))
        .axis_style(ShapeStyle::from(ink).stroke_width(px(1.0).max(1) as u32))
        .draw()
        .map_err(draw::error_text)?;
    let recording = panel.recording;
    let Some(sample) = recording.samples.get(panel.sample) else {
        return Ok(());
    };
    let pen = Pen { scale };
    draw_routes(
        &mut chart,
        &recording.summary.routes,
        recording.protective_radius,
        pen,
    )?;
    draw_obstacles(&mut chart, sample, recording.protective_radius, pen)?;
    draw_targets(&mut chart, sample, bounds, recording.l1, pen)?;
    let shown = recording.samples.get(..=panel.sample).unwrap_or(&[]);
    draw_paths(&mut chart, sample, shown, bounds, pen)?;
    draw_robots(&mut chart, sample, [recording.l1, recording.l2], pen)?;
    let (caption_width, _) = caption.dim_in_pixel();
    caption
        .draw(&Text::new(
            panel.caption.clone(),
            (caption_width as i32 / 2, px(4.0)),
            draw::text_style(14.0, scale, ink).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            )),
        ))
        .map_err(draw::error_text)?;
    Ok(())
}

/// A panel's chart: world coordinates on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Lines sized for the figure's scale.
#[derive(Clone, Copy)]
struct Pen {
    scale: f64,
}

impl Pen {
    /// A line `width` pixels (at scale 1) wide, at least one pixel.
    fn thin(self, color: RGBColor, width: f64) -> ShapeStyle {
        ShapeStyle::from(color).stroke_width(((width * self.scale).round() as u32).max(1))
    }
}

/// Each flock's route, dotted from its leader's start to its target, and the
/// obstacles' line across it (from a ring's width right of the rightmost disk
/// centre to as far left of the leftmost): what the passage moments are
/// measured by (`sim::metrics`).
fn draw_routes<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    routes: &[Option<crate::simulate::RouteSummary>],
    ring: f64,
    pen: Pen,
) -> Result<(), String> {
    let grey = RGBColor(150, 150, 158);
    for route in routes.iter().flatten() {
        let line = crate::sim::metrics::Route {
            origin: route.origin,
            along: route.along,
            length: route.length,
        };
        // Dots a unit apart along the route.
        let dots = (0..=route.length.floor() as usize).map(|k| {
            let [x, y] = line.point(k as f64, 0.0);
            Circle::new((x, y), (1.2 * pen.scale).max(1.0) as u32, grey.filled())
        });
        chart.draw_series(dots).map_err(draw::error_text)?;
        if let Some(gate) = route.gate {
            let reach = 3.0 * ring;
            let [a, b] = [
                line.point(gate.line, gate.right - reach),
                line.point(gate.line, gate.left + reach),
            ];
            chart
                .draw_series([PathElement::new(
                    vec![(a[0], a[1]), (b[0], b[1])],
                    pen.thin(grey, 1.0),
                )])
                .map_err(draw::error_text)?;
        }
    }
    Ok(())
}

/// Obstacles: the disk, its edge, and the avoidance ring ro + r_v; walls likewise.
fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    sample: &crate::figures::record::Sample,
    ring: f64,
    pen: Pen,
) -> Result<(), String> {
    let ink = draw::ink();
    let fill = draw::rgb(draw::palette().obstacle_fill);
    let grey = RGBColor(120, 120, 128);
    for obstacle in &sample.obstacles {
        let center = [obstacle[0], obstacle[1]];
        chart
            .draw_series([Polygon::new(
                draw::circle_points(center, obstacle[2], 96),
                fill.filled(),
            )])
            .map_err(draw::error_text)?;
        chart
            .draw_series([
                PathElement::new(
                    draw::circle_points(center, obstacle[2], 96),
                    pen.thin(ink, 1.2),
                ),
                PathElement::new(
                    draw::circle_points(center, obstacle[2] + ring, 96),
                    pen.thin(grey, 0.8),
                ),
            ])
            .map_err(draw::error_text)?;
    }
    for wall in &sample.walls {
        chart
            .draw_series([Polygon::new(draw::wall_points(*wall), fill.filled())])
            .map_err(draw::error_text)?;
        let mut ringed = *wall;
        ringed[4] += ring;
        chart
            .draw_series([
                PathElement::new(draw::wall_points(*wall), pen.thin(ink, 1.2)),
                PathElement::new(draw::wall_points(ringed), pen.thin(grey, 0.8)),
            ])
            .map_err(draw::error_text)?;
    }
    Ok(())
}

/// Targets: the arrival circle and a cross at its centre (one off the panel is left out:
/// plotters would pin its lines to the panel's edge).
fn draw_targets<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    sample: &crate::figures::record::Sample,
    bounds: &Bounds,
    l1: f64,
    pen: Pen,
) -> Result<(), String> {
    let ink = draw::ink();
    for target in &sample.targets {
        let (x, y, r) = (target[0], target[1], target[2]);
        if !(bounds.x[0]..=bounds.x[1]).contains(&x) || !(bounds.y[0]..=bounds.y[1]).contains(&y) {
            continue;
        }
        let arm = 0.5 * r.max(l1);
        chart
            .draw_series([
                PathElement::new(draw::circle_points([x, y], r, 64), pen.thin(ink, 1.0)),
                PathElement::new(vec![(x - arm, y), (x + arm, y)], pen.thin(ink, 1.0)),
                PathElement::new(vec![(x, y - arm), (x, y + arm)], pen.thin(ink, 1.0)),
            ])
            .map_err(draw::error_text)?;
    }
    Ok(())
}

/// The paths so far (`shown`), one colour per boid (the leader's orange goes
/// with the lead). A point closer than a fifth of a pixel to the last one
/// drawn changes nothing on the page (and made the SVG 1 MB).
fn draw_paths<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    sample: &crate::figures::record::Sample,
    shown: &[crate::figures::record::Sample],
    bounds: &Bounds,
    pen: Pen,
) -> Result<(), String> {
    let palette = draw::palette();
    let (plot_width, _) = chart.plotting_area().dim_in_pixel();
    let skip = 0.2 * (bounds.x[1] - bounds.x[0]) / f64::from(plot_width.max(1));
    for boid in 0..sample.boids.len() {
        let color = draw::rgb(palette.boid_led_by(boid, sample.leader));
        let mut points: Vec<(f64, f64)> = Vec::with_capacity(shown.len());
        for position in shown
            .iter()
            .filter_map(|s| s.boids.get(boid).map(|b| (b.x, b.y)))
        {
            match points.last() {
                Some(last) if (position.0 - last.0).hypot(position.1 - last.1) < skip => {}
                _ => points.push(position),
            }
        }
        if let (Some(last), Some(state)) = (points.last(), sample.boids.get(boid))
            && *last != (state.x, state.y)
        {
            points.push((state.x, state.y));
        }
        chart
            .draw_series(LineSeries::new(points, pen.thin(color, 1.1)))
            .map_err(draw::error_text)?;
    }
    Ok(())
}

/// The robots to scale (an l_1 × l_2 body, four wheels, the front pair
/// steered), the leader last (on top).
fn draw_robots<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    sample: &crate::figures::record::Sample,
    [l1, l2]: [f64; 2],
    pen: Pen,
) -> Result<(), String> {
    let ink = draw::ink();
    let palette = draw::palette();
    let mut order: Vec<usize> = (0..sample.boids.len())
        .filter(|&i| i != sample.leader)
        .collect();
    order.push(sample.leader);
    let wheels = draw::rgb(palette.wheels);
    for boid in order {
        let Some(state) = sample.boids.get(boid) else {
            continue;
        };
        let color = draw::rgb(palette.boid_led_by(boid, sample.leader));
        let center = [state.x, state.y];
        let (sin, cos) = state.theta.sin_cos();
        let at = |along: f64, across: f64| {
            [
                center[0] + along * cos - across * sin,
                center[1] + along * sin + across * cos,
            ]
        };
        let steer = f64::from(steering_angle(state.v, state.omega, l1));
        let wheel = [l1 / 6.0, l1 / 18.0];
        let body = draw::rect_points(center, [0.5 * l1, 0.5 * l2], state.theta);
        let outline = if boid == sample.leader {
            pen.thin(RGBColor(0, 0, 0), 1.4)
        } else {
            pen.thin(ink, 0.8)
        };
        let wheel_at = |along: f64, across: f64, turn: f64| {
            Polygon::new(
                draw::rect_points(at(along, across), wheel, state.theta + turn),
                wheels.filled(),
            )
        };
        chart
            .draw_series([
                wheel_at(-0.5 * l1, 0.5 * l2, 0.0),
                wheel_at(-0.5 * l1, -0.5 * l2, 0.0),
                wheel_at(0.5 * l1, 0.5 * l2, steer),
                wheel_at(0.5 * l1, -0.5 * l2, steer),
                Polygon::new(body.clone(), color.filled()),
            ])
            .map_err(draw::error_text)?;
        chart
            .draw_series([PathElement::new(body, outline)])
            .map_err(draw::error_text)?;
    }
    Ok(())
}
