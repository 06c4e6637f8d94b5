//! What every figure shares: the font, the paper colours, and one drawing
//! routine for both back ends (plotters' bitmap, supersampled, and SVG).
//!
//! How it works: a [`Figure`] draws itself on any plotters `DrawingArea`, with
//! every length in pixels multiplied by `scale`. PNG: it draws at
//! [`SUPERSAMPLING`] times the size (plotters' bitmap lines and glyphs are not
//! anti-aliased) and each block of pixels is averaged down. SVG: it draws at
//! scale 1 into a string (text stays text, in the reader's sans-serif).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::scene::{Palette, Style};

/// The PNG is drawn this many times larger in each direction, then averaged.
pub const SUPERSAMPLING: u32 = 2;

/// The font family every figure's text uses (egui's Ubuntu Light, embedded).
pub const FONT: &str = "sans-serif";

/// A figure that draws itself on any back end.
pub trait Figure {
    /// Size in pixels at scale 1.
    fn size(&self) -> (u32, u32);
    /// Draws on `area` (already `scale` times [`Self::size`]).
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: f64,
    ) -> Result<(), String>;
}

/// `png` or `svg`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A bitmap (anti-aliased by supersampling).
    Png,
    /// Vectors, with text as text.
    Svg,
}

impl Format {
    /// Parses `png` or `svg`.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text {
            "png" => Ok(Self::Png),
            "svg" => Ok(Self::Svg),
            other => Err(format!("unknown --format `{other}`: use png or svg")),
        }
    }

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Png => "png",
            Self::Svg => "svg",
        }
    }
}

/// Registers the embedded font with plotters (once; later calls are free).
pub fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(
                FONT,
                FontStyle::Normal,
                epaint_default_fonts::UBUNTU_LIGHT,
            )
            .map_err(|_| "the embedded Ubuntu Light font did not parse".to_owned())
        })
        .clone()
}

/// A plotters error as text.
pub fn error_text<E: std::error::Error + Send + Sync>(error: DrawingAreaErrorKind<E>) -> String {
    format!("drawing failed: {error}")
}

/// Draws `figure` as a PNG (RGBA8 pixels; `(width, height, pixels)`).
pub fn rasterize(figure: &impl Figure) -> Result<(u32, u32, Vec<u8>), String> {
    register_font()?;
    let (width, height) = figure.size();
    let (big_width, big_height) = (width * SUPERSAMPLING, height * SUPERSAMPLING);
    let mut rgb = vec![255_u8; big_width as usize * big_height as usize * 3];
    {
        let root =
            BitMapBackend::with_buffer(&mut rgb, (big_width, big_height)).into_drawing_area();
        figure.draw(&root, f64::from(SUPERSAMPLING))?;
        root.present().map_err(error_text)?;
    }
    let factor = SUPERSAMPLING as usize;
    let (w, h, bw) = (width as usize, height as usize, big_width as usize);
    let mut rgba = vec![255_u8; w * h * 4];
    let weight = (factor * factor) as u32;
    for (row, out_row) in rgba.chunks_exact_mut(w * 4).enumerate() {
        for (column, out) in out_row.chunks_exact_mut(4).enumerate() {
            for channel in 0..3 {
                let mut sum = 0_u32;
                for dy in 0..factor {
                    let start = ((row * factor + dy) * bw + column * factor) * 3 + channel;
                    for dx in 0..factor {
                        sum += u32::from(rgb.get(start + dx * 3).copied().unwrap_or(255));
                    }
                }
                if let Some(value) = out.get_mut(channel) {
                    *value = ((sum + weight / 2) / weight) as u8;
                }
            }
        }
    }
    Ok((width, height, rgba))
}

/// Draws `figure` in `format`: the file's bytes.
pub fn encode(figure: &impl Figure, format: Format) -> Result<Vec<u8>, String> {
    match format {
        Format::Png => {
            let (width, height, pixels) = rasterize(figure)?;
            crate::io::png::encode_rgba_small(width, height, &pixels)
                .map_err(|error| format!("PNG encoding failed: {error}"))
        }
        Format::Svg => {
            register_font()?;
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
                figure.draw(&root, 1.0)?;
                root.present().map_err(error_text)?;
            }
            Ok(svg.into_bytes())
        }
    }
}

// ---------------------------------------------------------------------------

/// The paper style's colours (the renderer's `--style paper`).
pub fn palette() -> Palette {
    Palette::of(Style::Paper)
}

/// An sRGB triple as a plotters colour.
pub fn rgb(color: [u8; 3]) -> RGBColor {
    RGBColor(color[0], color[1], color[2])
}

