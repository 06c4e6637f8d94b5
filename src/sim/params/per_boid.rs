//! Quantities given per boid ([`PerBoid`]) or per boid and second index
//! ([`PerPair`]), in the shapes a scenario file may write them; they keep that
//! shape so that a saved scenario round-trips exactly.
//!
//! They are read by hand, not by serde's `untagged`: a list is always one
//! value per boid (or a row per boid), and the `{ leader, followers }` pair is
//! only ever a table. (An untagged enum tries the pair first, and serde's
//! derived struct reader also takes a sequence, so `[5.0, 2.5]` was read as a
//! leader/followers pair whatever the flock's size.) A value of the wrong shape
//! is refused in words that say which shapes there are and what was found.

use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::sim::problem::{Problem, Problems};

/// A per-boid quantity: one number for every boid, one for the leader and one
/// for the followers, or a list with one per boid.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LeaderAndFollowers {
    /// The leader's value (boid 1's, or the boid `params.leader` names).
    pub leader: f64,
    /// The value of every other boid.
    pub followers: f64,
}

/// A gain indexed by boid and by a second index (an obstacle, another boid, a
/// speed limit): one number for all, one per boid, or a full table.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerPair {
    /// The same value everywhere.
    All(f64),
    /// One value per boid, the same for each second index.
    PerBoid(Vec<f64>),
    /// A table: one row per boid, one column per second index.
    Each(Vec<Vec<f64>>),
}

/// What a [`PerBoid`] value may be, in a refusal's words.
pub const PER_BOID_SHAPES: &str = "one number for every boid, a list with one number per boid, or a table { leader = …, followers = … }";

/// What a [`PerPair`] value may be, in a refusal's words.
pub const PER_PAIR_SHAPES: &str = "one number for every boid, a list with one number per boid, or a list with one row (a list of numbers) per boid";

/// A value's kind in a refusal: "a string", "a boolean", "a table".
fn found(unexpected: de::Unexpected<'_>) -> String {
    match unexpected {
        de::Unexpected::Str(text) => format!("the string \"{text}\""),
        de::Unexpected::Bool(value) => format!("the boolean {value}"),
        de::Unexpected::Map => "a table".to_owned(),
        de::Unexpected::Seq => "a list".to_owned(),
        other => other.to_string(),
    }
}

/// Refuses a value of the wrong kind: "must be SHAPES; got KIND".
fn wrong_kind<E: de::Error>(shapes: &str, unexpected: de::Unexpected<'_>) -> E {
    E::custom(format!("must be {shapes}; got {}", found(unexpected)))
}

/// Reads a list of numbers; a refusal says "element 2 is …, not a number".
fn numbers<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<Vec<f64>, A::Error> {
    let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
    while let Some(value) = seq.next_element::<Number>().map_err(|error| {
        de::Error::custom(format!(
            "element {} is {}, not a number",
            values.len() + 1,
            error.message_of_element()
        ))
    })? {
        values.push(value.0);
    }
    Ok(values)
}

/// The kind an element's refusal found (what [`Number`] wrote), without the
/// position the deserialiser may add.
trait ElementMessage {
    fn message_of_element(&self) -> String;
}

impl<E: std::fmt::Display> ElementMessage for E {
    fn message_of_element(&self) -> String {
        let text = self.to_string();
        text.lines().next().unwrap_or_default().trim().to_owned()
    }
}

/// One number (an integer is taken as the same number), refused in words.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NumberVisitor;
        impl<'de> Visitor<'de> for NumberVisitor {
            type Value = Number;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, value: f64) -> Result<Number, E> {
                Ok(Number(value))
            }
            fn visit_i64<E: de::Error>(self, value: i64) -> Result<Number, E> {
                Ok(Number(value as f64))
            }
            fn visit_u64<E: de::Error>(self, value: u64) -> Result<Number, E> {
                Ok(Number(value as f64))
            }
            fn visit_str<E: de::Error>(self, value: &str) -> Result<Number, E> {
                Err(E::custom(found(de::Unexpected::Str(value))))
            }
            fn visit_bool<E: de::Error>(self, value: bool) -> Result<Number, E> {
                Err(E::custom(found(de::Unexpected::Bool(value))))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Number, A::Error> {
                Err(de::Error::custom(found(de::Unexpected::Seq)))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Number, A::Error> {
                Err(de::Error::custom(found(de::Unexpected::Map)))
            }
        }
        deserializer.deserialize_any(NumberVisitor)
    }
}

/// The visits of a number (one value for every boid) and the refusals of a
/// string or a boolean, for the visitors of [`PerBoid`] and [`PerPair`].
macro_rules! scalar_visits {
    ($value:ident, $shapes:expr) => {
        fn visit_f64<E: de::Error>(self, value: f64) -> Result<$value, E> {
            Ok($value::All(value))
        }
        fn visit_i64<E: de::Error>(self, value: i64) -> Result<$value, E> {
            Ok($value::All(value as f64))
        }
        fn visit_u64<E: de::Error>(self, value: u64) -> Result<$value, E> {
            Ok($value::All(value as f64))
        }
        fn visit_str<E: de::Error>(self, value: &str) -> Result<$value, E> {
            Err(wrong_kind($shapes, de::Unexpected::Str(value)))
        }
        fn visit_bool<E: de::Error>(self, value: bool) -> Result<$value, E> {
            Err(wrong_kind($shapes, de::Unexpected::Bool(value)))
        }
    };
}

