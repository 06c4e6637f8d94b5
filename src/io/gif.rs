//! Animated GIFs of rendered frames (the `gif` crate), looping forever;
//! written to a temporary name and renamed when complete.
//!
//! How it works, with either palette:
//! - [`Palette::Global`] (the default): one NeuQuant palette of 255 colours
//!   from the first frame, and each later frame stores only the rectangle
//!   that changed, with the pixels that did not change transparent (index
//!   255) over the frame before. Small files: most of a frame is the same
//!   palette index as before.
//! - [`Palette::PerFrame`]: a NeuQuant palette per frame
//!   (`Frame::from_rgba_speed`), every frame whole: the truest colours, the
//!   largest files.
//!
//! Quantising is the cost (~100 ms a 1280×720 frame here for a palette), so
//! frames are quantised in batches on rayon's threads and written in order.

use std::io::{BufWriter, Write};
use std::path::Path;

use std::borrow::Cow;

use rayon::prelude::*;

/// How a GIF's colours are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Palette {
    /// One palette from the first frame; later frames store what changed.
    #[default]
    Global,
    /// A palette per frame, every frame whole.
    PerFrame,
}

impl Palette {
    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Global => "global",
            Self::PerFrame => "frame",
        }
    }

    /// Parses `global` or `frame`.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text {
            "global" => Ok(Self::Global),
            "frame" => Ok(Self::PerFrame),
            _ => Err(format!("unknown GIF palette `{text}`: use global or frame")),
        }
    }
}

/// The transparent index of [`Palette::Global`] frames (the palette has 255 colours).
const TRANSPARENT: u8 = 255;

/// NeuQuant's speed (1 best … 30 fastest): 10 is the crate's default balance.
const QUANTISER_SPEED: i32 = 10;
/// Frames quantised together.
const BATCH: usize = 4;
/// Palette entries kept for exact colours NeuQuant would wash out: a boid's
/// body is a few hundred pixels of one colour among a million of the field,
/// too few for NeuQuant to spend an entry on (the leader's orange came out
/// as the field's green, boid 5 as the leader's orange).
const KEPT_COLOURS: usize = 48;
/// Pixels of one exact colour that make it a fill worth keeping (a 4×4 body).
const KEPT_MIN_PIXELS: usize = 16;
/// A colour is kept when NeuQuant's nearest entry is off by more than this
/// in a channel.
const KEPT_MIN_ERROR: u8 = 6;

/// A GIF palette: NeuQuant's colours for the bulk of the picture, and up to
/// [`KEPT_COLOURS`] exact colours of flat fills it would lose; 255 entries.
struct ScenePalette {
    quantiser: color_quant::NeuQuant,
    /// NeuQuant's colours, RGB.
    map: Vec<u8>,
    /// The colours kept exactly, at indices `base..`.
    kept: Vec<[u8; 3]>,
    base: usize,
}

impl ScenePalette {
    /// The palette of `pixels` (RGBA8).
    fn of(pixels: &[u8]) -> Self {
        let base = 255 - KEPT_COLOURS;
        let quantiser = color_quant::NeuQuant::new(QUANTISER_SPEED, base, pixels);
        let map = quantiser.color_map_rgb();
        let mut counts: std::collections::HashMap<[u8; 3], usize> = Default::default();
        for pixel in pixels.chunks_exact(4) {
            *counts.entry([pixel[0], pixel[1], pixel[2]]).or_default() += 1;
        }
        let mut lost: Vec<([u8; 3], u8, usize)> = counts
            .into_iter()
            .filter(|&(_, count)| count >= KEPT_MIN_PIXELS)
            .filter_map(|(colour, count)| {
                let index = quantiser.index_of(&[colour[0], colour[1], colour[2], 255]);
                let near = &map[3 * index..3 * index + 3];
                let error = (0..3)
                    .map(|c| colour[c].abs_diff(near[c]))
                    .max()
                    .unwrap_or(0);
                (error > KEPT_MIN_ERROR).then_some((colour, error, count))
            })
            .collect();
        // The worst lost first; of equals, the larger fill; then by colour (one order).
        lost.sort_by(|a, b| b.1.cmp(&a.1).then(b.2.cmp(&a.2)).then(a.0.cmp(&b.0)));
        let kept = lost
            .into_iter()
            .take(KEPT_COLOURS)
            .map(|(colour, ..)| colour)
            .collect();
        Self {
            quantiser,
            map,
            kept,
            base,
        }
    }

    /// Its 255 colours, RGB (the kept ones after NeuQuant's, black after them).
    fn colours(&self) -> Vec<u8> {
        let mut colours = self.map.clone();
        for colour in &self.kept {
            colours.extend_from_slice(colour);
        }
        colours.resize(3 * 255, 0);
        colours
    }

