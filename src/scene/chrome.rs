//! What is drawn over the scene in pixels: text sizes, the colour bar and the legend.

use glam::Vec2;

use crate::render::camera::ScreenRect;
use crate::render::colormap::{Colormap, linear_rgba};
use crate::render::gpu_data::{ShapeInstance, ShapeKind};
use crate::render::text::{self, Align, TextRun};
use crate::scene::*;
use crate::sim::Attraction;

/// Pixel height of the scene's text (colour-bar labels, numbers, time) on a
/// target `height` pixels high.
pub fn text_pixels(height: f32) -> f32 {
    (height / 48.0).clamp(9.0, 28.0).round()
}

/// Pixels the colour bar covers at the right edge of a `size` target: the
/// margin, the bar, its ticks and the widest label it can have.
pub fn colorbar_inset(size: Vec2) -> f32 {
    let px = text_pixels(size.y);
    let layout = ColorbarLayout::new(size, ScreenRect::full(size));
    layout.margin + layout.bar_width + layout.tick + layout.gap + text::measure("1e-10", px)
}

/// Where the colour bar's parts go (pixels).
pub(crate) struct ColorbarLayout {
    px: f32,
    margin: f32,
    bar_width: f32,
    tick: f32,
    gap: f32,
    top: f32,
    bottom: f32,
}

impl ColorbarLayout {
    /// The layout on a `size` target, inside `area` (its top and bottom).
    fn new(size: Vec2, area: ScreenRect) -> Self {
        let px = text_pixels(size.y);
        Self {
            px,
            margin: (0.6 * px).round(),
            bar_width: (0.8 * px).round(),
            tick: (0.35 * px).round(),
            gap: (0.3 * px).round(),
            top: area.min.y + (2.4 * px).round(),
            bottom: area.max.y - (1.4 * px).round(),
        }
    }
}

/// The colour bar at the right edge: the gradient, a tick and a label per
/// decade, and above it what it shows.
#[allow(clippy::too_many_arguments)] // The bar's inputs, each used once.
pub(crate) fn colorbar(
    shapes: &mut Vec<ShapeInstance>,
    texts: &mut Vec<TextRun>,
    size: Vec2,
    area: ScreenRect,
    [low, high]: [f32; 2],
    colormap: Colormap,
    palette: &Palette,
    title: String,
) {
    let layout = ColorbarLayout::new(size, area);
    let pixel = ShapeInstance::in_pixels;
    let right = area.max.x - layout.margin;
    let bar_center = Vec2::new(
        right - 0.5 * layout.bar_width,
        0.5 * (layout.top + layout.bottom),
    );
    let bar_half = Vec2::new(0.5 * layout.bar_width, 0.5 * (layout.bottom - layout.top));
    let text_color = linear_rgba(palette.text, 1.0);
    shapes.push(pixel(
        bar_center,
        bar_half + Vec2::splat(1.0),
        linear_rgba(palette.ink, 0.8),
        ShapeKind::Rect,
        0,
    ));
    shapes.push(pixel(
        bar_center,
        bar_half,
        [1.0; 4],
        ShapeKind::Colorbar,
        colormap as u32,
    ));
    let backdrop = Some(linear_rgba(palette.label_backdrop, 0.55));
    let high = if high > low { high } else { low + 1.0 };
    let first = low.ceil() as i32;
    let last = high.floor() as i32;
    let step = ((last - first) / 8 + 1).max(1);
    let tick_right = right - layout.bar_width;
    for exponent in (first..=last).step_by(step as usize) {
        let t = (exponent as f32 - low) / (high - low);
        let y = (layout.bottom - (layout.bottom - layout.top) * t).round();
        shapes.push(pixel(
            Vec2::new(tick_right - 0.5 * layout.tick, y),
            Vec2::new(0.5 * layout.tick, 0.5),
            text_color,
            ShapeKind::Rect,
            0,
        ));
        texts.push(TextRun {
            text: crate::numbers::format_decade(exponent),
            px: layout.px,
            at: [tick_right - layout.tick - layout.gap, y],
            align: Align::Right,
            color: text_color,
            backdrop,
        });
    }
    texts.push(TextRun {
        text: title,
        px: layout.px,
        at: [right, area.min.y + (1.1 * layout.px).round()],
        align: Align::Right,
        color: text_color,
        backdrop,
    });
}

/// The legend at the bottom left: a swatch and a name per kind of thing drawn.
pub(crate) fn legend(
    shapes: &mut Vec<ShapeInstance>,
    texts: &mut Vec<TextRun>,
    size: Vec2,
    area: ScreenRect,
    palette: &Palette,
    boid_count: usize,
) {
    let px = text_pixels(size.y);
    let mut rows: Vec<([u8; 3], &str, ShapeKind)> = vec![
        (palette.leader, "leader", ShapeKind::Rect),
        (
            palette.boid(1),
            "followers (each its colour)",
            ShapeKind::Rect,
        ),
        (palette.boid(1), "ghost target", ShapeKind::Ring),
        ([230, 50, 50], "target", ShapeKind::Disk),
        (
            palette.obstacle_fill,
            "obstacle (ring: ro + r_v)",
            ShapeKind::Disk,
        ),
        (
            palette.outside,
            "outside the domain of L (no value)",
            ShapeKind::Disk,
        ),
    ];
    if boid_count < 2 {
        rows.drain(1..3);
    }
    let line = (1.5 * px).round();
    let left = area.min.x + (0.6 * px).round();
    let bottom = area.max.y - (0.6 * px).round();
    let width = rows
        .iter()
        .map(|(_, name, _)| text::measure(name, px))
        .fold(0.0, f32::max)
        + 1.8 * px;
    let height = line * rows.len() as f32;
    // The ring swatch's thickness scales with the text.
    let pixel = |center: Vec2, half_size: Vec2, color: [f32; 4], shape: ShapeKind| ShapeInstance {
        ring_thickness: (0.15 * px).max(1.0),
        ..ShapeInstance::in_pixels(center, half_size, color, shape, 0)
    };
    shapes.push(pixel(
        Vec2::new(left + 0.5 * width, bottom - 0.5 * height),
        Vec2::new(0.5 * width + 0.4 * px, 0.5 * height + 0.2 * px),
        linear_rgba(palette.label_backdrop, 0.55),
        ShapeKind::Rect,
    ));
    for (row, (color, name, shape)) in rows.iter().enumerate() {
        let y = bottom - height + line * (row as f32 + 0.5);
        let swatch = Vec2::new(left + 0.5 * px, y);
        shapes.push(pixel(
            swatch,
            Vec2::splat(0.4 * px),
            linear_rgba(*color, 1.0),
            *shape,
        ));
        texts.push(TextRun {
            text: (*name).to_owned(),
            px,
            at: [left + 1.4 * px, y],
            align: Align::Left,
            color: linear_rgba(palette.text, 1.0),
            backdrop: None,
        });
    }
}

/// What the colour bar shows, in words.
pub(crate) fn colorbar_title(field: FieldMode, attraction: Attraction, leader: usize) -> String {
    let whose = match field {
        FieldMode::Boid(i) if i == leader => "the leader's L".to_owned(),
        FieldMode::Boid(i) => format!("boid {}'s L", i + 1),
        FieldMode::Flock | FieldMode::Off => "min over the flock of L".to_owned(),
    };
    let form = match attraction {
        Attraction::Log => "log",
        Attraction::Quadratic => "quadratic",
    };
    format!("{whose} ({form} attraction), log scale")
}
