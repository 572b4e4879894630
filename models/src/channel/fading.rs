//! Small-scale fading, a unit-mean power factor `|h|²` drawn per slot, user, UAV and
//! subchannel from the user's `"fading"` stream (MODEL.md: Rayleigh, the paper's).

use ntnsim_engine::StreamRng;
use rand_distr::{Distribution, Exp1, StandardNormal};
use serde::{Deserialize, Serialize};

/// Small-scale fading, a unit-mean power factor `|h|²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Fading {
    /// No fading: `|h|² = 1`.
    None,
    /// Rayleigh: `|h|² ~ Exp(1)` (the paper).
    Rayleigh,
    /// Rician with factor `K` (LoS to scattered power, linear): `h = √(K/(K+1)) + √(1/(K+1))·CN(0,1)`.
    Rician {
        /// The K factor, linear, ≥ 0 (0 is Rayleigh).
        k_factor: f64,
    },
}

impl Fading {
    /// One draw of `|h|²` (mean 1).
    #[inline]
    pub fn sample(&self, rng: &mut StreamRng) -> f64 {
        match *self {
            Fading::None => 1.0,
            Fading::Rayleigh => Exp1.sample(rng),
            Fading::Rician { k_factor } => {
                let los = (k_factor / (k_factor + 1.0)).sqrt();
                let s = (1.0 / (2.0 * (k_factor + 1.0))).sqrt();
                let re: f64 = StandardNormal.sample(rng);
                let im: f64 = StandardNormal.sample(rng);
                let (x, y) = (los + s * re, s * im);
                x * x + y * y
            }
        }
    }
}