    /// The index of the entry nearest `pixel` (RGBA8).
    fn index_of(&self, pixel: &[u8]) -> u8 {
        let distance = |colour: &[u8]| -> u32 {
            (0..3)
                .map(|c| u32::from(pixel[c].abs_diff(colour[c])).pow(2))
                .sum()
        };
        let index = self.quantiser.index_of(pixel);
        let mut best = (index, distance(&self.map[3 * index..3 * index + 3]));
        for (k, colour) in self.kept.iter().enumerate() {
            let d = distance(colour);
            if d < best.1 {
                best = (self.base + k, d);
            }
        }
        best.0 as u8
    }
}

/// Writes `frames` (RGBA8, `size`) as an animated GIF, each shown `delay_cs`
/// hundredths of a second.
pub fn write_frames(
    path: &Path,
    size: [u32; 2],
    delay_cs: u16,
    palette: Palette,
    frames: impl Iterator<Item = Vec<u8>>,
) -> std::io::Result<()> {
    let invalid = |message: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, message);
    let width = u16::try_from(size[0]).map_err(|_| {
        invalid(format!(
            "a GIF is at most 65535 pixels wide, not {}",
            size[0]
        ))
    })?;
    let height = u16::try_from(size[1]).map_err(|_| {
        invalid(format!(
            "a GIF is at most 65535 pixels high, not {}",
            size[1]
        ))
    })?;
    let temp = crate::io::temporary_beside(path, ".gif.part")?;
    let mut writer = BufWriter::new(temp);
    let size = (width, height);
    match palette {
        Palette::PerFrame => write_per_frame(&mut writer, size, delay_cs, frames)?,
        Palette::Global => write_global(&mut writer, size, delay_cs, frames)?,
    }
    writer.flush()?;
    let temp = writer.into_inner().map_err(|error| error.into_error())?;
    temp.persist(path).map_err(|error| error.error)?;
    Ok(())
}

/// The encoder's error as an I/O error: the writer's own failure (a full
/// disk) stays an I/O error of its kind.
fn other(error: gif::EncodingError) -> std::io::Error {
    match error {
        gif::EncodingError::Io(error) => error,
        other => std::io::Error::other(other.to_string()),
    }
}

/// A palette per frame, every frame whole; frames quantised [`BATCH`] at a time.
fn write_per_frame(
    writer: &mut impl Write,
    (width, height): (u16, u16),
    delay_cs: u16,
    frames: impl Iterator<Item = Vec<u8>>,
) -> std::io::Result<()> {
    let mut encoder = gif::Encoder::new(writer, width, height, &[]).map_err(other)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(other)?;
    let mut batch: Vec<Vec<u8>> = Vec::with_capacity(BATCH);
    let mut frames = frames.peekable();
    while let Some(pixels) = frames.next() {
        batch.push(pixels);
        if batch.len() < BATCH && frames.peek().is_some() {
            continue;
        }
        let quantised: Vec<gif::Frame<'static>> = batch
            .par_drain(..)
            .map(|pixels| {
                let palette = ScenePalette::of(&pixels);
                let indices = palette_indices(&palette, &pixels, usize::from(width));
                let mut frame = gif::Frame::from_palette_pixels(
                    width,
                    height,
                    indices,
                    palette.colours(),
                    None,
                );
                frame.delay = delay_cs;
                frame
            })
            .collect();
        for frame in &quantised {
            encoder.write_frame(frame).map_err(other)?;
        }
    }
    Ok(())
}

/// One palette from the first frame; each later frame stores only the
/// rectangle that changed (see `changed_part`).
fn write_global(
    writer: &mut impl Write,
    (width, height): (u16, u16),
    delay_cs: u16,
    frames: impl Iterator<Item = Vec<u8>>,
) -> std::io::Result<()> {
    let mut frames = frames.peekable();
    let Some(first) = frames.peek() else {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "no frames to write",
        ));
    };
    let quantiser = ScenePalette::of(first);
    let mut colours = quantiser.colours();
    colours.extend_from_slice(&[0, 0, 0]);
    let mut encoder = gif::Encoder::new(writer, width, height, &colours).map_err(other)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(other)?;
    let row = usize::from(width);
    let mut previous: Option<Vec<u8>> = None;
    let mut batch: Vec<Vec<u8>> = Vec::with_capacity(BATCH);
    while let Some(pixels) = frames.next() {
        batch.push(pixels);
        if batch.len() < BATCH && frames.peek().is_some() {
            continue;
        }
        let indexed: Vec<Vec<u8>> = batch
            .par_drain(..)
            .map(|pixels| palette_indices(&quantiser, &pixels, row))
            .collect();
        for indices in indexed {
            let frame = changed_part(&indices, previous.as_deref(), width, height, delay_cs);
            encoder.write_frame(&frame).map_err(other)?;
            previous = Some(indices);
        }
    }
    Ok(())
}

