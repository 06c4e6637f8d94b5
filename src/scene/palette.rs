//! The styles' colours: ink, fills, the leader and one colour per follower.

use crate::scene::*;

/// The colours of a style (sRGB).
#[derive(Clone, Debug)]
pub struct Palette {
    /// Lines: obstacle edges, rings, outlines of the domain.
    pub ink: [u8; 3],
    /// Text (the colour bar's labels).
    pub text: [u8; 3],
    /// Behind labels.
    pub label_backdrop: [u8; 3],
    /// Obstacle disks.
    pub obstacle_fill: [u8; 3],
    /// The leader's body.
    pub leader: [u8; 3],
    /// The followers' bodies, trails, ghost targets and numbers (cycled).
    pub followers: &'static [[u8; 3]],
    /// Wheels and windscreens.
    pub wheels: [u8; 3],
    /// A thin rim around each wheel and the followers' outline, so that dark
    /// wheels read on a dark background.
    pub rim: [u8; 3],
    /// The outline of the leader's body.
    pub leader_outline: [u8; 3],
    /// The heat map's tint outside the domain of L (`shaders/heatmap.wgsl`'s
    /// tint, in sRGB bytes), for the legend's swatch.
    pub outside: [u8; 3],
}

/// Light, distinct hues that read on every colour map and on the dark
/// background (ColorBrewer's Set3 less its orange, which is the leader's).
const FOLLOWERS_DARK: [[u8; 3]; 10] = [
    [141, 211, 199],
    [255, 255, 179],
    [190, 186, 218],
    [251, 128, 114],
    [128, 177, 211],
    [179, 222, 105],
    [252, 205, 229],
    [217, 217, 217],
    [188, 128, 189],
    [204, 235, 197],
];

/// Dark, distinct hues for white paper (Tableau 10 less its orange).
const FOLLOWERS_PAPER: [[u8; 3]; 9] = [
    [31, 119, 180],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

impl Palette {
    /// The palette of `style`.
    pub fn of(style: Style) -> Self {
        match style {
            Style::Dark => Self {
                ink: [210, 214, 230],
                text: [235, 235, 235],
                label_backdrop: [10, 10, 14],
                obstacle_fill: [44, 46, 56],
                leader: [255, 140, 0],
                followers: &FOLLOWERS_DARK,
                wheels: [22, 22, 26],
                rim: [170, 172, 184],
                leader_outline: [255, 255, 255],
                outside: [56, 54, 64],
            },
            Style::Paper => Self {
                ink: [30, 30, 34],
                text: [20, 20, 24],
                label_backdrop: [255, 255, 255],
                obstacle_fill: [150, 152, 160],
                leader: [255, 127, 14],
                followers: &FOLLOWERS_PAPER,
                wheels: [20, 20, 24],
                rim: [20, 20, 24],
                leader_outline: [0, 0, 0],
                outside: [232, 227, 235],
            },
        }
    }

    /// Boid `i`'s colour (0 is the leader).
    pub fn boid(&self, i: usize) -> [u8; 3] {
        self.boid_led_by(i, 0)
    }

    /// Boid `i`'s colour with boid `leader` leading: the leader's colour goes
    /// with the lead, and the old leader (boid 0) takes the colour the new one
    /// had, so every other boid keeps its own.
    pub fn boid_led_by(&self, i: usize, leader: usize) -> [u8; 3] {
        if i == leader {
            return self.leader;
        }
        let slot = if i == 0 { leader } else { i };
        self.followers[(slot.max(1) - 1) % self.followers.len()]
    }

    /// Boid `i`'s colour with several flocks: each flock's leader its own
    /// colour (flock 1's is the one leader's), its followers the palette's
    /// colours drawn halfway towards it, so a flock reads as one family.
    pub fn boid_in_flock(&self, i: usize, flock: usize, leads: bool) -> [u8; 3] {
        const OTHER_LEADERS: [[u8; 3]; 4] =
            [[30, 100, 230], [30, 160, 70], [170, 60, 200], [200, 40, 90]];
        let head = if flock == 0 {
            self.leader
        } else {
            OTHER_LEADERS[(flock - 1) % OTHER_LEADERS.len()]
        };
        if leads {
            return head;
        }
        let own = self.followers[i % self.followers.len()];
        [0, 1, 2].map(|c| ((u16::from(own[c]) + u16::from(head[c])) / 2) as u8)
    }
}
