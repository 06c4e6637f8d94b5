//! Which adaptive integrator advances the flock (`sim::integrate` has them).

use serde::{Deserialize, Serialize};

use crate::sim::attraction::Attraction;

/// Which integrator advances the flock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `rodas4` for the stiff `log` attraction, `dopri5` for `quadratic`.
    #[default]
    Auto,
    /// Explicit Dormand–Prince 5(4), adaptive.
    Dopri5,
    /// Linearly implicit Rosenbrock 2(3) (Shampine's ode23s), adaptive, L-stable.
    Rosenbrock,
    /// Hairer & Wanner's RODAS, a Rosenbrock 4(3) method, adaptive, L-stable
    /// and stiffly accurate.
    Rodas4,
}

impl Method {
    /// Every method, in the order a UI lists them.
    pub const ALL: [Self; 4] = [Self::Auto, Self::Dopri5, Self::Rosenbrock, Self::Rodas4];

    /// The method that runs: `auto` resolved for `attraction` (RODAS for the stiff
    /// `log`, Dormand–Prince for `quadratic`), any other as it is.
    pub fn resolved(self, attraction: Attraction) -> Solver {
        match (self, attraction) {
            (Self::Auto, Attraction::Log) | (Self::Rodas4, _) => Solver::Rodas4,
            (Self::Auto, Attraction::Quadratic) | (Self::Dopri5, _) => Solver::Dopri5,
            (Self::Rosenbrock, _) => Solver::Rosenbrock,
        }
    }

    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Dopri5 => "dopri5",
            Self::Rosenbrock => "rosenbrock",
            Self::Rodas4 => "rodas4",
        }
    }
}

/// The integrator that runs: a [`Method`] with `auto` resolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// Explicit Dormand–Prince 5(4).
    Dopri5,
    /// Linearly implicit Rosenbrock 2(3).
    Rosenbrock,
    /// RODAS 4(3).
    Rodas4,
}

impl Solver {
    /// The order of the error estimate's exponent (1 / this in the step controller).
    pub fn error_order(self) -> f64 {
        match self {
            Self::Rosenbrock => 3.0,
            Self::Rodas4 => 4.0,
            Self::Dopri5 => 5.0,
        }
    }

    /// Its name, as its [`Method`] is written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dopri5 => "dopri5",
            Self::Rosenbrock => "rosenbrock",
            Self::Rodas4 => "rodas4",
        }
    }
}
