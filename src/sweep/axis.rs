//! The axes of a sweep: `NAME=FROM:TO:COUNT[:log]`, the parameter NAME
//! names (the scenario file's keys, `gains.alpha.3` for one boid,
//! `obstacles.1.radius` for one obstacle) and how a value is written into
//! [`SimParams`].

use crate::sim::SimParams;
use crate::sim::params::per_boid::{PerBoid, PerPair};
use crate::sim::params::spec::{self, Slot};

/// Which coordinate of an obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObstacleField {
    /// The centre's x.
    X,
    /// The centre's y.
    Y,
    /// The radius.
    Radius,
}

/// What an axis varies.
#[derive(Clone, Copy, Debug)]
pub enum Target {
    /// A declared parameter, for every boid or one (0-based).
    Spec {
        /// Its declaration.
        spec: &'static spec::ParamSpec,
        /// One boid only (per-boid and per-pair quantities).
        boid: Option<usize>,
    },
    /// One obstacle's centre or radius (0-based).
    Obstacle {
        /// Which obstacle.
        index: usize,
        /// Which number.
        field: ObstacleField,
    },
}

/// How an axis's values are spaced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Spacing {
    /// Evenly.
    #[default]
    Linear,
    /// Evenly in log10 (both ends > 0).
    Log,
}

/// An axis as a person gives it: `NAME=FROM:TO:COUNT[:log]` on the command
/// line (`--vary`, parsed by [`AxisSpec::parse`] as clap reads it) or the
/// panel's fields. It is checked on its own ([`AxisSpec::check`]); the
/// parameter it names is found in a scenario by [`Axis::resolve`].
#[derive(Clone, Debug, PartialEq)]
pub struct AxisSpec {
    /// The parameter's key as in the scenario file (`gains.alpha`,
    /// `gains.alpha.3` for boid 3, `obstacles.1.radius`).
    pub key: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// How many values (≥ 1; 1 takes `from`).
    pub count: usize,
    /// How they are spaced.
    pub spacing: Spacing,
}

/// One axis: what a person asked for and the parameter it writes.
#[derive(Clone, Debug)]
pub struct Axis {
    /// The axis as given.
    pub spec: AxisSpec,
    /// What it writes.
    pub target: Target,
}

/// The declared live numbers an axis may vary (not the whole numbers), in panel order.
pub fn sweepable_keys() -> impl Iterator<Item = &'static str> {
    spec::LIVE
        .iter()
        .filter(|spec| !matches!(spec.slot, Slot::Count { .. }))
        .map(|spec| spec.key)
}

/// The names an axis may take, for messages: every declared live number,
/// the per-boid form and the obstacles' numbers.
pub fn valid_names(boid_count: usize, obstacle_count: usize) -> String {
    let mut names: Vec<String> = sweepable_keys().map(str::to_owned).collect();
    names.push(format!(
        "a per-boid one with its boid (1..={boid_count}), like gains.alpha.3"
    ));
    if obstacle_count > 0 {
        names.push(format!(
            "obstacles.K.x, obstacles.K.y, obstacles.K.radius (K in 1..={obstacle_count})"
        ));
    }
    names.join(", ")
}

/// Resolves a parameter name against a scenario with `boid_count` boids and
/// `obstacle_count` obstacles.
pub fn resolve(name: &str, boid_count: usize, obstacle_count: usize) -> Result<Target, String> {
    let unknown = || {
        format!(
            "--vary {name}: no such parameter; the names are {}",
            valid_names(boid_count, obstacle_count)
        )
    };
    if let Some(rest) = name.strip_prefix("obstacles.") {
        let (index, field) = rest.split_once('.').ok_or_else(unknown)?;
        let index: usize = index.parse().map_err(|_| unknown())?;
        if index == 0 || index > obstacle_count {
            return Err(format!(
                "--vary {name}: the scenario has {obstacle_count} obstacle(s); number them from 1"
            ));
        }
        let field = match field {
            "x" => ObstacleField::X,
            "y" => ObstacleField::Y,
            "radius" => ObstacleField::Radius,
            _ => return Err(unknown()),
        };
        return Ok(Target::Obstacle {
            index: index - 1,
            field,
        });
    }
    if let Some(spec) = spec::find(name) {
        if matches!(spec.slot, Slot::Count { .. }) {
            return Err(format!(
                "--vary {name}: a whole number cannot be swept; the names are {}",
                valid_names(boid_count, obstacle_count)
            ));
        }
        return Ok(Target::Spec { spec, boid: None });
    }
    let (key, boid) = name.rsplit_once('.').ok_or_else(unknown)?;
    let spec = spec::find(key).ok_or_else(unknown)?;
    let boid: usize = boid.parse().map_err(|_| unknown())?;
    if !matches!(spec.slot, Slot::PerBoid { .. } | Slot::PerPair { .. }) {
        return Err(format!(
            "--vary {name}: {key} is one number for the whole flock; drop the boid number"
        ));
    }
    if boid == 0 || boid > boid_count {
        return Err(format!(
            "--vary {name}: the scenario has {boid_count} boids; number them from 1"
        ));
    }
    Ok(Target::Spec {
        spec,
        boid: Some(boid - 1),
    })
}

