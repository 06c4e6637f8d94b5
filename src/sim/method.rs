//! Which adaptive integrator advances the flock (`sim::integrate` has them).

use serde::{Deserialize, Serialize};

/// Which integrator advances the flock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `rosenbrock` for the stiff `log` attraction, `dopri5` for `quadratic`.
    #[default]
    Auto,
    /// Explicit Dormand–Prince 5(4), adaptive.
    Dopri5,
    /// Linearly implicit Rosenbrock 2(3) (Shampine's ode23s), adaptive, L-stable.
    Rosenbrock,
}

impl Method {
    /// Every method, in the order a UI lists them.
    pub const ALL: [Self; 3] = [Self::Auto, Self::Dopri5, Self::Rosenbrock];

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Dopri5 => "dopri5",
            Self::Rosenbrock => "rosenbrock",
        }
    }
}
