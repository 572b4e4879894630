//! User → UAV channel models (MODEL.md, "User → UAV channel"; the paper's `(channel gain)`).
//!
//! A [`ChannelModel`] gives the power gain between a ground point and an aerial point: its
//! mean (large-scale) value and one random realization, drawn from a stream the caller
//! chooses (so that a draw can be addressed by its coordinates). Built in:
//! - [`FreeSpace`]: `g = β0 / d²` (**Decision** `β0 = −60 dB` at 1 m);
//! - [`AirToGround`]: Al-Hourani et al. (2014), a LoS probability that grows with elevation
//!   and excess losses for LoS and NLoS on top of free-space loss at the carrier;
//! - [`Faded`]: small-scale fading on top of any model: Rayleigh (`|h|² ~ Exp(1)`, the paper)
//!   or Rician with factor `K`.
//!
//! The gain is a power already: it is never squared again (the paper writes `|g|²`).

use std::f64::consts::PI;
use std::fmt::Debug;

use ntnsim_engine::StreamRng;
use rand::RngExt;
use rand_distr::{Distribution, Exp1, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::geometry::{Aerial, Ground, distance_m, elevation_deg};
use crate::units::{Db, SPEED_OF_LIGHT_M_PER_S};
use crate::validate::Issue;

/// The power gain (linear, ≤ 1) between a ground point and an aerial point.
pub trait ChannelModel: Debug + Send + Sync {
    /// The mean gain over the random part of the model.
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64;
    /// One realization, drawing from `rng`.
    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64;

    /// Whether a realization is the mean, drawing nothing (free space).
    fn is_deterministic(&self) -> bool {
        false
    }

    /// `block.count` realizations in a row, each divided by `block.divisor`, appended to
    /// `out`: the same values as that many calls of [`ChannelModel::sample_gain`] (a model
    /// may compute what the draws share once).
    fn sample_gains(
        &self,
        link: Link<'_>,
        rng: &mut StreamRng,
        block: GainBlock,
        out: &mut Vec<f64>,
    ) {
        sample_one_by_one(self, link, rng, block, out);
    }
}

/// The two ends of a user–UAV link.
#[derive(Debug, Clone, Copy)]
pub struct Link<'a> {
    /// The user's point.
    pub ground: &'a Ground,
    /// The UAV's point.
    pub aerial: &'a Aerial,
}

/// A block of gains drawn in a row ([`ChannelModel::sample_gains`]): how many (one per
/// subchannel), and what each is divided by (the noise power, for normalized gains).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainBlock {
    /// Gains to draw.
    pub count: usize,
    /// What each is divided by.
    pub divisor: f64,
}

/// [`ChannelModel::sample_gains`] by `count` calls of [`ChannelModel::sample_gain`].
fn sample_one_by_one<M: ChannelModel + ?Sized>(
    model: &M,
    link: Link<'_>,
    rng: &mut StreamRng,
    block: GainBlock,
    out: &mut Vec<f64>,
) {
    for _ in 0..block.count {
        out.push(model.sample_gain(link.ground, link.aerial, rng) / block.divisor);
    }
}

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

impl ChannelModel for FreeSpaceGain {
    #[inline]
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        let d = distance_m(ground, aerial).max(1.0);
        self.beta0 / (d * d)
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, _: &mut StreamRng) -> f64 {
        self.mean_gain(ground, aerial)
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

impl ChannelModel for FreeSpace {
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        FreeSpaceGain::from(*self).mean_gain(ground, aerial)
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64 {
        FreeSpaceGain::from(*self).sample_gain(ground, aerial, rng)
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}

/// The environments of Al-Hourani, Kandeepan & Lardner, "Optimal LAP altitude for maximum
/// coverage", IEEE WCL 2014 (the S-curve parameters `a`, `b` and excess losses in dB).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Environment {
    /// a = 4.88, b = 0.43, η_LoS = 0.1 dB, η_NLoS = 21 dB.
    Suburban,
    /// a = 9.61, b = 0.16, η_LoS = 1.0 dB, η_NLoS = 20 dB.
    Urban,
    /// a = 12.08, b = 0.11, η_LoS = 1.6 dB, η_NLoS = 23 dB.
    DenseUrban,
    /// a = 27.23, b = 0.08, η_LoS = 2.3 dB, η_NLoS = 34 dB.
    HighRiseUrban,
}

/// Al-Hourani's fitted constants of one environment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirToGroundParameters {
    /// `a` of the LoS probability's S-curve.
    pub a: f64,
    /// `b` of the LoS probability's S-curve.
    pub b: f64,
    /// The excess loss of a line of sight, dB.
    pub eta_los_db: f64,
    /// The excess loss without one, dB.
    pub eta_nlos_db: f64,
}

