//! The run a figure draws: `simulate`'s samples, kept in memory.
//!
//! How it works: [`record`] calls [`crate::simulate::run`] (the same
//! integration, the same sample grid, the same stop handling as `simulate
//! --out`) and keeps, at every state the CSV gets a row for, each boid's
//! (x, y, θ, v, ω, σ, η), L, the formation error, the smallest clearances and
//! where the obstacles, walls and targets are. A test compares these samples
//! with `simulate --out` at the same times.

use crate::sim::ValidScenario;
use crate::sim::metrics::Moments;
use crate::sim::parking::ParkingMode;
use crate::simulate::{self, RunSample, SimulateError, SimulateOptions, Summary};

/// One boid at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoidSample {
    /// Position x.
    pub x: f64,
    /// Position y.
    pub y: f64,
    /// Heading θ (rad).
    pub theta: f64,
    /// Speed v (length units/s).
    pub v: f64,
    /// Turn rate ω (rad/s).
    pub omega: f64,
    /// Control σ = dv/dt (length units/s²).
    pub sigma: f64,
    /// Control η = dω/dt (rad/s²).
    pub eta: f64,
    /// Its final orientation t_i3 there (rad; turned with its formation).
    pub target_theta: f64,
}

/// The flock at one sample time.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Simulated time (s).
    pub t: f64,
    /// The leading boid (0-based; changes at a handover).
    pub leader: usize,
    /// Every boid.
    pub boids: Vec<BoidSample>,
    /// The Lyapunov function L.
    pub lyapunov: f64,
    /// Max over followers of the distance to the ghost target.
    pub formation_error: f64,
    /// Smallest centre distance − (ro + r_v) now (∞ without obstacles).
    pub obstacle_clearance: f64,
    /// Smallest boid distance − 2 r_v now (∞ with one boid).
    pub boid_clearance: f64,
    /// Obstacles now (x, y, radius).
    pub obstacles: Vec<[f64; 3]>,
    /// Walls now (a_x, a_y, b_x, b_y, half-thickness).
    pub walls: Vec<[f64; 5]>,
    /// Each flock's target now (x, y, radius).
    pub targets: Vec<[f64; 3]>,
}

/// A whole run: its samples, its moments and its summary.
#[derive(Clone, Debug)]
pub struct SampledRun {
    /// The scenario's name.
    pub name: String,
    /// Samples at t = 0, dt, 2 dt, … (and where the run stopped).
    pub samples: Vec<Sample>,
    /// The summary `simulate` prints (its `error` says why a run stopped).
    pub summary: Summary,
    /// Body length l_1 (axle distance).
    pub l1: f64,
    /// Body width l_2 (axle length).
    pub l2: f64,
    /// Protective radius r_v (the obstacles' rings are radius + r_v).
    pub protective_radius: f64,
}

impl SampledRun {
    /// The run's moments.
    pub fn moments(&self) -> Moments {
        self.summary.moments
    }

    /// Why the run stopped early, if it did.
    pub fn stop(&self) -> Option<&str> {
        self.summary.error.as_deref()
    }

    /// The last sample's time (the end, or where the run stopped).
    pub fn end_secs(&self) -> f64 {
        self.samples.last().map_or(0.0, |sample| sample.t)
    }

    /// Sample `index`'s time (0 for an index past the samples).
    pub fn time_of(&self, index: usize) -> f64 {
        self.samples.get(index).map_or(0.0, |sample| sample.t)
    }

    /// Index of the sample nearest `t`.
    pub fn nearest(&self, t: f64) -> usize {
        let after = self.samples.partition_point(|sample| sample.t < t);
        match (after.checked_sub(1), self.samples.get(after)) {
            (Some(before), Some(next)) => {
                let before_t = self.samples.get(before).map_or(f64::NEG_INFINITY, |s| s.t);
                if t - before_t <= next.t - t {
                    before
                } else {
                    after
                }
            }
            (Some(before), None) => before,
            (None, _) => 0,
        }
    }
}

