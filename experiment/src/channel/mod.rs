//! The channel probe (`ntnsim channel`): what a scenario's channel model gives at one
//! geometry — LoS probability, path loss with and without a line of sight, shadow fading's
//! σ, clutter and atmospheric losses, the mean gain — for the user → UAV link or the UAV →
//! HAP backhaul; and ([`charts`]) the same against distance or elevation for every model side
//! by side. Nothing here draws a random number: the probe reads the models' budgets.

pub mod charts;

use ntnsim_models::backhaul::{BackhaulLink, MIN_ATMOSPHERE_ELEVATION_DEG};
use ntnsim_models::channel::{LinkBudget, PathLossConfig};
use ntnsim_models::geometry::{Aerial, Ground};
use ntnsim_models::units::Db;
use ntnsim_models::validate::readable;
use ntnsim_models::world::WorldConfig;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Which link is probed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ProbeLink {
    /// A ground user to a UAV (`world.channel`).
    UserUav,
    /// A UAV to the HAP (`world.hap.backhaul`).
    UavHap,
}

/// Where the link is probed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// The far end at this elevation, degrees, the UAV at `height_m` (the scenario's
    /// starting altitude if `None`).
    Elevation {
        /// Degrees above the horizon, seen from the link's lower end.
        elevation_deg: f64,
        /// The UAV's height, m.
        height_m: Option<f64>,
    },
    /// The two ends this far apart horizontally, the UAV at `height_m`.
    Position {
        /// Horizontal distance, m.
        distance_m: f64,
        /// The UAV's height, m (the scenario's starting altitude if `None`).
        height_m: Option<f64>,
    },
    /// Each of the standard tables' elevations, 10° to 90°, the UAV at its starting altitude.
    Grid,
}

/// A probe that cannot be made.
#[derive(Debug, Error, PartialEq)]
pub enum ProbeError {
    /// A geometry value out of its range.
    #[error("{flag}: {message}")]
    Geometry {
        /// The flag that gave it.
        flag: &'static str,
        /// What is wrong and what is allowed.
        message: String,
    },
}

/// One probed point (what `--json` prints, one object per point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProbePoint {
    /// The elevation of the upper end seen from the lower, degrees.
    pub elevation_deg: f64,
    /// The horizontal distance, m.
    pub horizontal_distance_m: f64,
    /// The 3-D distance, m.
    pub distance_m: f64,
    /// The UAV's height, m.
    pub height_m: f64,
    /// The probability of a line of sight.
    pub los_probability: f64,
    /// Path loss with a line of sight, dB (every loss of the state included).
    pub path_loss_db_los: f64,
    /// Path loss without one, dB; `null` where the model has no NLoS state.
    pub path_loss_db_nlos: Option<f64>,
    /// Shadow fading's σ with a line of sight, dB.
    pub shadow_fading_sigma_db_los: f64,
    /// Shadow fading's σ without one, dB.
    pub shadow_fading_sigma_db_nlos: Option<f64>,
    /// Clutter loss (in the NLoS path loss), dB.
    pub clutter_loss_db: Option<f64>,
    /// The atmosphere's losses together (in both path losses), dB.
    pub atmospheric_loss_db: f64,
    /// Of which gases, dB.
    pub gases_db: f64,
    /// Of which tropospheric scintillation, dB.
    pub scintillation_db: f64,
    /// Of which rain, dB.
    pub rain_db: f64,
    /// The mean gain over state and shadowing, linear (on the backhaul, antenna gain and
    /// additional loss included).
    pub mean_gain: f64,
    /// The same in dB.
    pub mean_gain_db: f64,
    /// On the backhaul, the rate at the UAV's largest power, bit/s.
    pub rate_bps_at_max_power: Option<f64>,
}

/// What the probe says of a scenario: the model and its points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// The link.
    pub link: ProbeLink,
    /// The model, in words.
    pub model: String,
    /// The carrier, Hz.
    pub carrier_hz: Option<f64>,
    /// The points.
    pub points: Vec<ProbePoint>,
}

/// The tables' elevations, degrees.
const GRID: [f64; 9] = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];

/// The farthest horizontal distance the probe holds, m (what `--distance-m` takes).
const MAX_DISTANCE_M: f64 = 1e7;

/// A distance as a person reads it: to the decimetre, or in three figures past 10⁶ m.
fn metres(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e6 {
        format!("{v:.1}")
    } else if v.is_finite() {
        format!("{v:.3e}")
    } else {
        readable(v)
    }
}