impl Environment {
    /// Its constants.
    pub fn parameters(self) -> AirToGroundParameters {
        let (a, b, eta_los_db, eta_nlos_db) = match self {
            Environment::Suburban => (4.88, 0.43, 0.1, 21.0),
            Environment::Urban => (9.61, 0.16, 1.0, 20.0),
            Environment::DenseUrban => (12.08, 0.11, 1.6, 23.0),
            Environment::HighRiseUrban => (27.23, 0.08, 2.3, 34.0),
        };
        AirToGroundParameters {
            a,
            b,
            eta_los_db,
            eta_nlos_db,
        }
    }
}

/// Al-Hourani's air-to-ground model: `P_LoS(θ) = 1 / (1 + a·exp(−b(θ − a)))` with `θ` the
/// elevation in degrees; path loss `FSPL(d, f) + η_LoS` or `+ η_NLoS` dB.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AirToGround {
    /// The propagation environment (default urban).
    pub environment: Environment,
    /// Carrier frequency, Hz (default 2 GHz, the S band the paper's scenario sits in; the
    /// paper states no carrier for the users' links).
    pub carrier_hz: f64,
}

impl Default for AirToGround {
    fn default() -> Self {
        AirToGround {
            environment: Environment::Urban,
            carrier_hz: 2e9,
        }
    }
}

impl AirToGround {
    /// The probability of a line of sight.
    pub fn los_probability(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        let AirToGroundParameters { a, b, .. } = self.environment.parameters();
        let theta = elevation_deg(ground, aerial);
        1.0 / (1.0 + a * (-b * (theta - a)).exp())
    }

    /// Free-space gain `(c / (4π d f))²`.
    fn free_space_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        let d = distance_m(ground, aerial).max(1.0);
        let r = SPEED_OF_LIGHT_M_PER_S / (4.0 * PI * d * self.carrier_hz);
        r * r
    }

    /// The gains `(LoS, NLoS)` at this geometry.
    pub fn conditional_gains(&self, ground: &Ground, aerial: &Aerial) -> (f64, f64) {
        let p = self.environment.parameters();
        let fs = self.free_space_gain(ground, aerial);
        (
            fs * Db(-p.eta_los_db).linear(),
            fs * Db(-p.eta_nlos_db).linear(),
        )
    }
}

impl ChannelModel for AirToGround {
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        let p = self.los_probability(ground, aerial);
        let (los, nlos) = self.conditional_gains(ground, aerial);
        p * los + (1.0 - p) * nlos
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64 {
        let (los, nlos) = self.conditional_gains(ground, aerial);
        if rng.random::<f64>() < self.los_probability(ground, aerial) {
            los
        } else {
            nlos
        }
    }
}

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

/// A channel model with small-scale fading on top: `g = mean-model realization × |h|²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Faded<C> {
    /// The large-scale model.
    pub base: C,
    /// The fading on top.
    pub fading: Fading,
}

impl<C: ChannelModel> ChannelModel for Faded<C> {
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        self.base.mean_gain(ground, aerial)
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64 {
        self.base.sample_gain(ground, aerial, rng) * self.fading.sample(rng)
    }

    fn sample_gains(
        &self,
        link: Link<'_>,
        rng: &mut StreamRng,
        block: GainBlock,
        out: &mut Vec<f64>,
    ) {
        if !self.base.is_deterministic() {
            return sample_one_by_one(self, link, rng, block, out);
        }
        // The large-scale gain once for the block; the same products as one draw at a time.
        let mean = self.base.mean_gain(link.ground, link.aerial);
        for _ in 0..block.count {
            out.push(mean * self.fading.sample(rng) / block.divisor);
        }
    }
}

/// The large-scale part of a scenario's channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PathLossConfig {
    /// See [`FreeSpace`].
    FreeSpace(FreeSpace),
    /// See [`AirToGround`].
    AirToGround(AirToGround),
}

/// The choice of user → UAV channel in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelConfig {
    /// Large-scale loss.
    pub path_loss: PathLossConfig,
    /// Small-scale fading, drawn per slot, user, UAV and subchannel.
    pub fading: Fading,
}

impl Default for ChannelConfig {
    /// The paper scenario: `β0/d²` with `β0 = −60 dB` and Rayleigh fading.
    fn default() -> Self {
        ChannelConfig {
            path_loss: PathLossConfig::FreeSpace(FreeSpace::default()),
            fading: Fading::Rayleigh,
        }
    }
}

