//! `flockfield render` end to end, through the binary.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use crate::common::flockfield;

#[test]
fn render_writes_frames_and_their_times() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let output = flockfield()
        .args([
            "render", "circular", "--t-end", "2", "--fps", "2.5", "--size", "320x192", "--field",
            "flock",
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_success(&output);
    let csv = std::fs::read_to_string(dir.path().join("frames.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines,
        ["frame,t", "0,0", "1,0.4", "2,0.8", "3,1.2", "4,1.6", "5,2"]
    );
    for index in 0..6 {
        let (width, height, pixels) =
            common::read_png(&dir.path().join(format!("frame_{index:05}.png")));
        assert_eq!((width, height), (320, 192));
        assert_eq!(pixels.len(), 320 * 192 * 4);
    }
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names.len(),
        7,
        "six frames and frames.csv, no temporary files: {names:?}"
    );
}

#[test]
fn frame_at_renders_just_those_times() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "20,0,5.5",
            "--size",
            "128x64",
            "--trails",
            "off",
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_success(&output);
    let csv = std::fs::read_to_string(dir.path().join("frames.csv")).unwrap();
    assert_eq!(csv, "frame,t\n0,0\n1,5.5\n2,20\n");
}

#[test]
fn bad_options_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let output = flockfield()
            .args(args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(!output.status.success(), "{args:?} must fail");
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    let stderr = run(&["render", "arrowhead", "--size", "12x"]);
    assert!(stderr.contains("expected WIDTHxHEIGHT"), "{stderr}");
    let stderr = run(&["render", "arrowhead", "--size", "0x100"]);
    assert!(stderr.contains("expected WIDTHxHEIGHT"), "{stderr}");
    let stderr = run(&["render", "arrowhead", "--field", "boid:11"]);
    assert!(
        stderr.contains("boid:11 does not exist: the scenario has boids 1..=10"),
        "{stderr}"
    );
    let stderr = run(&["render", "arrowhead", "--field", "sideways"]);
    assert!(stderr.contains("unknown field mode `sideways`"), "{stderr}");
    let stderr = run(&["render", "arrowhead", "--fps", "0"]);
    assert!(stderr.contains("--fps is 0"), "{stderr}");
    let stderr = run(&["render", "arrowhead", "--trails", "maybe"]);
    assert!(stderr.contains("use on or off"), "{stderr}");
}

#[test]
fn no_adapter_is_a_clear_error_not_a_panic() {
    // No backend at all: wgpu finds no adapter.
    let dir = tempfile::tempdir().unwrap();
    let output = flockfield()
        .args(["render", "arrowhead", "--frame-at", "0"])
        .arg("--out")
        .arg(dir.path())
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("no GPU adapter found"), "{stderr}");
    assert!(stderr.contains("mesa-vulkan-drivers"), "{stderr}");
}

