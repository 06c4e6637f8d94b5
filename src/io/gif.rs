//! Animated GIFs of rendered frames (the `gif` crate): one palette per frame,
//! quantised by NeuQuant (`Frame::from_rgba_speed`), looping forever; written
//! to a temporary name and renamed when complete. Quantising is the cost
//! (~100 ms a 1280×720 frame here), so frames are quantised in batches on
//! rayon's threads and written in order.

use std::io::{BufWriter, Write as _};
use std::path::Path;

use rayon::prelude::*;

/// NeuQuant's speed (1 best … 30 fastest): 10 is the crate's default balance.
const QUANTISER_SPEED: i32 = 10;
/// Frames quantised together.
const BATCH: usize = 4;

/// Writes `frames` (RGBA8, `size`) as an animated GIF, each shown `delay_cs`
/// hundredths of a second.
pub fn write_frames(
    path: &Path,
    size: [u32; 2],
    delay_cs: u16,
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
    let temp = crate::config::temporary_beside(path, ".gif.part")?;
    let mut writer = BufWriter::new(temp);
    {
        let mut encoder = gif::Encoder::new(&mut writer, width, height, &[])
            .map_err(|error| std::io::Error::other(error.to_string()))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|error| std::io::Error::other(error.to_string()))?;
        let mut batch: Vec<Vec<u8>> = Vec::with_capacity(BATCH);
        let mut frames = frames.peekable();
        while let Some(pixels) = frames.next() {
            batch.push(pixels);
            if batch.len() < BATCH && frames.peek().is_some() {
                continue;
            }
            let quantised: Vec<gif::Frame<'static>> = batch
                .par_drain(..)
                .map(|mut pixels| {
                    let mut frame =
                        gif::Frame::from_rgba_speed(width, height, &mut pixels, QUANTISER_SPEED);
                    frame.delay = delay_cs;
                    frame
                })
                .collect();
            for frame in &quantised {
                encoder
                    .write_frame(frame)
                    .map_err(|error| std::io::Error::other(error.to_string()))?;
            }
        }
    }
    writer.flush()?;
    let temp = writer.into_inner().map_err(|error| error.into_error())?;
    temp.persist(path).map_err(|error| error.error)?;
    Ok(())
}
