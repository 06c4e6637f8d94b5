//! How a frame is drawn: the field mode, the view settings the panel edits, the style.

use crate::render::camera::ScreenRect;
use crate::render::colormap::Colormap;

/// What the heat map shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldMode {
    /// No heat map.
    Off,
    /// The field felt by one boid (0-based; 0, the leader, is the default).
    Boid(usize),
    /// The minimum over the flock (every valley, like the paper's Fig. 3).
    Flock,
}

/// How a frame is drawn (the UI's View section edits these).
#[derive(Clone, Debug, PartialEq)]
pub struct ViewSettings {
    /// Heat-map mode.
    pub field: FieldMode,
    /// log10 of the colour range's ends; `None`: chosen from the first frame.
    pub field_log10_range: Option<[f32; 2]>,
    /// Iso-contour lines.
    pub contours: bool,
    /// Contour lines per decade.
    pub contours_per_decade: f32,
    /// Past positions.
    pub trails: bool,
    /// The protective circles r_v.
    pub protective_circles: bool,
    /// Ghost targets and the lines to them.
    pub ghost_targets: bool,
    /// The colour bar with its scale.
    pub colorbar: bool,
    /// The boid drawn highlighted (0-based), if any.
    pub highlighted: Option<usize>,
    /// The predicted paths and their markers (and the pinned run's).
    pub predicted_paths: bool,
    /// The heat map's colour map (the paper style uses light greys instead).
    pub colormap: Colormap,
    /// Dark (the window's) or paper (white, dark lines, for figures).
    pub style: Style,
    /// How the outside of the domain of L is drawn.
    pub outside: Outside,
    /// Each boid's number next to it.
    pub labels: bool,
    /// The simulated time at the top left (headless frames and videos).
    pub timestamp: bool,
    /// Added to the time shown (a recording starts its run at 0 from a later state).
    pub timestamp_offset_secs: f64,
    /// A legend at the bottom left.
    pub legend: bool,
    /// The scene editor's handles: each boid's start and heading, each
    /// follower's ghost slot (`app::scene_handles` drags them).
    pub scene_handles: bool,
    /// The part of the target left visible by the window's panels (pixels):
    /// the colour bar and the legend are laid out inside it. `None`: the
    /// whole target (headless frames and videos).
    pub chrome_area: Option<ScreenRect>,
}

/// The look of a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Style {
    /// Dark background, the colour map at full strength (the window's).
    #[default]
    Dark,
    /// White background, light-grey field, dark lines: like the paper's Figs. 4 and 6.
    Paper,
}

impl Style {
    /// The name in the CLI and the panel.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dark => "dark",
            Self::Paper => "paper",
        }
    }

    /// Parses `dark` or `paper`.
    pub fn parse(text: &str) -> Result<Self, String> {
        [Self::Dark, Self::Paper]
            .into_iter()
            .find(|style| style.name() == text)
            .ok_or_else(|| format!("unknown style `{text}`: use dark or paper"))
    }

    /// The colour the frame is cleared to (linear).
    pub fn background(self) -> [f64; 4] {
        match self {
            // sRGB (0.06, 0.065, 0.08).
            Self::Dark => [0.004_9, 0.005_4, 0.007_1, 1.0],
            Self::Paper => [1.0, 1.0, 1.0, 1.0],
        }
    }
}

/// How the outside of the domain of L is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Outside {
    /// A faint tint, the domain's edge outlined (the window's).
    #[default]
    Tint,
    /// Saturated magenta stripes.
    Hatch,
}

impl Outside {
    /// The name in the CLI (`--outside`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Tint => "tint",
            Self::Hatch => "hatch",
        }
    }

    /// Parses `tint` or `hatch`.
    pub fn parse(text: &str) -> Result<Self, String> {
        [Self::Tint, Self::Hatch]
            .into_iter()
            .find(|outside| outside.name() == text)
            .ok_or_else(|| format!("unknown --outside `{text}`: use tint or hatch"))
    }
}

impl ViewSettings {
    /// The colour map the heat map uses (the paper style's own greys).
    pub fn effective_colormap(&self) -> Colormap {
        match self.style {
            Style::Dark => self.colormap,
            Style::Paper => Colormap::Paper,
        }
    }
}

impl Default for ViewSettings {
    fn default() -> Self {
        Self {
            field: FieldMode::Boid(0),
            field_log10_range: None,
            contours: true,
            contours_per_decade: 4.0,
            trails: true,
            protective_circles: false,
            ghost_targets: true,
            colorbar: true,
            highlighted: None,
            predicted_paths: true,
            colormap: Colormap::Viridis,
            style: Style::Dark,
            outside: Outside::Tint,
            labels: false,
            timestamp: false,
            timestamp_offset_secs: 0.0,
            legend: false,
            scene_handles: false,
            chrome_area: None,
        }
    }
}
