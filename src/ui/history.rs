//! The plots' memory: the flock's series and every boid's, bounded.
//!
//! How it works: a [`Series`] holds (t, value) points; when the longest series
//! is full, every series drops every other point and the sampling interval
//! doubles, so a run of hours keeps constant memory and still spans from
//! t = 0. The flock's series (L, formation error, clearances) are recorded
//! whatever boid is selected; every boid has its own θ, v, ω, σ, η, so
//! selecting a boid shows its past. The per-boid series share a budget
//! ([`BOID_SERIES_BUDGET_POINTS`]), so a large flock keeps fewer points each.

use crate::runner::SimSnapshot;

/// Points per series before decimation.
pub const SERIES_CAPACITY: usize = 2048;
/// Points of all per-boid series together (5 series a boid): 10 boids keep
/// [`SERIES_CAPACITY`] each, 1000 boids ~100 each.
pub const BOID_SERIES_BUDGET_POINTS: usize = 500_000;
/// Smallest interval between recorded samples (sim seconds).
const FIRST_INTERVAL_SECS: f64 = 0.02;

/// One decimated time series.
#[derive(Clone, Debug, Default)]
pub struct Series {
    points: Vec<[f64; 2]>,
}

impl Series {
    fn push(&mut self, t: f64, value: f64) {
        if value.is_finite() {
            self.points.push([t, value]);
        }
    }

    fn halve(&mut self) {
        let kept: Vec<[f64; 2]> = self.points.iter().step_by(2).copied().collect();
        self.points = kept;
    }

    /// The points (t, value).
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The points up to time `t` (a scrub back shows the past of that moment).
    pub fn until(&self, t: f64) -> &[[f64; 2]] {
        &self.points[..self.points.partition_point(|p| p[0] <= t)]
    }

    /// Drops the points after `t` (the run branched there).
    fn truncate_after(&mut self, t: f64) {
        let keep = self.points.partition_point(|p| p[0] <= t);
        self.points.truncate(keep);
    }
}

/// One boid's series.
#[derive(Clone, Debug, Default)]
pub struct BoidSeries {
    /// θ.
    pub theta: Series,
    /// v.
    pub v: Series,
    /// ω.
    pub omega: Series,
    /// σ.
    pub sigma: Series,
    /// η.
    pub eta: Series,
}

impl BoidSeries {
    /// The series in the order θ, v, ω, σ, η (a prediction's order).
    pub fn all(&self) -> [&Series; 5] {
        [&self.theta, &self.v, &self.omega, &self.sigma, &self.eta]
    }

    fn all_mut(&mut self) -> [&mut Series; 5] {
        [
            &mut self.theta,
            &mut self.v,
            &mut self.omega,
            &mut self.sigma,
            &mut self.eta,
        ]
    }
}

/// The flock's series.
#[derive(Clone, Debug, Default)]
pub struct FlockSeries {
    /// log10 L(t).
    pub log_lyapunov: Series,
    /// Formation error.
    pub formation_error: Series,
    /// Obstacle clearance now (centre distance − (ro + r_v), smallest over boids and obstacles).
    pub obstacle_clearance: Series,
    /// Boid clearance now (distance − 2 r_v, smallest over pairs).
    pub boid_clearance: Series,
    /// dL/dt (NaN unless an obstacle moves).
    pub lyapunov_rate: Series,
    /// ∂L/∂t, the moving obstacles' share of dL/dt (NaN unless an obstacle moves).
    pub lyapunov_rate_motion: Series,
}

impl FlockSeries {
    fn all_mut(&mut self) -> [&mut Series; 6] {
        [
            &mut self.log_lyapunov,
            &mut self.formation_error,
            &mut self.obstacle_clearance,
            &mut self.boid_clearance,
            &mut self.lyapunov_rate,
            &mut self.lyapunov_rate_motion,
        ]
    }
}

/// When the next sample of a group of series is due.
#[derive(Clone, Copy, Debug)]
struct SampleClock {
    interval_secs: f64,
    last_secs: f64,
}

impl Default for SampleClock {
    fn default() -> Self {
        Self {
            interval_secs: FIRST_INTERVAL_SECS,
            last_secs: f64::NEG_INFINITY,
        }
    }
}

impl SampleClock {
    /// Whether a sample at `t` is due (and takes it).
    fn due(&mut self, t: f64) -> bool {
        if t < self.last_secs + self.interval_secs {
            return false;
        }
        self.last_secs = t;
        true
    }

