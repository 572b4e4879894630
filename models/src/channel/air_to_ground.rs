//! Al-Hourani, Kandeepan & Lardner, "Optimal LAP altitude for maximum coverage", IEEE WCL
//! 2014: a line of sight whose probability is an S-curve in the elevation, and excess losses
//! for LoS and NLoS on top of free-space loss at the carrier. No shadowing (the paper's mean
//! excess losses); the state is drawn once per slot, user and UAV from the model's own
//! stream, `"air_to_ground"`.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::shadowing::{Conditional, TwoState, TwoStateModel};
use super::{ChannelModel, Faded, Fading, PathLossConfig, PathLossModel};
use crate::atmosphere::AtmosphericLosses;
use crate::geometry::{Aerial, Ground, distance_m, elevation_deg};
use crate::units::SPEED_OF_LIGHT_M_PER_S;
use crate::validate::Checker;

/// The environments of Al-Hourani et al. (the S-curve's `a`, `b` and the excess losses).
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

    /// Free-space path loss `20 log10(4π d f / c)`, dB.
    fn free_space_loss_db(&self, ground: &Ground, aerial: &Aerial) -> f64 {
        let d = distance_m(ground, aerial).max(1.0);
        20.0 * (4.0 * PI * d * self.carrier_hz / SPEED_OF_LIGHT_M_PER_S).log10()
    }

    /// The gains `(LoS, NLoS)` at this geometry.
    pub fn conditional_gains(&self, ground: &Ground, aerial: &Aerial) -> (f64, f64) {
        let s = self.states(ground, aerial);
        (s.los.gain_at(0.0), s.nlos.map_or(0.0, |n| n.gain_at(0.0)))
    }

    /// Both states at this geometry.
    pub fn states(&self, ground: &Ground, aerial: &Aerial) -> TwoState {
        let p = self.environment.parameters();
        let fspl = self.free_space_loss_db(ground, aerial);
        TwoState {
            los_probability: self.los_probability(ground, aerial),
            los: Conditional {
                path_loss_db: fspl + p.eta_los_db,
                sigma_db: 0.0,
            },
            nlos: Some(Conditional {
                path_loss_db: fspl + p.eta_nlos_db,
                sigma_db: 0.0,
            }),
            clutter_loss_db: None,
            atmospheric: AtmosphericLosses::default(),
        }
    }
}

impl TwoStateModel for AirToGround {
    const STREAM: &'static str = "air_to_ground";

    fn two_state(&self, ground: &Ground, aerial: &Aerial) -> TwoState {
        self.states(ground, aerial)
    }
}

impl PathLossModel for AirToGround {
    fn label(&self) -> String {
        format!("Al-Hourani {:?}", self.environment)
    }

    fn carrier_hz(&self) -> Option<f64> {
        Some(self.carrier_hz)
    }

    fn build(&self, fading: Fading) -> Box<dyn ChannelModel> {
        Box::new(Faded {
            base: *self,
            fading,
        })
    }

    fn check(&self, c: &mut Checker) {
        if !(self.carrier_hz.is_finite() && self.carrier_hz > 0.0) {
            c.push(
                "path_loss.carrier_hz",
                format!("must be > 0 Hz, got {}", self.carrier_hz),
            );
        }
    }

    fn family(carrier_hz: f64) -> Vec<PathLossConfig> {
        [
            Environment::Suburban,
            Environment::Urban,
            Environment::DenseUrban,
            Environment::HighRiseUrban,
        ]
        .map(|environment| {
            PathLossConfig::AirToGround(AirToGround {
                environment,
                carrier_hz,
            })
        })
        .to_vec()
    }
}