/// Lines and text (the palette's ink).
pub fn ink() -> RGBColor {
    rgb(palette().ink)
}

/// The line colours of the signal plots, in order (Tableau's blue, orange, green).
pub const SERIES_COLORS: [[u8; 3]; 3] = [[31, 119, 180], [255, 127, 14], [44, 160, 44]];

/// Text `size_px` high (at scale 1) in `color`.
pub fn text_style(size_px: f64, scale: f64, color: RGBColor) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, size_px * scale).into_font(),
        color: color.to_backend_color(),
        pos: plotters::style::text_anchor::Pos::default(),
    }
}

/// `count` points on a circle (closed polygon, world coordinates).
pub fn circle_points(center: [f64; 2], radius: f64, count: usize) -> Vec<(f64, f64)> {
    (0..=count)
        .map(|k| {
            let angle = std::f64::consts::TAU * k as f64 / count as f64;
            (
                center[0] + radius * angle.cos(),
                center[1] + radius * angle.sin(),
            )
        })
        .collect()
}

/// A rectangle centred at `center`, `half` = (along, across), turned by
/// `angle` (world coordinates, closed).
pub fn rect_points(center: [f64; 2], half: [f64; 2], angle: f64) -> Vec<(f64, f64)> {
    let (sin, cos) = angle.sin_cos();
    [
        [-1.0, -1.0],
        [1.0, -1.0],
        [1.0, 1.0],
        [-1.0, 1.0],
        [-1.0, -1.0],
    ]
    .iter()
    .map(|[a, b]| {
        let (u, v) = (a * half[0], b * half[1]);
        (center[0] + u * cos - v * sin, center[1] + u * sin + v * cos)
    })
    .collect()
}

/// The outline of a wall: a segment a–b thickened by `half` on each side
/// with round caps (closed, world coordinates).
pub fn wall_points(wall: [f64; 5]) -> Vec<(f64, f64)> {
    let [ax, ay, bx, by, half] = wall;
    let angle = (by - ay).atan2(bx - ax);
    let mut points = Vec::with_capacity(42);
    for k in 0..=20 {
        let a = angle + std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(k) / 20.0;
        points.push((ax + half * a.cos(), ay + half * a.sin()));
    }
    for k in 0..=20 {
        let a = angle - std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(k) / 20.0;
        points.push((bx + half * a.cos(), by + half * a.sin()));
    }
    if let Some(first) = points.first().copied() {
        points.push(first);
    }
    points
}

/// Height of a figure's title line (pixels at scale 1).
const TITLE_PX: f64 = 34.0;
/// Height of the note under the title.
const NOTE_PX: f64 = 22.0;

/// The width the figures' text, lines and margins are sized for (pixels).
pub const DESIGN_WIDTH: f64 = 1800.0;

/// How much larger than at [`DESIGN_WIDTH`] a figure `width` wide draws its
/// text, lines and margins: in proportion, so that a 4000-pixel figure for
/// print is an enlargement, not the same small text on more paper (0.75 to 4).
pub fn detail_scale(width: u32) -> f64 {
    (f64::from(width) / DESIGN_WIDTH).clamp(0.75, 4.0)
}

/// The height [`header`] takes (pixels at scale 1, for `detail_scale` `detail`).
pub fn header_height(with_note: bool, detail: f64) -> f64 {
    detail * (TITLE_PX + if with_note { NOTE_PX } else { 0.0 })
}

/// Clears `area` to white and draws a figure's title and note (red when a
/// `warning`, e.g. a stop); returns the area below them. `scale` includes
/// the figure's [`detail_scale`].
pub fn header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    note: Option<&str>,
    warning: bool,
    scale: f64,
) -> Result<DrawingArea<DB, Shift>, String> {
    let px = |value: f64| (value * scale).round() as i32;
    area.fill(&WHITE).map_err(error_text)?;
    area.draw(&Text::new(
        title.to_owned(),
        (px(8.0), px(8.0)),
        text_style(18.0, scale, ink()),
    ))
    .map_err(error_text)?;
    if let Some(note) = note {
        let color = if warning {
            RGBColor(190, 20, 20)
        } else {
            ink()
        };
        area.draw(&Text::new(
            note.to_owned(),
            (px(8.0), px(TITLE_PX + 2.0)),
            text_style(14.0, scale, color),
        ))
        .map_err(error_text)?;
    }
    Ok(area.margin(px(header_height(note.is_some(), 1.0)), 0, 0, 0))
}

/// Formats seconds for a caption: one decimal (the sample grid is coarser).
pub fn secs(t: f64) -> String {
    format!("{t:.1} s")
}
