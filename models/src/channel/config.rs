//! The scenario's choice of user → UAV channel, its checks, and what it is built into.

use serde::{Deserialize, Serialize};

use super::{
    AirToGround, ChannelModel, Faded, Fading, FreeSpace, FreeSpaceGain, Tr36777, Tr38811,
    Tr38811Model,
};
use crate::atmosphere::Atmosphere;
use crate::validate::{Checker, Issue, readable};

/// The carriers the standard's models hold for, Hz: TR 38.811's and TR 38.901's 0.5–100 GHz
/// (the formulas TR 36.777 Annex B extends).
const STANDARD_CARRIER_HZ: (f64, f64) = (0.5e9, 100e9);

/// The large-scale part of a scenario's channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PathLossConfig {
    /// See [`FreeSpace`].
    FreeSpace(FreeSpace),
    /// See [`AirToGround`].
    AirToGround(AirToGround),
    /// See [`Tr36777`].
    Tr36777(Tr36777),
    /// See [`Tr38811`].
    Tr38811(Tr38811),
}

impl PathLossConfig {
    /// A short name for tables and plots.
    pub fn label(&self) -> String {
        match self {
            PathLossConfig::FreeSpace(m) => format!("free space (β0 {} dB)", m.beta0.0),
            PathLossConfig::AirToGround(m) => format!("Al-Hourani {:?}", m.environment),
            PathLossConfig::Tr36777(m) => format!("TR 36.777 {}", m.scenario.label()),
            PathLossConfig::Tr38811(m) => format!("TR 38.811 {:?}", m.environment),
        }
    }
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

/// Where the UAVs can be relative to the users: what a model's range is checked against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// The UAVs' lowest altitude, m.
    pub altitude_min_m: f64,
    /// Their highest, m.
    pub altitude_max_m: f64,
    /// The longest horizontal distance between a user and a UAV (the area's diagonal), m.
    pub max_horizontal_m: f64,
}

impl ChannelConfig {
    /// The model this configuration names.
    pub fn build(&self) -> Box<dyn ChannelModel> {
        let fading = self.fading;
        match self.path_loss {
            PathLossConfig::FreeSpace(m) => Box::new(Faded {
                base: FreeSpaceGain::from(m),
                fading,
            }),
            PathLossConfig::AirToGround(base) => Box::new(Faded { base, fading }),
            PathLossConfig::Tr36777(base) => Box::new(Faded { base, fading }),
            PathLossConfig::Tr38811(m) => Box::new(Faded {
                base: Tr38811Model::from(m),
                fading,
            }),
        }
    }

    /// Every value out of its range, each with its path (relative to this part).
    pub fn validate(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        match &self.path_loss {
            PathLossConfig::FreeSpace(m) => {
                if !(m.beta0.0.is_finite() && m.beta0.0 <= 0.0) {
                    c.push(
                        "path_loss.beta0",
                        format!("must be a finite gain ≤ 0 dB, got {}", m.beta0.0),
                    );
                }
            }
            PathLossConfig::AirToGround(m) => {
                if !(m.carrier_hz.is_finite() && m.carrier_hz > 0.0) {
                    c.push(
                        "path_loss.carrier_hz",
                        format!("must be > 0 Hz, got {}", m.carrier_hz),
                    );
                }
            }
            PathLossConfig::Tr36777(m) => standard_carrier(&mut c, m.carrier_hz),
            PathLossConfig::Tr38811(m) => {
                standard_carrier(&mut c, m.carrier_hz);
                if let Some(a) = &m.atmosphere {
                    c.nested("path_loss.atmosphere", a.validate());
                    if c.issues.iter().all(|i| i.path != "path_loss.carrier_hz")
                        && let Some(why) = Atmosphere::carrier_issue(m.carrier_hz)
                    {
                        c.push("path_loss.carrier_hz", why);
                    }
                }
            }
        }
        if let Fading::Rician { k_factor } = self.fading
            && !(k_factor.is_finite() && k_factor >= 0.0)
        {
            c.push(
                "fading.k_factor",
                format!("must be a finite number ≥ 0, got {k_factor}"),
            );
        }
        c.issues
    }

    /// The model's range against where the UAVs can be, with paths from the world's root
    /// (`channel_path` names this part there): TR 36.777's heights and distances.
    pub fn validate_reach(&self, reach: Reach, channel_path: &str) -> Vec<Issue> {
        let mut bad = Vec::new();
        if let PathLossConfig::Tr36777(m) = &self.path_loss {
            let model = format!("under {channel_path}.path_loss");
            for (path, h) in [
                ("uavs.kinematics.altitude_min_m", reach.altitude_min_m),
                ("uavs.kinematics.altitude_max_m", reach.altitude_max_m),
            ] {
                if let Err(why) = m.check_height(h) {
                    bad.push(Issue::new(path, format!("{why} ({model})")));
                }
            }
            let limit = m.scenario.max_horizontal_m();
            if reach.max_horizontal_m > limit {
                bad.push(Issue::new(
                    "area",
                    format!(
                        "its diagonal, {} m, exceeds the {limit} m horizontal distance TR 36.777 \
                         {} holds for ({model})",
                        readable(reach.max_horizontal_m),
                        m.scenario.label()
                    ),
                ));
            }
        }
        bad
    }
}

/// The carrier of a standard's model lies in its range.
fn standard_carrier(c: &mut Checker, carrier_hz: f64) {
    c.within(
        "path_loss.carrier_hz",
        carrier_hz,
        STANDARD_CARRIER_HZ.0,
        STANDARD_CARRIER_HZ.1,
    );
}
