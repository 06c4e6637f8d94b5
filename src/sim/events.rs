//! Scheduled events: parameter changes and leadership handovers at given
//! simulated times, written as `[[events]]` in a scenario file.
//!
//! How it works: each entry has `at = T` (s), optionally `leader = K` (boid K,
//! 1-based, takes the lead: [`SimParams::handed_over`]), and any keys of
//! `[params]` (`target = { x = 40.0 }`, `gains = { beta = 0.02 }`,
//! `formation = { preset = "circle" }`, `obstacles = [...]`). They apply on
//! top of the parameters in force at T (tables merge key by key, a list
//! replaces the list; a `formation.preset` without `offsets` drops the old
//! offsets). Events run in time order, two at one time in file order.
//!
//! The [`Flock`](crate::sim::Flock) applies them: its step is clipped so the
//! integrator lands exactly on T, then each due event is applied like a live
//! edit: validated, and refused (the run stops there with the file, the entry
//! and the reason) if the state at T lies outside the new domain of L. L is a
//! new function after an event: its value may jump, and it is non-increasing
//! again until the next one. At load every entry is checked against the
//! scenario's own parameters (unknown keys, invalid values, boid numbers), so
//! a typo is refused before the run starts; only the domain at T has to wait for T.

use serde::{Deserialize, Serialize};

use crate::sim::model::Model;
use crate::sim::params::SimParams;
use crate::sim::problem::{Problem, Problems};

/// One `[[events]]` entry as a scenario file writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventSpec {
    /// When it applies (simulated seconds, finite, ≥ 0).
    pub at: f64,
    /// The boid (1-based) that takes the lead, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leader: Option<usize>,
    /// Changes of live parameters, with the keys of `[params]`.
    #[serde(flatten)]
    pub changes: toml::Table,
}

/// A validated event, ready to apply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// When (s).
    pub at_secs: f64,
    /// Its index among the file's `[[events]]` (0-based).
    pub entry: usize,
    /// The boid (0-based) that takes the lead, if any.
    pub leader: Option<usize>,
    /// Changes of live parameters (keys of `[params]`).
    pub changes: toml::Table,
}

/// The events of a run, in the order they apply, and where they were written.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// The scenario they came from (a file path or a built-in's name), for messages.
    pub source: String,
    /// Sorted by time, then by entry.
    pub events: Vec<Event>,
}

/// An event as it was applied.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AppliedEvent {
    /// When (s).
    pub time_secs: f64,
    /// Its index among the file's `[[events]]` (0-based).
    pub entry: usize,
    /// What changed, in words ("leader: boid 1 → boid 5; target.x = 40").
    pub text: String,
    /// Whether leadership passed to another boid.
    #[serde(default)]
    pub handover: bool,
    /// L just before it.
    pub lyapunov_before: f64,
    /// L just after it (a new function).
    pub lyapunov_after: f64,
}

impl Schedule {
    /// Validates `specs` for a flock of `boid_count` boids starting from
    /// `params`: each entry in turn is applied to the parameters the earlier
    /// ones left, so an unknown key or an invalid value is refused at load.
    /// Problems are keyed `events[i]…`.
    pub fn new(
        source: impl Into<String>,
        specs: &[EventSpec],
        params: &SimParams,
        boid_count: usize,
    ) -> Result<Self, Problems> {
        let mut problems = Problems::default();
        let mut events = Vec::with_capacity(specs.len());
        for (entry, spec) in specs.iter().enumerate() {
            let key = format!("events[{entry}]");
            if !(spec.at.is_finite() && spec.at >= 0.0) {
                problems.push(Problem::new(
                    format!("{key}.at"),
                    format!(
                        "is {}; give the simulated time in seconds, a finite number ≥ 0",
                        spec.at
                    ),
                ));
                continue;
            }
            if let Some(leader) = spec.leader
                && !(1..=boid_count).contains(&leader)
            {
                problems.push(Problem::new(
                    format!("{key}.leader"),
                    format!("is {leader}; name the new leader by its number, 1..={boid_count}"),
                ));
                continue;
            }
            events.push(Event {
                at_secs: spec.at,
                entry,
                leader: spec.leader.map(|leader| leader - 1),
                changes: spec.changes.clone(),
            });
        }
        // Stable: two events at one time keep their file order.
        events.sort_by(|a, b| a.at_secs.total_cmp(&b.at_secs));
        let mut current = params.clone();
        for event in &events {
            match event.apply(&current, boid_count) {
                Ok((params, _)) => current = params,
                Err(event_problems) => {
                    problems
                        .0
                        .extend(event_problems.0.into_iter().map(|problem| {
                            let key = if problem.key.is_empty() {
                                format!("events[{}]", event.entry)
                            } else {
                                format!("events[{}].{}", event.entry, problem.key)
                            };
                            Problem::new(key, problem.message)
                        }));
                }
            }
        }
        problems.into_result(Self {
            source: source.into(),
            events,
        })
    }

