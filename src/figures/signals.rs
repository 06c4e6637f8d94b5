//! The analogue of the paper's Figs. 5 and 7: θ, σ, η, v, ω over time, with
//! L on a log axis, the formation error and the smallest clearances.
//!
//! How it works: six plotters charts in a 3 × 2 grid, each a few labelled
//! lines over the recording's samples (every sample, no smoothing), with
//! dotted vertical lines at the run's moments (formed, split, passed,
//! rejoined, arrived) and at a stop. Non-finite values (a clearance with no
//! obstacle, L ≤ 0 on the log axis) are left out, never drawn.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::figures::draw::{self, Figure};
use crate::figures::record::{BoidSample, ParkingComparison, Sample, SampledRun};

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Line {
    /// Its key.
    pub name: String,
    /// (t, value), finite.
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed, in the colour of the chart's line `colour` (a comparison
    /// run's line beside the line it compares with); `None`: solid, coloured by
    /// its place in the chart.
    pub dashed: Option<usize>,
    /// The boid whose heading this is (chart (a)), for a comparison to follow.
    pub boid: Option<usize>,
}

/// One chart.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Above it, e.g. "(a) heading".
    pub title: String,
    /// The y axis' label with its unit.
    pub y_desc: String,
    /// A log y axis.
    pub log: bool,
    /// Its lines (at most three solid ones, and the dashed lines beside them).
    pub lines: Vec<Line>,
}

/// The six charts of a run, with the moments marked.
#[derive(Clone, Debug)]
pub struct Signals {
    /// Above the charts.
    pub title: String,
    /// Under the title, in red (a stop), if any.
    pub note: Option<String>,
    /// The charts, row by row, three a row.
    pub charts: Vec<Chart>,
    /// (time, name) of the dotted vertical lines.
    pub marks: Vec<(f64, String)>,
    /// The time axis' end (s).
    pub t_end_secs: f64,
    /// Figure width in pixels.
    pub width: u32,
}

/// The moments the signals mark: formed, split, passed, rejoined, arrived (and
/// where a stopped run ended), one label per time.
fn marks_of(recording: &SampledRun) -> Vec<(f64, String)> {
    let moments = recording.moments();
    let mut marks: Vec<(f64, String)> = [
        (moments.formed_at, "formed"),
        (moments.split_at, "split"),
        (moments.passed_at, "passed"),
        (moments.rejoined_at, "rejoined"),
        (moments.arrived_at, "arrived"),
    ]
    .into_iter()
    .filter_map(|(t, name)| Some((t?, name.to_owned())))
    .collect();
    if recording.stop().is_some() {
        marks.push((recording.end_secs(), "stopped".to_owned()));
    }
    // One line per time: the arrowhead first forms when it rejoins.
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    marks.dedup_by(|later, earlier| {
        let same = (later.0 - earlier.0).abs() < 1e-9;
        if same {
            earlier.1 = format!("{}, {}", earlier.1, later.1);
        }
        same
    });
    marks
}

/// The six charts: headings, the leader's controls, L, the follower's velocities and
/// controls, and the formation error with the clearances.
fn charts_of(recording: &SampledRun, leader: usize, follower: usize) -> Vec<Chart> {
    let series = |boid: usize, value: fn(&BoidSample) -> f64| {
        over_time(recording, |sample| sample.boids.get(boid).map(value))
    };
    let flock = |value: fn(&Sample) -> f64| over_time(recording, |sample| Some(value(sample)));
    let lead = format!("boid {} (leader)", leader + 1);
    let follow = if follower == leader {
        lead.clone()
    } else {
        format!("boid {}", follower + 1)
    };
    let line = |name: &str, points| Line {
        name: name.to_owned(),
        points,
        dashed: None,
        boid: None,
    };
    let heading = |name: &str, boid: usize| Line {
        boid: Some(boid),
        ..line(name, series(boid, |b| b.theta))
    };
    vec![
        Chart {
            title: "(a) headings".to_owned(),
            y_desc: "θ (rad)".to_owned(),
            log: false,
            // The leader's final orientation beside the headings: where the
            // flock does not arrive driving that way, it is not reached (see the
            // README's final-orientation finding).
            lines: if follower == leader {
                vec![
                    heading(&lead, leader),
                    line("leader's t_13", series(leader, |b| b.target_theta)),
                ]
            } else {
                vec![
                    heading(&lead, leader),
                    heading(&follow, follower),
                    line("leader's t_13", series(leader, |b| b.target_theta)),
                ]
            },
        },
        Chart {
            title: format!("(b) boid {} (leader): controls", leader + 1),
            y_desc: "σ (length/s²), η (rad/s²)".to_owned(),
            log: false,
            lines: vec![
                line("σ = dv/dt", series(leader, |b| b.sigma)),
                line("η = dω/dt", series(leader, |b| b.eta)),
            ],
        },
        Chart {
            title: "(c) Lyapunov function".to_owned(),
            y_desc: "L (log)".to_owned(),
            log: true,
            lines: vec![line(
                "L",
                flock(|s| s.lyapunov)
                    .into_iter()
                    .filter(|p| p.1 > 0.0)
                    .collect(),
            )],
        },
        Chart {
            title: format!("(d) {follow}: velocities"),
            y_desc: "v (length/s), ω (rad/s)".to_owned(),
            log: false,
            lines: vec![
                line("v", series(follower, |b| b.v)),
                line("ω", series(follower, |b| b.omega)),
            ],
        },
        Chart {
            title: format!("(e) {follow}: controls"),
            y_desc: "σ (length/s²), η (rad/s²)".to_owned(),
            log: false,
            lines: vec![
                line("σ = dv/dt", series(follower, |b| b.sigma)),
                line("η = dω/dt", series(follower, |b| b.eta)),
            ],
        },
        Chart {
            title: "(f) formation error and clearances".to_owned(),
            y_desc: "length".to_owned(),
            log: false,
            lines: vec![
                line("formation error", flock(|s| s.formation_error)),
                line("obstacle clearance", flock(|s| s.obstacle_clearance)),
                line("boid clearance", flock(|s| s.boid_clearance)),
            ],
        },
    ]
}

