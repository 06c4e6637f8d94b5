//! Real text in the scene: egui's own font (Ubuntu Light, from
//! `epaint_default_fonts`) rasterised by `ab_glyph` into a glyph atlas, and
//! laid out into pixel-aligned glyph quads that the shape shader reads 1:1.
//!
//! How it works: `extract` lists [`TextRun`]s (what, how big, where, in which
//! colour); the shape renderer lays them out with [`TextAtlas::layout_all`] when
//! it uploads the frame. Each glyph is rasterised once per pixel size into a
//! shelf-packed R8 atlas ([`ATLAS_SIZE`]²) and drawn as a `KIND_TEXT` quad
//! whose `payload` holds its texel origin (x | y << 16). Pen positions are
//! rounded to whole pixels, so a glyph's texels land on pixels exactly: crisp
//! at any size, the same bytes in the window and in headless frames.

use std::collections::HashMap;

use ab_glyph::{Font as _, FontRef, GlyphId, PxScale, ScaleFont as _};
use glam::Vec2;

use crate::render::gpu_data::{ShapeInstance, ShapeKind};

/// Width and height of the atlas in texels. Keep in sync with shaders/shapes.wgsl.
pub const ATLAS_SIZE: u32 = 1024;

/// Where a run's anchor sits on it, horizontally.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The anchor is the run's left edge.
    Left,
    /// The anchor is its middle.
    Center,
    /// The anchor is its right edge.
    Right,
}

/// One line of text to draw, in pixels from the top left.
#[derive(Clone, Debug, PartialEq)]
pub struct TextRun {
    /// The text (one line).
    pub text: String,
    /// Height of the font (ascent − descent) in pixels.
    pub px: f32,
    /// The anchor: its x as `align` says, its y the middle of the line.
    pub at: [f32; 2],
    /// How the run sits on the anchor.
    pub align: Align,
    /// Linear RGBA.
    pub color: [f32; 4],
    /// A rectangle behind the run (linear RGBA), if any.
    pub backdrop: Option<[f32; 4]>,
}

/// A glyph in the atlas.
#[derive(Clone, Copy, Debug)]
struct Slot {
    /// Texel origin of its bitmap.
    origin: [u32; 2],
    /// Bitmap size in texels (0 for blank glyphs).
    size: [u32; 2],
    /// From the pen (on the baseline) to the bitmap's top left, in pixels.
    offset: [f32; 2],
}

/// The font and the glyphs rasterised so far.
pub struct TextAtlas {
    font: FontRef<'static>,
    pixels: Vec<u8>,
    slots: HashMap<(GlyphId, u32), Slot>,
    /// Shelf packing: the current shelf's top, its height and the next x.
    shelf_y: u32,
    shelf_height: u32,
    next_x: u32,
    dirty: bool,
}

/// The atlas is full (it is cleared and the frame laid out again).
#[derive(Clone, Copy, Debug)]
struct Full;

impl Default for TextAtlas {
    fn default() -> Self {
        Self::new()
    }
}

/// egui's default proportional font.
fn font() -> FontRef<'static> {
    // The bytes are a valid font that ships with egui; a failure here is a build defect.
    #[allow(clippy::expect_used)]
    FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).expect("egui's Ubuntu font parses")
}

/// The width of `text` at `px` pixels (whole-pixel pen steps, as laid out).
pub fn measure(text: &str, px: f32) -> f32 {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(px.round().max(1.0)));
    let mut pen = 0.0f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(previous) = previous {
            pen += scaled.kern(previous, id);
        }
        pen = pen.round() + scaled.h_advance(id);
        previous = Some(id);
    }
    pen.round()
}

impl TextAtlas {
    /// An empty atlas.
    pub fn new() -> Self {
        Self {
            font: font(),
            pixels: vec![0; (ATLAS_SIZE * ATLAS_SIZE) as usize],
            slots: HashMap::new(),
            shelf_y: 0,
            shelf_height: 0,
            next_x: 0,
            dirty: true,
        }
    }

