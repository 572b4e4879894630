//! The scenario's choice of user → UAV channel, its checks, and what it is built into.

use serde::{Deserialize, Serialize};

use super::{AirToGround, ChannelModel, Fading, FreeSpace, Tr36777, Tr38811};
use crate::validate::{Checker, Issue, readable};

/// The carriers the standard's models hold for, Hz: TR 38.811's and TR 38.901's 0.5–100 GHz
/// (the formulas TR 36.777 Annex B extends).
const STANDARD_CARRIER_HZ: (f64, f64) = (0.5e9, 100e9);

/// What every large-scale model a scenario can name says of itself: the one interface a new
/// model implements, beside its one entry in [`PathLossConfig`]'s table below.
pub trait PathLossModel {
    /// A short name for tables and plots (`TR 36.777 UMa-AV`).
    fn label(&self) -> String;
    /// Its carrier, Hz, where the model has one.
    fn carrier_hz(&self) -> Option<f64>;
    /// The channel: this model with `fading` on top.
    fn build(&self, fading: Fading) -> Box<dyn ChannelModel>;
    /// Its values out of range, with paths under the channel (`path_loss.carrier_hz`).
    fn check(&self, c: &mut Checker);
    /// Whether its formulas hold at a UAV height of `height_m` (the reason if not).
    fn check_height(&self, height_m: f64) -> Result<(), String> {
        let _ = height_m;
        Ok(())
    }
    /// The longest horizontal distance its formulas hold for, m, where they have one.
    fn max_horizontal_m(&self) -> Option<f64> {
        None
    }
    /// The models of its family the probe draws side by side, at `carrier_hz`.
    fn family(carrier_hz: f64) -> Vec<PathLossConfig>
    where
        Self: Sized;
}

/// The table of large-scale models: each entry a variant of [`PathLossConfig`] (its name in a
/// scenario file) and the type that implements [`PathLossModel`]; the dispatch and the
/// probe's catalogue are made from it, so adding a model is adding one entry.
macro_rules! path_loss_models {
    ($($(#[$doc:meta])* $variant:ident($model:ty)),* $(,)?) => {
        /// The large-scale part of a scenario's channel.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        pub enum PathLossConfig {
            $($(#[$doc])* $variant($model)),*
        }

        impl PathLossConfig {
            /// The model, by the interface every model implements.
            pub fn model(&self) -> &dyn PathLossModel {
                match self {
                    $(PathLossConfig::$variant(m) => m),*
                }
            }

            /// Every model's family at `carrier_hz`, in the table's order.
            pub fn catalogue(carrier_hz: f64) -> Vec<PathLossConfig> {
                let mut out = Vec::new();
                $(out.extend(<$model as PathLossModel>::family(carrier_hz));)*
                out
            }
        }
    };
}

path_loss_models! {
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
        self.model().label()
    }

    /// Its carrier, Hz, where the model has one.
    pub fn carrier_hz(&self) -> Option<f64> {
        self.model().carrier_hz()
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
        self.path_loss.model().build(self.fading)
    }

    /// Every value out of its range, each with its path (relative to this part).
    pub fn validate(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        self.path_loss.model().check(&mut c);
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
    pub(crate) fn validate_reach(&self, reach: Reach, channel_path: &str) -> Vec<Issue> {
        let m = self.path_loss.model();
        let model = format!("under {channel_path}.path_loss");
        let mut bad = Vec::new();
        for (path, h) in [
            ("uavs.kinematics.altitude_min_m", reach.altitude_min_m),
            ("uavs.kinematics.altitude_max_m", reach.altitude_max_m),
        ] {
            if let Err(why) = m.check_height(h) {
                bad.push(Issue::new(path, format!("{why} ({model})")));
            }
        }
        if let Some(limit) = m.max_horizontal_m()
            && reach.max_horizontal_m > limit
        {
            bad.push(Issue::new(
                "area",
                format!(
                    "its diagonal, {} m, exceeds the {limit} m horizontal distance {} holds for \
                     ({model})",
                    readable(reach.max_horizontal_m),
                    m.label()
                ),
            ));
        }
        bad
    }
}

/// The carrier of a standard's model lies in its range.
pub(super) fn standard_carrier(c: &mut Checker, carrier_hz: f64) {
    c.within(
        "path_loss.carrier_hz",
        carrier_hz,
        STANDARD_CARRIER_HZ.0,
        STANDARD_CARRIER_HZ.1,
    );
}
