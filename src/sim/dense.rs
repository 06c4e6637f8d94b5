//! Dense output: the continuous solution over an accepted step.
//!
//! How it works: every accepted step from t₀ to t₀ + h leaves y₀, y₁, h f(y₀)
//! and h f(y₁) (the field at both ends, which every method evaluates), and
//! Dormand–Prince one more vector from its stages. The solution at
//! t₀ + θ h, θ ∈ [0, 1], is (Hairer, Nørsett & Wanner, *Solving ODEs I*,
//! II.6, the `contd5` of their DOPRI5)
//!
//! y(θ) = y₀ + θ (r₂ + (1 − θ) (r₃ + θ (r₄ + (1 − θ) r₅))),
//!
//! with r₂ = y₁ − y₀, r₃ = h f₀ − r₂, r₄ = r₂ − h f₁ − r₃. With r₅ = 0 this is
//! the cubic Hermite interpolant of the two ends and their derivatives (third
//! order: what `ode23s`, a second-order method, gets); Dormand–Prince's r₅
//! makes it the method's own fourth-order continuous extension, and RODAS
//! puts its own third-order extension in r₃ and r₄ (`rodas.f`'s `CONTRO`,
//! which follows its stiff stages where the Hermite cubic does not). The
//! error of each is within the step's tolerance (tested against a step of
//! the same method landed on the interior time).
//!
//! Events and extremes over a step are located on this polynomial
//! ([`locate_root`], [`locate_minimum`]), as scipy's `solve_ivp(events=…)`
//! and MATLAB's `odeset('Events', …)` do, so what the run reports does not
//! depend on where it was sampled.

/// Which continuous extension a step has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Extension {
    /// The cubic Hermite interpolant (r₅ = 0).
    #[default]
    Hermite,
    /// Dormand–Prince's fourth-order one: r₅ is `extra[0]`.
    Dopri5,
    /// RODAS's third-order one: r₃ and r₄ are `extra[0]` and `extra[1]`.
    Rodas,
}

/// The continuous solution over one accepted step (see the module doc).
/// Recording a step copies its ends and rates (and the method's one or two
/// extra vectors); the coefficients r₂…r₄ are formed where it is read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DenseStep {
    /// The step's start (s).
    pub t0: f64,
    /// Its length (s; 0 before the first step).
    pub h: f64,
    y0: Vec<f64>,
    y1: Vec<f64>,
    /// f(y₀) and f(y₁): the rates at the ends, exactly.
    f0: Vec<f64>,
    f1: Vec<f64>,
    extension: Extension,
    extra: [Vec<f64>; 2],
}

impl DenseStep {
    /// Records a step from (`t0`, `y0`) of length `h` to `y1`, with the field
    /// `f0` at y₀ and `f1` at y₁ (its Hermite interpolant).
    pub fn record(&mut self, t0: f64, h: f64, [y0, y1]: [&[f64]; 2], [f0, f1]: [&[f64]; 2]) {
        for (to, from) in [
            (&mut self.y0, y0),
            (&mut self.y1, y1),
            (&mut self.f0, f0),
            (&mut self.f1, f1),
        ] {
            to.clear();
            to.extend_from_slice(from);
        }
        self.t0 = t0;
        self.h = h;
        self.extension = Extension::Hermite;
    }

    /// The vector a Dormand–Prince step's extension needs (`r5`, already
    /// multiplied by h), to fill after [`Self::record`].
    pub fn dopri5_r5(&mut self) -> &mut Vec<f64> {
        self.extension = Extension::Dopri5;
        &mut self.extra[0]
    }

    /// The two vectors of a RODAS step's extension (`rodas.f`'s `CONTRO`,
    /// y(θ) = (1 − θ) y₀ + θ (y₁ + (1 − θ) (c₂ + θ c₃))), to fill after
    /// [`Self::record`].
    pub fn rodas_c2_c3(&mut self) -> &mut [Vec<f64>; 2] {
        self.extension = Extension::Rodas;
        &mut self.extra
    }

    /// The step's end (s).
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// Whether a step is recorded (there is none before the first).
    pub fn is_empty(&self) -> bool {
        self.h <= 0.0 || self.y0.is_empty()
    }

    /// Entries of the state.
    pub fn len(&self) -> usize {
        self.y0.len()
    }

