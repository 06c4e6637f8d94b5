//! CPU twins of shaders/colormap.wgsl (the colour bar itself is drawn on the
//! GPU by shapes.wgsl): `extract` turns its sRGB colours into linear ones with
//! them, and the unit tests check the viridis fit against the reference map.
// Keep in sync with shaders/colormap.wgsl.

/// The heat map's colour maps (the index is the shaders' `COLORMAP_*`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Colormap {
    /// matplotlib's viridis: perceptually uniform, blue–green–yellow (the default).
    #[default]
    Viridis = 0,
    /// matplotlib's magma: perceptually uniform, black–purple–cream.
    Magma = 1,
    /// matplotlib's inferno: perceptually uniform, black–red–yellow.
    Inferno = 2,
    /// Light greys (0.8 to 1.0), the paper style's.
    Paper = 3,
}

impl Colormap {
    /// The maps a user picks from (the paper style picks its own).
    pub const CHOICES: [Self; 3] = [Self::Viridis, Self::Magma, Self::Inferno];

    /// The name in the CLI and the panel.
    pub fn name(self) -> &'static str {
        match self {
            Self::Viridis => "viridis",
            Self::Magma => "magma",
            Self::Inferno => "inferno",
            Self::Paper => "paper",
        }
    }

    /// Parses a name of [`Self::CHOICES`].
    pub fn parse(text: &str) -> Result<Self, String> {
        Self::CHOICES
            .into_iter()
            .find(|map| map.name() == text)
            .ok_or_else(|| format!("unknown colour map `{text}`: use viridis, magma or inferno"))
    }

    /// The colour of t ∈ [0, 1] (clamped), sRGB-encoded.
    pub fn srgb(self, t: f32) -> [f32; 3] {
        let t = t.clamp(0.0, 1.0);
        let table = match self {
            Self::Viridis => &VIRIDIS,
            Self::Magma => &MAGMA,
            Self::Inferno => &INFERNO,
            Self::Paper => return [0.80 + 0.20 * t; 3],
        };
        let mut rgb = [0.0f32; 3];
        for (channel, value) in rgb.iter_mut().enumerate() {
            let mut acc = table[6][channel];
            for row in table[..6].iter().rev() {
                acc = row[channel] + t * acc;
            }
            *value = acc.clamp(0.0, 1.0);
        }
        rgb
    }
}

/// Degree-6 polynomial fits (Matt Zucker's, CC0), constant term first.
type Table = [[f32; 3]; 7];

const VIRIDIS: Table = [
    [0.277_727_33, 0.005_407_344_5, 0.334_099_8],
    [0.105_093_04, 1.404_613_5, 1.384_590_2],
    [-0.330_861_83, 0.214_847_56, 0.095_095_165],
    [-4.634_230_6, -5.799_101, -19.332_441],
    [6.228_27, 14.179_933, 56.690_55],
    [4.776_385, -13.745_145, -65.353_03],
    [-5.435_456, 4.645_852_6, 26.312_435],
];

const MAGMA: Table = [
    [-0.002_136_485, -0.000_749_655_05, -0.005_386_128],
    [0.251_660_54, 0.677_523_24, 2.494_026_7],
    [8.353_717, -3.577_719_4, 0.314_467_9],
    [-27.668_733, 14.264_731, -13.649_213],
    [52.176_14, -27.943_607, 12.944_169],
    [-50.768_524, 29.046_583, 4.234_153],
    [18.655_705, -11.489_774, -5.601_961_6],
];

const INFERNO: Table = [
    [0.000_218_940_37, 0.001_651_004_6, -0.019_480_899],
    [0.106_513_42, 0.563_956_44, 3.932_712_3],
    [11.602_493, -3.972_854, -15.942_394],
    [-41.703_995, 17.436_4, 44.354_145],
    [77.162_94, -33.402_36, -81.807_31],
    [-71.319_43, 32.626_064, 73.209_52],
    [25.131_126, -12.242_669, -23.070_326],
];

/// Viridis in sRGB, t ∈ [0, 1] (clamped).
pub fn viridis_srgb(t: f32) -> [f32; 3] {
    Colormap::Viridis.srgb(t)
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
    fn magma_and_inferno_match_the_reference_colormaps() {
        // matplotlib: magma #000004, #b73779, #fcfdbf; inferno #000004, #bc3754, #fcffa4.
        let references: [(Colormap, f32, [u8; 3]); 6] = [
            (Colormap::Magma, 0.0, [0, 0, 4]),
            (Colormap::Magma, 0.5, [183, 55, 121]),
            (Colormap::Magma, 1.0, [252, 253, 191]),
            (Colormap::Inferno, 0.0, [0, 0, 4]),
            (Colormap::Inferno, 0.5, [188, 55, 84]),
            (Colormap::Inferno, 1.0, [252, 255, 164]),
        ];
        for (map, t, expected) in references {
            let rgb = map.srgb(t);
            for (value, reference) in rgb.iter().zip(expected) {
                assert!(
                    (value * 255.0 - f32::from(reference)).abs() < 8.0,
                    "{map:?} t = {t}: {rgb:?} vs {expected:?}"
                );
            }
        }
    }

    #[test]
    fn every_map_is_monotonic_in_lightness() {
        let luminance = |rgb: [f32; 3]| 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
        for map in Colormap::CHOICES.into_iter().chain([Colormap::Paper]) {
            let mut last = -1.0;
            for step in 0..=100 {
                let l = luminance(map.srgb(step as f32 / 100.0));
                assert!(l > last - 1e-3, "{map:?}: lightness drops at {step}");
                last = l;
            }
        }
    }

    #[test]
    fn names_parse_back() {
        for map in Colormap::CHOICES {
            assert_eq!(Colormap::parse(map.name()), Ok(map));
        }
        let error = Colormap::parse("jet").unwrap_err();
        assert!(error.contains("viridis, magma or inferno"), "{error}");
    }
}