    /// Half the samples were dropped: sample half as often.
    fn slow_down(&mut self) {
        self.interval_secs *= 2.0;
    }
}

/// Bounded plot history of the flock and of every boid, since the last reset.
/// A scrub back shows it up to the state's time; a branch drops what came after.
#[derive(Clone, Debug)]
pub struct PlotHistory {
    generation: u64,
    branch: u64,
    /// The time of the state shown: the plots end there.
    pub until_secs: f64,
    flock_clock: SampleClock,
    boid_clock: SampleClock,
    /// The flock's series.
    pub flock: FlockSeries,
    /// Every boid's series, leader first.
    pub boids: Vec<BoidSeries>,
}

impl Default for PlotHistory {
    fn default() -> Self {
        Self {
            generation: u64::MAX,
            branch: 0,
            until_secs: f64::INFINITY,
            flock_clock: SampleClock::default(),
            boid_clock: SampleClock::default(),
            flock: FlockSeries::default(),
            boids: Vec::new(),
        }
    }
}

impl PlotHistory {
    /// Number of boids recorded.
    pub fn boid_count(&self) -> usize {
        self.boids.len()
    }

    /// Points held in the flock's L series.
    pub fn len(&self) -> usize {
        self.flock.log_lyapunov.points.len()
    }

    /// Whether nothing is recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The series of boid `index` (0-based), if recorded.
    pub fn boid(&self, index: usize) -> Option<&BoidSeries> {
        self.boids.get(index)
    }

    /// Points each per-boid series may hold for `boid_count` boids.
    fn boid_capacity(boid_count: usize) -> usize {
        (BOID_SERIES_BUDGET_POINTS / (5 * boid_count.max(1))).clamp(16, SERIES_CAPACITY)
    }

    /// Records a snapshot (starting over after a reset or a load).
    pub fn record(&mut self, snapshot: &SimSnapshot) {
        if snapshot.frame.generation != self.generation
            || snapshot.frame.boids.len() != self.boids.len()
        {
            *self = Self {
                generation: snapshot.frame.generation,
                branch: snapshot.status.branch,
                boids: vec![BoidSeries::default(); snapshot.frame.boids.len()],
                ..Self::default()
            };
        }
        let t = snapshot.frame.sim_time_secs;
        if snapshot.status.branch != self.branch {
            self.branch = snapshot.status.branch;
            let cut = snapshot.status.branch_time_secs;
            for series in self.flock.all_mut() {
                series.truncate_after(cut);
            }
            for boid in &mut self.boids {
                boid.all_mut()
                    .into_iter()
                    .for_each(|series| series.truncate_after(cut));
            }
            self.flock_clock.last_secs = self.flock_clock.last_secs.min(cut);
            self.boid_clock.last_secs = self.boid_clock.last_secs.min(cut);
        }
        self.until_secs = t;
        if self.flock_clock.due(t) {
            let metrics = snapshot.frame.metrics.as_ref();
            let moving = snapshot.values.model.as_ref().is_some_and(|m| m.moving());
            let (dissipation, explicit) = snapshot.frame.lyapunov_rate;
            let (rate, rate_motion) = if moving {
                (dissipation + explicit, explicit)
            } else {
                (f64::NAN, f64::NAN)
            };
            let values = [
                snapshot.frame.lyapunov.max(1e-300).log10(),
                metrics.map_or(f64::NAN, |m| m.formation_error),
                snapshot.frame.clearance.obstacle,
                snapshot.frame.clearance.boid,
                rate,
                rate_motion,
            ];
            for (series, value) in self.flock.all_mut().into_iter().zip(values) {
                series.push(t, value);
            }
            if self.flock.log_lyapunov.points.len() >= SERIES_CAPACITY {
                self.flock.all_mut().into_iter().for_each(Series::halve);
                self.flock_clock.slow_down();
            }
        }
        if self.boid_clock.due(t) {
            for (series, boid) in self.boids.iter_mut().zip(&snapshot.frame.boids) {
                let values = [
                    boid.state.theta,
                    boid.state.v,
                    boid.state.omega,
                    boid.sigma,
                    boid.eta,
                ];
                for (series, value) in series.all_mut().into_iter().zip(values) {
                    series.push(t, value);
                }
            }
            let capacity = Self::boid_capacity(self.boids.len());
            if self
                .boids
                .first()
                .is_some_and(|b| b.theta.points.len() >= capacity)
            {
                for boid in &mut self.boids {
                    boid.all_mut().into_iter().for_each(Series::halve);
                }
                self.boid_clock.slow_down();
            }
        }
    }
}
