//! Formation presets: the ghost-target offsets (a_i, b_i) of the followers.
//!
//! How it works: follower i chases its mobile ghost target at
//! (x_1 − a_i, y_1 − b_i) (paper Section 3.1.1, Fig. 2), so a formation is just
//! the list of offsets for boids 2..n. Presets generate that list from a few
//! numbers; `custom` takes it verbatim. `arrowhead` with spacing 3 is exactly
//! Table 1; `circle` with radius 7 and Table 2's angles is exactly Table 2.

use serde::{Deserialize, Serialize};

use crate::sim::params::spec;
use crate::sim::problem::{Problem, Problems, Validity};

/// The shape of a formation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FormationPreset {
    /// Rows k = 1, 2, … behind the leader, row k holding k + 1 boids `spacing` apart (Table 1).
    #[default]
    Arrowhead,
    /// A circle of radius `radius` around the leader (Table 2).
    Circle,
    /// Abreast: one line through the leader, across the direction of travel.
    Line,
    /// In single file behind the leader.
    Column,
    /// The two outer arms of the arrowhead only.
    #[serde(alias = "v")]
    Wedge,
    /// Rows of `columns` boids behind the leader.
    Grid,
    /// The offsets listed in `offsets`.
    Custom,
}

impl FormationPreset {
    /// Every preset, in the order a UI lists them.
    pub const ALL: [Self; 7] = [
        Self::Arrowhead,
        Self::Circle,
        Self::Line,
        Self::Column,
        Self::Wedge,
        Self::Grid,
        Self::Custom,
    ];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Arrowhead => "arrowhead",
            Self::Circle => "circle",
            Self::Line => "line",
            Self::Column => "column",
            Self::Wedge => "wedge",
            Self::Grid => "grid",
            Self::Custom => "custom",
        }
    }
}

/// How the offsets turn with the flock (`formation.rotate`; equations in `sim::potential`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FormationRotate {
    /// The paper's offsets, never turned.
    #[default]
    Fixed,
    /// Turned by a formation heading ψ of its own that descends L towards t_13.
    Formation,
    /// Turned by the leader's heading θ_1 (shows why that alone does not converge).
    LeaderHeading,
}

impl FormationRotate {
    /// Every choice, in the order a UI lists them.
    pub const ALL: [Self; 3] = [Self::Fixed, Self::Formation, Self::LeaderHeading];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Formation => "formation",
            Self::LeaderHeading => "leader_heading",
        }
    }
}

/// How the ghost-target offsets are given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FormationSpec {
    /// The shape (default: `arrowhead`).
    pub preset: FormationPreset,
    /// Distance between neighbouring slots for `arrowhead`, `line`, `column`, `wedge`, `grid` (length units, default: 3, > 0).
    pub spacing: f64,
    /// Circle radius κ for `circle` (length units, default: 7, > 0).
    pub radius: f64,
    /// Angles of the followers on the circle (degrees, default: evenly spaced from 180°/(n−1)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angles_deg: Option<Vec<f64>>,
    /// Boids per row for `grid` (default: 3, ≥ 1).
    pub columns: usize,
    /// Offsets (a_i, b_i) of boids 2..n for `custom` (length units).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub offsets: Vec<[f64; 2]>,
    /// How the offsets turn with the flock (default: `fixed`, the paper's).
    pub rotate: FormationRotate,
    /// κ_ψ of `rotate = "formation"` (default: 100, > 0).
    pub rotate_stiffness: f64,
    /// k_ψ of `rotate = "formation"` (1/s, default: 0.1, > 0).
    pub rotate_rate: f64,
}

impl Default for FormationSpec {
    fn default() -> Self {
        Self {
            preset: FormationPreset::Arrowhead,
            spacing: spec::SPACING.default.scalar(),
            radius: spec::RADIUS.default.scalar(),
            angles_deg: None,
            columns: spec::COLUMNS.default.scalar() as usize,
            offsets: Vec::new(),
            rotate: FormationRotate::Fixed,
            rotate_stiffness: spec::ROTATE_STIFFNESS.default.scalar(),
            rotate_rate: spec::ROTATE_RATE.default.scalar(),
        }
    }
}

impl FormationSpec {
    /// A custom formation with the given offsets of boids 2..n.
    pub fn custom(offsets: Vec<[f64; 2]>) -> Self {
        Self {
            preset: FormationPreset::Custom,
            offsets,
            ..Self::default()
        }
    }

