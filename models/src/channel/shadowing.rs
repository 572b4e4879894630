//! A link's large-scale state: line of sight or not, drawn with its probability, and
//! log-normal shadow fading around the state's path loss — the structure the standard's
//! models share (TR 36.777 Annex B, TR 38.811 §6.6.1–6.6.2) and Al-Hourani's has with `σ = 0`.
//!
//! One realization draws, in this order, a uniform (the state) and a standard normal (the
//! shadowing, in dB: `PL + σ z`), whichever state comes out, so a draw takes the same words of
//! its stream every time. Its mean over both is
//! `Σ_state P(state) · 10^(−PL/10) · exp((σ ln10 / 10)² / 2)` — the mean of a log-normal.

use ntnsim_engine::StreamRng;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use super::{LargeScale, LinkBudget};
use crate::atmosphere::AtmosphericLosses;
use crate::geometry::{Aerial, Ground};
use crate::units::Db;

/// `E[10^(−X/10)]` for `X ~ N(0, σ²)` in dB: `exp((σ ln10 / 10)² / 2)`.
pub(crate) fn lognormal_mean_factor(sigma_db: f64) -> f64 {
    let s = sigma_db * std::f64::consts::LN_10 / 10.0;
    (0.5 * s * s).exp()
}

/// One state's path loss and shadow-fading spread, dB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditional {
    /// The path loss, dB (every loss of the state included).
    pub path_loss_db: f64,
    /// The shadow fading's standard deviation, dB.
    pub sigma_db: f64,
}

impl Conditional {
    /// The mean gain over the shadowing.
    pub fn mean_gain(&self) -> f64 {
        Db(-self.path_loss_db).linear() * lognormal_mean_factor(self.sigma_db)
    }

    /// The gain with the shadowing at `z` standard deviations.
    pub fn gain_at(&self, z: f64) -> f64 {
        Db(-(self.path_loss_db + self.sigma_db * z)).linear()
    }
}

/// A stochastic model whose link is a [`TwoState`] at each geometry (Al-Hourani's, TR 36.777's,
/// TR 38.811's): its [`LargeScale`] behaviour — mean, draw, budget — is that of its states, so
/// it is written once here.
pub(crate) trait TwoStateModel: std::fmt::Debug + Send + Sync {
    /// The name of the per-user stream its states and shadowing draw from.
    const STREAM: &'static str;
    /// The link's two states at this geometry.
    fn two_state(&self, ground: &Ground, aerial: &Aerial) -> TwoState;
}

impl<T: TwoStateModel> LargeScale for T {
    fn stream(&self) -> Option<&'static str> {
        Some(T::STREAM)
    }

    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        self.two_state(ground, aerial).mean_gain()
    }

    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64 {
        self.two_state(ground, aerial).sample(rng)
    }

    fn budget(&self, ground: &Ground, aerial: &Aerial) -> LinkBudget {
        self.two_state(ground, aerial).budget()
    }
}

/// A link's two states at one geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoState {
    /// The probability of a line of sight, in `[0, 1]`.
    pub los_probability: f64,
    /// With a line of sight.
    pub los: Conditional,
    /// Without one; `None` where the model has no such state here (its probability is 0).
    pub nlos: Option<Conditional>,
    /// The clutter loss of the NLoS state, dB, already in its path loss (TR 38.811).
    pub clutter_loss_db: Option<f64>,
    /// The atmosphere's losses, already in both path losses.
    pub atmospheric: AtmosphericLosses,
}

impl TwoState {
    /// The mean gain over the state and the shadowing.
    pub fn mean_gain(&self) -> f64 {
        let p = self.los_probability;
        match &self.nlos {
            Some(nlos) => p * self.los.mean_gain() + (1.0 - p) * nlos.mean_gain(),
            None => self.los.mean_gain(),
        }
    }

    /// One realization: a uniform picks the state, a normal its shadowing.
    pub fn sample(&self, rng: &mut StreamRng) -> f64 {
        let u: f64 = rng.random();
        let z: f64 = StandardNormal.sample(rng);
        match &self.nlos {
            Some(nlos) if u >= self.los_probability => nlos.gain_at(z),
            _ => self.los.gain_at(z),
        }
    }

    /// What the probe prints of it.
    pub fn budget(&self) -> LinkBudget {
        LinkBudget {
            los_probability: self.los_probability,
            path_loss_db_los: self.los.path_loss_db,
            path_loss_db_nlos: self.nlos.map(|s| s.path_loss_db),
            shadow_fading_sigma_db_los: self.los.sigma_db,
            shadow_fading_sigma_db_nlos: self.nlos.map(|s| s.sigma_db),
            clutter_loss_db: self.clutter_loss_db,
            atmospheric: self.atmospheric,
            mean_gain: self.mean_gain(),
        }
    }
}
