//! CPU twins of shaders/colormap.wgsl (the colour bar itself is drawn on the
//! GPU by shapes.wgsl): `extract` turns its sRGB colours into linear ones with
//! them, and the unit tests check the viridis fit against the reference map.
// Keep in sync with shaders/colormap.wgsl.

/// Viridis in sRGB, t ∈ [0, 1] (clamped).
pub fn viridis_srgb(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0);
    const C: [[f32; 3]; 7] = [
        [0.277_727_33, 0.005_407_344_5, 0.334_099_8],
        [0.105_093_04, 1.404_613_5, 1.384_590_2],
        [-0.330_861_83, 0.214_847_56, 0.095_095_165],
        [-4.634_230_6, -5.799_101, -19.332_441],
        [6.228_27, 14.179_933, 56.690_55],
        [4.776_385, -13.745_145, -65.353_03],
        [-5.435_456, 4.645_852_6, 26.312_435],
    ];
    let mut rgb = [0.0f32; 3];
    for (channel, value) in rgb.iter_mut().enumerate() {
        let mut acc = C[6][channel];
        for row in C[..6].iter().rev() {
            acc = row[channel] + t * acc;
        }
        *value = acc.clamp(0.0, 1.0);
    }
    rgb
}

/// sRGB-encoded channel to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// An sRGB colour (0–255 per channel) as linear RGBA.
pub fn linear_rgba(srgb: [u8; 3], alpha: f32) -> [f32; 4] {
    [
        srgb_to_linear(f32::from(srgb[0]) / 255.0),
        srgb_to_linear(f32::from(srgb[1]) / 255.0),
        srgb_to_linear(f32::from(srgb[2]) / 255.0),
        alpha,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_match_the_reference_colormap() {
        // matplotlib's viridis: #440154 at 0, #21918c at 0.5, #fde725 at 1.
        let references: [(f32, [u8; 3]); 3] = [
            (0.0, [68, 1, 84]),
            (0.5, [33, 145, 140]),
            (1.0, [253, 231, 37]),
        ];
        for (t, expected) in references {
            let rgb = viridis_srgb(t);
            for (value, reference) in rgb.iter().zip(expected) {
                assert!(
                    (value * 255.0 - f32::from(reference)).abs() < 6.0,
                    "t = {t}: {rgb:?} vs {expected:?}"
                );
            }
        }
    }

    #[test]
    fn viridis_is_monotonic_in_lightness() {
        let luminance = |rgb: [f32; 3]| 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
        let mut last = -1.0;
        for step in 0..=100 {
            let l = luminance(viridis_srgb(step as f32 / 100.0));
            assert!(l > last - 1e-3, "lightness drops at {step}");
            last = l;
        }
    }
}
