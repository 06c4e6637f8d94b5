//! `sweep.png`: the chosen metric over a one- or two-axis grid, drawn on the
//! CPU into an RGBA image: one rectangle per cell in viridis (the heat map's
//! colour map), cells without a value in grey with their outcome's letter
//! (E error, S stalled, U unfinished), a labelled colour bar, the axes' names
//! and values as real text (egui's Ubuntu font through ab_glyph), and a title.

use std::path::Path;

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _};

use crate::render::colormap::viridis_srgb;
use crate::sim::Ending;
use crate::sweep::{Point, Sweep, SweepError};

const BACKGROUND: [u8; 3] = [22, 24, 30];
const TEXT: [u8; 3] = [232, 234, 240];
const NO_VALUE: [u8; 3] = [70, 72, 80];
const ERROR: [u8; 3] = [230, 70, 70];

/// An RGBA8 canvas.
pub struct Canvas {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// Pixels, row-major, RGBA8 (sRGB).
    pub pixels: Vec<u8>,
    font: FontRef<'static>,
}

impl Canvas {
    /// A canvas filled with the background colour.
    pub fn new(width: u32, height: u32) -> Result<Self, String> {
        let font = FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
            .map_err(|error| format!("cannot read the bundled font: {error}"))?;
        let mut pixels = Vec::with_capacity((width * height * 4) as usize);
        for _ in 0..width * height {
            pixels.extend_from_slice(&[BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255]);
        }
        Ok(Self {
            width,
            height,
            pixels,
            font,
        })
    }

    fn blend(&mut self, x: i64, y: i64, rgb: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let index = ((y as u32 * self.width + x as u32) * 4) as usize;
        for (channel, value) in rgb.iter().enumerate() {
            let old = f32::from(self.pixels[index + channel]);
            let new = old + (f32::from(*value) - old) * alpha.clamp(0.0, 1.0);
            self.pixels[index + channel] = new.round() as u8;
        }
    }

    /// Fills the rectangle [x0, x1) × [y0, y1).
    pub fn fill(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, rgb: [u8; 3]) {
        for y in y0.round() as i64..y1.round() as i64 {
            for x in x0.round() as i64..x1.round() as i64 {
                self.blend(x, y, rgb, 1.0);
            }
        }
    }

    /// The width of `text` at `size` px.
    pub fn text_width(&self, text: &str, size: f32) -> f32 {
        let font = self.font.as_scaled(PxScale::from(size));
        text.chars().map(|c| font.h_advance(font.glyph_id(c))).sum()
    }

    /// Draws `text` with its left end at `x` and its baseline at `y`.
    pub fn text(&mut self, text: &str, x: f32, y: f32, size: f32, rgb: [u8; 3]) {
        let scale = PxScale::from(size);
        let mut caret = x;
        let glyphs: Vec<_> = {
            let font = self.font.as_scaled(scale);
            text.chars()
                .map(|c| {
                    let glyph = font
                        .glyph_id(c)
                        .with_scale_and_position(scale, ab_glyph::point(caret, y));
                    caret += font.h_advance(font.glyph_id(c));
                    glyph
                })
                .collect()
        };
        for glyph in glyphs {
            if let Some(outlined) = self.font.outline_glyph(glyph) {
                let bounds = outlined.px_bounds();
                let mut coverage = Vec::new();
                outlined.draw(|gx, gy, c| coverage.push((gx, gy, c)));
                for (gx, gy, c) in coverage {
                    self.blend(
                        bounds.min.x as i64 + i64::from(gx),
                        bounds.min.y as i64 + i64::from(gy),
                        rgb,
                        c,
                    );
                }
            }
        }
    }

    /// Draws `text` centred on `x`.
    pub fn text_centred(&mut self, text: &str, x: f32, y: f32, size: f32, rgb: [u8; 3]) {
        let width = self.text_width(text, size);
        self.text(text, x - 0.5 * width, y, size, rgb);
    }

    /// Draws `text` with its right end at `x`.
    pub fn text_right(&mut self, text: &str, x: f32, y: f32, size: f32, rgb: [u8; 3]) {
        let width = self.text_width(text, size);
        self.text(text, x - width, y, size, rgb);
    }
}

/// A value for a label: four significant digits (`crate::numbers`).
pub fn label(value: f64) -> String {
    crate::numbers::format_significant(value, 4)
}

