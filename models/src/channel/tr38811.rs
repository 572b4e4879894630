//! 3GPP TR 38.811 §6.6, the channel between a ground terminal and a non-terrestrial platform
//! by the elevation angle `θ`: LoS probability (Table 6.6.1-1), and the basic path loss
//! `PL_b = FSPL(d, f_c) + SF + CL(θ, f_c)` (§6.6.2) with
//! `FSPL = 32.45 + 20 log10 f_c[GHz] + 20 log10 d[m]`, shadow fading `SF ~ N(0, σ²)` and a
//! clutter loss `CL` in NLoS only, σ and CL from Tables 6.6.2-1 (dense urban), 6.6.2-2 (urban)
//! and 6.6.2-3 (suburban and rural), S band or Ka band; optionally the atmosphere's losses
//! (§6.6.4–6.6.6, [`crate::atmosphere`]) along the path.
//!
//! **Decisions**:
//! - the tables are given on a 10° grid from 10° to 90°. [`ElevationRule::Nearest`] (the
//!   default) takes the nearest grid row, as ns-3 and OpenNTN do, so that numbers compare
//!   with theirs; [`ElevationRule::Linear`] interpolates between the two rows around `θ`,
//!   which removes the steps (several dB of clutter, up to 14 points of LoS probability) a
//!   moving UAV would otherwise jump across. Below 10° both take the 10° row (the standard
//!   tabulates none lower; ns-3 does the same).
//! - the S-band columns apply below 13 GHz, the Ka-band ones from 13 GHz (the standard
//!   tabulates 2 GHz and 20/30 GHz; the split is ns-3's).
//! - suburban and rural share Table 6.6.1-1's and Table 6.6.2-3's rows, as the standard does.
//! - the standard writes the model for satellites and HAPS; ntnsim applies it to the link
//!   between a ground user and a UAV too, the platform being whatever is at that elevation.
//!
//! The state and the shadowing are drawn once per slot, user and UAV from the model's own
//! stream, `"tr38811"`.

use serde::{Deserialize, Serialize};

use super::config::standard_carrier;
use super::shadowing::{Conditional, TwoState, TwoStateModel};
use super::{ChannelModel, Faded, Fading, PathLossConfig, PathLossModel};
use crate::atmosphere::scintillation::effective_diameter_m;
use crate::atmosphere::{Atmosphere, AtmosphereAt, AtmosphericLosses, SlantPath};
use crate::geometry::{Aerial, Ground, distance_m, elevation_deg};
use crate::validate::Checker;

/// The environments of TR 38.811 §6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NtnEnvironment {
    /// Dense urban (Table 6.6.2-1).
    DenseUrban,
    /// Urban (Table 6.6.2-2).
    Urban,
    /// Suburban (Table 6.6.2-3).
    Suburban,
    /// Rural (Table 6.6.2-3, the same rows as suburban).
    Rural,
}

/// How an elevation between the tables' 10° rows is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ElevationRule {
    /// The nearest row (ns-3's and OpenNTN's rule).
    Nearest,
    /// Linear interpolation between the two rows around the elevation.
    Linear,
}

/// The frequency bands the tables give columns for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Band {
    /// S band (the standard's 2 GHz), used below 13 GHz.
    S,
    /// Ka band (the standard's 20 GHz down, 30 GHz up), used from 13 GHz.
    Ka,
}

impl Band {
    /// The band whose columns a carrier takes.
    pub(crate) fn of_carrier(carrier_hz: f64) -> Band {
        if carrier_hz < 13e9 { Band::S } else { Band::Ka }
    }
}

/// The tables' elevations, degrees.
pub const GRID_DEG: [f64; 9] = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];

/// Table 6.6.1-1, LoS probability in percent at the grid's elevations: dense urban, urban,
/// suburban and rural.
const LOS_PERCENT: [[f64; 9]; 3] = [
    [28.2, 33.1, 39.8, 46.8, 53.7, 61.2, 73.8, 82.0, 98.1],
    [24.6, 38.6, 49.3, 61.3, 72.6, 80.5, 91.9, 96.8, 99.2],
    [78.2, 86.9, 91.9, 92.9, 93.5, 94.0, 94.9, 95.2, 99.8],
];