    /// Whether there are no events.
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    /// The events still to come after `from_secs` as file entries, their
    /// times counted from `from_secs` (for a scenario that starts from a state
    /// at `from_secs` again; an event at exactly `from_secs` > 0 has already
    /// applied to that state).
    pub fn specs_after(&self, from_secs: f64) -> Vec<EventSpec> {
        self.events
            .iter()
            .filter(|event| event.at_secs > from_secs || from_secs == 0.0)
            .map(|event| EventSpec {
                at: event.at_secs - from_secs,
                leader: event.leader.map(|leader| leader + 1),
                changes: event.changes.clone(),
            })
            .collect()
    }

    /// How many events lie before `time_secs` (those a run starting there skips).
    pub fn count_before(&self, time_secs: f64) -> usize {
        self.events
            .partition_point(|event| event.at_secs < time_secs)
    }
}

impl Event {
    /// These changes on top of `params`: the parameters and their model. Problems are keyed relative to the entry
    /// (`leader`, `gains.beta`, or the whole entry for an unknown key).
    pub fn apply(
        &self,
        params: &SimParams,
        boid_count: usize,
    ) -> Result<(SimParams, Model), Problems> {
        let mut next = match self.leader {
            Some(leader) => params.handed_over(leader, boid_count)?,
            None => params.clone(),
        };
        if !self.changes.is_empty() {
            next = overlay(&next, &self.changes)?;
        }
        let model = next.validate(boid_count)?;
        Ok((next, model))
    }

    /// What it changes, in words.
    pub fn describe(&self, before: &SimParams) -> String {
        let mut parts = Vec::new();
        if let Some(leader) = self.leader {
            parts.push(format!(
                "leader: boid {} → boid {}",
                before.leader,
                leader + 1
            ));
        }
        let mut keys = Vec::new();
        flat_keys("", &self.changes, &mut keys);
        parts.extend(keys);
        if parts.is_empty() {
            "no change".to_owned()
        } else {
            parts.join("; ")
        }
    }
}

/// `key = value` for each leaf of `table` (lists shown by their length).
fn flat_keys(prefix: &str, table: &toml::Table, out: &mut Vec<String>) {
    for (key, value) in table {
        let path = format!("{prefix}{key}");
        match value {
            toml::Value::Table(inner) => flat_keys(&format!("{path}."), inner, out),
            toml::Value::Array(items) => out.push(format!("{path} = [{} entries]", items.len())),
            other => out.push(format!("{path} = {other}")),
        }
    }
}

/// `params` with `changes` merged in (see the module doc).
fn overlay(params: &SimParams, changes: &toml::Table) -> Result<SimParams, Problems> {
    let whole = |message: String| Problems(vec![Problem::new("", message)]);
    let mut value = toml::Value::try_from(params)
        .map_err(|error| whole(format!("the parameters cannot be written out: {error}")))?;
    if let Some(table) = value.as_table_mut() {
        merge(table, changes, "");
    }
    value.try_into::<SimParams>().map_err(|error| {
        whole(format!(
            "is not a valid change of [params]: {}",
            error.message()
        ))
    })
}