const COLUMNS: usize = 3;
/// A chart's height over its width.
const CHART_ASPECT: f64 = 0.62;

impl Signals {
    /// The figure for `recording`, with `follower` (0-based) as the follower
    /// shown beside the leader.
    pub fn of(recording: &SampledRun, follower: usize, width: u32, note: Option<String>) -> Self {
        let leader = recording.samples.first().map_or(0, |sample| sample.leader);
        let charts = charts_of(recording, leader, follower);
        let marks = marks_of(recording);
        Self {
            title: format!(
                "{}: signals over time ({} attraction)",
                recording.name, recording.summary.attraction
            ),
            note,
            charts,
            marks,
            t_end_secs: recording.end_secs().max(1e-9),
            width,
        }
    }

    /// Draws the headings of `comparison`'s run (the other parking mode)
    /// dashed beside this run's in chart (a), and names both modes in its
    /// title; where the scenario refuses the other mode, the title says so.
    pub fn compare_parking(&mut self, comparison: &ParkingComparison) {
        let Some(chart) = self.charts.first_mut() else {
            return;
        };
        let (own, other) = (comparison.own.name(), comparison.other.name());
        match &comparison.run {
            Ok(run) => {
                chart.title = format!("(a) headings: {own} parking, {other} dashed");
                let dashed: Vec<Line> = chart
                    .lines
                    .iter()
                    .enumerate()
                    .filter_map(|(k, line)| {
                        let boid = line.boid?;
                        Some(Line {
                            name: format!("boid {}, {other}", boid + 1),
                            points: over_time(run, |sample| {
                                sample.boids.get(boid).map(|b| b.theta)
                            }),
                            dashed: Some(k),
                            boid: None,
                        })
                    })
                    .collect();
                chart.lines.extend(dashed);
            }
            Err(_) => chart.title = format!("(a) headings ({other} parking refused here)"),
        }
    }

    fn chart_size(&self) -> (f64, f64) {
        let width = (f64::from(self.width) / COLUMNS as f64).floor();
        (width, (width * CHART_ASPECT).round())
    }

    fn header_height(&self) -> f64 {
        draw::header_height(self.note.is_some(), draw::detail_scale(self.width))
    }
}