/// Tables 6.6.2-1 to 6.6.2-3 at the grid's elevations, dB: S band `σ_LoS, σ_NLoS, CL_NLoS`
/// then Ka band `σ_LoS, σ_NLoS, CL_NLoS`.
const SHADOWING_AND_CLUTTER: [[[f64; 6]; 9]; 3] = [
    [
        [3.5, 15.5, 34.3, 2.9, 17.1, 44.3],
        [3.4, 13.9, 30.9, 2.4, 17.1, 39.9],
        [2.9, 12.4, 29.0, 2.7, 15.6, 37.5],
        [3.0, 11.7, 27.7, 2.4, 14.6, 35.8],
        [3.1, 10.6, 26.8, 2.4, 14.2, 34.6],
        [2.7, 10.5, 26.2, 2.7, 12.6, 33.8],
        [2.5, 10.1, 25.8, 2.6, 12.1, 33.3],
        [2.3, 9.2, 25.5, 2.8, 12.3, 33.0],
        [1.2, 9.2, 25.5, 0.6, 12.3, 32.9],
    ],
    [
        [4.0, 6.0, 34.3, 4.0, 6.0, 44.3],
        [4.0, 6.0, 30.9, 4.0, 6.0, 39.9],
        [4.0, 6.0, 29.0, 4.0, 6.0, 37.5],
        [4.0, 6.0, 27.7, 4.0, 6.0, 35.8],
        [4.0, 6.0, 26.8, 4.0, 6.0, 34.6],
        [4.0, 6.0, 26.2, 4.0, 6.0, 33.8],
        [4.0, 6.0, 25.8, 4.0, 6.0, 33.3],
        [4.0, 6.0, 25.5, 4.0, 6.0, 33.0],
        [4.0, 6.0, 25.5, 4.0, 6.0, 32.9],
    ],
    [
        [1.79, 8.93, 19.52, 1.9, 10.7, 29.5],
        [1.14, 9.08, 18.17, 1.6, 10.0, 24.6],
        [1.14, 8.78, 18.42, 1.9, 11.2, 21.9],
        [0.92, 10.25, 18.28, 2.3, 11.6, 20.0],
        [1.42, 10.56, 18.63, 2.7, 11.8, 18.7],
        [1.56, 10.74, 17.68, 3.1, 10.8, 17.8],
        [0.85, 10.17, 16.5, 3.0, 10.8, 17.2],
        [0.72, 11.52, 16.3, 3.6, 10.8, 16.9],
        [0.72, 11.52, 16.3, 0.4, 10.8, 16.8],
    ],
];

/// One row of the tables, as read at an elevation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableRow {
    /// LoS probability, in `[0, 1]`.
    pub los_probability: f64,
    /// Shadow fading σ with a line of sight, dB.
    pub sigma_los_db: f64,
    /// Shadow fading σ without one, dB.
    pub sigma_nlos_db: f64,
    /// Clutter loss without a line of sight, dB.
    pub clutter_loss_db: f64,
}

impl NtnEnvironment {
    /// The index of its rows in the tables.
    fn table(self) -> usize {
        match self {
            NtnEnvironment::DenseUrban => 0,
            NtnEnvironment::Urban => 1,
            NtnEnvironment::Suburban | NtnEnvironment::Rural => 2,
        }
    }

    /// Its row at grid index `i` for `band`.
    pub(crate) fn grid_row(self, i: usize, band: Band) -> TableRow {
        let t = self.table();
        let cols = SHADOWING_AND_CLUTTER[t][i];
        let c = match band {
            Band::S => 0,
            Band::Ka => 3,
        };
        TableRow {
            los_probability: LOS_PERCENT[t][i] / 100.0,
            sigma_los_db: cols[c],
            sigma_nlos_db: cols[c + 1],
            clutter_loss_db: cols[c + 2],
        }
    }

    /// Its row at `elevation_deg` read by `rule`.
    pub fn row(self, elevation_deg: f64, band: Band, rule: ElevationRule) -> TableRow {
        let theta = elevation_deg.clamp(10.0, 90.0);
        // The grid index below θ, and how far θ lies towards the next one.
        let position = (theta - 10.0) / 10.0;
        match rule {
            ElevationRule::Nearest => self.grid_row((position.round() as usize).min(8), band),
            ElevationRule::Linear => {
                let i = (position.floor() as usize).min(7);
                let w = position - i as f64;
                let (a, b) = (self.grid_row(i, band), self.grid_row(i + 1, band));
                let mix = |x: f64, y: f64| x + w * (y - x);
                TableRow {
                    los_probability: mix(a.los_probability, b.los_probability),
                    sigma_los_db: mix(a.sigma_los_db, b.sigma_los_db),
                    sigma_nlos_db: mix(a.sigma_nlos_db, b.sigma_nlos_db),
                    clutter_loss_db: mix(a.clutter_loss_db, b.clutter_loss_db),
                }
            }
        }
    }
}

