//! A scenario: the initial flock ([`SceneConfig`]) plus the live-tunable
//! parameters ([`SimParams`]), exactly as a scenario file holds them.
//!
//! How it works: a file has two tables, `[scene]` (changing it means a reset)
//! and `[params]` (editable while the flock moves). [`Scenario::validate`]
//! expands the parameters into a [`Model`] and checks that the initial state
//! lies in the domain of L, collecting every problem with its key.

use serde::{Deserialize, Serialize};

use crate::sim::domain::Barrier;
use crate::sim::model::Model;
use crate::sim::params::{PerBoid, SimParams};
use crate::sim::problem::{Problem, Problems};
use crate::sim::state::{self, BoidState};

/// The initial flock. Changing it means a reset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneConfig {
    /// Short name shown in the UI.
    pub name: String,
    /// One line about the scenario.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Initial states, boid 1 (the leader) first (default: Table 1).
    pub boids: Vec<BoidState>,
}

impl Default for SceneConfig {
    fn default() -> Self {
        // Table 1: θ = 0, v = 0.5, ω = 0.8 for every boid.
        let positions = [
            (8.0, 24.0),
            (8.0, 27.0),
            (8.0, 21.0),
            (8.0, 30.0),
            (2.0, 24.0),
            (8.0, 18.0),
            (2.0, 30.0),
            (2.0, 27.0),
            (2.0, 21.0),
            (2.0, 18.0),
        ];
        Self {
            name: "arrowhead".to_owned(),
            description: String::new(),
            boids: positions
                .iter()
                .map(|&(x, y)| BoidState {
                    x,
                    y,
                    theta: 0.0,
                    v: 0.5,
                    omega: 0.8,
                })
                .collect(),
        }
    }
}

/// A whole scenario file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// The initial flock.
    pub scene: SceneConfig,
    /// The live-tunable parameters.
    pub params: SimParams,
    /// Scheduled changes and handovers (`[[events]]`, see `sim::events`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<crate::sim::events::EventSpec>,
}

/// A scenario that passed validation, with its dense model and initial state vector.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidScenario {
    /// The scenario as written.
    pub scenario: Scenario,
    /// Its dense model.
    pub model: Model,
    /// Its initial state vector (5 n numbers, and ψ with a turning formation).
    pub initial_state: Vec<f64>,
    /// Its scheduled events, validated against its parameters (empty without `[[events]]`).
    pub schedule: std::sync::Arc<crate::sim::events::Schedule>,
    /// The list-valued keys the file left out and that were taken from Table 1,
    /// each as a sentence for the user ("no `params.obstacles`: using Table 1's
    /// two disks; …"); empty for a file that writes them (filled by the loader).
    pub defaults_taken: Vec<String>,
}

/// Whether `barrier` depends on any of the parameter `keys` (relative to `[params]`).
fn depends_on(barrier: Barrier, keys: &[String]) -> bool {
    let prefixes: &[&str] = match barrier {
        Barrier::Speed => &["limits.v_max"],
        Barrier::TurnRate => &["limits."],
        Barrier::Obstacle(_) => &["obstacles", "body."],
        Barrier::Wall(_) => &["walls", "body."],
        Barrier::Boid(_) => &["body."],
        Barrier::NotFinite => &[],
    };
    keys.iter()
        .any(|key| prefixes.iter().any(|prefix| key.starts_with(prefix)))
}

impl Scenario {
    /// Number of boids.
    pub fn boid_count(&self) -> usize {
        self.scene.boids.len()
    }

    /// Validates the parameters, the events and the initial state; keys are
    /// full paths (`params.gains.alpha`, `events[0].leader`).
    pub fn validate(&self) -> Result<ValidScenario, Problems> {
        self.validate_from(&format!("scenario `{}`", self.scene.name))
    }

    /// Every start coordinate finite.
    fn check_finite_starts(&self, problems: &mut Problems) {
        for (index, boid) in self.scene.boids.iter().enumerate() {
            for (name, value) in [
                ("x", boid.x),
                ("y", boid.y),
                ("theta", boid.theta),
                ("v", boid.v),
                ("omega", boid.omega),
            ] {
                if !value.is_finite() {
                    problems.push(Problem::new(
                        format!("scene.boids[{index}].{name}"),
                        format!("is {value} for boid {}; it must be finite", index + 1),
                    ));
                }
            }
        }
    }

    /// Every boid starts inside D(L), except for the barriers of parameters in
    /// `reset` (refused already; the defaults stood in for them).
    fn check_starts_in_domain(
        &self,
        model: &Model,
        initial_state: &[f64],
        reset: &[String],
        problems: &mut Problems,
    ) {
        for violation in model.domain_violations(initial_state) {
            if violation.barrier == Barrier::NotFinite || depends_on(violation.barrier, reset) {
                continue;
            }
            let boid = self
                .scene
                .boids
                .get(violation.boid)
                .copied()
                .unwrap_or_default();
            problems.push(Problem::new(
            format!("scene.boids[{}]", violation.boid),
            format!(
                "(boid {} at x = {}, y = {}, v = {}, ω = {}) starts outside the domain of L: {}; {}",
                violation.boid + 1,
                boid.x,
                boid.y,
                boid.v,
                boid.omega,
                violation,
                violation.fix()
            ),
        ));
        }
    }

