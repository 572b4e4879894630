//! Free-space loss with a reference gain, the paper's channel: `g = β0 / d²` (MODEL.md,
//! **Decision** `β0 = −60 dB` at 1 m).

use serde::{Deserialize, Serialize};

use super::{ChannelModel, Faded, Fading, LargeScale, LinkBudget, PathLossConfig, PathLossModel};
use crate::geometry::{Aerial, Ground, distance_m};
use crate::units::Db;
use crate::validate::Checker;
use ntnsim_engine::StreamRng;

/// Free-space loss with reference gain `β0` at 1 m: `g = β0 / d²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FreeSpace {
    /// Gain at the reference distance of 1 m.
    pub beta0: Db,
}

impl Default for FreeSpace {
    fn default() -> Self {
        FreeSpace { beta0: Db(-60.0) }
    }
}

/// [`FreeSpace`] with `β0` already linear: what a scenario's channel is built into, so the
/// hot path never converts decibels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSpaceGain {
    beta0: f64,
}

impl From<FreeSpace> for FreeSpaceGain {
    fn from(m: FreeSpace) -> Self {
        FreeSpaceGain {
            beta0: m.beta0.linear(),
        }
    }
}

impl LargeScale for FreeSpaceGain {
    fn stream(&self) -> Option<&'static str> {
        None
    }

    #[inline]
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        let d = distance_m(ground, aerial).max(1.0);
        self.beta0 / (d * d)
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, _: &mut StreamRng) -> f64 {
        self.mean_gain(ground, aerial)
    }

    fn budget(&self, ground: &Ground, aerial: &Aerial) -> LinkBudget {
        LinkBudget::line_of_sight(-Db::from_linear(self.mean_gain(ground, aerial)).0)
    }
}

impl LargeScale for FreeSpace {
    fn stream(&self) -> Option<&'static str> {
        None
    }

    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        FreeSpaceGain::from(*self).mean_gain(ground, aerial)
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64 {
        FreeSpaceGain::from(*self).sample_gain(ground, aerial, rng)
    }

    fn budget(&self, ground: &Ground, aerial: &Aerial) -> LinkBudget {
        FreeSpaceGain::from(*self).budget(ground, aerial)
    }
}

impl PathLossModel for FreeSpace {
    fn label(&self) -> String {
        format!("free space (β0 {} dB)", self.beta0.0)
    }

    fn carrier_hz(&self) -> Option<f64> {
        None
    }

    fn build(&self, fading: Fading) -> Box<dyn ChannelModel> {
        let base = FreeSpaceGain::from(*self);
        Box::new(Faded { base, fading })
    }

    fn check(&self, c: &mut Checker) {
        if !(self.beta0.0.is_finite() && self.beta0.0 <= 0.0) {
            c.push(
                "path_loss.beta0",
                format!("must be a finite gain ≤ 0 dB, got {}", self.beta0.0),
            );
        }
    }

    fn family(_: f64) -> Vec<PathLossConfig> {
        vec![PathLossConfig::FreeSpace(FreeSpace::default())]
    }
}