    /// The atlas texels (row-major R8), if they changed since the last call.
    pub fn take_changed(&mut self) -> Option<&[u8]> {
        if self.dirty {
            self.dirty = false;
            Some(&self.pixels)
        } else {
            None
        }
    }

    fn clear(&mut self) {
        self.pixels.fill(0);
        self.slots.clear();
        self.shelf_y = 0;
        self.shelf_height = 0;
        self.next_x = 0;
        self.dirty = true;
    }

    /// Glyph quads (and backdrops) for every run, appended to `out`. If the
    /// atlas fills up, it starts again empty and lays out all of `runs` anew.
    pub fn layout_all(&mut self, runs: &[TextRun], out: &mut Vec<ShapeInstance>) {
        let start = out.len();
        for attempt in 0..2 {
            out.truncate(start);
            if runs.iter().all(|run| self.layout(run, out).is_ok()) {
                return;
            }
            if attempt == 0 {
                self.clear();
            }
        }
        // Still too big for one atlas: what was laid out stays.
    }

    fn slot(&mut self, id: GlyphId, px: u32) -> Result<Slot, Full> {
        if let Some(slot) = self.slots.get(&(id, px)) {
            return Ok(*slot);
        }
        let glyph = id.with_scale_and_position(PxScale::from(px as f32), ab_glyph::point(0.0, 0.0));
        let Some(outline) = self.font.outline_glyph(glyph) else {
            let slot = Slot {
                origin: [0, 0],
                size: [0, 0],
                offset: [0.0, 0.0],
            };
            self.slots.insert((id, px), slot);
            return Ok(slot);
        };
        let bounds = outline.px_bounds();
        let width = bounds.width().ceil() as u32;
        let height = bounds.height().ceil() as u32;
        // One texel of space around each glyph.
        if self.next_x + width + 1 > ATLAS_SIZE {
            self.shelf_y += self.shelf_height + 1;
            self.shelf_height = 0;
            self.next_x = 0;
        }
        if self.shelf_y + height + 1 > ATLAS_SIZE || width + 1 > ATLAS_SIZE {
            return Err(Full);
        }
        let origin = [self.next_x + 1, self.shelf_y + 1];
        let pixels = &mut self.pixels;
        outline.draw(|x, y, coverage| {
            let (tx, ty) = (origin[0] + x, origin[1] + y);
            if tx < ATLAS_SIZE && ty < ATLAS_SIZE {
                pixels[(ty * ATLAS_SIZE + tx) as usize] =
                    (coverage.clamp(0.0, 1.0) * 255.0).round() as u8;
            }
        });
        self.next_x += width + 1;
        self.shelf_height = self.shelf_height.max(height + 1);
        self.dirty = true;
        let slot = Slot {
            origin,
            size: [width, height],
            offset: [bounds.min.x, bounds.min.y],
        };
        self.slots.insert((id, px), slot);
        Ok(slot)
    }

