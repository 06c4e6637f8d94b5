//! How the flock parks: the paper's scheme, or the slide that reaches the
//! final headings t_i3 (`params.parking`).
//!
//! Why a second mode: the paper's closed loop is a continuous, time-invariant
//! state feedback of a nonholonomic system, so by Brockett's condition (R. W.
//! Brockett, "Asymptotic stability and feedback stabilization", 1983) it
//! cannot make the target configuration (t_i1, t_i2, t_i3, 0, 0) asymptotically
//! stable. A boid parks where it arrives, facing the way it drove in (see the
//! README, "The final-orientation finding").
//!
//! How the slide works: the controlled point (x_i, y_i) sits l_1/2 ahead of the
//! axle, so it is fully actuated and the heading follows it like a trailer:
//! tracking a point that moves along a unit vector ê at speed u turns the
//! heading error φ = θ − ∠ê as φ' = −(2u/l_1) sin φ. So each target starts d back
//! along its boid's final heading and slides into its slot:
//!
//! - a progress state s (1 at the start, 0 parked) moves every target:
//!   t_i(s) = t_i − s d w_i, with w_i = ê_i for a leader and w_i = ê_i − ê_L
//!   for a follower (its ghost target already moves with its leader), ê_i the
//!   unit vector of boid i's final heading (with a turning formation, the
//!   heading it has once the offsets have turned onto the leader's t_13:
//!   `turn-slide`); so boid i's target slides along ê_i. One progress s moves
//!   every target, so the slide parks one flock: with several flocks it is
//!   refused (a flock still on its way when the slide has run would park
//!   without its heading);
//! - L gains the term κ_s d² (√(s² + ε²) − ε), ε = ρ_s / d (nearly κ_s d² s: a
//!   pull of constant strength, softened over the last ρ_s of the slide), and
//!   ∂L/∂s = κ_s d² s / √(s² + ε²) + d Σ_i a_i (Δ_i · w_i), a_i = c_i + R_i;
//! - s descends L through a gate: s' = −k_s χ ∂L/∂s / (κ_s d²), with
//!   χ = exp(−H̄ / ρ_s²) and H̄ the flock's mean H_i (distance to target and
//!   speeds). Far from the staging points χ is 0 to rounding and s stays 1;
//!   once the flock is there and slow, s falls at the rate k_s (the targets
//!   move at k_s d) until the last ρ_s, where they slow to rest, and the slide
//!   waits whenever the flock lags (a lag makes ∂L/∂s small).
//!
//! - G_i's heading term is 1 − cos(θ_i − t_i3) in place of the paper's
//!   ½ (θ_i − t_i3)² ([`HeadingTerm`]): the slide turns boids through whole
//!   loops on the way in, and a boid that looped once must count as on its
//!   heading, not 2π off it (the unwrapped term keeps G_i ≈ 2π² and its
//!   repulsions up, holding a leader ≈ 0.06 off its target in `turn`).
//!
//! Then dL/dt = −Σ (δ_i1 v_i² + δ_i2 ω_i²) − k_s χ (∂L/∂s)² / (κ_s d²) ≤ 0:
//! no switch and no clock, L stays a Lyapunov function. It is still a
//! continuous time-invariant (dynamic) feedback, so Brockett's condition
//! still holds: the slide reaches t_i3 from its start s = 1, it does not make
//! the target stable. A boid pushed off its slot after the slide parks with a
//! heading error again (s is then 0 and stays there).

use serde::{Deserialize, Serialize};

/// How the flock parks (`params.parking`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParkingMode {
    /// The paper's scheme (bit for bit): parks on the targets, facing the way it arrived.
    #[default]
    Paper,
    /// The targets start d back along their final headings and slide into the slots.
    Slide,
}

impl ParkingMode {
    /// Every mode, in the order a UI lists them.
    pub const ALL: [Self; 2] = [Self::Paper, Self::Slide];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Slide => "slide",
        }
    }

    /// Whether this is the paper's mode (the default, left out of saved files).
    pub fn is_paper(&self) -> bool {
        *self == Self::Paper
    }
}

