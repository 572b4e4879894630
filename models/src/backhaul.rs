//! The UAV → HAP link budget (MODEL.md, "UAV → HAP link"; the paper's `(rateU2U)`, C4).
//!
//! `R = B_h log2(1 + p G_a L_s L_l / (k_B T B_h))` with free-space loss
//! `L_s = (c / (4π d f))²`; optionally the atmosphere's losses along the slant path
//! (TR 38.811 §6.6.4–6.6.6: gases, tropospheric scintillation, rain; [`crate::atmosphere`]).
//! Both ends fly above the clutter, so the link is always in line of sight and draws nothing.
//! A [`BackhaulLink`] is what a scenario writes; [`Backhaul`] is it prepared, what the world
//! evaluates each slot.

use serde::{Deserialize, Serialize};

use crate::atmosphere::scintillation::effective_diameter_m;
use crate::atmosphere::{Atmosphere, AtmosphereAt, AtmosphericLosses, SlantPath};
use crate::geometry::{Aerial, Area};
use crate::units::{Db, SPEED_OF_LIGHT_M_PER_S, shannon_rate_bps, thermal_noise_w};
use crate::validate::{Checker, Issue};

/// The lowest elevation the atmosphere's slant-path methods hold for (P.676 Annex 2 §2.2,
/// P.618 §2.4.1), degrees.
pub const MIN_ATMOSPHERE_ELEVATION_DEG: f64 = 5.0;

/// The backhaul's radio parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BackhaulLink {
    /// Bandwidth `B_h`, Hz (the paper: 20 MHz).
    pub bandwidth_hz: f64,
    /// Antenna gain `G_a` (the paper: 15 dB).
    pub antenna_gain: Db,
    /// Carrier frequency `f`, Hz (the paper: 2.4 GHz).
    pub carrier_hz: f64,
    /// Noise temperature `T`, K (the paper: 1000 K).
    pub noise_temperature_k: f64,
    /// Additional loss `L_l` (**Decision**: 0 dB).
    pub additional_loss: Db,
    /// A UAV's largest transmit power, W (C4; the paper: 0.5).
    pub max_power_w: f64,
    /// The atmosphere along the path; `None` (the paper): free space only.
    pub atmosphere: Option<Atmosphere>,
}

impl Default for BackhaulLink {
    fn default() -> Self {
        BackhaulLink {
            bandwidth_hz: 20e6,
            antenna_gain: Db(15.0),
            carrier_hz: 2.4e9,
            noise_temperature_k: 1000.0,
            additional_loss: Db(0.0),
            max_power_w: 0.5,
            atmosphere: None,
        }
    }
}

impl BackhaulLink {
    /// It prepared for evaluation.
    pub fn prepare(&self) -> Backhaul {
        Backhaul {
            link: *self,
            antenna_gain: self.antenna_gain.linear(),
            additional_loss: self.additional_loss.linear(),
            noise_w: thermal_noise_w(self.noise_temperature_k, self.bandwidth_hz),
            effective_diameter_m: effective_diameter_m(
                self.antenna_gain.linear(),
                self.carrier_hz / 1e9,
            ),
            atmosphere: self
                .atmosphere
                .map(|a| AtmosphereAt::new(a, self.carrier_hz)),
        }
    }

    /// The rate, bit/s, from `uav` to `hap` at `power_w` (`(rateU2U)`).
    pub fn rate_bps(&self, power_w: f64, uav: &Aerial, hap: &Aerial) -> f64 {
        self.prepare().rate_bps(power_w, uav, hap)
    }

    /// Every value out of its range, paths relative to this part.
    pub fn validate(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        c.within("bandwidth_hz", self.bandwidth_hz, 1.0, 1e12);
        c.within("carrier_hz", self.carrier_hz, 1e3, 1e13);
        c.within("noise_temperature_k", self.noise_temperature_k, 1e-3, 1e6);
        c.within("max_power_w", self.max_power_w, 0.0, 1e4);
        // Gains and losses in dB: ±100 dB spans every antenna and loss a link budget has.
        c.within("antenna_gain", self.antenna_gain.0, -100.0, 100.0);
        c.within("additional_loss", self.additional_loss.0, 0.0, 300.0);
        if let Some(a) = &self.atmosphere {
            c.nested("atmosphere", a.validate());
            if let Some(why) = Atmosphere::carrier_issue(self.carrier_hz) {
                c.push("carrier_hz", why);
            }
        }
        c.issues
    }

