//! Quantities given per boid ([`PerBoid`]) or per boid and second index
//! ([`PerPair`]), in the shapes a scenario file may write them; they keep that
//! shape so that a saved scenario round-trips exactly.

use serde::{Deserialize, Serialize};

use crate::sim::problem::{Problem, Problems};

/// A per-boid quantity: one number for every boid, one for the leader and one
/// for the followers, or a list with one per boid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerBoid {
    /// The same value for every boid.
    All(f64),
    /// One value for the leader, one for every follower (`{ leader = 3.0,
    /// followers = 2.0 }`): it fits a flock of any size.
    Split(LeaderAndFollowers),
    /// One value per boid, boid 1 (the leader) first.
    Each(Vec<f64>),
}

/// The leader's value and the followers' value of a [`PerBoid`] quantity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeaderAndFollowers {
    /// The leader's value (boid 1's, or the boid `params.leader` names).
    pub leader: f64,
    /// The value of every other boid.
    pub followers: f64,
}

/// A gain indexed by boid and by a second index (an obstacle, another boid, a
/// speed limit): one number for all, one per boid, or a full table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerPair {
    /// The same value everywhere.
    All(f64),
    /// One value per boid, the same for each second index.
    PerBoid(Vec<f64>),
    /// A table: one row per boid, one column per second index.
    Each(Vec<Vec<f64>>),
}

impl PerBoid {
    /// The value of boid `index` (0-based), if the list has one.
    pub fn get(&self, index: usize) -> Option<f64> {
        match self {
            Self::All(value) => Some(*value),
            Self::Split(split) => Some(if index == 0 {
                split.leader
            } else {
                split.followers
            }),
            Self::Each(values) => values.get(index).copied(),
        }
    }

    /// The single value if every boid has the same one.
    pub fn uniform(&self, boid_count: usize) -> Option<f64> {
        match self {
            Self::All(value) => Some(*value),
            Self::Split(split) if boid_count <= 1 || split.leader == split.followers => {
                Some(split.leader)
            }
            Self::Split(_) => None,
            Self::Each(values) => {
                let first = *values.first()?;
                values.iter().all(|v| *v == first).then_some(first)
            }
        }
    }

    /// Expands to `boid_count` values, or explains why it cannot; a
    /// `{ leader, followers }` pair gives boid `leader` (0-based) the leader's value.
    pub fn expand(
        &self,
        key: &str,
        boid_count: usize,
        leader: usize,
        problems: &mut Problems,
    ) -> Vec<f64> {
        match self {
            Self::All(value) => vec![*value; boid_count],
            Self::Split(split) => (0..boid_count)
                .map(|i| {
                    if i == leader {
                        split.leader
                    } else {
                        split.followers
                    }
                })
                .collect(),
            Self::Each(values) if values.len() == boid_count => values.clone(),
            Self::Each(values) => {
                problems.push(Problem::new(
                    key,
                    format!(
                        "has {} values but the scenario has {boid_count} boids: give one number for all, or exactly {boid_count}",
                        values.len()
                    ),
                ));
                vec![f64::NAN; boid_count]
            }
        }
    }
}

impl PerPair {
    /// Expands to a row-major `boid_count × column_count` table, or explains why it cannot.
    pub fn expand(
        &self,
        key: &str,
        boid_count: usize,
        column_count: usize,
        column_what: &str,
        problems: &mut Problems,
    ) -> Vec<f64> {
        let bad = || vec![f64::NAN; boid_count * column_count];
        match self {
            Self::All(value) => vec![*value; boid_count * column_count],
            Self::PerBoid(values) if values.len() == boid_count => values
                .iter()
                .flat_map(|&value| std::iter::repeat_n(value, column_count))
                .collect(),
            Self::PerBoid(values) => {
                problems.push(Problem::new(
                    key,
                    format!(
                        "has {} values but the scenario has {boid_count} boids: give one number, {boid_count} numbers, or {boid_count} lists of {column_count} ({column_what})",
                        values.len()
                    ),
                ));
                bad()
            }
            Self::Each(rows) => {
                if rows.len() != boid_count {
                    problems.push(Problem::new(
                        key,
                        format!(
                            "has {} rows but the scenario has {boid_count} boids: give {boid_count} rows of {column_count} ({column_what})",
                            rows.len()
                        ),
                    ));
                    return bad();
                }
                let mut table = Vec::with_capacity(boid_count * column_count);
                for (row_index, row) in rows.iter().enumerate() {
                    if row.len() != column_count {
                        problems.push(Problem::new(
                            format!("{key}[{row_index}]"),
                            format!(
                                "row for boid {} has {} values; it needs {column_count} ({column_what})",
                                row_index + 1,
                                row.len()
                            ),
                        ));
                        return bad();
                    }
                    table.extend_from_slice(row);
                }
                table
            }
        }
    }

    /// The single value if it is given as one number for everything.
    pub fn uniform(&self) -> Option<f64> {
        match self {
            Self::All(value) => Some(*value),
            _ => None,
        }
    }
}