/// The validated slide (`parking = "slide"`), see the module doc.
#[derive(Clone, Debug, PartialEq)]
pub struct Slide {
    /// d: how far back along its final heading each target starts (length units).
    pub distance: f64,
    /// κ_s: the pull of the slide towards the slots (term κ_s d² (√(s² + ε²) − ε) in L).
    pub stiffness: f64,
    /// k_s (1/s): how fast s falls when the flock keeps up.
    pub rate: f64,
    /// ρ_s (length units): the gate χ = exp(−H̄/ρ_s²).
    pub radius: f64,
    /// w_i per boid: the direction its target slides in, see the module doc.
    pub directions: Vec<[f64; 2]>,
}

impl Slide {
    /// How far boid i's target is moved at progress s: −s d w_i.
    #[inline]
    pub fn offset(&self, i: usize, progress: f64) -> [f64; 2] {
        let [wx, wy] = self.directions.get(i).copied().unwrap_or([0.0, 0.0]);
        let scale = -progress * self.distance;
        [scale * wx, scale * wy]
    }

    /// Boid i's target `target` moved by the slide at progress s (by [`Self::offset`]).
    #[inline]
    pub fn moved(&self, i: usize, progress: f64, [x, y]: [f64; 2]) -> [f64; 2] {
        let [ox, oy] = self.offset(i, progress);
        [x + ox, y + oy]
    }

    /// ε = ρ_s / d: the progress below which the slide slows to rest.
    fn softening(&self) -> f64 {
        self.radius / self.distance
    }

    /// κ_s d² (√(s² + ε²) − ε): the slide's own term of L, formed as
    /// κ_s d² s² / (√(s² + ε²) + ε), its equal without the cancellation: near
    /// s = 0 the difference of two numbers ≈ ε kept only the last bits of ε
    /// (steps of κ_s d² ulp(ε) ≈ 7e-16 in `turn-slide`), so L jumped by more
    /// than its rounding while the flock stood still and no step was accepted.
    pub fn energy(&self, progress: f64) -> f64 {
        let epsilon = self.softening();
        self.stiffness * self.distance * self.distance * progress * progress
            / (progress.hypot(epsilon) + epsilon)
    }

    /// ∂L/∂s = κ_s d² s / √(s² + ε²) + d Σ_i a_i (Δ_i · w_i), from the sum (`pull`).
    pub fn gradient(&self, progress: f64, pull: f64) -> f64 {
        self.stiffness * self.distance * self.distance * progress / progress.hypot(self.softening())
            + self.distance * pull
    }

    /// The gate χ = exp(−H̄/ρ_s²) from the flock's mean H_i.
    pub fn gate(&self, mean_h: f64) -> f64 {
        (-mean_h / (self.radius * self.radius)).exp()
    }

    /// s' = −k_s χ ∂L/∂s / (κ_s d²).
    pub fn progress_rate(&self, gate: f64, gradient: f64) -> f64 {
        -self.rate * gate * gradient / (self.stiffness * self.distance * self.distance)
    }

    /// The slide's share of dL/dt, −k_s χ (∂L/∂s)² / (κ_s d²) (never positive).
    pub fn dissipation(&self, gate: f64, gradient: f64) -> f64 {
        self.progress_rate(gate, gradient) * gradient
    }
}

/// How G_i measures the heading error Δθ: the paper's ½ Δθ², or with the
/// slide 1 − cos Δθ, which measures the error on the circle. Both agree to
/// O(Δθ⁴) near the target heading, but a boid that has looped once on its way
/// (Δθ ≈ 2π) is then on its heading, not 2π off it: the unwrapped term would
/// make G_i ≈ 2π² and keep its repulsions up as it parks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadingTerm {
    /// ½ Δθ² (the paper's G_i).
    Quadratic,
    /// 1 − cos Δθ (with the slide).
    Wrapped,
}

impl HeadingTerm {
    /// The term and its slope ∂/∂θ_i at the heading error Δθ.
    ///
    /// The wrapped term is formed as 2 sin²(Δθ/2) and its slope as 2 sin(Δθ/2)
    /// cos(Δθ/2), their equals without the cancellation of 1 − cos Δθ (which near
    /// Δθ = 0 keeps only the last bits of 1: an error of ulp(1) on a value of Δθ²/2).
    #[inline]
    pub fn value_and_slope(self, dtheta: f64) -> (f64, f64) {
        match self {
            Self::Wrapped => {
                let (sin, cos) = (0.5 * dtheta).sin_cos();
                (2.0 * sin * sin, 2.0 * sin * cos)
            }
            Self::Quadratic => (0.5 * dtheta * dtheta, dtheta),
        }
    }
}

