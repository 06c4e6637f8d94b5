//! The flock's state vector: five numbers per boid, boid after boid.
//!
//! How it works: the state of boid i (0-based) is `(x, y, θ, v, ω)` at
//! `state[5 i .. 5 i + 5]` (paper eq. 2.1); the integrators see one flat vector
//! of 5 n numbers.

use serde::{Deserialize, Serialize};

/// Numbers per boid in the state vector.
pub const BOID_DIM: usize = 5;
/// Offset of x in a boid's block.
pub const X: usize = 0;
/// Offset of y in a boid's block.
pub const Y: usize = 1;
/// Offset of θ in a boid's block.
pub const THETA: usize = 2;
/// Offset of v in a boid's block.
pub const V: usize = 3;
/// Offset of ω in a boid's block.
pub const OMEGA: usize = 4;

/// One boid's kinodynamic state (paper eq. 2.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoidState {
    /// Centre of mass x (length units).
    pub x: f64,
    /// Centre of mass y (length units).
    pub y: f64,
    /// Heading θ (radians).
    #[serde(default)]
    pub theta: f64,
    /// Translational speed v (length units / s).
    #[serde(default)]
    pub v: f64,
    /// Rotational speed ω (rad / s).
    #[serde(default)]
    pub omega: f64,
}

impl BoidState {
    /// The block of boid `index` in a flat state vector.
    pub fn read(state: &[f64], index: usize) -> Option<Self> {
        let block = state.get(BOID_DIM * index..BOID_DIM * (index + 1))?;
        Some(Self {
            x: block[X],
            y: block[Y],
            theta: block[THETA],
            v: block[V],
            omega: block[OMEGA],
        })
    }

    /// The five numbers in state-vector order.
    pub fn to_array(self) -> [f64; BOID_DIM] {
        [self.x, self.y, self.theta, self.v, self.omega]
    }
}

/// Flattens boid states into a state vector.
pub fn flatten(boids: &[BoidState]) -> Vec<f64> {
    boids.iter().flat_map(|boid| boid.to_array()).collect()
}

/// Serde for an `f64` that may be infinite or NaN: a number when finite, else
/// the string `inf`, `-inf` or `nan` (JSON has no such numbers).
pub mod any_f64 {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// A number or one of the strings.
    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Number(f64),
        Text(String),
    }

    /// Writes `value`.
    pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        if value.is_finite() {
            serializer.serialize_f64(*value)
        } else if value.is_nan() {
            serializer.serialize_str("nan")
        } else if *value > 0.0 {
            serializer.serialize_str("inf")
        } else {
            serializer.serialize_str("-inf")
        }
    }

    /// Reads a value written by [`serialize`].
    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        match Repr::deserialize(deserializer)? {
            Repr::Number(value) => Ok(value),
            Repr::Text(text) => match text.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                other => Err(serde::de::Error::custom(format!(
                    "`{other}` is not a number (inf, -inf or nan)"
                ))),
            },
        }
    }
}