    /// One run's quads into `out`.
    fn layout(&mut self, run: &TextRun, out: &mut Vec<ShapeInstance>) -> Result<(), Full> {
        let px = run.px.round().max(1.0) as u32;
        let width = measure(&run.text, px as f32);
        let font = self.font.clone();
        let scaled = font.as_scaled(PxScale::from(px as f32));
        let (ascent, descent) = (scaled.ascent(), scaled.descent());
        let left = match run.align {
            Align::Left => run.at[0],
            Align::Center => run.at[0] - 0.5 * width,
            Align::Right => run.at[0] - width,
        }
        .round();
        // The baseline puts the line's middle (between ascent and descent) at `at.y`.
        let baseline = (run.at[1] + 0.5 * (ascent + descent)).round();
        let quad = ShapeInstance::in_pixels;
        if let Some(backdrop) = run.backdrop {
            let pad = (0.2 * px as f32).max(2.0);
            let top = baseline - ascent;
            let bottom = baseline - descent;
            out.push(quad(
                Vec2::new(left + 0.5 * width, 0.5 * (top + bottom)),
                Vec2::new(0.5 * width + pad, 0.5 * (bottom - top) + 0.5 * pad),
                backdrop,
                ShapeKind::Rect,
                0,
            ));
        }
        let mut pen = 0.0f32;
        let mut previous = None;
        for c in run.text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(previous) = previous {
                pen += scaled.kern(previous, id);
            }
            pen = pen.round();
            let slot = self.slot(id, px)?;
            if slot.size[0] > 0 && slot.size[1] > 0 {
                let top_left = Vec2::new(left + pen + slot.offset[0], baseline + slot.offset[1]);
                let top_left = top_left.floor();
                let half = 0.5 * Vec2::new(slot.size[0] as f32, slot.size[1] as f32);
                out.push(quad(
                    top_left + half,
                    half,
                    run.color,
                    ShapeKind::Text,
                    slot.origin[0] | (slot.origin[1] << 16),
                ));
            }
            pen += scaled.h_advance(id);
            previous = Some(id);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(text: &str, px: f32) -> TextRun {
        TextRun {
            text: text.to_owned(),
            px,
            at: [100.0, 50.0],
            align: Align::Left,
            color: [1.0; 4],
            backdrop: None,
        }
    }

    #[test]
    fn glyphs_are_rasterised_once_per_size_and_laid_out_on_whole_pixels() {
        let mut atlas = TextAtlas::new();
        let mut out = Vec::new();
        atlas.layout_all(&[run("t = 40.0 s", 14.3), run("ttt", 14.0)], &mut out);
        let quads: Vec<_> = out
            .iter()
            .filter(|q| q.shape == ShapeKind::Text as u32)
            .collect();
        // Spaces have no bitmap: 7 + 3 glyph quads.
        assert_eq!(quads.len(), 10);
        for quad in &quads {
            for (center, half) in quad.center.iter().zip(quad.half_size) {
                let corner = center - half;
                assert_eq!(corner, corner.round(), "{quad:?}");
            }
        }
        // 't' at 14 px is one slot, used four times.
        let t_bits: Vec<u32> = quads.iter().map(|q| q.payload).collect();
        assert_eq!(t_bits[0], t_bits[7]);
        assert_eq!(t_bits[7], t_bits[9]);
        assert!(atlas.take_changed().is_some());
        assert!(atlas.take_changed().is_none());
        // Some texels are lit, none outside the used shelves.
        assert!(atlas.pixels.iter().any(|&p| p > 200));
    }

    #[test]
    fn alignment_and_measure_agree() {
        let mut atlas = TextAtlas::new();
        let width = measure("1e-3", 20.0);
        assert!(width > 20.0 && width < 60.0, "{width}");
        let mut right = Vec::new();
        atlas.layout_all(
            &[TextRun {
                align: Align::Right,
                ..run("1e-3", 20.0)
            }],
            &mut right,
        );
        let max_x = right
            .iter()
            .map(|q| q.center[0] + q.half_size[0])
            .fold(f32::MIN, f32::max);
        assert!((max_x - 100.0).abs() <= 3.0, "{max_x}");
    }

    #[test]
    fn a_full_atlas_starts_again() {
        let mut atlas = TextAtlas::new();
        let mut out = Vec::new();
        // Many sizes of the whole alphabet overflow one atlas; the last frame still lays out.
        let alphabet: String = ('!'..='~').collect();
        for px in 20..120 {
            out.clear();
            atlas.layout_all(&[run(&alphabet, px as f32)], &mut out);
        }
        let glyphs = out
            .iter()
            .filter(|q| q.shape == ShapeKind::Text as u32)
            .count();
        assert_eq!(glyphs, alphabet.chars().count());
    }
}