impl ChannelConfig {
    /// The model this configuration names.
    pub fn build(&self) -> Box<dyn ChannelModel> {
        match self.path_loss {
            PathLossConfig::FreeSpace(m) => Box::new(Faded {
                base: FreeSpaceGain::from(m),
                fading: self.fading,
            }),
            PathLossConfig::AirToGround(m) => Box::new(Faded {
                base: m,
                fading: self.fading,
            }),
        }
    }

    /// Every value out of its range, each with its path (relative to this part).
    pub fn validate(&self) -> Vec<Issue> {
        let mut bad = Vec::new();
        match self.path_loss {
            PathLossConfig::FreeSpace(m) => {
                if !(m.beta0.0.is_finite() && m.beta0.0 <= 0.0) {
                    bad.push(Issue::new(
                        "path_loss.beta0",
                        format!("must be a finite gain ≤ 0 dB, got {}", m.beta0.0),
                    ));
                }
            }
            PathLossConfig::AirToGround(m) => {
                if !(m.carrier_hz.is_finite() && m.carrier_hz > 0.0) {
                    bad.push(Issue::new(
                        "path_loss.carrier_hz",
                        format!("must be > 0 Hz, got {}", m.carrier_hz),
                    ));
                }
            }
        }
        if let Fading::Rician { k_factor } = self.fading
            && !(k_factor.is_finite() && k_factor >= 0.0)
        {
            bad.push(Issue::new(
                "fading.k_factor",
                format!("must be a finite number ≥ 0, got {k_factor}"),
            ));
        }
        bad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_space_gain_at_the_paper_altitude() {
        // β0 = 1e-6, d = 400 m straight down: g = 1e-6 / 160 000 = 6.25e-12.
        let g =
            FreeSpace::default().mean_gain(&Ground::new(0.0, 0.0), &Aerial::new(0.0, 0.0, 400.0));
        assert!((g - 6.25e-12).abs() < 1e-24);
    }

    #[test]
    fn al_hourani_los_probability_by_hand() {
        // Urban at 45°: 1 / (1 + 9.61·exp(−0.16·(45 − 9.61))) = 1 / (1 + 9.61·exp(−5.6624))
        //             = 1 / (1 + 9.61·0.0034744) = 1 / 1.033388 = 0.967692.
        let m = AirToGround {
            environment: Environment::Urban,
            carrier_hz: 2e9,
        };
        let p = m.los_probability(&Ground::new(0.0, 0.0), &Aerial::new(300.0, 0.0, 300.0));
        assert!((p - 0.967_692).abs() < 1e-5, "{p}");
        // High-rise urban at 10°: 1 / (1 + 27.23·exp(−0.08·(10 − 27.23))) = 1 / (1 + 27.23·3.9684)
        //                      = 1 / 109.06 = 0.009169.
        let m = AirToGround {
            environment: Environment::HighRiseUrban,
            carrier_hz: 2e9,
        };
        let x = 100.0 / 10f64.to_radians().tan();
        let p = m.los_probability(&Ground::new(0.0, 0.0), &Aerial::new(x, 0.0, 100.0));
        assert!((p - 0.009_169).abs() < 2e-6, "{p}");
    }

    #[test]
    fn air_to_ground_losses_by_hand() {
        // d = 1000 m, f = 2 GHz: FSPL = 20 log10(4π·1000·2e9 / 299 792 458) = 98.4684 dB.
        // Suburban LoS adds 0.1 dB: gain = 10^(−9.85684) = 1.3904e-10.
        let m = AirToGround {
            environment: Environment::Suburban,
            carrier_hz: 2e9,
        };
        let (los, nlos) =
            m.conditional_gains(&Ground::new(0.0, 0.0), &Aerial::new(0.0, 0.0, 1000.0));
        assert!(
            (Db::from_linear(los).0 + 98.5684).abs() < 1e-3,
            "{}",
            Db::from_linear(los).0
        );
        assert!((Db::from_linear(nlos).0 + 119.4684).abs() < 1e-3);
    }

    #[test]
    fn bad_channel_parameters_are_named() {
        let c = ChannelConfig {
            path_loss: PathLossConfig::AirToGround(AirToGround {
                environment: Environment::Urban,
                carrier_hz: 0.0,
            }),
            fading: Fading::Rician { k_factor: -1.0 },
        };
        let fields: Vec<_> = c.validate().into_iter().map(|i| i.path).collect();
        assert_eq!(fields, ["path_loss.carrier_hz", "fading.k_factor"]);
    }
}