impl Figure for Signals {
    fn size(&self) -> (u32, u32) {
        let rows = self.charts.len().div_ceil(COLUMNS).max(1);
        let (_, chart_height) = self.chart_size();
        (
            self.width,
            (self.header_height() + rows as f64 * chart_height).ceil() as u32,
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: f64,
    ) -> Result<(), String> {
        let px = |value: f64| (value * scale).round() as i32;
        let detail = scale * draw::detail_scale(self.width);
        let body = draw::header(area, &self.title, self.note.as_deref(), true, detail)?;
        let (chart_width, chart_height) = self.chart_size();
        for (index, chart) in self.charts.iter().enumerate() {
            let (row, column) = (index / COLUMNS, index % COLUMNS);
            let cell = body.clone().shrink(
                (
                    px(column as f64 * chart_width),
                    px(row as f64 * chart_height),
                ),
                (px(chart_width), px(chart_height)),
            );
            draw_chart(&cell, chart, self, index == 0, detail)?;
        }
        Ok(())
    }
}

/// (t, value) at every sample where `value` is there and finite.
fn over_time(recording: &SampledRun, value: impl Fn(&Sample) -> Option<f64>) -> Vec<(f64, f64)> {
    recording
        .samples
        .iter()
        .filter_map(|sample| {
            let y = value(sample)?;
            y.is_finite().then_some((sample.t, y))
        })
        .collect()
}

/// The y range of `lines`, padded (a flat line gets ±1 around it).
fn y_range(lines: &[Line], log: bool) -> (f64, f64) {
    let values = lines
        .iter()
        .flat_map(|line| line.points.iter().map(|p| p.1));
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    if !(low.is_finite() && high.is_finite()) {
        return if log { (1e-3, 1.0) } else { (-1.0, 1.0) };
    }
    // Room above the data for the key (top right).
    if log {
        let (low, high) = (low.log10().floor(), high.log10().ceil());
        let high = if high <= low { low + 1.0 } else { high };
        let high = high + (0.3 * (high - low)).ceil();
        (10_f64.powf(low), 10_f64.powf(high))
    } else if high - low < 1e-12 * low.abs().max(1.0) {
        (low - 1.0, high + 1.0)
    } else {
        let pad = 0.06 * (high - low);
        (low - pad, high + 0.3 * (high - low))
    }
}

/// The points of a line as drawn: in each pixel column (`column_secs` wide)
/// its first, lowest, highest and last point, in time order. The drawn line
/// covers the same pixels as every sample would (6001 a run), with a few
/// points a column (and an SVG a tenth the size).
pub fn per_column(points: &[(f64, f64)], column_secs: f64) -> Vec<(f64, f64)> {
    if !(column_secs.is_finite() && column_secs > 0.0) {
        return points.to_vec();
    }
    let mut out = Vec::new();
    let mut start = 0;
    while let Some(first) = points.get(start) {
        let column = (first.0 / column_secs).floor();
        let end = start
            + points
                .get(start..)
                .unwrap_or(&[])
                .iter()
                .take_while(|p| (p.0 / column_secs).floor() == column)
                .count()
                .max(1);
        let group = points.get(start..end).unwrap_or(&[]);
        let by_value = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
        let mut kept: Vec<(usize, (f64, f64))> = Vec::with_capacity(4);
        let indexed = group.iter().enumerate();
        if let Some((k, p)) = indexed.clone().min_by(|a, b| by_value(&a.1, &b.1)) {
            kept.push((k, *p));
        }
        if let Some((k, p)) = indexed.max_by(|a, b| by_value(&a.1, &b.1)) {
            kept.push((k, *p));
        }
        kept.push((0, *first));
        if let Some(last) = group.last() {
            kept.push((group.len() - 1, *last));
        }
        kept.sort_by_key(|(k, _)| *k);
        kept.dedup_by_key(|(k, _)| *k);
        out.extend(kept.into_iter().map(|(_, p)| p));
        start = end;
    }
    out
}

fn chart_builder<'a, 'b, DB: DrawingBackend>(
    cell: &'a DrawingArea<DB, Shift>,
    title: &str,
    scale: f64,
) -> ChartBuilder<'a, 'b, DB> {
    let px = |value: f64| (value * scale).round() as i32;
    let mut builder = ChartBuilder::on(cell);
    builder
        .margin(px(8.0))
        .margin_right(px(16.0))
        .caption(title, draw::text_style(15.0, scale, draw::ink()))
        .x_label_area_size(px(36.0))
        .y_label_area_size(px(62.0));
    builder
}

// The two axis kinds (linear, log) are different types: one body for both.
macro_rules! chart_body {
    ($context:expr, ($chart:expr, $figure:expr, $label_marks:expr, $scale:expr, $low:expr, $high:expr)) => {{
        let (chart, figure, label_marks, scale, low, high) =
            ($chart, $figure, $label_marks, $scale, $low, $high);
        let px = |value: f64| (value * scale).round() as i32;
        let width = |w: f64| ((w * scale).round() as u32).max(1);
        let ink = draw::ink();
        let mut context = $context;
        context
            .configure_mesh()
            .light_line_style(RGBColor(236, 236, 240))
            .bold_line_style(RGBColor(218, 218, 224))
            .x_label_formatter(&|v| crate::numbers::format_tick(*v))
            .y_label_formatter(&|v| crate::numbers::format_tick(*v))
            .x_desc("t (s)")
            .y_desc(chart.y_desc.clone())
            .x_labels(7)
            .y_labels(6)
            .label_style(draw::text_style(12.0, scale, ink))
            .axis_desc_style(draw::text_style(13.0, scale, ink))
            .axis_style(ShapeStyle::from(ink).stroke_width(width(1.0)))
            .draw()
            .map_err(draw::error_text)?;
        for (k, (t, name)) in figure.marks.iter().enumerate() {
            let style = ShapeStyle::from(RGBColor(150, 150, 158)).stroke_width(width(1.0));
            context
                .draw_series([DashedPathElement::new(
                    vec![(*t, low), (*t, high)],
                    px(3.0).max(1),
                    px(3.0).max(1),
                    style,
                )])
                .map_err(draw::error_text)?;
            if label_marks {
                context
                    .draw_series([Text::new(
                        name.clone(),
                        // Staggered, so close moments' names do not overlap.
                        (*t, high - (0.04 + 0.055 * (k % 3) as f64) * (high - low)),
                        draw::text_style(11.0, scale, RGBColor(90, 90, 98)),
                    )])
                    .map_err(draw::error_text)?;
            }
        }
        let key = px(18.0);
        let (plot_width, _) = context.plotting_area().dim_in_pixel();
        let column_secs = figure.t_end_secs / f64::from(plot_width.max(1));
        for (k, line) in chart.lines.iter().enumerate() {
            let colour = draw::SERIES_COLORS[line.dashed.unwrap_or(k) % draw::SERIES_COLORS.len()];
            let style = ShapeStyle::from(draw::rgb(colour)).stroke_width(width(1.4));
            let points = per_column(&line.points, column_secs);
            let (dash, gap) = (px(5.0).max(1), px(4.0).max(1));
            let dashed = line.dashed.is_some();
            let drawn = if dashed {
                context.draw_series(DashedLineSeries::new(points, dash, gap, style))
            } else {
                context.draw_series(LineSeries::new(points, style))
            };
            drawn
                .map_err(draw::error_text)?
                .label(line.name.clone())
                .legend(move |(x, y)| {
                    let ends = vec![(x, y), (x + key, y)];
                    if dashed {
                        DashedPathElement::new(ends, dash / 2 + 1, gap / 2 + 1, style).into_dyn()
                    } else {
                        PathElement::new(ends, style).into_dyn()
                    }
                });
        }
        context
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(draw::text_style(12.0, scale, ink))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 206))
            .margin(px(6.0))
            .legend_area_size(px(26.0))
            .draw()
            .map_err(draw::error_text)?;
    }};
}