impl Geometry {
    /// The flag the geometry's horizontal distance comes from, in an error about it.
    fn distance_flag(self) -> &'static str {
        match self {
            Geometry::Elevation { .. } => "--elevation-deg",
            Geometry::Position { .. } => "--distance-m",
            Geometry::Grid => "the tables' elevations",
        }
    }
}

/// Probes `world`'s `link` at `geometry`.
pub fn probe(
    world: &WorldConfig,
    link: ProbeLink,
    geometry: Geometry,
) -> Result<Probe, ProbeError> {
    let (model, carrier_hz) = match link {
        ProbeLink::UserUav => (
            world.channel.path_loss.label(),
            world.channel.path_loss.carrier_hz(),
        ),
        ProbeLink::UavHap => (
            backhaul_label(&world.hap.backhaul),
            Some(world.hap.backhaul.carrier_hz),
        ),
    };
    let mut points = Vec::new();
    for (lower, upper) in ends(world, link, geometry)? {
        check_reach(world, link, geometry, &lower, &upper)?;
        points.push(match link {
            ProbeLink::UserUav => user_point(world, &lower, &upper),
            ProbeLink::UavHap => hap_point(&world.hap.backhaul, &lower, &upper),
        });
    }
    Ok(Probe {
        link,
        model,
        carrier_hz,
        points,
    })
}

/// The backhaul's model, in words.
pub(crate) fn backhaul_label(b: &BackhaulLink) -> String {
    match &b.atmosphere {
        None => "free space (the paper)".into(),
        Some(a) if a.rain.is_some() => "free space, TR 38.811 atmosphere and rain".into(),
        Some(_) => "free space and TR 38.811 atmosphere".into(),
    }
}

/// The geometry's ends, lower then upper, as aerial points (a ground user at `z = 0`).
fn ends(
    world: &WorldConfig,
    link: ProbeLink,
    geometry: Geometry,
) -> Result<Vec<(Aerial, Aerial)>, ProbeError> {
    let start = world.uavs.initial_altitude_m;
    let top = world.hap.position_m[2];
    let pair = |horizontal_m: f64, height_m: f64| match link {
        ProbeLink::UserUav => (
            Aerial::new(0.0, 0.0, 0.0),
            Aerial::new(horizontal_m, 0.0, height_m),
        ),
        ProbeLink::UavHap => (
            Aerial::new(0.0, 0.0, height_m),
            Aerial::new(horizontal_m, 0.0, top),
        ),
    };
    let rise = |height_m: f64| match link {
        ProbeLink::UserUav => height_m,
        ProbeLink::UavHap => top - height_m,
    };
    let height = |h: Option<f64>| -> Result<f64, ProbeError> {
        let h = h.unwrap_or(start);
        if !(h.is_finite() && h > 0.0 && h < top) {
            return Err(ProbeError::Geometry {
                flag: "--height-m",
                message: format!(
                    "must lie between the ground and the HAP's {} m, got {}",
                    readable(top),
                    readable(h)
                ),
            });
        }
        Ok(h)
    };
    let at_elevation = |e: f64, h: f64| -> Result<(Aerial, Aerial), ProbeError> {
        if !(e.is_finite() && e > 0.0 && e <= 90.0) {
            return Err(ProbeError::Geometry {
                flag: "--elevation-deg",
                message: format!("must lie in (0, 90] degrees, got {}", readable(e)),
            });
        }
        // cos/sin rather than 1/tan, so that 90° lands straight overhead.
        let r = e.to_radians();
        Ok(pair(rise(h) * r.cos() / r.sin(), h))
    };
    match geometry {
        Geometry::Elevation {
            elevation_deg,
            height_m,
        } => Ok(vec![at_elevation(elevation_deg, height(height_m)?)?]),
        Geometry::Position {
            distance_m,
            height_m,
        } => {
            if !(distance_m.is_finite() && (0.0..=1e7).contains(&distance_m)) {
                return Err(ProbeError::Geometry {
                    flag: "--distance-m",
                    message: format!("must lie in [0, 1e7] m, got {}", readable(distance_m)),
                });
            }
            Ok(vec![pair(distance_m, height(height_m)?)])
        }
        Geometry::Grid => GRID.iter().map(|&e| at_elevation(e, start)).collect(),
    }
}

