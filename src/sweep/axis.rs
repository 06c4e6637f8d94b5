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

/// One axis: a parameter and its values.
#[derive(Clone, Debug)]
pub struct Axis {
    /// The name as given (`gains.alpha`, `gains.alpha.3`, `obstacles.1.radius`).
    pub name: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// How many values (≥ 1; 1 takes `from`).
    pub count: usize,
    /// Spaced evenly in log10 (both ends > 0).
    pub log: bool,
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

/// An axis as `NAME=FROM:TO:COUNT[:log]` (what `--vary` takes).
pub fn axis_text(name: &str, from: f64, to: f64, count: usize, log: bool) -> String {
    format!(
        "{name}={from}:{to}:{count}{}",
        if log { ":log" } else { "" }
    )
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

impl Axis {
    /// Parses `NAME=FROM:TO:COUNT[:log]` for a scenario of this size.
    pub fn parse(text: &str, boid_count: usize, obstacle_count: usize) -> Result<Self, String> {
        let form = "give NAME=FROM:TO:COUNT or NAME=FROM:TO:COUNT:log, like gains.alpha=0.1:2:20";
        let (name, range) = text
            .split_once('=')
            .ok_or_else(|| format!("--vary {text}: {form}"))?;
        let name = name.trim();
        let target = resolve(name, boid_count, obstacle_count)?;
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let (from, to, count, log) = match parts.as_slice() {
            [from, to, count] => (*from, *to, *count, false),
            [from, to, count, "log"] => (*from, *to, *count, true),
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
        let from = number(from, "FROM")?;
        let to = number(to, "TO")?;
        let count: usize = count
            .parse()
            .map_err(|_| format!("--vary {text}: COUNT `{count}` is not a whole number ≥ 1"))?;
        if count < 1 {
            return Err(format!("--vary {text}: COUNT is 0; give at least 1"));
        }
        if count > 1 && from == to {
            return Err(format!(
                "--vary {text}: the range {from}..{to} is empty; give FROM < TO (or COUNT 1)"
            ));
        }
        if from > to {
            return Err(format!(
                "--vary {text}: the range is reversed ({from} > {to}); give FROM < TO"
            ));
        }
        if log && from <= 0.0 {
            return Err(format!(
                "--vary {text}: a log axis needs FROM > 0 (it is {from})"
            ));
        }
        Ok(Self {
            name: name.to_owned(),
            from,
            to,
            count,
            log,
            target,
        })
    }

    /// The `k`-th value (0-based): evenly spaced, in log10 for a log axis;
    /// the ends exactly `from` and `to`.
    pub fn value(&self, k: usize) -> f64 {
        if self.count == 1 || k == 0 {
            return self.from;
        }
        if k + 1 == self.count {
            return self.to;
        }
        let fraction = k as f64 / (self.count - 1) as f64;
        if self.log {
            let (a, b) = (self.from.log10(), self.to.log10());
            10f64.powf(a + fraction * (b - a))
        } else {
            self.from + fraction * (self.to - self.from)
        }
    }

    /// The axis as typed back (for the sweep id and the summary).
    pub fn spec_text(&self) -> String {
        axis_text(&self.name, self.from, self.to, self.count, self.log)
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