    /// [`Scenario::validate`], naming `source` (the file) in the messages of
    /// scheduled events refused during the run.
    pub fn validate_from(&self, source: &str) -> Result<ValidScenario, Problems> {
        let n = self.boid_count();
        let mut problems = Problems::default();
        if n > crate::sim::params::MAX_BOIDS {
            // Refused before any n × n table or per-boid check is made.
            problems.push(Problem::new(
                "scene.boids",
                format!(
                    "lists {n} boids; at most {} (each evaluation of L is O(n²)); split the flock into several scenarios",
                    crate::sim::params::MAX_BOIDS
                ),
            ));
            return Err(problems);
        }
        self.check_finite_starts(&mut problems);
        if n == 0 {
            problems.push(Problem::new(
                "scene.boids",
                "is empty; list at least one boid (the leader), e.g. boids = [{ x = 0.0, y = 0.0 }]",
            ));
        }
        // With invalid parameters the start is still checked, against the
        // defaults of the invalid numbers, for the barriers they do not touch.
        let (model, reset) = match self.params.validate(n) {
            Ok(model) => (Some(model), Vec::new()),
            Err(param_problems) => {
                let keys: Vec<String> = param_problems.0.iter().map(|p| p.key.clone()).collect();
                problems.0.extend(param_problems.prefixed("params.").0);
                let key_refs: Vec<&str> = keys.iter().map(String::as_str).collect();
                let (repaired, kept) = self.params.with_defaults_for(&key_refs);
                let model = if kept.is_empty() {
                    repaired.validate(n).ok()
                } else {
                    None
                };
                (model, keys)
            }
        };
        let Some(model) = model else {
            return Err(problems);
        };
        let mut initial_state = state::flatten(&self.scene.boids);
        model.adapt_state(&mut initial_state, 0.0);
        self.check_starts_in_domain(&model, &initial_state, &reset, &mut problems);
        if problems.0.is_empty() {
            start_overflow(&model, &initial_state, &mut problems);
        }
        let Some(model) = reset.is_empty().then_some(model) else {
            return Err(problems);
        };
        let schedule =
            match crate::sim::events::Schedule::new(source, &self.events, &self.params, n) {
                Ok(schedule) => schedule,
                Err(event_problems) => {
                    problems.0.extend(event_problems.0);
                    crate::sim::events::Schedule::default()
                }
            };
        problems.into_result(ValidScenario {
            scenario: self.clone(),
            model,
            initial_state,
            schedule: std::sync::Arc::new(schedule),
            defaults_taken: Vec::new(),
        })
    }

    /// A scaled-up version of Table 1 with `boid_count` boids: the leader at
    /// (8, 24), followers on a square lattice 3 apart behind it (in the domain
    /// of L for any n), a `grid` formation, one number per gain. For benchmarks.
    pub fn scaled_table_1(boid_count: usize) -> Self {
        let columns = (boid_count as f64).sqrt().ceil().max(1.0) as usize;
        let mut boids = vec![BoidState {
            x: 8.0,
            y: 24.0,
            theta: 0.0,
            v: 0.5,
            omega: 0.8,
        }];
        for index in 0..boid_count.saturating_sub(1) {
            let row = (index / columns + 1) as f64;
            let column = (index % columns) as f64 - (columns as f64 - 1.0) / 2.0;
            boids.push(BoidState {
                x: 8.0 - 3.0 * row,
                // In its slot: the ghost target is (x_L − a_i, y_L − b_i).
                y: 24.0 - 3.0 * column,
                theta: 0.0,
                v: 0.5,
                omega: 0.8,
            });
        }
        let mut params = SimParams::default();
        params.gains.delta1 = PerBoid::All(2.0);
        params.gains.delta2 = PerBoid::All(2.0);
        params.formation = crate::sim::params::FormationSpec {
            preset: crate::sim::params::FormationPreset::Grid,
            columns,
            ..Default::default()
        };
        // Far enough left that no boid of the lattice starts inside a ring.
        params
            .obstacles
            .iter_mut()
            .for_each(|obstacle| obstacle.x += 30.0);
        Self {
            events: Vec::new(),
            scene: SceneConfig {
                name: format!("scaled-{boid_count}"),
                description: format!("Table 1 scaled up to {boid_count} boids"),
                boids,
            },
            params,
        }
    }
}

/// Refuses a start whose L, σ or η does not compute (numbers so large that
/// they overflow, e.g. a spacing of 1e308): the run would begin with NaN.
fn start_overflow(model: &crate::sim::Model, state: &[f64], problems: &mut Problems) {
    let mut ws = crate::sim::potential::Workspace::new(model.boid_count);
    let mut derivative = vec![0.0; state.len()];
    let evaluated = crate::sim::control::derivative(model, state, &mut ws, &mut derivative);
    if evaluated.is_ok() && ws.lyapunov.is_finite() && derivative.iter().all(|d| d.is_finite()) {
        return;
    }
    // The first boid whose own terms or controls do not compute, else boid 1.
    let boid = (0..model.boid_count)
        .find(|&i| !(ws.terms[i].is_finite() && ws.sigma[i].is_finite() && ws.eta[i].is_finite()))
        .unwrap_or(0);
    problems.push(Problem::new(
        format!("scene.boids[{boid}]"),
        format!(
            "(boid {}) starts where L or its controls do not compute (L = {}, σ = {}, η = {}): \
             the numbers overflow; keep gains, formation sizes, positions and the target \
             well below 1e150",
            boid + 1,
            ws.lyapunov,
            ws.sigma[boid],
            ws.eta[boid]
        ),
    ));
}
