//! Rain attenuation on a slant path (ITU-R P.618 §2.2.1.1), with the specific attenuation
//! `γ_R = k R^α` of ITU-R P.838-3 (its regression of `k` and `α` on frequency, Tables 1–4).
//!
//! The rain rate exceeded 0.01 % of an average year `R_0.01` and the rain height `h_R` come
//! from maps in P.837 and P.839 that ntnsim does not carry: a scenario states them for its
//! site ([`Rain`]). The attenuation is then the one exceeded `p` % of the time, `p` in
//! 0.001–5 % — a margin the link budget plans for, not a random fade.

use serde::{Deserialize, Serialize};

/// The polarization a link's `k` and `α` are taken for (P.838-3 eqs. (4)–(5)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Polarization {
    /// Circular (tilt τ = 45°): the mean of the horizontal and vertical coefficients.
    Circular,
    /// Horizontal (τ = 0°).
    Horizontal,
    /// Vertical (τ = 90°).
    Vertical,
}

/// A site's rain climate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rain {
    /// `R_0.01`, the rain rate exceeded 0.01 % of an average year, mm/h (**Decision** default
    /// 30, a temperate site's order in P.837's maps).
    pub rate_mm_per_h: f64,
    /// The rain height `h_R` above mean sea level, m (**Decision** default 3360: P.839's
    /// `h_0 + 360 m` with a 3 km 0 °C isotherm, a mid-latitude value).
    pub height_m: f64,
    /// The site's latitude, degrees (P.618 steps 7 and 10).
    pub latitude_deg: f64,
    /// The polarization of the link.
    pub polarization: Polarization,
}

impl Default for Rain {
    fn default() -> Self {
        Rain {
            rate_mm_per_h: 30.0,
            height_m: 3360.0,
            latitude_deg: 45.0,
            polarization: Polarization::Circular,
        }
    }
}

/// One of P.838-3's regressions: Gaussian terms `(a_j, b_j, c_j)` in `log10 f`, then the
/// slope `m` and the intercept `c`.
struct Regression {
    terms: &'static [(f64, f64, f64)],
    slope: f64,
    intercept: f64,
}

impl Regression {
    fn at(&self, log_f: f64) -> f64 {
        let sum: f64 = self
            .terms
            .iter()
            .map(|&(a, b, c)| a * (-((log_f - b) / c).powi(2)).exp())
            .sum();
        sum + self.slope * log_f + self.intercept
    }
}

/// P.838-3 Table 1: `log10 k_H`.
const K_H: Regression = Regression {
    terms: &[
        (-5.33980, -0.10008, 1.13098),
        (-0.35351, 1.26970, 0.45400),
        (-0.23789, 0.86036, 0.15354),
        (-0.94158, 0.64552, 0.16817),
    ],
    slope: -0.18961,
    intercept: 0.71147,
};
/// P.838-3 Table 2: `log10 k_V`.
const K_V: Regression = Regression {
    terms: &[
        (-3.80595, 0.56934, 0.81061),
        (-3.44965, -0.22911, 0.51059),
        (-0.39902, 0.73042, 0.11899),
        (0.50167, 1.07319, 0.27195),
    ],
    slope: -0.16398,
    intercept: 0.63297,
};
/// P.838-3 Table 3: `α_H`.
const ALPHA_H: Regression = Regression {
    terms: &[
        (-0.14318, 1.82442, -0.55187),
        (0.29591, 0.77564, 0.19822),
        (0.32177, 0.63773, 0.13164),
        (-5.37610, -0.96230, 1.47828),
        (16.1721, -3.29980, 3.43990),
    ],
    slope: 0.67849,
    intercept: -1.95537,
};
/// P.838-3 Table 4: `α_V`.
const ALPHA_V: Regression = Regression {
    terms: &[
        (-0.07771, 2.33840, -0.76284),
        (0.56727, 0.95545, 0.54039),
        (-0.20238, 1.14520, 0.26809),
        (-48.2991, 0.791669, 0.116226),
        (48.5833, 0.791459, 0.116479),
    ],
    slope: -0.053739,
    intercept: 0.83433,
};

/// P.838-3's coefficients at one frequency, for both polarizations: what a carrier fixes, so a
/// link computes them once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// The frequency, GHz.
    pub frequency_ghz: f64,
    /// `k_H`.
    pub k_h: f64,
    /// `k_V`.
    pub k_v: f64,
    /// `α_H`.
    pub alpha_h: f64,
    /// `α_V`.
    pub alpha_v: f64,
}