    /// The offsets (a_i, b_i) for all `boid_count` boids with boid 1 leading;
    /// entry 0 (the leader) is (0, 0).
    ///
    /// Keys in problems are relative to the formation table (`spacing`, `offsets`, …).
    pub fn offsets(&self, boid_count: usize) -> Result<Vec<[f64; 2]>, Problems> {
        self.offsets_led_by(boid_count, 0)
    }

    /// The offsets (a_i, b_i) for all `boid_count` boids with boid `leader`
    /// (0-based) leading: the preset's (or the list's) follower slots go to the
    /// other boids in their order, and the leader's entry is (0, 0).
    pub fn offsets_led_by(
        &self,
        boid_count: usize,
        leader: usize,
    ) -> Result<Vec<[f64; 2]>, Problems> {
        let follower_count = boid_count.saturating_sub(1);
        let mut problems = Problems::default();
        let spacing = self.spacing;
        // The preset's own size (the other one is kept but unused).
        let size = match self.preset {
            FormationPreset::Custom => None,
            FormationPreset::Circle => Some((&spec::RADIUS, self.radius)),
            _ => Some((&spec::SPACING, spacing)),
        };
        if let Some((size_spec, value)) = size {
            let key = size_spec.key.trim_start_matches("formation.");
            problems.check(key, value, &size_spec.valid, size_spec.meaning);
        }
        if self.preset != FormationPreset::Custom && !self.offsets.is_empty() {
            problems.push(Problem::new(
                "offsets",
                format!(
                    "is given with preset = \"{}\"; set preset = \"custom\" to use the listed offsets, or remove them",
                    self.preset.name()
                ),
            ));
        }
        if self.angles_deg.is_some() && self.preset != FormationPreset::Circle {
            problems.push(Problem::new(
                "angles_deg",
                format!(
                    "only applies to preset = \"circle\", not \"{}\"; remove it",
                    self.preset.name()
                ),
            ));
        }
        let followers = self.follower_offsets(follower_count, boid_count, &mut problems);
        let mut offsets = Vec::with_capacity(boid_count);
        offsets.extend(followers);
        if boid_count > 0 {
            offsets.insert(leader.min(offsets.len()), [0.0, 0.0]);
        }
        problems.into_result(offsets)
    }

