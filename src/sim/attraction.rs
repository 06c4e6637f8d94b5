//! The attraction term H_N of the Lyapunov function (paper eq. 3.1), in the
//! two forms flockfield offers.

use serde::{Deserialize, Serialize};

/// The attraction term H_N of the Lyapunov function (paper eq. 3.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Attraction {
    /// The printed form H_N = ½ ln(H + 1). With the printed gains it cannot
    /// reach the obstacles (see the README); its dynamics are stiff.
    Log,
    /// The classic Lyapunov-based-control-scheme form H_N = H / 2, which
    /// reproduces the paper's Figs. 4 and 6 with the printed gains.
    #[default]
    Quadratic,
}

impl Attraction {
    /// H_N at H = |Δp|² + v² + ω² (Δp: the offset from the boid's target).
    #[inline]
    pub fn value(self, h: f64) -> f64 {
        match self {
            Self::Log => 0.5 * h.ln_1p(),
            Self::Quadratic => 0.5 * h,
        }
    }

    /// c = 2 dH_N/dH at H: ∂H_N/∂x = c Δx (likewise for y, v and ω).
    #[inline]
    pub fn slope(self, h: f64) -> f64 {
        match self {
            Self::Log => 1.0 / (h + 1.0),
            Self::Quadratic => 1.0,
        }
    }

    /// Every form, in the order a UI lists them.
    pub const ALL: [Self; 2] = [Self::Quadratic, Self::Log];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Log => "log",
            Self::Quadratic => "quadratic",
        }
    }
}
