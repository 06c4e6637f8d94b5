//! How a run ended — converged, stalled, unfinished, or stopped — decided in
//! one place for the sweep's cells, the invariant check and the what-if.
//!
//! How it works: a [`StallWatch`] is told the leader's distance from its
//! target as the run goes (every sample, every step: any rate); it keeps the
//! reading nearest in time to where the run's last fifth begins. At the end
//! [`Ending::decide`] applies the one rule: a stop is [`Ending::Error`]; a
//! converged flock is [`Ending::Converged`]; else the leader has stalled when
//! it ends outside its target radius having gained less than 1 % of its
//! distance (or 1e-3) over that last fifth ([`Ending::Stalled`]), and is
//! still on its way otherwise ([`Ending::Unfinished`]).

use serde::{Deserialize, Serialize};

/// The stall rule looks at the last fifth of a run.
pub const STALL_WINDOW_FRACTION: f64 = 0.2;
/// Over that window the leader must gain at least this fraction of its
/// distance from the target (and at least [`STALL_PROGRESS_FLOOR`]).
pub const STALL_PROGRESS_FRACTION: f64 = 0.01;
/// The least gain (length units) that counts as progress, whatever the distance.
pub const STALL_PROGRESS_FLOOR: f64 = 1e-3;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// The flock converged (leader in its target, formation formed, at rest).
    Converged,
    /// Not converged, the leader short of its target and no longer getting
    /// closer over the last fifth of the run.
    Stalled,
    /// Neither: still getting closer, or arrived with the formation not yet
    /// settled, at the end of the horizon.
    Unfinished,
    /// The run could not go on: it stopped at the edge of the domain of L (or
    /// its values were not valid).
    Error,
}

impl Ending {
    /// Every ending, in the order the tables list them.
    pub const ALL: [Self; 4] = [
        Self::Converged,
        Self::Stalled,
        Self::Unfinished,
        Self::Error,
    ];

    /// Its name in the CSV and the tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::Stalled => "stalled",
            Self::Unfinished => "unfinished",
            Self::Error => "error",
        }
    }

    /// The one rule: how a run ended that `stopped` (or not), converged (or
    /// not), whose leader is `distance_now` from its target of radius
    /// `target_radius`, its distances watched by `watch`.
    pub fn decide(
        stopped: bool,
        converged: bool,
        watch: &StallWatch,
        distance_now: f64,
        target_radius: f64,
    ) -> Self {
        if stopped {
            Self::Error
        } else if converged {
            Self::Converged
        } else if watch.stalled(distance_now, target_radius) {
            Self::Stalled
        } else {
            Self::Unfinished
        }
    }
}

/// The leader's distance from its target where a run's last fifth begins
/// (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StallWatch {
    /// Where the window begins (s).
    window_start_secs: f64,
    /// The reading nearest to it so far: |t − window start| and the distance.
    nearest: Option<(f64, f64)>,
}

impl StallWatch {
    /// A watch over the run from `start_secs` to `end_secs`.
    pub fn new(start_secs: f64, end_secs: f64) -> Self {
        Self {
            window_start_secs: start_secs + (1.0 - STALL_WINDOW_FRACTION) * (end_secs - start_secs),
            nearest: None,
        }
    }

    /// The leader is `distance` from its target at `time_secs`.
    pub fn observe(&mut self, time_secs: f64, distance: f64) {
        let off = (time_secs - self.window_start_secs).abs();
        if self.nearest.is_none_or(|(nearest, _)| off < nearest) {
            self.nearest = Some((off, distance));
        }
    }

    /// Whether the leader, now `distance_now` from its target, has stalled:
    /// outside `target_radius`, and it gained less than the rule asks since
    /// the window began. Never before a reading was taken.
    pub fn stalled(&self, distance_now: f64, target_radius: f64) -> bool {
        self.nearest.is_some_and(|(_, before)| {
            let needed = (STALL_PROGRESS_FRACTION * before).max(STALL_PROGRESS_FLOOR);
            distance_now > target_radius && before - distance_now < needed
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_reading_is_the_one_nearest_the_last_fifth_at_any_sampling() {
        for every in [0.5, 1.0, 20.0] {
            let mut watch = StallWatch::new(0.0, 100.0);
            let mut t = 0.0;
            while t <= 100.0 {
                // 10 from the target until t = 80, then closing by 0.5 a second.
                watch.observe(t, 10.0 - 0.5 * (t - 80.0).max(0.0));
                t += every;
            }
            assert!(!watch.stalled(0.5, 0.3), "gained 9.5 (every {every} s)");
            assert!(watch.stalled(9.95, 0.3), "gained 0.05 < 1 % of 10");
            assert!(!watch.stalled(0.2, 0.3), "inside the target radius");
        }
        assert!(!StallWatch::new(0.0, 1.0).stalled(5.0, 0.1), "no reading");
    }

    #[test]
    fn a_stop_comes_first_then_convergence_then_the_stall_rule() {
        let mut watch = StallWatch::new(10.0, 20.0);
        watch.observe(18.0, 4.0);
        let decide = |stopped, converged, now| Ending::decide(stopped, converged, &watch, now, 0.5);
        assert_eq!(decide(true, true, 4.0), Ending::Error);
        assert_eq!(decide(false, true, 4.0), Ending::Converged);
        assert_eq!(decide(false, false, 4.0), Ending::Stalled);
        assert_eq!(decide(false, false, 3.0), Ending::Unfinished);
    }
}