fn draw_chart<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    chart: &Chart,
    figure: &Signals,
    label_marks: bool,
    scale: f64,
) -> Result<(), String> {
    let (low, high) = y_range(&chart.lines, chart.log);
    if chart.log {
        chart_body!(
            chart_builder(cell, &chart.title, scale)
                .build_cartesian_2d(0.0..figure.t_end_secs, (low..high).log_scale())
                .map_err(draw::error_text)?,
            (chart, figure, label_marks, scale, low, high)
        );
    } else {
        chart_body!(
            chart_builder(cell, &chart.title, scale)
                .build_cartesian_2d(0.0..figure.t_end_secs, low..high)
                .map_err(draw::error_text)?,
            (chart, figure, label_marks, scale, low, high)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::per_column;

    #[test]
    fn per_column_keeps_each_columns_ends_and_extremes_in_order() {
        // 100 points over 10 columns of 1 s, a spike in column 3.
        let points: Vec<(f64, f64)> = (0..100)
            .map(|k| {
                let t = f64::from(k) * 0.1;
                (t, if k == 34 { 50.0 } else { t.sin() })
            })
            .collect();
        let drawn = per_column(&points, 1.0);
        assert!(drawn.len() <= 40 && drawn.len() >= 20, "{}", drawn.len());
        assert_eq!(drawn.first(), points.first());
        assert_eq!(drawn.last(), points.last());
        assert!(drawn.contains(&points[34]), "the spike survives");
        assert!(drawn.windows(2).all(|w| w[0].0 < w[1].0), "in time order");
        for column in 0..10 {
            let inside = |p: &&(f64, f64)| (p.0.floor() as i32) == column;
            let low = points
                .iter()
                .filter(inside)
                .map(|p| p.1)
                .fold(f64::INFINITY, f64::min);
            let high = points
                .iter()
                .filter(inside)
                .map(|p| p.1)
                .fold(f64::NEG_INFINITY, f64::max);
            let kept: Vec<f64> = drawn.iter().filter(inside).map(|p| p.1).collect();
            assert!(
                kept.contains(&low) && kept.contains(&high),
                "column {column}"
            );
        }
        assert_eq!(per_column(&points, f64::NAN), points);
    }
}