    /// The followers' offsets of the preset, in order.
    fn follower_offsets(
        &self,
        follower_count: usize,
        boid_count: usize,
        problems: &mut Problems,
    ) -> Vec<[f64; 2]> {
        let spacing = self.spacing;
        let mut followers: Vec<[f64; 2]> = Vec::with_capacity(follower_count);
        match self.preset {
            FormationPreset::Arrowhead => {
                let mut row = 1usize;
                'rows: loop {
                    for slot in 0..=row {
                        if followers.len() == follower_count {
                            break 'rows;
                        }
                        let k = row as f64;
                        followers.push([k * spacing, -k * spacing + 2.0 * spacing * slot as f64]);
                    }
                    row += 1;
                }
            }
            FormationPreset::Circle => {
                let angles = self.circle_angles(follower_count, boid_count, problems);
                followers.extend(
                    angles
                        .iter()
                        .take(follower_count)
                        .map(|angle| [self.radius * angle.cos(), self.radius * angle.sin()]),
                );
            }
            FormationPreset::Line => {
                for index in 0..follower_count {
                    let k = (index / 2 + 1) as f64;
                    let side = if index % 2 == 0 { -1.0 } else { 1.0 };
                    followers.push([0.0, side * k * spacing]);
                }
            }
            FormationPreset::Column => {
                for index in 0..follower_count {
                    followers.push([(index + 1) as f64 * spacing, 0.0]);
                }
            }
            FormationPreset::Wedge => {
                for index in 0..follower_count {
                    let k = (index / 2 + 1) as f64;
                    let side = if index % 2 == 0 { -1.0 } else { 1.0 };
                    followers.push([k * spacing, side * k * spacing]);
                }
            }
            FormationPreset::Grid => {
                if self.columns == 0 {
                    problems.push(Problem::new(
                        "columns",
                        "is 0; a grid needs at least 1 boid per row",
                    ));
                } else {
                    let columns = self.columns;
                    let centre = (columns as f64 - 1.0) / 2.0;
                    for index in 0..follower_count {
                        let row = (index / columns + 1) as f64;
                        let column = (index % columns) as f64;
                        followers.push([row * spacing, (column - centre) * spacing]);
                    }
                }
            }
            FormationPreset::Custom => {
                self.check_custom_offsets(follower_count, boid_count, problems);
                followers.extend(self.offsets.iter().take(follower_count));
            }
        }
        followers
    }

    /// The circle's angles (radians): `angles_deg` checked, or evenly spaced.
    fn circle_angles(
        &self,
        follower_count: usize,
        boid_count: usize,
        problems: &mut Problems,
    ) -> Vec<f64> {
        match &self.angles_deg {
            Some(angles) => {
                if angles.len() != follower_count {
                    problems.push(Problem::new(
                        "angles_deg",
                        format!(
                            "has {} angles but there are {follower_count} followers: give one angle per follower (boids 2..{boid_count})",
                            angles.len()
                        ),
                    ));
                }
                for (index, angle) in angles.iter().enumerate() {
                    problems.check(
                        &format!("angles_deg[{index}]"),
                        *angle,
                        &Validity::Finite,
                        "an angle",
                    );
                }
                angles.iter().map(|degrees| degrees.to_radians()).collect()
            }
            None => {
                let step = std::f64::consts::TAU / follower_count.max(1) as f64;
                (0..follower_count)
                    .map(|index| step / 2.0 + step * index as f64)
                    .collect()
            }
        }
    }

    /// Custom offsets: one finite [a, b] per follower.
    fn check_custom_offsets(
        &self,
        follower_count: usize,
        boid_count: usize,
        problems: &mut Problems,
    ) {
        if self.offsets.len() != follower_count {
            problems.push(Problem::new(
                "offsets",
                format!(
                    "has {} entries but there are {follower_count} followers: give one [a, b] per follower (boids 2..{boid_count})",
                    self.offsets.len()
                ),
            ));
        }
        for (index, offset) in self.offsets.iter().enumerate() {
            for value in offset {
                problems.check(
                    &format!("offsets[{index}]"),
                    *value,
                    &Validity::Finite,
                    "an offset",
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrowhead_with_spacing_3_is_table_1() {
        let offsets = FormationSpec::default().offsets(10).unwrap();
        let table_1 = [
            [0.0, 0.0],
            [3.0, -3.0],
            [3.0, 3.0],
            [6.0, -6.0],
            [6.0, 0.0],
            [6.0, 6.0],
            [9.0, -9.0],
            [9.0, -3.0],
            [9.0, 3.0],
            [9.0, 9.0],
        ];
        assert_eq!(offsets, table_1);
    }

    #[test]
    fn circle_with_table_2_angles() {
        let spec = FormationSpec {
            preset: FormationPreset::Circle,
            radius: 7.0,
            angles_deg: Some(vec![
                20.0, 340.0, 60.0, 180.0, 300.0, 100.0, 140.0, 220.0, 260.0,
            ]),
            ..FormationSpec::default()
        };
        let offsets = spec.offsets(10).unwrap();
        let pi = std::f64::consts::PI;
        let expected_angles = [pi / 9.0, 17.0 * pi / 9.0, pi / 3.0, pi, 5.0 * pi / 3.0];
        for (offset, angle) in offsets[1..].iter().zip(expected_angles) {
            assert!((offset[0] - 7.0 * angle.cos()).abs() < 1e-12);
            assert!((offset[1] - 7.0 * angle.sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn every_preset_gives_distinct_slots() {
        for preset in FormationPreset::ALL {
            if preset == FormationPreset::Custom {
                continue;
            }
            let spec = FormationSpec {
                preset,
                ..FormationSpec::default()
            };
            let offsets = spec.offsets(13).unwrap();
            assert_eq!(offsets.len(), 13);
            for i in 0..offsets.len() {
                for j in 0..i {
                    let d = (offsets[i][0] - offsets[j][0]).hypot(offsets[i][1] - offsets[j][1]);
                    assert!(d > 1.0, "{preset:?}: slots {i} and {j} coincide");
                }
            }
        }
    }

    #[test]
    fn custom_counts_are_checked() {
        let problems = FormationSpec::custom(vec![[1.0, 2.0]])
            .offsets(4)
            .unwrap_err();
        assert!(
            problems
                .to_string()
                .contains("has 1 entries but there are 3 followers")
        );
    }
}