/// The unit vector of a heading.
pub fn heading_vector(theta: f64) -> [f64; 2] {
    let (sin, cos) = theta.sin_cos();
    [cos, sin]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slides_heading_term_counts_a_whole_loop_as_on_heading() {
        let tau = std::f64::consts::TAU;
        assert!(HeadingTerm::Wrapped.value_and_slope(tau).0.abs() < 1e-15);
        assert!(
            HeadingTerm::Wrapped.value_and_slope(tau + 0.3).0
                - HeadingTerm::Wrapped.value_and_slope(0.3).0
                < 1e-12
        );
        assert_eq!(
            HeadingTerm::Quadratic.value_and_slope(tau).0,
            0.5 * tau * tau
        );
        // Near the heading the two terms agree to O(Δθ⁴), and each slope is its derivative.
        for term in [HeadingTerm::Quadratic, HeadingTerm::Wrapped] {
            let (value, _) = term.value_and_slope(0.01);
            assert!((value - 5e-5).abs() < 1e-9);
            for dtheta in [-2.5, -0.4, 0.0, 0.7, 3.0, 7.0] {
                let h = 1e-5;
                let numeric = (term.value_and_slope(dtheta + h).0
                    - term.value_and_slope(dtheta - h).0)
                    / (2.0 * h);
                assert!((numeric - term.value_and_slope(dtheta).1).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn near_their_zero_the_slide_energy_and_the_heading_term_keep_full_relative_precision() {
        // Both are ≈ c x² near 0; formed as differences of two numbers near a
        // constant they kept only its last bits (an absolute error of ulp(c)).
        let slide = slide();
        let epsilon = 1.0 / 8.0;
        for progress in [1e-9, -3e-7, 2e-4] {
            // κ d² (√(s² + ε²) − ε) = κ d² s²/(2ε) (1 − s²/(4ε²) + …).
            let series = 64.0 * progress * progress / (2.0 * epsilon)
                * (1.0 - progress * progress / (4.0 * epsilon * epsilon));
            let relative = (slide.energy(progress) - series).abs() / series;
            assert!(relative < 1e-12, "s = {progress}: {relative:e}");
        }
        for dtheta in [1e-8, -2e-5, 1e-3] {
            let (value, slope) = HeadingTerm::Wrapped.value_and_slope(dtheta);
            // 1 − cos Δθ = Δθ²/2 − Δθ⁴/24 + …; its slope sin Δθ.
            let series = 0.5 * dtheta * dtheta * (1.0 - dtheta * dtheta / 12.0);
            assert!((value - series).abs() / series < 1e-14, "{dtheta}");
            assert!((slope - dtheta.sin()).abs() <= 2.0 * f64::EPSILON * dtheta.abs());
        }
    }

    fn slide() -> Slide {
        Slide {
            distance: 8.0,
            stiffness: 1.0,
            rate: 0.1,
            radius: 1.0,
            directions: vec![[0.0, 1.0], [0.6, -0.8]],
        }
    }

    #[test]
    fn the_target_moves_back_along_its_direction_by_the_progress() {
        let slide = slide();
        let close = |[x, y]: [f64; 2], [ex, ey]: [f64; 2]| (x - ex).hypot(y - ey) < 1e-15;
        assert!(close(slide.offset(0, 1.0), [0.0, -8.0]));
        assert!(close(slide.offset(1, 0.5), [-2.4, 3.2]));
        assert!(close(slide.offset(0, 0.0), [0.0, 0.0]));
    }

    #[test]
    fn at_rest_on_the_sliding_targets_s_falls_at_the_rate_until_the_last_radius() {
        let slide = slide();
        // ε = ρ_s / d = 1/8: s' = −k_s s / √(s² + ε²), nearly −k_s far from the slot.
        let rate_at = |s: f64| slide.progress_rate(slide.gate(0.0), slide.gradient(s, 0.0));
        assert!((rate_at(1.0) + 0.1 / (1.0f64 + 1.0 / 64.0).sqrt()).abs() < 1e-15);
        assert!((rate_at(0.01) + 0.1 * 0.01 / 0.01f64.hypot(0.125)).abs() < 1e-15);
        let gradient = slide.gradient(0.5, 0.0);
        assert!(slide.dissipation(1.0, gradient) < 0.0);
        // Far from the staging points the gate is shut to rounding.
        assert_eq!(slide.gate(1e4), 0.0);
    }
}
