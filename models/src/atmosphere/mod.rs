//! The atmosphere's losses on a slant path (TR 38.811 §6.6.4–6.6.6): gaseous absorption
//! ([`gases`], ITU-R P.676 Annex 2), tropospheric scintillation ([`scintillation`], P.618
//! §2.4.1) and, where a site's rain climate is given, rain ([`rain`], P.618 §2.2.1.1 with
//! P.838-3). Each is a loss in dB added to the path loss: scintillation and rain as the fade
//! exceeded a stated percentage of the time (the margin a link budget plans for), so the
//! losses are deterministic and draw nothing.
//!
//! [`Atmosphere`] is what a scenario writes; [`AtmosphereAt`] is it prepared for one carrier
//! (what depends on the frequency alone, computed once), and [`AtmosphereAt::losses`] gives a
//! path's [`AtmosphericLosses`].

pub mod gases;
pub mod rain;
pub mod scintillation;

use serde::{Deserialize, Serialize};

use self::gases::{GasAbsorption, MAX_GAS_FREQUENCY_GHZ, MIN_GAS_FREQUENCY_GHZ, SurfaceAir};
use self::rain::{Coefficients, Rain, RainPath};
use crate::validate::{Checker, Issue};

/// The air along a link and the percentage of time its fades are planned for. The defaults
/// are TR 38.811 §6.6.4's reference atmosphere (1013.25 hPa dry air, 288.15 K, 7.5 g/m³).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Atmosphere {
    /// Dry-air pressure at the surface, hPa.
    pub dry_pressure_hpa: f64,
    /// Temperature at the surface, K.
    pub temperature_k: f64,
    /// Water-vapour density at the surface, g/m³.
    pub water_vapour_density_g_per_m3: f64,
    /// The percentage of time the scintillation and rain fades are exceeded (**Decision**
    /// default 1 %: TR 38.811 Table 6.6.6.2.1-1's 99 % availability).
    pub exceedance_percent: f64,
    /// Whether tropospheric scintillation is counted.
    pub scintillation: bool,
    /// The site's rain climate; `None`: no rain.
    pub rain: Option<Rain>,
}

impl Default for Atmosphere {
    fn default() -> Self {
        Atmosphere {
            dry_pressure_hpa: 1013.25,
            temperature_k: 288.15,
            water_vapour_density_g_per_m3: 7.5,
            exceedance_percent: 1.0,
            scintillation: true,
            rain: None,
        }
    }
}

impl Atmosphere {
    /// The surface air.
    pub fn air(&self) -> SurfaceAir {
        SurfaceAir {
            dry_pressure_hpa: self.dry_pressure_hpa,
            temperature_k: self.temperature_k,
            water_vapour_density_g_per_m3: self.water_vapour_density_g_per_m3,
        }
    }

    /// Why a link at `carrier_hz` cannot have an atmosphere, if it cannot: the gas model's
    /// band.
    pub fn carrier_issue(carrier_hz: f64) -> Option<String> {
        let f_ghz = carrier_hz / 1e9;
        (!(MIN_GAS_FREQUENCY_GHZ..=MAX_GAS_FREQUENCY_GHZ).contains(&f_ghz)).then(|| {
            format!(
                "must lie in [{MIN_GAS_FREQUENCY_GHZ}, {MAX_GAS_FREQUENCY_GHZ}] GHz with an \
                 atmosphere (P.676 Annex 2's oxygen formula, eq. (22a)), got {f_ghz} GHz"
            )
        })
    }