impl AxisSpec {
    /// Parses `NAME=FROM:TO:COUNT[:log]` and checks it ([`AxisSpec::check`]).
    pub fn parse(text: &str) -> Result<Self, String> {
        let form = "give NAME=FROM:TO:COUNT or NAME=FROM:TO:COUNT:log, like gains.alpha=0.1:2:20";
        let (name, range) = text
            .split_once('=')
            .ok_or_else(|| format!("--vary {text}: {form}"))?;
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let (from, to, count, spacing) = match parts.as_slice() {
            [from, to, count] => (*from, *to, *count, Spacing::Linear),
            [from, to, count, "log"] => (*from, *to, *count, Spacing::Log),
            _ => return Err(format!("--vary {text}: {form}")),
        };
        let number = |part: &str, what: &str| {
            part.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!("--vary {text}: {what} `{part}` is not a finite number; {form}")
                })
        };
        let spec = Self {
            key: name.trim().to_owned(),
            from: number(from, "FROM")?,
            to: number(to, "TO")?,
            count: count
                .parse()
                .map_err(|_| format!("--vary {text}: COUNT `{count}` is not a whole number ≥ 1"))?,
            spacing,
        };
        spec.check()?;
        Ok(spec)
    }

    /// Its key, and "(log)" for a log axis: the caption of a map's axis.
    pub fn caption(&self) -> String {
        match self.spacing {
            Spacing::Linear => self.key.clone(),
            Spacing::Log => format!("{} (log)", self.key),
        }
    }

    /// Whether its values make an axis: at least one, a range that is not
    /// reversed nor empty, a log axis above 0.
    pub fn check(&self) -> Result<(), String> {
        let Self {
            from, to, count, ..
        } = *self;
        if count < 1 {
            return Err(format!("--vary {self}: COUNT is 0; give at least 1"));
        }
        if count > 1 && from == to {
            return Err(format!(
                "--vary {self}: the range {from}..{to} is empty; give FROM < TO (or COUNT 1)"
            ));
        }
        if from > to {
            return Err(format!(
                "--vary {self}: the range is reversed ({from} > {to}); give FROM < TO"
            ));
        }
        if self.spacing == Spacing::Log && from <= 0.0 {
            return Err(format!(
                "--vary {self}: a log axis needs FROM > 0 (it is {from})"
            ));
        }
        Ok(())
    }
}

impl std::fmt::Display for AxisSpec {
    /// `NAME=FROM:TO:COUNT[:log]`, as `--vary` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Self {
            key,
            from,
            to,
            count,
            spacing,
        } = self;
        let log = if *spacing == Spacing::Log { ":log" } else { "" };
        write!(f, "{key}={from}:{to}:{count}{log}")
    }
}

/// Saved as its text (`summary.json`'s `axes`).
impl serde::Serialize for AxisSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for AxisSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        Self::parse(&text).map_err(serde::de::Error::custom)
    }
}

impl std::str::FromStr for AxisSpec {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        Self::parse(text)
    }
}

impl Axis {
    /// `spec` checked and its parameter found in a scenario of `boid_count`
    /// boids and `obstacle_count` obstacles.
    pub fn resolve(
        spec: &AxisSpec,
        boid_count: usize,
        obstacle_count: usize,
    ) -> Result<Self, String> {
        spec.check()?;
        Ok(Self {
            target: resolve(&spec.key, boid_count, obstacle_count)?,
            spec: spec.clone(),
        })
    }

