//! 3GPP TR 36.777 Annex B, the channel between a terrestrial site and an aerial vehicle, by
//! the vehicle's height `h` (m) and the horizontal and 3-D distances `d_2D`, `d_3D` (m):
//! LoS probability (Table B-1), path loss with and without a line of sight and the shadow
//! fading's σ (Table B-2), for the UMa-AV, UMi-AV and RMa-AV scenarios, at carrier `f_c` (GHz).
//!
//! The standard writes these for an aerial *user* and a base station on a mast; ntnsim's
//! link is the reverse (a ground user, a UAV base station), and path loss is reciprocal, so
//! the UAV takes the aerial role and the ground user the terrestrial one, at its own
//! height (the ground, `z = 0`) rather than the standard's mast. **Decision** (the standard
//! has no ground-user-to-aerial-base-station model; this is its nearest).
//!
//! Heights outside a scenario's range (UMa-AV and UMi-AV `22.5 < h ≤ 300 m`, RMa-AV
//! `10 < h ≤ 300 m`; below, the standard falls back to TR 38.901's terrestrial users) and
//! horizontal distances beyond its reach (4 km, 10 km for RMa-AV) are refused by the
//! scenario's validation. The state and the shadowing are drawn once per slot, user and UAV
//! from the model's own stream, `"tr36777"`.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::config::standard_carrier;
use super::shadowing::{Conditional, TwoState, TwoStateModel};
use super::{ChannelModel, Faded, Fading, PathLossConfig, PathLossModel};
use crate::atmosphere::AtmosphericLosses;
use crate::geometry::{Aerial, Ground, distance_m, horizontal_distance_m};
use crate::validate::Checker;

/// The deployment scenarios of TR 36.777 Annex B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AerialScenario {
    /// Urban macro (25 m masts in the standard).
    UmaAv,
    /// Urban micro (10 m masts).
    UmiAv,
    /// Rural macro (35 m masts).
    RmaAv,
}

impl AerialScenario {
    /// Its name as the standard writes it.
    pub fn label(self) -> &'static str {
        match self {
            AerialScenario::UmaAv => "UMa-AV",
            AerialScenario::UmiAv => "UMi-AV",
            AerialScenario::RmaAv => "RMa-AV",
        }
    }

    /// The aerial heights its formulas hold for: `(low, high]`, m.
    pub(crate) fn height_range_m(self) -> (f64, f64) {
        match self {
            AerialScenario::UmaAv | AerialScenario::UmiAv => (22.5, 300.0),
            AerialScenario::RmaAv => (10.0, 300.0),
        }
    }

    /// The longest horizontal distance its path loss holds for, m (Table B-2).
    pub fn max_horizontal_m(self) -> f64 {
        match self {
            AerialScenario::UmaAv | AerialScenario::UmiAv => 4_000.0,
            AerialScenario::RmaAv => 10_000.0,
        }
    }
}

/// TR 36.777's aerial-vehicle channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tr36777 {
    /// The deployment scenario (default UMa-AV).
    pub scenario: AerialScenario,
    /// Carrier frequency, Hz (default 2 GHz).
    pub carrier_hz: f64,
}

impl Default for Tr36777 {
    fn default() -> Self {
        Tr36777 {
            scenario: AerialScenario::UmaAv,
            carrier_hz: 2e9,
        }
    }
}

/// Table B-1's shape, `1` up to `d_1`, then `d_1/d + exp(−d/p_1)(1 − d_1/d)`.
fn los_shape(d2d_m: f64, d1_m: f64, p1_m: f64) -> f64 {
    if d2d_m <= d1_m {
        1.0
    } else {
        d1_m / d2d_m + (-d2d_m / p1_m).exp() * (1.0 - d1_m / d2d_m)
    }
}

impl Tr36777 {
    /// Whether `height_m` lies in the scenario's range; the message says the range if not.
    pub fn check_height(&self, height_m: f64) -> Result<(), String> {
        let (low, high) = self.scenario.height_range_m();
        if height_m > low && height_m <= high {
            Ok(())
        } else {
            Err(format!(
                "TR 36.777 {} holds for aerial heights {low} < h ≤ {high} m, got {height_m} m",
                self.scenario.label()
            ))
        }
    }