/// Each RGBA pixel's index in the palette, rows in parallel. Runs of one
/// colour are common (the background, bodies): a run's colour is looked up once.
fn palette_indices(quantiser: &ScenePalette, pixels: &[u8], row: usize) -> Vec<u8> {
    pixels
        .par_chunks(4 * row)
        .flat_map_iter(|line| {
            let mut last: Option<(&[u8], u8)> = None;
            line.chunks_exact(4)
                .map(|pixel| match last {
                    Some((colour, index)) if colour == pixel => index,
                    _ => {
                        let index = quantiser.index_of(pixel);
                        last = Some((pixel, index));
                        index
                    }
                })
                .collect::<Vec<u8>>()
        })
        .collect()
}

/// The part of `indices` that differs from `previous` (the whole frame if
/// none): its bounding rectangle, with unchanged pixels transparent.
fn changed_part(
    indices: &[u8],
    previous: Option<&[u8]>,
    width: u16,
    height: u16,
    delay_cs: u16,
) -> gif::Frame<'static> {
    let row = usize::from(width);
    let mut frame = gif::Frame {
        delay: delay_cs,
        dispose: gif::DisposalMethod::Keep,
        transparent: Some(TRANSPARENT),
        ..gif::Frame::default()
    };
    let Some(previous) = previous else {
        frame.width = width;
        frame.height = height;
        frame.buffer = Cow::Owned(indices.to_vec());
        return frame;
    };
    let changed = |index: usize| indices[index] != previous[index];
    let rows: Vec<usize> = (0..usize::from(height))
        .filter(|y| (0..row).any(|x| changed(y * row + x)))
        .collect();
    let (Some(&top), Some(&bottom)) = (rows.first(), rows.last()) else {
        // Nothing changed: one transparent pixel keeps the frame's time.
        frame.width = 1;
        frame.height = 1;
        frame.buffer = Cow::Owned(vec![TRANSPARENT]);
        return frame;
    };
    let columns = |x: usize| (top..=bottom).any(|y| changed(y * row + x));
    let left = (0..row).find(|&x| columns(x)).unwrap_or(0);
    let right = (0..row).rev().find(|&x| columns(x)).unwrap_or(row - 1);
    let mut buffer = Vec::with_capacity((right - left + 1) * (bottom - top + 1));
    for y in top..=bottom {
        for x in left..=right {
            let index = y * row + x;
            buffer.push(if changed(index) {
                indices[index]
            } else {
                TRANSPARENT
            });
        }
    }
    frame.left = left as u16;
    frame.top = top as u16;
    frame.width = (right - left + 1) as u16;
    frame.height = (bottom - top + 1) as u16;
    frame.buffer = Cow::Owned(buffer);
    frame
}

#[cfg(test)]
mod tests {
    use super::{Palette, write_frames};
    use crate::scene::{Style, palette};

    /// A 320×180 frame like a scene: a smooth field over it all and, on it,
    /// one 5×5 body per `colours`, 20 pixels apart.
    fn scene_like(colours: &[[u8; 3]]) -> Vec<u8> {
        let (width, height) = (320usize, 180usize);
        let mut pixels = Vec::with_capacity(width * height * 4);
        for y in 0..height {
            for x in 0..width {
                // A viridis-like ramp: green-blue-purple.
                let t = (x + y) as f32 / (width + height) as f32;
                pixels.extend_from_slice(&[
                    (60.0 + 40.0 * t) as u8,
                    (200.0 - 170.0 * t) as u8,
                    (110.0 + 40.0 * t) as u8,
                    255,
                ]);
            }
        }
        for (k, colour) in colours.iter().enumerate() {
            let (x0, y0) = (10 + 20 * (k % 14), 20 + 40 * (k / 14));
            for y in y0..y0 + 5 {
                for x in x0..x0 + 5 {
                    let at = 4 * (y * width + x);
                    pixels[at..at + 3].copy_from_slice(colour);
                }
            }
        }
        pixels
    }

    /// Bug: the report's GIF washed out the follower colours and drew boid 5
    /// orange like the leader: every boid's colour keeps its own entry.
    #[test]
    fn bug_the_gif_palette_washed_out_the_boid_colours() {
        let scene = palette::Palette::of(Style::Dark);
        let mut colours = vec![scene.leader];
        colours.extend_from_slice(scene.followers);
        let frame = scene_like(&colours);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.gif");
        write_frames(
            &path,
            [320, 180],
            10,
            Palette::Global,
            std::iter::once(frame),
        )
        .unwrap();
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options
            .read_info(std::fs::File::open(&path).unwrap())
            .unwrap();
        let decoded = decoder.read_next_frame().unwrap().unwrap().buffer.to_vec();
        assert_eq!(decoded.len(), 320 * 180 * 4);
        for (k, colour) in colours.iter().enumerate() {
            let (x, y) = (12 + 20 * (k % 14), 22 + 40 * (k / 14));
            let at = 4 * (y * 320 + x);
            let shown = &decoded[at..at + 3];
            let error = shown
                .iter()
                .zip(colour)
                .map(|(a, b)| a.abs_diff(*b))
                .max()
                .unwrap();
            assert!(error <= 4, "boid colour {k} {colour:?} became {shown:?}");
        }
    }
}