#[test]
fn render_prediction_on_draws_the_predicted_paths_from_each_frame() {
    if common::gpu().is_none() {
        return;
    }
    let render = |prediction: &str| {
        let dir = tempfile::tempdir().unwrap();
        let output = flockfield()
            .args([
                "render",
                "arrowhead",
                "--frame-at",
                "4,30",
                "--size",
                "320x180",
                "--field",
                "off",
                "--prediction",
                prediction,
            ])
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        common::assert_success(&output);
        (0..2)
            .map(|index| common::read_png(&dir.path().join(format!("frame_{index:05}.png"))).2)
            .collect::<Vec<_>>()
    };
    let on = render("on");
    let off = render("off");
    for (index, (on, off)) in on.iter().zip(&off).enumerate() {
        let changed = common::changed_pixels(on, off);
        assert!(
            changed > 300,
            "frame {index}: the prediction changed {changed} pixels"
        );
    }
    // Each frame draws the prediction from its own state: the frames differ where it is drawn.
    let changed = |frame: usize| common::changed_pixels(&on[frame], &off[frame]);
    assert_ne!(changed(0), changed(1));

    let output = flockfield()
        .args(["render", "arrowhead", "--prediction", "maybe", "--out", "x"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--prediction"), "{stderr}");
}

/// The frames of a GIF as a viewer shows them: each drawn over the one
/// before at its offset, transparent pixels keeping what was there.
fn decode_gif(path: &std::path::Path, [width, height]: [u16; 2]) -> Vec<Vec<u8>> {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    assert_eq!((decoder.width(), decoder.height()), (width, height));
    let (width, height) = (usize::from(width), usize::from(height));
    let mut canvas = vec![0u8; width * height * 4];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let (left, top) = (usize::from(frame.left), usize::from(frame.top));
        let w = usize::from(frame.width);
        assert!(left + w <= width && top + usize::from(frame.height) <= height);
        for (index, pixel) in frame.buffer.chunks_exact(4).enumerate() {
            if pixel[3] == 0 {
                continue;
            }
            let (x, y) = (left + index % w, top + index / w);
            canvas[(y * width + x) * 4..(y * width + x) * 4 + 4].copy_from_slice(pixel);
        }
        frames.push(canvas.clone());
    }
    frames
}

#[test]
fn render_gif_writes_the_same_frames_as_an_animation() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let gif_path = dir.path().join("run.gif");
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "0,5,10",
            "--size",
            "160x90",
        ])
        .arg("--out")
        .arg(dir.path().join("frames"))
        .arg("--gif")
        .arg(&gif_path)
        .output()
        .unwrap();
    common::assert_success(&output);
    // The default (one palette, changed rectangles) and a palette per frame.
    let per_frame = dir.path().join("per_frame.gif");
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "0,5,10",
            "--size",
            "160x90",
            "--gif-palette",
            "frame",
            "--gif",
        ])
        .arg(&per_frame)
        .output()
        .unwrap();
    common::assert_success(&output);
    for (path, tolerance) in [(&gif_path, 4.0), (&per_frame, 4.0)] {
        let frames = decode_gif(path, [160, 90]);
        assert_eq!(frames.len(), 3);
        // Each GIF frame is its PNG frame within the palette's rounding.
        for (index, gif_frame) in frames.iter().enumerate() {
            let (_, _, png) =
                common::read_png(&dir.path().join(format!("frames/frame_{index:05}.png")));
            let mean: f64 = gif_frame
                .iter()
                .zip(&png)
                .map(|(a, b)| f64::from(a.abs_diff(*b)))
                .sum::<f64>()
                / png.len() as f64;
            eprintln!(
                "{}: frame {index}: mean difference {mean:.2}",
                path.display()
            );
            assert!(mean < tolerance, "frame {index}: mean difference {mean}");
        }
    }
    // One palette and only what changed: smaller.
    let (global, whole) = (
        std::fs::metadata(&gif_path).unwrap().len(),
        std::fs::metadata(&per_frame).unwrap().len(),
    );
    assert!(global < whole, "{global} vs {whole} bytes");
    // A GIF alone (no frames), and nothing at all is refused.
    let alone = dir.path().join("alone.gif");
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "0",
            "--size",
            "64x36",
            "--gif",
        ])
        .arg(&alone)
        .output()
        .unwrap();
    common::assert_success(&output);
    assert!(alone.exists());
    let output = flockfield().args(["render", "arrowhead"]).output().unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--out"));
}