fn merge(into: &mut toml::Table, changes: &toml::Table, path: &str) {
    if path == "formation" {
        // A new preset replaces a custom list; a list alone means `custom`.
        if changes.contains_key("preset") {
            for key in ["offsets", "angles_deg"] {
                if !changes.contains_key(key) {
                    into.remove(key);
                }
            }
        } else if changes.contains_key("offsets") {
            into.insert("preset".to_owned(), toml::Value::from("custom"));
        }
    }
    for (key, change) in changes {
        match (into.get_mut(key), change) {
            (Some(toml::Value::Table(inner)), toml::Value::Table(change_table)) => {
                let inner_path = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                merge(inner, change_table, &inner_path);
            }
            _ => {
                into.insert(key.clone(), change.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> EventSpec {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn a_change_merges_into_the_parameters_in_force() {
        let params = SimParams::default();
        let event = spec("at = 3\ntarget = { x = 40.0 }\ngains = { beta = 0.02 }");
        let schedule = Schedule::new("test", &[event], &params, 10).unwrap();
        let (next, model) = schedule.events[0].apply(&params, 10).unwrap();
        assert_eq!(next.target.x, 40.0);
        assert_eq!(next.target.y, params.target.y, "the other keys stay");
        assert_eq!(model.target, [40.0, params.target.y]);
        assert_eq!(next.gains.alpha, params.gains.alpha);
        // In the file's order.
        assert_eq!(
            schedule.events[0].describe(&params),
            "target.x = 40.0; gains.beta = 0.02"
        );
    }

    #[test]
    fn a_preset_replaces_custom_offsets_and_a_handover_comes_first() {
        let params = SimParams::default();
        let event = spec("at = 1\nleader = 5\nformation = { preset = \"column\" }");
        let schedule = Schedule::new("test", &[event], &params, 10).unwrap();
        let (next, model) = schedule.events[0].apply(&params, 10).unwrap();
        assert_eq!(next.leader, 5);
        assert_eq!(model.leader, 4);
        // The column's slots go to the other boids in order: boid 1 first.
        assert_eq!(model.offsets[0], [3.0, 0.0]);
        assert_eq!(model.offsets[4], [0.0, 0.0]);
        assert_eq!(model.offsets[5], [15.0, 0.0]);
    }

    #[test]
    fn an_unknown_key_or_a_bad_value_is_refused_at_load_with_the_entry() {
        let params = SimParams::default();
        let events = [
            spec("at = 1\ntarget = { x = 40.0 }"),
            spec("at = 2\ngains = { betta = 0.1 }"),
            spec("at = -1\nleader = 2"),
            spec("at = 4\nleader = 11"),
            spec("at = 5\ngains = { beta = -1.0 }"),
        ];
        let problems = Schedule::new("test", &events, &params, 10).unwrap_err();
        let text = problems.to_string();
        assert!(
            text.contains("events[1]") && text.contains("betta"),
            "{text}"
        );
        assert!(
            text.contains("events[2].at") && text.contains("≥ 0"),
            "{text}"
        );
        assert!(
            text.contains("events[3].leader") && text.contains("1..=10"),
            "{text}"
        );
        assert!(text.contains("events[4].gains.beta"), "{text}");
        assert!(!text.contains("events[0]"), "{text}");
    }

    #[test]
    fn events_at_one_time_keep_their_file_order() {
        let params = SimParams::default();
        let events = [
            spec("at = 5\ntarget = { x = 30.0 }"),
            spec("at = 2\ntarget = { x = 20.0 }"),
            spec("at = 5\ntarget = { x = 40.0 }"),
        ];
        let schedule = Schedule::new("test", &events, &params, 10).unwrap();
        let order: Vec<usize> = schedule.events.iter().map(|e| e.entry).collect();
        assert_eq!(order, vec![1, 0, 2]);
        assert_eq!(schedule.count_before(5.0), 1);
        assert_eq!(schedule.count_before(5.1), 3);
    }
}