    /// The LoS probability (Table B-1) at horizontal distance `d2d_m` and height `height_m`.
    pub fn los_probability(&self, d2d_m: f64, height_m: f64) -> f64 {
        let lg = height_m.log10();
        match self.scenario {
            AerialScenario::UmaAv if height_m <= 100.0 => {
                los_shape(d2d_m, (460.0 * lg - 700.0).max(18.0), 4300.0 * lg - 3800.0)
            }
            AerialScenario::UmiAv => {
                los_shape(d2d_m, (294.05 * lg - 432.94).max(18.0), 233.98 * lg - 0.95)
            }
            AerialScenario::RmaAv if height_m <= 40.0 => los_shape(
                d2d_m,
                (1350.8 * lg - 1602.0).max(18.0),
                (15021.0 * lg - 16053.0).max(1000.0),
            ),
            AerialScenario::UmaAv | AerialScenario::RmaAv => 1.0,
        }
    }

    /// The LoS and NLoS states (Table B-2) at `d3d_m` and `height_m`; no NLoS state where
    /// the standard gives none for the height (UMa-AV above 100 m, where `P_LoS = 1`).
    pub(crate) fn conditionals(
        &self,
        d3d_m: f64,
        height_m: f64,
    ) -> (Conditional, Option<Conditional>) {
        let fc = self.carrier_hz / 1e9;
        let (lg_h, lg_d) = (height_m.log10(), d3d_m.max(1.0).log10());
        // 20 log10(40π f_c / 3): the free-space loss at 1 m, f_c in GHz.
        let at_one_metre = 20.0 * (40.0 * PI * fc / 3.0).log10();
        match self.scenario {
            AerialScenario::UmaAv => {
                let los = Conditional {
                    path_loss_db: 28.0 + 22.0 * lg_d + 20.0 * fc.log10(),
                    sigma_db: 4.64 * (-0.0066 * height_m).exp(),
                };
                let nlos = (height_m <= 100.0).then(|| Conditional {
                    path_loss_db: -17.5 + (46.0 - 7.0 * lg_h) * lg_d + at_one_metre,
                    sigma_db: 6.0,
                });
                (los, nlos)
            }
            AerialScenario::UmiAv => {
                let fitted = 30.9 + (22.25 - 0.5 * lg_h) * lg_d + 20.0 * fc.log10();
                let los = Conditional {
                    path_loss_db: fitted.max(at_one_metre + 20.0 * lg_d),
                    sigma_db: (5.0 * (-0.01 * height_m).exp()).max(2.0),
                };
                let nlos = 32.4 + (43.2 - 7.6 * lg_h) * lg_d + 20.0 * fc.log10();
                let nlos = Conditional {
                    path_loss_db: nlos.max(los.path_loss_db),
                    sigma_db: 8.0,
                };
                (los, Some(nlos))
            }
            AerialScenario::RmaAv => {
                let los = Conditional {
                    path_loss_db: (23.9 - 1.8 * lg_h).max(20.0) * lg_d + at_one_metre,
                    sigma_db: 4.2 * (-0.0046 * height_m).exp(),
                };
                let nlos = -12.0 + (35.0 - 5.3 * lg_h) * lg_d + at_one_metre;
                let nlos = Conditional {
                    path_loss_db: nlos.max(los.path_loss_db),
                    sigma_db: 6.0,
                };
                (los, Some(nlos))
            }
        }
    }

    /// Both states at this geometry.
    pub fn states(&self, ground: &Ground, aerial: &Aerial) -> TwoState {
        let height_m = aerial.z;
        let (los, nlos) = self.conditionals(distance_m(ground, aerial), height_m);
        TwoState {
            los_probability: self.los_probability(horizontal_distance_m(ground, aerial), height_m),
            los,
            nlos,
            clutter_loss_db: None,
            atmospheric: AtmosphericLosses::default(),
        }
    }
}

impl TwoStateModel for Tr36777 {
    const STREAM: &'static str = "tr36777";

    fn two_state(&self, ground: &Ground, aerial: &Aerial) -> TwoState {
        self.states(ground, aerial)
    }
}

impl PathLossModel for Tr36777 {
    fn label(&self) -> String {
        format!("TR 36.777 {}", self.scenario.label())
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
        standard_carrier(c, self.carrier_hz);
    }

    fn check_height(&self, height_m: f64) -> Result<(), String> {
        Tr36777::check_height(self, height_m)
    }

    fn max_horizontal_m(&self) -> Option<f64> {
        Some(self.scenario.max_horizontal_m())
    }

    fn family(carrier_hz: f64) -> Vec<PathLossConfig> {
        [
            AerialScenario::UmaAv,
            AerialScenario::UmiAv,
            AerialScenario::RmaAv,
        ]
        .map(|scenario| {
            PathLossConfig::Tr36777(Tr36777 {
                scenario,
                carrier_hz,
            })
        })
        .to_vec()
    }
}