/// The free-space path loss of §6.6.2, dB: `32.45 + 20 log10 f_c[GHz] + 20 log10 d[m]`.
pub fn free_space_loss_db(carrier_hz: f64, distance_m: f64) -> f64 {
    32.45 + 20.0 * (carrier_hz / 1e9).log10() + 20.0 * distance_m.max(1.0).log10()
}

/// TR 38.811's ground-to-platform channel, as a scenario writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tr38811 {
    /// The environment (default urban).
    pub environment: NtnEnvironment,
    /// Carrier frequency, Hz (default 2 GHz, S band).
    pub carrier_hz: f64,
    /// How elevations between the tables' rows are read (default the nearest row).
    pub elevation_rule: ElevationRule,
    /// The atmosphere along the path; `None` (the default): none counted.
    pub atmosphere: Option<Atmosphere>,
}

impl Default for Tr38811 {
    fn default() -> Self {
        Tr38811 {
            environment: NtnEnvironment::Urban,
            carrier_hz: 2e9,
            elevation_rule: ElevationRule::Nearest,
            atmosphere: None,
        }
    }
}

/// [`Tr38811`] built: its atmosphere prepared for the carrier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tr38811Model {
    config: Tr38811,
    atmosphere: Option<AtmosphereAt>,
}

impl From<Tr38811> for Tr38811Model {
    fn from(config: Tr38811) -> Self {
        Tr38811Model {
            config,
            atmosphere: config
                .atmosphere
                .map(|a| AtmosphereAt::new(a, config.carrier_hz)),
        }
    }
}

impl Tr38811Model {
    /// Both states at this geometry.
    pub fn states(&self, ground: &Ground, aerial: &Aerial) -> TwoState {
        let c = &self.config;
        let theta = elevation_deg(ground, aerial);
        let d = distance_m(ground, aerial);
        let row = c
            .environment
            .row(theta, Band::of_carrier(c.carrier_hz), c.elevation_rule);
        let atmospheric = self.atmosphere.map_or(AtmosphericLosses::default(), |a| {
            a.losses(&SlantPath {
                elevation_deg: theta,
                low_m: 0.0,
                high_m: aerial.z,
                length_m: d,
                // A ground user's antenna: isotropic, no aperture averaging.
                effective_diameter_m: effective_diameter_m(1.0, c.carrier_hz / 1e9),
            })
        });
        let base = free_space_loss_db(c.carrier_hz, d) + atmospheric.total_db();
        TwoState {
            los_probability: row.los_probability,
            los: Conditional {
                path_loss_db: base,
                sigma_db: row.sigma_los_db,
            },
            nlos: Some(Conditional {
                path_loss_db: base + row.clutter_loss_db,
                sigma_db: row.sigma_nlos_db,
            }),
            clutter_loss_db: Some(row.clutter_loss_db),
            atmospheric,
        }
    }
}

impl TwoStateModel for Tr38811Model {
    const STREAM: &'static str = "tr38811";

    fn two_state(&self, ground: &Ground, aerial: &Aerial) -> TwoState {
        self.states(ground, aerial)
    }
}

impl PathLossModel for Tr38811 {
    fn label(&self) -> String {
        format!("TR 38.811 {:?}", self.environment)
    }

    fn carrier_hz(&self) -> Option<f64> {
        Some(self.carrier_hz)
    }

    fn build(&self, fading: Fading) -> Box<dyn ChannelModel> {
        let base = Tr38811Model::from(*self);
        Box::new(Faded { base, fading })
    }

    fn check(&self, c: &mut Checker) {
        standard_carrier(c, self.carrier_hz);
        if let Some(a) = &self.atmosphere {
            c.nested("path_loss.atmosphere", a.validate());
            if c.issues.iter().all(|i| i.path != "path_loss.carrier_hz")
                && let Some(why) = Atmosphere::carrier_issue(self.carrier_hz)
            {
                c.push("path_loss.carrier_hz", why);
            }
        }
    }

    /// Suburban and rural share their rows: one line for both.
    fn family(carrier_hz: f64) -> Vec<PathLossConfig> {
        [
            NtnEnvironment::DenseUrban,
            NtnEnvironment::Urban,
            NtnEnvironment::Suburban,
        ]
        .map(|environment| {
            PathLossConfig::Tr38811(Tr38811 {
                environment,
                carrier_hz,
                ..Tr38811::default()
            })
        })
        .to_vec()
    }
}
