//! User → UAV channel models (MODEL.md, "User → UAV channel"; the paper's `(channel gain)`).
//!
//! A channel is a large-scale model ([`LargeScale`]: path loss, line-of-sight state,
//! shadowing) with small-scale [`Fading`] on top ([`Faded`]). Built in, one file each:
//! - [`FreeSpace`]: `g = β0 / d²` (the paper; **Decision** `β0 = −60 dB` at 1 m);
//! - [`AirToGround`]: Al-Hourani et al. (2014), a LoS probability that grows with elevation
//!   and excess losses for LoS and NLoS on top of free-space loss at the carrier;
//! - [`Tr36777`]: 3GPP TR 36.777 Annex B's aerial-vehicle channel (UMa-AV, UMi-AV, RMa-AV),
//!   by the UAV's height;
//! - [`Tr38811`]: 3GPP TR 38.811 §6.6's ground-to-platform channel by elevation (dense urban,
//!   urban, suburban, rural; S and Ka band), optionally with the atmosphere's losses.
//!
//! Randomness is split by what it models: a stochastic large-scale model draws its state and
//! shadowing once per slot, user and UAV from its own named stream ([`LargeScale::stream`]),
//! the fading once per subchannel from the `"fading"` stream — so choosing a large-scale
//! model leaves every fading draw, task arrival and move of a run as it was. The gain is a
//! power already: it is never squared again (the paper writes `|g|²`).

mod air_to_ground;
mod config;
mod fading;
mod free_space;
pub mod shadowing;
pub mod tr36777;
pub mod tr38811;

use std::fmt::Debug;

use ntnsim_engine::StreamRng;
use serde::{Deserialize, Serialize};

pub use self::air_to_ground::{AirToGround, AirToGroundParameters, Environment};
pub use self::config::{ChannelConfig, PathLossConfig, PathLossModel, Reach};
pub use self::fading::Fading;
pub use self::free_space::{FreeSpace, FreeSpaceGain};
pub use self::tr36777::{AerialScenario, Tr36777};
pub use self::tr38811::{ElevationRule, NtnEnvironment, Tr38811, Tr38811Model};
use crate::atmosphere::AtmosphericLosses;
use crate::geometry::{Aerial, Ground};

/// What a link's large-scale model gives at one geometry, for people (the `channel` probe)
/// as much as for code. Path losses include every loss of their state (clutter, atmosphere).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkBudget {
    /// The probability of a line of sight.
    pub los_probability: f64,
    /// The path loss with a line of sight, dB.
    pub path_loss_db_los: f64,
    /// The path loss without one, dB; `None` where the model has no NLoS state.
    pub path_loss_db_nlos: Option<f64>,
    /// The shadow fading's σ with a line of sight, dB.
    pub shadow_fading_sigma_db_los: f64,
    /// The shadow fading's σ without one, dB.
    pub shadow_fading_sigma_db_nlos: Option<f64>,
    /// The clutter loss (in the NLoS path loss), dB, where the model has one.
    pub clutter_loss_db: Option<f64>,
    /// The atmosphere's losses (in both path losses).
    pub atmospheric: AtmosphericLosses,
    /// The mean gain over state and shadowing (linear).
    pub mean_gain: f64,
}

impl LinkBudget {
    /// A deterministic line of sight with path loss `path_loss_db`.
    pub fn line_of_sight(path_loss_db: f64) -> LinkBudget {
        LinkBudget {
            los_probability: 1.0,
            path_loss_db_los: path_loss_db,
            path_loss_db_nlos: None,
            shadow_fading_sigma_db_los: 0.0,
            shadow_fading_sigma_db_nlos: None,
            clutter_loss_db: None,
            atmospheric: AtmosphericLosses::default(),
            mean_gain: crate::units::Db(-path_loss_db).linear(),
        }
    }
}

/// The large-scale part of a channel: path loss, line-of-sight state and shadowing.
pub trait LargeScale: Debug + Send + Sync {
    /// The name of the stream its realizations draw from; `None`: it draws nothing.
    fn stream(&self) -> Option<&'static str>;
    /// The mean gain (linear, ≤ 1) over its random part.
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64;
    /// One realization, drawing from `rng` (its own stream, sought to the link's block).
    fn sample_gain(&self, ground: &Ground, aerial: &Aerial, rng: &mut StreamRng) -> f64;
    /// Its budget at this geometry.
    fn budget(&self, ground: &Ground, aerial: &Aerial) -> LinkBudget;
}

/// The streams one link's draws come from, each already sought to the link's block.
#[derive(Debug)]
pub struct LinkDraws<'a> {
    /// The large-scale model's own stream.
    pub large_scale: &'a mut StreamRng,
    /// The fading stream.
    pub fading: &'a mut StreamRng,
}

/// The power gain (linear, ≤ 1) between a ground point and an aerial point.
pub trait ChannelModel: Debug + Send + Sync {
    /// The mean gain over the random part of the model.
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64;
    /// The large-scale budget at this geometry.
    fn budget(&self, ground: &Ground, aerial: &Aerial) -> LinkBudget;
    /// The large-scale model's stream name (`None`: it draws nothing).
    fn large_scale_stream(&self) -> Option<&'static str>;
    /// The gains of one link on `block.count` subchannels, each divided by `block.divisor`,
    /// appended to `out`: one large-scale realization for the link, then one fading draw per
    /// subchannel in order (so the first `k` gains do not depend on how many are asked for).
    fn sample_gains(
        &self,
        link: Link<'_>,
        draws: LinkDraws<'_>,
        block: GainBlock,
        out: &mut Vec<f64>,
    );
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

/// A large-scale model with small-scale fading on top: `g = large-scale realization × |h|²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Faded<C> {
    /// The large-scale model.
    pub base: C,
    /// The fading on top.
    pub fading: Fading,
}

impl<C: LargeScale> ChannelModel for Faded<C> {
    fn mean_gain(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        self.base.mean_gain(ground, aerial)
    }

    fn budget(&self, ground: &Ground, aerial: &Aerial) -> LinkBudget {
        self.base.budget(ground, aerial)
    }

    fn large_scale_stream(&self) -> Option<&'static str> {
        self.base.stream()
    }

    fn sample_gains(
        &self,
        link: Link<'_>,
        draws: LinkDraws<'_>,
        block: GainBlock,
        out: &mut Vec<f64>,
    ) {
        // The state and the shadowing are flat across the subchannels of one UAV's band.
        let large = match self.base.stream() {
            None => self.base.mean_gain(link.ground, link.aerial),
            Some(_) => self
                .base
                .sample_gain(link.ground, link.aerial, draws.large_scale),
        };
        for _ in 0..block.count {
            out.push(large * self.fading.sample(draws.fading) / block.divisor);
        }
    }
}
