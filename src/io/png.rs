//! RGBA8 images to PNG files, written to a temporary name and renamed.

use std::path::Path;

/// Encodes tightly packed RGBA8 `pixels` as a PNG.
pub fn encode_rgba(
    width: u32,
    height: u32,
    pixels: &[u8],
) -> Result<Vec<u8>, ::png::EncodingError> {
    // Fastest (fdeflate): frames are many and the encoder shares the two
    // cores with lavapipe; Fast costs ~13 ms per 1280×720 frame here.
    encode(width, height, pixels, ::png::Compression::Fastest)
}

/// Encodes RGBA8 `pixels` as a small PNG (deflate at its best level): for
/// figures, which are few and kept, where frames want speed.
pub fn encode_rgba_small(
    width: u32,
    height: u32,
    pixels: &[u8],
) -> Result<Vec<u8>, ::png::EncodingError> {
    encode(width, height, pixels, ::png::Compression::High)
}

fn encode(
    width: u32,
    height: u32,
    pixels: &[u8],
    compression: ::png::Compression,
) -> Result<Vec<u8>, ::png::EncodingError> {
    let mut bytes = Vec::with_capacity(pixels.len() / 4);
    {
        let mut encoder = ::png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(::png::ColorType::Rgba);
        encoder.set_depth(::png::BitDepth::Eight);
        encoder.set_compression(compression);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(pixels)?;
        writer.finish()?;
    }
    Ok(bytes)
}

/// Writes a PNG file atomically.
pub fn write_rgba(path: &Path, width: u32, height: u32, pixels: &[u8]) -> std::io::Result<()> {
    let bytes = encode_rgba(width, height, pixels).map_err(std::io::Error::other)?;
    crate::io::write_atomically(path, &bytes)
}