    /// Every value out of its range, paths relative to this part.
    pub fn validate(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        // Sea level to the Tibetan plateau, polar winter to desert noon, dry to tropical air.
        c.within("dry_pressure_hpa", self.dry_pressure_hpa, 300.0, 1100.0);
        c.within("temperature_k", self.temperature_k, 200.0, 330.0);
        c.within(
            "water_vapour_density_g_per_m3",
            self.water_vapour_density_g_per_m3,
            0.0,
            50.0,
        );
        if let Some(r) = &self.rain {
            // P.618 step 10 holds for 0.001 % to 5 %; scintillation's a(p) down to 0.01 %.
            c.within("exceedance_percent", self.exceedance_percent, 0.01, 5.0);
            c.within("rain.rate_mm_per_h", r.rate_mm_per_h, 0.0, 300.0);
            c.within("rain.height_m", r.height_m, 0.0, 10_000.0);
            c.within("rain.latitude_deg", r.latitude_deg, -90.0, 90.0);
        } else {
            c.within("exceedance_percent", self.exceedance_percent, 0.01, 50.0);
        }
        c.issues
    }
}

/// The losses of one path, dB; [`AtmosphericLosses::total_db`] is what the link loses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct AtmosphericLosses {
    /// Gaseous absorption.
    pub gases_db: f64,
    /// Tropospheric scintillation (the fade exceeded `p` % of the time).
    pub scintillation_db: f64,
    /// Rain (exceeded `p` % of the time).
    pub rain_db: f64,
}

impl AtmosphericLosses {
    /// Their sum.
    pub fn total_db(&self) -> f64 {
        self.gases_db + self.scintillation_db + self.rain_db
    }
}

/// A straight path between two heights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlantPath {
    /// Its elevation seen from the lower end, degrees.
    pub elevation_deg: f64,
    /// The lower end's height, m.
    pub low_m: f64,
    /// The upper end's height, m.
    pub high_m: f64,
    /// Its length, m.
    pub length_m: f64,
    /// The effective aperture diameter of the antenna that averages scintillation, m.
    pub effective_diameter_m: f64,
}

/// An [`Atmosphere`] prepared for one carrier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereAt {
    atmosphere: Atmosphere,
    frequency_ghz: f64,
    gases: GasAbsorption,
    wet_refractivity: f64,
    rain: Option<(Rain, Coefficients)>,
}

impl AtmosphereAt {
    /// `atmosphere` at `carrier_hz` (validated: 1–54 GHz).
    pub fn new(atmosphere: Atmosphere, carrier_hz: f64) -> AtmosphereAt {
        let air = atmosphere.air();
        let frequency_ghz = carrier_hz / 1e9;
        AtmosphereAt {
            atmosphere,
            frequency_ghz,
            gases: GasAbsorption::new(frequency_ghz, &air),
            wet_refractivity: scintillation::wet_refractivity(
                air.vapour_pressure_hpa(),
                air.temperature_k,
            ),
            rain: atmosphere
                .rain
                .map(|r| (r, Coefficients::at(frequency_ghz))),
        }
    }

    /// The gases' absorption at this carrier.
    pub fn gases(&self) -> &GasAbsorption {
        &self.gases
    }

    /// The losses along `path`.
    pub fn losses(&self, path: &SlantPath) -> AtmosphericLosses {
        let a = &self.atmosphere;
        let gases_db = self
            .gases
            .loss_db(path.low_m / 1e3, path.high_m / 1e3, path.length_m / 1e3);
        let scintillation_db =
            if a.scintillation && scintillation::crosses_turbulent_layer(path.low_m, path.high_m) {
                scintillation::fade_depth_db(
                    self.wet_refractivity,
                    self.frequency_ghz,
                    path.elevation_deg,
                    path.effective_diameter_m,
                    a.exceedance_percent,
                )
            } else {
                0.0
            };
        let rain_db = self.rain.as_ref().map_or(0.0, |(r, coefficients)| {
            let geometry = RainPath {
                elevation_deg: path.elevation_deg,
                low_m: path.low_m,
                high_m: path.high_m,
            };
            rain::attenuation_db(r, coefficients, geometry, a.exceedance_percent)
        });
        AtmosphericLosses {
            gases_db,
            scintillation_db,
            rain_db,
        }
    }
}
