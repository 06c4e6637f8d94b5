//! MP4 video of rendered frames: H.264 from the `openh264` crate (Cisco's
//! encoder, built from source by its `-sys` crate, BSD-2) in an MP4
//! container from `muxide` (pure Rust, fast start: the index before the
//! data, so a browser plays it at once); written to a temporary name and
//! renamed when complete.
//!
//! How it works: each RGBA8 frame becomes limited-range BT.601 YUV 4:2:0
//! (which the stream's VUI declares, so players convert it back the same
//! way), is encoded with every frame kept (no rate-control frame skipping)
//! and a key frame every two seconds of video, and is written with its
//! presentation time: frame k at k / fps, one simulated second per second.

use std::io::{BufWriter, Write as _};
use std::path::Path;

use muxide::api::{MuxerBuilder, VideoCodec};
use openh264::OpenH264API;
use openh264::encoder::{
    BitRate, Encoder, EncoderConfig, FrameRate, FrameType, IntraFramePeriod, RateControlMode,
    VuiConfig,
};
use openh264::formats::{RgbaSliceU8, YUVBuffer};

/// Bits per pixel per frame of the target rate: the scenes are flat colours
/// and thin lines, sharp at about a tenth of a bit per pixel.
const BITS_PER_PIXEL: f64 = 0.12;

/// Why `size` cannot be an H.264 4:2:0 frame, if it cannot.
pub fn check_size(size: [u32; 2]) -> Result<(), String> {
    if size[0] % 2 == 1 || size[1] % 2 == 1 {
        return Err(format!(
            "an MP4 (H.264, 4:2:0) needs an even width and height, not {}x{}: try {}x{}",
            size[0],
            size[1],
            size[0] + size[0] % 2,
            size[1] + size[1] % 2
        ));
    }
    if size[0] < 16 || size[1] < 16 {
        return Err(format!(
            "an MP4 frame must be at least 16x16, not {}x{}",
            size[0], size[1]
        ));
    }
    Ok(())
}

/// Writes `frames` (RGBA8, `size`) as an H.264 MP4 at `fps` frames per second.
pub fn write_frames(
    path: &Path,
    size: [u32; 2],
    fps: f64,
    frames: impl Iterator<Item = Vec<u8>>,
) -> std::io::Result<()> {
    let invalid = |message: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, message);
    check_size(size).map_err(invalid)?;
    let fail = |error: &dyn std::fmt::Display| std::io::Error::other(error.to_string());
    let [width, height] = size;
    let pixels = f64::from(width) * f64::from(height);
    let bitrate = (pixels * fps * BITS_PER_PIXEL).clamp(200_000.0, 40_000_000.0) as u32;
    let config = EncoderConfig::new()
        .bitrate(BitRate::from_bps(bitrate))
        .max_frame_rate(FrameRate::from_hz(fps as f32))
        .rate_control_mode(RateControlMode::Quality)
        .skip_frames(false)
        .intra_frame_period(IntraFramePeriod::from_num_frames(
            (2.0 * fps).round().max(1.0) as u32,
        ))
        .vui(VuiConfig::bt601());
    let mut encoder =
        Encoder::with_api_config(OpenH264API::from_source(), config).map_err(|e| fail(&e))?;
    let temp = crate::io::temporary_beside(path, ".mp4.part")?;
    let mut writer = BufWriter::new(temp);
    {
        let mut muxer = MuxerBuilder::new(&mut writer)
            .video(VideoCodec::H264, width, height, fps)
            .build()
            .map_err(|e| fail(&e))?;
        let mut bitstream = Vec::new();
        for (index, frame) in frames.enumerate() {
            if frame.len() != (pixels as usize) * 4 {
                return Err(invalid(format!(
                    "frame {index} has {} bytes, not {} ({width}x{height} RGBA)",
                    frame.len(),
                    pixels as usize * 4
                )));
            }
            let yuv = YUVBuffer::from_rgba8_source(RgbaSliceU8::new(
                &frame,
                (width as usize, height as usize),
            ));
            let encoded = encoder.encode(&yuv).map_err(|e| fail(&e))?;
            let key = matches!(encoded.frame_type(), FrameType::IDR | FrameType::I);
            bitstream.clear();
            encoded.write_vec(&mut bitstream);
            muxer
                .write_video(index as f64 / fps, &bitstream, key)
                .map_err(|e| fail(&e))?;
        }
        muxer.finish().map_err(|e| fail(&e))?;
    }
    writer.flush()?;
    let temp = writer.into_inner().map_err(|error| error.into_error())?;
    temp.persist(path).map_err(|error| error.error)?;
    Ok(())
}
