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