impl Coefficients {
    /// At `frequency_ghz` (1–1000 GHz), eqs. (2)–(3).
    pub fn at(frequency_ghz: f64) -> Coefficients {
        let log_f = frequency_ghz.log10();
        Coefficients {
            frequency_ghz,
            k_h: 10f64.powf(K_H.at(log_f)),
            k_v: 10f64.powf(K_V.at(log_f)),
            alpha_h: ALPHA_H.at(log_f),
            alpha_v: ALPHA_V.at(log_f),
        }
    }

    /// `(k, α)` for a path at `elevation_deg` in `polarization`, eqs. (4)–(5).
    pub(crate) fn for_path(&self, elevation_deg: f64, polarization: Polarization) -> (f64, f64) {
        let (k_h, k_v, a_h, a_v) = (self.k_h, self.k_v, self.alpha_h, self.alpha_v);
        let cos2_tau = match polarization {
            Polarization::Circular => 0.0,
            Polarization::Horizontal => 1.0,
            Polarization::Vertical => -1.0,
        };
        let tilt = elevation_deg.to_radians().cos().powi(2) * cos2_tau;
        let k = (k_h + k_v + (k_h - k_v) * tilt) / 2.0;
        let alpha = (k_h * a_h + k_v * a_v + (k_h * a_h - k_v * a_v) * tilt) / (2.0 * k);
        (k, alpha)
    }
}

/// `(k, α)` of P.838-3 at `frequency_ghz` for a path at `elevation_deg`.
pub fn coefficients(
    frequency_ghz: f64,
    elevation_deg: f64,
    polarization: Polarization,
) -> (f64, f64) {
    Coefficients::at(frequency_ghz).for_path(elevation_deg, polarization)
}

/// The geometry of a slant path for P.618: the elevation and the heights it spans, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RainPath {
    /// Elevation, degrees.
    pub elevation_deg: f64,
    /// The lower end's height `h_s`, m.
    pub low_m: f64,
    /// The upper end's height, m (the path stops there if below the rain height).
    pub high_m: f64,
}

/// The rain attenuation, dB, exceeded `exceedance_percent` (0.001–5) of the time on `path`
/// at the frequency of `coefficients` (P.618 §2.2.1.1, steps 2–10; flat-earth slant length,
/// see the module).
pub fn attenuation_db(
    rain: &Rain,
    coefficients: &Coefficients,
    path: RainPath,
    exceedance_percent: f64,
) -> f64 {
    let frequency_ghz = coefficients.frequency_ghz;
    let theta = path.elevation_deg;
    let (sin_t, cos_t) = (theta.to_radians().sin(), theta.to_radians().cos());
    // Steps 1–2: the part of the path below the rain height, km.
    let rain_rise_km = (rain.height_m.min(path.high_m) - path.low_m) / 1000.0;
    if rain_rise_km <= 0.0 || rain.rate_mm_per_h <= 0.0 {
        return 0.0;
    }
    let slant_km = rain_rise_km / sin_t;
    let ground_km = slant_km * cos_t; // step 3
    let (k, alpha) = coefficients.for_path(theta, rain.polarization);
    let gamma = k * rain.rate_mm_per_h.powf(alpha); // step 5
    // Step 6: the horizontal reduction factor.
    let r001 = 1.0
        / (1.0 + 0.78 * (ground_km * gamma / frequency_ghz).sqrt()
            - 0.38 * (1.0 - (-2.0 * ground_km).exp()));
    // Step 7: the vertical adjustment factor.
    let zeta = (rain_rise_km / (ground_km * r001)).atan().to_degrees();
    let rain_km = if zeta > theta {
        ground_km * r001 / cos_t
    } else {
        slant_km
    };
    let chi = if rain.latitude_deg.abs() < 36.0 {
        36.0 - rain.latitude_deg.abs()
    } else {
        0.0
    };
    let v001 = 1.0
        / (1.0
            + sin_t.sqrt()
                * (31.0 * (1.0 - (-theta / (1.0 + chi)).exp()) * (rain_km * gamma).sqrt()
                    / (frequency_ghz * frequency_ghz)
                    - 0.45));
    let a001 = gamma * rain_km * v001; // steps 8–9
    scale_to_percentage(a001, exceedance_percent, rain.latitude_deg, theta)
}

/// Step 10: from the attenuation exceeded 0.01 % of the time to the one exceeded `p` %.
fn scale_to_percentage(a001: f64, p: f64, latitude_deg: f64, theta: f64) -> f64 {
    let phi = latitude_deg.abs();
    let beta = if p >= 1.0 || phi >= 36.0 {
        0.0
    } else if theta >= 25.0 {
        -0.005 * (phi - 36.0)
    } else {
        -0.005 * (phi - 36.0) + 1.8 - 4.25 * theta.to_radians().sin()
    };
    let exponent =
        0.655 + 0.033 * p.ln() - 0.045 * a001.ln() - beta * (1.0 - p) * theta.to_radians().sin();
    a001 * (p / 0.01).powf(-exponent)
}