    /// The `k`-th value (0-based): evenly spaced, in log10 for a log axis;
    /// the ends exactly `from` and `to`.
    pub fn value(&self, k: usize) -> f64 {
        let AxisSpec {
            from,
            to,
            count,
            spacing,
            ..
        } = self.spec;
        if count == 1 || k == 0 {
            return from;
        }
        if k + 1 == count {
            return to;
        }
        let fraction = k as f64 / (count - 1) as f64;
        match spacing {
            Spacing::Log => {
                let (a, b) = (from.log10(), to.log10());
                10f64.powf(a + fraction * (b - a))
            }
            Spacing::Linear => from + fraction * (to - from),
        }
    }

    /// The axis as typed back (for the sweep id and the summary).
    pub fn spec_text(&self) -> String {
        self.spec.to_string()
    }

    /// Writes `value` into `params` (a flock of `boid_count` boids).
    pub fn apply(&self, params: &mut SimParams, value: f64, boid_count: usize) {
        write(self.target, params, value, boid_count);
    }

    /// Reads the value in `params` (the leader's, or the named boid's).
    pub fn read(&self, params: &SimParams) -> Option<f64> {
        read(self.target, params)
    }
}

/// Writes `value` where `target` says.
pub fn write(target: Target, params: &mut SimParams, value: f64, boid_count: usize) {
    match target {
        Target::Obstacle { index, field } => {
            if let Some(obstacle) = params.obstacles.get_mut(index) {
                match field {
                    ObstacleField::X => obstacle.x = value,
                    ObstacleField::Y => obstacle.y = value,
                    ObstacleField::Radius => obstacle.radius = value,
                }
            }
        }
        Target::Spec { spec, boid } => match (spec.slot, boid) {
            (Slot::Scalar { get_mut, .. }, _) => *get_mut(params) = value,
            (Slot::Count { .. }, _) => {}
            (Slot::PerBoid { get_mut, .. }, None) => *get_mut(params) = PerBoid::All(value),
            (Slot::PerBoid { get, get_mut }, Some(i)) => {
                let current = get(params);
                let mut values: Vec<f64> = (0..boid_count)
                    .map(|b| current.get(b).unwrap_or(value))
                    .collect();
                if let Some(slot) = values.get_mut(i) {
                    *slot = value;
                }
                *get_mut(params) = PerBoid::Each(values);
            }
            (Slot::PerPair { get_mut, .. }, None) => *get_mut(params) = PerPair::All(value),
            (Slot::PerPair { get_mut, .. }, Some(i)) => {
                let pair = get_mut(params);
                match pair {
                    PerPair::Each(rows) => {
                        if let Some(row) = rows.get_mut(i) {
                            row.iter_mut().for_each(|v| *v = value);
                        }
                    }
                    PerPair::PerBoid(values) => {
                        if let Some(slot) = values.get_mut(i) {
                            *slot = value;
                        }
                    }
                    PerPair::All(all) => {
                        let mut values = vec![*all; boid_count];
                        if let Some(slot) = values.get_mut(i) {
                            *slot = value;
                        }
                        *pair = PerPair::PerBoid(values);
                    }
                }
            }
        },
    }
}

/// Reads the value at `target` (the leader's, or the named boid's).
pub fn read(target: Target, params: &SimParams) -> Option<f64> {
    match target {
        Target::Obstacle { index, field } => params.obstacles.get(index).map(|o| match field {
            ObstacleField::X => o.x,
            ObstacleField::Y => o.y,
            ObstacleField::Radius => o.radius,
        }),
        Target::Spec { spec, boid } => match spec.slot {
            Slot::Scalar { get, .. } => Some(*get(params)),
            Slot::Count { get, .. } => Some(*get(params) as f64),
            Slot::PerBoid { get, .. } => get(params).get(boid.unwrap_or(0)),
            Slot::PerPair { get, .. } => match get(params) {
                PerPair::All(v) => Some(*v),
                PerPair::PerBoid(values) => values.get(boid.unwrap_or(0)).copied(),
                PerPair::Each(rows) => rows.get(boid.unwrap_or(0)).and_then(|r| r.first().copied()),
            },
        },
    }
}
