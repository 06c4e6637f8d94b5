//! Helpers shared by the integration tests.
#![allow(dead_code)] // Each test binary uses a different subset.

use flockfield::config;
use flockfield::sim::{Flock, ValidScenario};

/// A built-in scenario, validated.
pub fn builtin(name: &str) -> ValidScenario {
    config::builtin(name)
        .unwrap_or_else(|| panic!("no built-in scenario {name}"))
        .unwrap_or_else(|error| panic!("{error}"))
}

/// Samples of a run: (t, formation error, per-boid x, per-boid θ).
pub struct Trace {
    pub times: Vec<f64>,
    pub formation_error: Vec<f64>,
    pub xs: Vec<Vec<f64>>,
    pub leader_x: Vec<f64>,
}

/// Runs `flock` to `t_end`, sampling every `dt`.
pub fn trace(flock: &mut Flock, t_end: f64, dt: f64) -> Trace {
    let mut trace = Trace {
        times: Vec::new(),
        formation_error: Vec::new(),
        xs: Vec::new(),
        leader_x: Vec::new(),
    };
    let n = flock.model().boid_count;
    let mut k = 0u64;
    loop {
        let t = k as f64 * dt;
        if t > t_end + 1e-9 {
            break;
        }
        flock
            .advance_to(t)
            .unwrap_or_else(|error| panic!("{error}"));
        trace.times.push(t);
        trace.formation_error.push(flock.metrics().formation_error);
        let xs: Vec<f64> = (0..n).map(|i| flock.boid(i).unwrap().x).collect();
        trace.leader_x.push(xs[0]);
        trace.xs.push(xs);
        k += 1;
    }
    trace
}