    /// θ of time `t` in the step (0 at t₀, 1 at its end).
    pub fn theta_of(&self, t: f64) -> f64 {
        if self.h > 0.0 {
            ((t - self.t0) / self.h).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// Entry `j` of the solution at `theta` (the ends exactly).
    #[inline]
    pub fn component(&self, j: usize, theta: f64) -> f64 {
        if theta >= 1.0 {
            return self.y1[j];
        }
        if theta <= 0.0 {
            return self.y0[j];
        }
        let r2 = self.y1[j] - self.y0[j];
        let (r3, r4, r5) = match self.extension {
            Extension::Rodas => (self.extra[0][j], self.extra[1][j], 0.0),
            extension => {
                let r3 = self.h * self.f0[j] - r2;
                let r5 = if extension == Extension::Dopri5 {
                    self.extra[0][j]
                } else {
                    0.0
                };
                (r3, r2 - self.h * self.f1[j] - r3, r5)
            }
        };
        let s = 1.0 - theta;
        self.y0[j] + theta * (r2 + s * (r3 + theta * (r4 + s * r5)))
    }

    /// The solution at `theta` into `out` (as long as the state).
    pub fn state_at(&self, theta: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend((0..self.len()).map(|j| self.component(j, theta)));
    }

    /// d(entry j)/dt at the step's start: the field there, exactly.
    #[inline]
    pub fn rate_at_start(&self, j: usize) -> f64 {
        self.f0[j]
    }

    /// d(entry j)/dt at the step's end: the field there, exactly.
    #[inline]
    pub fn rate_at_end(&self, j: usize) -> f64 {
        self.f1[j]
    }
}

/// How close in θ a located root or extremum is bracketed: 1e-13 of the
/// step, far below the step's own accuracy (and, for steps under 1000 s,
/// below 1e-10 s).
pub const THETA_TOLERANCE: f64 = 1e-13;

/// The root of `g` on [`a`, `b`] ⊂ [0, 1], given g(a) and g(b) of opposite
/// signs (g(b) may be 0), by the Illinois variant of regula falsi, to
/// [`THETA_TOLERANCE`]. Returns θ with g(θ) of g(b)'s sign (or 0): the first
/// point at which the new sign holds, as far as the bracket tells.
pub fn locate_root(
    mut g: impl FnMut(f64) -> f64,
    [mut a, mut b]: [f64; 2],
    [mut ga, mut gb]: [f64; 2],
) -> f64 {
    if ga == 0.0 {
        return a;
    }
    if gb == 0.0 {
        return b;
    }
    let mut side = 0i32;
    for _ in 0..200 {
        if (b - a).abs() <= THETA_TOLERANCE {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc == 0.0 || (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
        if gb == 0.0 {
            break;
        }
    }
    b
}

/// The minimum of `f` on [0, 1] where a minimum is known to lie inside (the
/// rate falls at 0 and rises at 1): Brent's method (golden sections with
/// parabolic steps), to [`THETA_TOLERANCE`]. Returns (θ, f(θ)).
pub fn locate_minimum(mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
    const GOLDEN: f64 = 0.381_966_011_250_105_1;
    let (mut a, mut b) = (0.0f64, 1.0f64);
    let mut x = GOLDEN;
    let mut fx = f(x);
    let (mut w, mut v) = (x, x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let middle = 0.5 * (a + b);
        let tolerance = THETA_TOLERANCE + 1e-10 * x.abs();
        if (x - middle).abs() <= 2.0 * tolerance - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tolerance {
            // A parabola through x, w and v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < 2.0 * tolerance || b - u < 2.0 * tolerance {
                    d = if x < middle { tolerance } else { -tolerance };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < middle { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tolerance {
            x + d
        } else if d > 0.0 {
            x + tolerance
        } else {
            x - tolerance
        };
        let fu = f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_no_fifth_term_it_is_the_cubic_hermite_interpolant() {
        let (y0, y1, f0, f1, h) = (1.0, 2.5, -0.4, 3.0, 0.7);
        let mut dense = DenseStep::default();
        dense.record(10.0, h, [&[y0], &[y1]], [&[f0], &[f1]]);
        for theta in [0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
            let (t2, t3) = (theta * theta, theta * theta * theta);
            let hermite = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
                + (t3 - 2.0 * t2 + theta) * h * f0
                + (-2.0 * t3 + 3.0 * t2) * y1
                + (t3 - t2) * h * f1;
            assert!(
                (dense.component(0, theta) - hermite).abs() < 1e-14,
                "{theta}"
            );
        }
        assert_eq!(dense.component(0, 0.0), y0);
        assert_eq!(dense.component(0, 1.0), y1);
        assert_eq!(dense.rate_at_start(0), f0);
        assert_eq!(dense.rate_at_end(0), f1);
    }

    #[test]
    fn roots_and_minima_are_located_to_the_tolerance() {
        let root = locate_root(|t| t * t - 0.3, [0.0, 1.0], [-0.3, 0.7]);
        assert!((root - 0.3f64.sqrt()).abs() < 1e-12, "{root}");
        // A root at the end of the bracket.
        assert_eq!(locate_root(|t| t - 1.0, [0.0, 1.0], [-1.0, 0.0]), 1.0);
        let (at, value) = locate_minimum(|t| (t - 0.7123).powi(2) + 2.0);
        assert!((at - 0.7123).abs() < 1e-7, "{at}");
        assert!((value - 2.0).abs() < 1e-14);
        let (at, _) = locate_minimum(|t| (t - 0.01).powi(4));
        assert!((at - 0.01).abs() < 1e-3, "{at}");
    }
}