fn rgb_of(t: f32) -> [u8; 3] {
    viridis_srgb(t).map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// Draws the sweep's metric over its grid (one or two axes) into a canvas.
pub fn draw(sweep: &Sweep, points: &[Point]) -> Result<Canvas, String> {
    let two = sweep.axes.len() == 2;
    let (width, height) = (960u32, if two { 760u32 } else { 380u32 });
    let mut canvas = Canvas::new(width, height)?;
    let columns = sweep.axes.last().map_or(1, |axis| axis.spec.count);
    let rows = if two { sweep.axes[0].spec.count } else { 1 };
    let (left, right, top, bottom) = (
        120.0f32,
        width as f32 - 170.0,
        56.0f32,
        height as f32 - 96.0,
    );
    let grid = Grid {
        left,
        right,
        top,
        bottom,
        cell_w: (right - left) / columns as f32,
        cell_h: (bottom - top) / rows as f32,
        rows,
        columns,
    };
    let metric = sweep.metric;
    let values: Vec<f64> = points.iter().filter_map(|p| p.metric(metric)).collect();
    let (low, high) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let span = if high > low { high - low } else { 1.0 };
    for point in points {
        grid.cell(&mut canvas, sweep, point, (low, span));
    }
    grid.axes(&mut canvas, sweep)?;
    // Title and key.
    let title = format!(
        "{}: {} after {} s ({} cells)",
        sweep.scenario.scenario.scene.name,
        metric.quantity().titled(),
        label(sweep.t_end_secs),
        sweep.cell_count()
    );
    canvas.text(&title, left, 28.0, 19.0, TEXT);
    canvas.text(
        "grey: no value · E: stopped (would leave the domain of L) · S: stalled · U: unfinished",
        left,
        height as f32 - 14.0,
        13.0,
        TEXT,
    );
    let range = (!values.is_empty()).then_some((low, span));
    grid.colour_bar(&mut canvas, range, &metric.quantity().titled());
    Ok(canvas)
}

/// The picture's grid of cells: its edges, the cells' size and count.
struct Grid {
    left: f32,
    right: f32,
    top: f32,
    bottom: f32,
    cell_w: f32,
    cell_h: f32,
    rows: usize,
    columns: usize,
}

impl Grid {
    /// One cell in the metric's colour (over `low`, `low + span`) with its
    /// outcome's letter: E stopped, S stalled, U unfinished.
    fn cell(&self, canvas: &mut Canvas, sweep: &Sweep, point: &Point, (low, span): (f64, f64)) {
        let (cell_w, cell_h) = (self.cell_w, self.cell_h);
        let indices = sweep.indices(point.cell);
        let column = *indices.last().unwrap_or(&0);
        // The first axis grows upwards.
        let row = if sweep.axes.len() == 2 {
            self.rows - 1 - indices[0]
        } else {
            0
        };
        let (x0, y0) = (
            self.left + column as f32 * cell_w,
            self.top + row as f32 * cell_h,
        );
        let gap = if cell_w > 6.0 && cell_h > 6.0 {
            1.0
        } else {
            0.0
        };
        let color = match point.metric(sweep.metric) {
            Some(value) => rgb_of(((value - low) / span) as f32),
            None => NO_VALUE,
        };
        canvas.fill(x0, y0, x0 + cell_w - gap, y0 + cell_h - gap, color);
        let letter = match point.outcome {
            Ending::Error => Some(("E", ERROR)),
            Ending::Stalled => Some(("S", TEXT)),
            Ending::Unfinished => Some(("U", TEXT)),
            Ending::Converged => None,
        };
        if let Some((letter, color)) = letter {
            let size = (0.6 * cell_h.min(cell_w)).clamp(6.0, 18.0);
            canvas.text_centred(
                letter,
                x0 + 0.5 * cell_w,
                y0 + 0.5 * cell_h + 0.35 * size,
                size,
                color,
            );
        }
    }

    /// Axes: values under the columns, beside the rows, the names.
    fn axes(&self, canvas: &mut Canvas, sweep: &Sweep) -> Result<(), String> {
        let (left, bottom) = (self.left, self.bottom);
        let last = sweep.axes.last().ok_or("a sweep without axes")?;
        let ticks = |count: usize| (count / 8).max(1);
        for k in (0..self.columns).step_by(ticks(self.columns)) {
            let x = left + (k as f32 + 0.5) * self.cell_w;
            canvas.fill(x - 0.5, bottom, x + 0.5, bottom + 5.0, TEXT);
            canvas.text_centred(&label(last.value(k)), x, bottom + 22.0, 14.0, TEXT);
        }
        canvas.text_centred(
            &last.spec.caption(),
            0.5 * (left + self.right),
            bottom + 50.0,
            17.0,
            TEXT,
        );
        if sweep.axes.len() == 2 {
            let first = &sweep.axes[0];
            for k in (0..self.rows).step_by(ticks(self.rows)) {
                let y = self.top + (self.rows - 1 - k) as f32 * self.cell_h + 0.5 * self.cell_h;
                canvas.fill(left - 5.0, y - 0.5, left, y + 0.5, TEXT);
                canvas.text_right(&label(first.value(k)), left - 8.0, y + 5.0, 14.0, TEXT);
            }
            canvas.text(
                &format!("rows: {}", first.spec.caption()),
                8.0,
                self.top - 14.0,
                17.0,
                TEXT,
            );
        }
        Ok(())
    }

    /// The colour bar right of the grid with five labelled ticks over
    /// `range` (low, span), or a note that no cell has a value.
    fn colour_bar(&self, canvas: &mut Canvas, range: Option<(f64, f64)>, name: &str) {
        let (top, bottom) = (self.top, self.bottom);
        let (bar_x0, bar_x1) = (self.right + 30.0, self.right + 52.0);
        for y in top.round() as i64..bottom.round() as i64 {
            let t = (bottom - y as f32) / (bottom - top);
            canvas.fill(bar_x0, y as f32, bar_x1, y as f32 + 1.0, rgb_of(t));
        }
        match range {
            None => canvas.text("no cell has a value", bar_x0 - 10.0, top - 14.0, 13.0, TEXT),
            Some((low, span)) => {
                for i in 0..=4 {
                    let t = i as f32 / 4.0;
                    let y = bottom - t * (bottom - top);
                    canvas.fill(bar_x1, y - 0.5, bar_x1 + 5.0, y + 0.5, TEXT);
                    let value = low + f64::from(t) * span;
                    canvas.text(&label(value), bar_x1 + 8.0, y + 5.0, 14.0, TEXT);
                }
            }
        }
        canvas.text(name, bar_x0 - 10.0, top - 14.0, 13.0, TEXT);
    }
}

/// Writes the picture to `path`.
pub fn write(sweep: &Sweep, points: &[Point], path: &Path) -> Result<(), SweepError> {
    let canvas = draw(sweep, points).map_err(|error| super::file_error(path, error))?;
    crate::io::png::write_rgba(path, canvas.width, canvas.height, &canvas.pixels)
        .map_err(|error| super::file_error(path, error))
}