/// What a run would refuse at this geometry, the probe refuses too: a derived distance
/// beyond the probe's, a user-link model's own range (TR 36.777's heights and distances), and
/// with an atmosphere a HAP below the slant-path methods' lowest elevation.
fn check_reach(
    world: &WorldConfig,
    link: ProbeLink,
    geometry: Geometry,
    lower: &Aerial,
    upper: &Aerial,
) -> Result<(), ProbeError> {
    let flag = geometry.distance_flag();
    let horizontal_m = (upper.xy() - lower.xy()).norm();
    if !(horizontal_m.is_finite() && horizontal_m <= MAX_DISTANCE_M) {
        return Err(ProbeError::Geometry {
            flag,
            message: format!(
                "the far end would be {} m away horizontally, beyond the probe's {} m: a larger elevation",
                metres(horizontal_m),
                readable(MAX_DISTANCE_M)
            ),
        });
    }
    match link {
        ProbeLink::UserUav => model_range(&world.channel.path_loss, upper, flag),
        ProbeLink::UavHap => {
            let elevation_deg = (upper.z - lower.z).atan2(horizontal_m).to_degrees();
            // A hair's tolerance: the elevation is recomputed from the ends it gave.
            if world.hap.backhaul.atmosphere.is_some()
                && elevation_deg < MIN_ATMOSPHERE_ELEVATION_DEG - 1e-9
            {
                return Err(ProbeError::Geometry {
                    flag,
                    message: format!(
                        "with an atmosphere the HAP must be at least {MIN_ATMOSPHERE_ELEVATION_DEG}° up (P.676 Annex 2, P.618 §2.4.1), as `check` and `run` require; got {:.2}°",
                        elevation_deg
                    ),
                });
            }
            Ok(())
        }
    }
}

/// Whether the user-link model `path_loss` holds with the UAV at `upper` (the ground user at
/// the origin): its heights, then its horizontal reach, which `flag` gave.
pub(crate) fn model_range(
    path_loss: &PathLossConfig,
    upper: &Aerial,
    flag: &'static str,
) -> Result<(), ProbeError> {
    let m = path_loss.model();
    m.check_height(upper.z)
        .map_err(|message| ProbeError::Geometry {
            flag: "--height-m",
            message,
        })?;
    if let Some(limit) = m.max_horizontal_m()
        && upper.x > limit
    {
        return Err(ProbeError::Geometry {
            flag,
            message: format!(
                "{} holds up to {} m horizontally, got {} m",
                m.label(),
                readable(limit),
                metres(upper.x)
            ),
        });
    }
    Ok(())
}

/// The point of the user link from the ground user at `lower` to the UAV at `upper`.
fn user_point(world: &WorldConfig, lower: &Aerial, upper: &Aerial) -> ProbePoint {
    let model = world.channel.build();
    let ground = Ground::new(lower.x, lower.y);
    point(lower, upper, &model.budget(&ground, upper), None)
}

/// The point of the backhaul from the UAV at `lower` to the HAP at `upper`.
fn hap_point(link: &BackhaulLink, lower: &Aerial, upper: &Aerial) -> ProbePoint {
    let prepared = link.prepare();
    let b = prepared.budget(lower, upper);
    let mean_gain = prepared.received_w(1.0, &b);
    let mut budget = LinkBudget::line_of_sight(b.free_space_loss_db() + b.atmospheric.total_db());
    budget.atmospheric = b.atmospheric;
    budget.mean_gain = mean_gain;
    let rate = prepared.rate_bps(link.max_power_w, lower, upper);
    point(lower, upper, &budget, Some(rate))
}

fn point(lower: &Aerial, upper: &Aerial, b: &LinkBudget, rate: Option<f64>) -> ProbePoint {
    let horizontal_distance_m = (upper.xy() - lower.xy()).norm();
    ProbePoint {
        elevation_deg: (upper.z - lower.z)
            .atan2(horizontal_distance_m)
            .to_degrees(),
        horizontal_distance_m,
        distance_m: (upper - lower).norm(),
        height_m: if lower.z > 0.0 { lower.z } else { upper.z },
        los_probability: b.los_probability,
        path_loss_db_los: b.path_loss_db_los,
        path_loss_db_nlos: b.path_loss_db_nlos,
        shadow_fading_sigma_db_los: b.shadow_fading_sigma_db_los,
        shadow_fading_sigma_db_nlos: b.shadow_fading_sigma_db_nlos,
        clutter_loss_db: b.clutter_loss_db,
        atmospheric_loss_db: b.atmospheric.total_db(),
        gases_db: b.atmospheric.gases_db,
        scintillation_db: b.atmospheric.scintillation_db,
        rain_db: b.atmospheric.rain_db,
        mean_gain: b.mean_gain,
        mean_gain_db: Db::from_linear(b.mean_gain).0,
        rate_bps_at_max_power: rate,
    }
}