fn sample_of(run: &RunSample<'_>) -> Sample {
    let model = run.model;
    let t = run.time_secs;
    let boids = (0..model.boid_count)
        .filter_map(|index| {
            let boid = run.boid(index)?;
            let (sigma, eta) = run.controls(index);
            Some(BoidSample {
                x: boid.x,
                y: boid.y,
                theta: boid.theta,
                v: boid.v,
                omega: boid.omega,
                sigma,
                eta,
                target_theta: run.target_heading(index),
            })
        })
        .collect();
    let (obstacle_clearance, boid_clearance) = run.clearances();
    let targets = if model.flocks.len() > 1 {
        model
            .flocks
            .iter()
            .map(|head| [head.target[0], head.target[1], head.target_radius])
            .collect()
    } else {
        vec![[model.target[0], model.target[1], model.target_radius]]
    };
    Sample {
        t,
        leader: model.leader,
        boids,
        lyapunov: run.lyapunov(),
        formation_error: run.formation().0,
        obstacle_clearance,
        boid_clearance,
        obstacles: model.obstacles_at(t),
        walls: model.walls_at(t),
        targets,
    }
}

/// Runs `scenario` to `t_end_secs`, keeping a sample every `sample_dt_secs`.
///
/// A run that stops early (it could not stay inside the domain of L) is
/// still a recording, up to the stop; its summary's `error` says why.
pub fn record(
    scenario: &ValidScenario,
    t_end_secs: f64,
    sample_dt_secs: f64,
) -> Result<SampledRun, SimulateError> {
    let options = SimulateOptions {
        t_end_secs,
        sample_dt_secs,
        rtol: None,
        atol: None,
        out: None,
        summary: None,
    };
    let mut samples = Vec::new();
    let summary = match simulate::run(scenario, &options, |run| samples.push(sample_of(run))) {
        Ok(summary) => summary,
        Err(SimulateError::Stopped { summary, .. }) => *summary,
        Err(error) => return Err(error),
    };
    Ok(SampledRun {
        name: scenario.scenario.scene.name.clone(),
        samples,
        summary,
        l1: scenario.model.l1,
        l2: scenario.model.l2,
        protective_radius: scenario.model.protective_radius,
    })
}

/// The same scenario run with the other parking mode, for the headings chart
/// (see [`parking_comparison`]).
#[derive(Clone, Debug)]
pub struct ParkingComparison {
    /// The figure's own run's mode.
    pub own: ParkingMode,
    /// The mode of the run beside it.
    pub other: ParkingMode,
    /// That run, or why the scenario refuses it (e.g. a slide that would cross a disk).
    pub run: Result<SampledRun, String>,
}

/// Where a final heading t_i3 is not 0 the parking mode decides whether it is
/// reached, so the figures run the scenario with the other mode too (the
/// paper's beside the slide) and draw both runs' headings. `None` when every
/// t_i3 is 0 (the paper's scenarios: nothing to compare, no second run).
pub fn parking_comparison(
    scenario: &ValidScenario,
    t_end_secs: f64,
    sample_dt_secs: f64,
) -> Result<Option<ParkingComparison>, SimulateError> {
    if scenario.model.final_theta.iter().all(|theta| *theta == 0.0) {
        return Ok(None);
    }
    let own = scenario.scenario.params.parking;
    let other = match own {
        ParkingMode::Paper => ParkingMode::Slide,
        ParkingMode::Slide => ParkingMode::Paper,
    };
    let mut edited = scenario.scenario.clone();
    edited.params.parking = other;
    let run = match edited.validate() {
        Ok(valid) => Ok(record(&valid, t_end_secs, sample_dt_secs)?),
        Err(error) => Err(error.to_string()),
    };
    Ok(Some(ParkingComparison { own, other, run }))
}