    /// With an atmosphere, the lowest elevation a UAV over `area` at up to
    /// `altitude_max_m` sees the HAP at `hap_m` must be one the slant-path methods hold for;
    /// the issue is the HAP position's (path from the world's root).
    pub(crate) fn validate_reach(
        &self,
        hap_m: [f64; 3],
        area: &Area,
        altitude_max_m: f64,
    ) -> Vec<Issue> {
        if self.atmosphere.is_none() {
            return Vec::new();
        }
        let farthest_m = [
            (0.0, 0.0),
            (area.width_m, 0.0),
            (0.0, area.height_m),
            (area.width_m, area.height_m),
        ]
        .iter()
        .map(|&(x, y)| (hap_m[0] - x).hypot(hap_m[1] - y))
        .fold(0.0, f64::max);
        let lowest_deg = (hap_m[2] - altitude_max_m).atan2(farthest_m).to_degrees();
        if lowest_deg >= MIN_ATMOSPHERE_ELEVATION_DEG {
            return Vec::new();
        }
        let seen = if lowest_deg < 0.0 {
            format!(
                "{:.2}° below the horizon (the UAVs may fly above it)",
                -lowest_deg
            )
        } else {
            format!("{lowest_deg:.2}° up")
        };
        vec![Issue::new(
            "hap.position_m",
            format!(
                "a UAV at the area's farthest corner sees the HAP {seen}; with \
                 hap.backhaul.atmosphere every UAV must see it at least \
                 {MIN_ATMOSPHERE_ELEVATION_DEG}° up (P.676 Annex 2, P.618 §2.4.1)"
            ),
        )]
    }
}

/// The budget of one UAV's backhaul at one geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BackhaulBudget {
    /// The UAV–HAP distance, m.
    pub distance_m: f64,
    /// The HAP's elevation seen from the UAV, degrees.
    pub elevation_deg: f64,
    /// The free-space loss factor `L_s = (c / (4π d f))²`.
    pub free_space_factor: f64,
    /// The atmosphere's losses.
    pub atmospheric: AtmosphericLosses,
}

impl BackhaulBudget {
    /// Free-space path loss, dB.
    pub fn free_space_loss_db(&self) -> f64 {
        -Db::from_linear(self.free_space_factor).0
    }
}

/// A [`BackhaulLink`] prepared: its constant factors and its atmosphere at its carrier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backhaul {
    link: BackhaulLink,
    antenna_gain: f64,
    additional_loss: f64,
    noise_w: f64,
    effective_diameter_m: f64,
    atmosphere: Option<AtmosphereAt>,
}

impl Backhaul {
    /// The link it was prepared from.
    pub fn link(&self) -> &BackhaulLink {
        &self.link
    }

    /// The free-space loss factor `L_s = (c / (4π d f))²` over `distance_m`.
    pub(crate) fn free_space_factor(&self, distance_m: f64) -> f64 {
        let r = SPEED_OF_LIGHT_M_PER_S
            / (4.0 * std::f64::consts::PI * distance_m.max(1.0) * self.link.carrier_hz);
        r * r
    }

    /// The budget from `uav` to `hap`.
    pub fn budget(&self, uav: &Aerial, hap: &Aerial) -> BackhaulBudget {
        let distance_m = (hap - uav).norm();
        let elevation_deg = (hap.z - uav.z)
            .atan2((hap.xy() - uav.xy()).norm())
            .to_degrees();
        let atmospheric = self.atmosphere.map_or(AtmosphericLosses::default(), |a| {
            a.losses(&SlantPath {
                elevation_deg,
                low_m: uav.z.min(hap.z),
                high_m: uav.z.max(hap.z),
                length_m: distance_m,
                effective_diameter_m: self.effective_diameter_m,
            })
        });
        BackhaulBudget {
            distance_m,
            elevation_deg,
            free_space_factor: self.free_space_factor(distance_m),
            atmospheric,
        }
    }

    /// The received power, W, at transmit power `power_w` over `budget`:
    /// `p G_a L_s / L_l` over the atmosphere's losses.
    pub fn received_w(&self, power_w: f64, budget: &BackhaulBudget) -> f64 {
        let received =
            power_w * self.antenna_gain * budget.free_space_factor / self.additional_loss;
        match self.atmosphere {
            Some(_) => received / Db(budget.atmospheric.total_db()).linear(),
            None => received,
        }
    }

    /// The SNR at `power_w` over `budget`.
    pub(crate) fn snr(&self, power_w: f64, budget: &BackhaulBudget) -> f64 {
        self.received_w(power_w, budget) / self.noise_w
    }

    /// The rate, bit/s, from `uav` to `hap` at `power_w` (`(rateU2U)`).
    pub fn rate_bps(&self, power_w: f64, uav: &Aerial, hap: &Aerial) -> f64 {
        let budget = self.budget(uav, hap);
        shannon_rate_bps(self.link.bandwidth_hz, self.snr(power_w, &budget))
    }
}