/// The H.264 samples of an MP4 as Annex B, one packet per NAL unit: the
/// `avcC` parameter sets first, then the `mdat` box's length-prefixed NAL
/// units (a test-sized demuxer: enough for what `render --mp4` writes).
fn annex_b_packets(mp4: &[u8]) -> Vec<Vec<u8>> {
    let start = |nal: &[u8]| [&[0u8, 0, 0, 1][..], nal].concat();
    let mut packets = Vec::new();
    // avcC: version, profile, compatibility, level, 0xFF (length size), then SPS and PPS lists.
    let avcc = mp4
        .windows(4)
        .position(|w| w == b"avcC")
        .expect("an avcC box")
        + 4;
    let mut at = avcc + 5;
    let sps_count = usize::from(mp4[at] & 0x1f);
    at += 1;
    for _ in 0..sps_count {
        let len = usize::from(u16::from_be_bytes([mp4[at], mp4[at + 1]]));
        packets.push(start(&mp4[at + 2..at + 2 + len]));
        at += 2 + len;
    }
    let pps_count = usize::from(mp4[at]);
    at += 1;
    for _ in 0..pps_count {
        let len = usize::from(u16::from_be_bytes([mp4[at], mp4[at + 1]]));
        packets.push(start(&mp4[at + 2..at + 2 + len]));
        at += 2 + len;
    }
    // Top-level boxes: size (u32, big-endian), type.
    let mut offset = 0;
    while offset + 8 <= mp4.len() {
        let size = u32::from_be_bytes(mp4[offset..offset + 4].try_into().unwrap()) as usize;
        let kind = &mp4[offset + 4..offset + 8];
        assert!(size >= 8, "box size {size}");
        if kind == b"mdat" {
            let mut nal = offset + 8;
            while nal + 4 <= offset + size {
                let len = u32::from_be_bytes(mp4[nal..nal + 4].try_into().unwrap()) as usize;
                packets.push(start(&mp4[nal + 4..nal + 4 + len]));
                nal += 4 + len;
            }
        }
        offset += size;
    }
    packets
}

#[test]
fn render_mp4_writes_the_same_frames_as_h264() {
    if common::gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mp4_path = dir.path().join("run.mp4");
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "0,5,10,15",
            "--size",
            "320x180",
        ])
        .arg("--out")
        .arg(dir.path().join("frames"))
        .arg("--mp4")
        .arg(&mp4_path)
        .output()
        .unwrap();
    common::assert_success(&output);
    let bytes = std::fs::read(&mp4_path).unwrap();
    assert_eq!(&bytes[4..8], b"ftyp");
    // Fast start: the index (moov) before the data (mdat).
    let moov = bytes.windows(4).position(|w| w == b"moov").unwrap();
    let mdat = bytes.windows(4).position(|w| w == b"mdat").unwrap();
    assert!(moov < mdat, "moov at {moov}, mdat at {mdat}");
    // Decoded by openh264's decoder: 4 frames of 320 × 180, each near its PNG.
    let mut decoder = openh264::decoder::Decoder::new().unwrap();
    let mut frames = Vec::new();
    for packet in annex_b_packets(&bytes) {
        if let Some(picture) = decoder.decode(&packet).unwrap() {
            use openh264::formats::YUVSource as _;
            assert_eq!(picture.dimensions(), (320, 180));
            let mut rgba = vec![0u8; 320 * 180 * 4];
            picture.write_rgba8(&mut rgba);
            frames.push(rgba);
        }
    }
    for picture in decoder.flush_remaining().unwrap() {
        let mut rgba = vec![0u8; 320 * 180 * 4];
        picture.write_rgba8(&mut rgba);
        frames.push(rgba);
    }
    assert_eq!(frames.len(), 4);
    for (index, frame) in frames.iter().enumerate() {
        let (_, _, png) =
            common::read_png(&dir.path().join(format!("frames/frame_{index:05}.png")));
        let mean: f64 = frame
            .iter()
            .zip(&png)
            .enumerate()
            .filter(|(byte, _)| byte % 4 != 3)
            .map(|(_, (a, b))| f64::from(a.abs_diff(*b)))
            .sum::<f64>()
            / (png.len() as f64 * 0.75);
        // Lossy 4:2:0 at ~0.12 bit per pixel: a few levels on average.
        assert!(mean < 7.0, "frame {index}: mean difference {mean}");
        eprintln!("frame {index}: mean difference {mean:.2}");
    }
    // An odd size is refused before anything renders, with the fix.
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "0",
            "--size",
            "321x180",
            "--mp4",
        ])
        .arg(dir.path().join("odd.mp4"))
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("even width and height") && stderr.contains("322x180"),
        "{stderr}"
    );
    assert!(!dir.path().join("odd.mp4").exists());
}