/// Reads a [`PerBoid`]: a number, a list (one per boid) or a `{ leader, followers }` table.
struct PerBoidVisitor;

impl<'de> Visitor<'de> for PerBoidVisitor {
    type Value = PerBoid;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(PER_BOID_SHAPES)
    }
    scalar_visits!(PerBoid, PER_BOID_SHAPES);
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<PerBoid, A::Error> {
        numbers(seq).map(PerBoid::Each).map_err(|error| {
            de::Error::custom(format!(
                "must be {PER_BOID_SHAPES}; {}",
                error.message_of_element()
            ))
        })
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PerBoid, A::Error> {
        let refuse = |what: String| {
            de::Error::custom(format!("must be {PER_BOID_SHAPES}; this table {what}"))
        };
        let (mut leader, mut followers) = (None, None);
        while let Some(key) = map.next_key::<String>()? {
            let slot = match key.as_str() {
                "leader" => &mut leader,
                "followers" => &mut followers,
                other => {
                    return Err(refuse(format!(
                        "has `{other}`, which is not one of its two keys, `leader` and `followers`"
                    )));
                }
            };
            let value = map.next_value::<Number>().map_err(|error| {
                refuse(format!(
                    "has `{key}` = {}, not a number",
                    error.message_of_element()
                ))
            })?;
            *slot = Some(value.0);
        }
        match (leader, followers) {
            (Some(leader), Some(followers)) => {
                Ok(PerBoid::Split(LeaderAndFollowers { leader, followers }))
            }
            (None, _) => Err(refuse("needs `leader` too".to_owned())),
            (_, None) => Err(refuse("needs `followers` too".to_owned())),
        }
    }
}

impl<'de> Deserialize<'de> for PerBoid {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(PerBoidVisitor)
    }
}

/// One element of a [`PerPair`] list: a number (a per-boid list) or a row.
enum PairCell {
    Number(f64),
    Row(Vec<f64>),
}

impl<'de> Deserialize<'de> for PairCell {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct CellVisitor;
        impl<'de> Visitor<'de> for CellVisitor {
            type Value = PairCell;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number or a row of numbers")
            }
            fn visit_f64<E: de::Error>(self, value: f64) -> Result<PairCell, E> {
                Ok(PairCell::Number(value))
            }
            fn visit_i64<E: de::Error>(self, value: i64) -> Result<PairCell, E> {
                Ok(PairCell::Number(value as f64))
            }
            fn visit_u64<E: de::Error>(self, value: u64) -> Result<PairCell, E> {
                Ok(PairCell::Number(value as f64))
            }
            fn visit_str<E: de::Error>(self, value: &str) -> Result<PairCell, E> {
                Err(E::custom(format!(
                    "is {}, not a number or a row of numbers",
                    found(de::Unexpected::Str(value))
                )))
            }
            fn visit_bool<E: de::Error>(self, value: bool) -> Result<PairCell, E> {
                Err(E::custom(format!(
                    "is the boolean {value}, not a number or a row of numbers"
                )))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<PairCell, A::Error> {
                Err(de::Error::custom(
                    "is a table, not a number or a row of numbers",
                ))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<PairCell, A::Error> {
                numbers(seq).map(PairCell::Row).map_err(|error| {
                    de::Error::custom(format!("is a row whose {}", error.message_of_element()))
                })
            }
        }
        deserializer.deserialize_any(CellVisitor)
    }
}

/// Reads a [`PerPair`]: a number, a list of numbers (one per boid) or a list of rows.
struct PerPairVisitor;

impl<'de> Visitor<'de> for PerPairVisitor {
    type Value = PerPair;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(PER_PAIR_SHAPES)
    }
    scalar_visits!(PerPair, PER_PAIR_SHAPES);
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<PerPair, A::Error> {
        Err(wrong_kind(PER_PAIR_SHAPES, de::Unexpected::Map))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<PerPair, A::Error> {
        let mut numbers = Vec::new();
        let mut rows = Vec::new();
        let mut index = 0;
        while let Some(cell) = seq.next_element::<PairCell>().map_err(|error| {
            de::Error::custom(format!(
                "must be {PER_PAIR_SHAPES}; element {} {error}",
                index + 1
            ))
        })? {
            match cell {
                PairCell::Number(value) => numbers.push(value),
                PairCell::Row(row) => rows.push(row),
            }
            index += 1;
            if !numbers.is_empty() && !rows.is_empty() {
                return Err(de::Error::custom(format!(
                    "must be {PER_PAIR_SHAPES}; this list mixes numbers and rows"
                )));
            }
        }
        Ok(if rows.is_empty() {
            PerPair::PerBoid(numbers)
        } else {
            PerPair::Each(rows)
        })
    }
}

impl<'de> Deserialize<'de> for PerPair {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(PerPairVisitor)
    }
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
