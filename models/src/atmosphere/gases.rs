//! Absorption by atmospheric gases (TR 38.811 §6.6.4, by ITU-R P.676 Annex 2, the
//! approximate method): oxygen and water vapour each attenuate by a specific attenuation at
//! the surface (dB/km, eqs. (22a) and (23a)) that falls off with height over an equivalent
//! height (eqs. (25) and (26)). A slant path between two heights crosses the part of each
//! exponential profile between them, stretched by the path's length over its rise (`1/sin θ`
//! for a straight path).
//!
//! **Decision**: the equivalent-height profile is used for paths up to the HAP (P.676 states
//! it for stations below 10 km; above, the dry-air column left is under a fifth of the
//! total and the profile's tail is the natural continuation). Earth's curvature is ignored:
//! the links ntnsim draws are a few tens of kilometres long at most, and paths below 5° of
//! elevation are refused where the path is long (`backhaul`).

/// The reference pressure of P.676's ratios `r_p`, hPa.
const REFERENCE_PRESSURE_HPA: f64 = 1013.0;
/// The reference temperature of P.676's ratio `r_t = 288 / (273 + t)`, K.
const REFERENCE_TEMPERATURE_K: f64 = 288.0;
/// The highest frequency of the oxygen formula used (eq. (22a)): the 60 GHz complex above
/// it is outside this model.
pub(crate) const MAX_GAS_FREQUENCY_GHZ: f64 = 54.0;
/// The lowest frequency P.676's approximation is stated for.
pub(crate) const MIN_GAS_FREQUENCY_GHZ: f64 = 1.0;

/// The state of the air at the surface that P.676 needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceAir {
    /// Dry-air pressure `p`, hPa.
    pub dry_pressure_hpa: f64,
    /// Temperature `T`, K.
    pub temperature_k: f64,
    /// Water-vapour density `ρ`, g/m³.
    pub water_vapour_density_g_per_m3: f64,
}

impl SurfaceAir {
    /// The water-vapour partial pressure `e = ρ T / 216.7`, hPa (P.676 eq. (4)).
    pub fn vapour_pressure_hpa(&self) -> f64 {
        self.water_vapour_density_g_per_m3 * self.temperature_k / 216.7
    }

    /// The total pressure `p + e`, hPa.
    pub(crate) fn total_pressure_hpa(&self) -> f64 {
        self.dry_pressure_hpa + self.vapour_pressure_hpa()
    }

    /// `(r_p, r_t)` of Annex 2.
    fn ratios(&self) -> (f64, f64) {
        (
            self.total_pressure_hpa() / REFERENCE_PRESSURE_HPA,
            REFERENCE_TEMPERATURE_K / self.temperature_k,
        )
    }
}

/// `φ(r_p, r_t, a, b, c, d) = r_p^a r_t^b exp(c(1 − r_p) + d(1 − r_t))`, eq. (22u).
fn phi(rp: f64, rt: f64, [a, b, c, d]: [f64; 4]) -> f64 {
    rp.powf(a) * rt.powf(b) * (c * (1.0 - rp) + d * (1.0 - rt)).exp()
}

/// The specific attenuation of dry air (oxygen) at the surface, dB/km, for
/// `f ≤ 54 GHz` (eq. (22a), with ξ1–ξ3 of eqs. (22g)–(22i)).
pub fn oxygen_db_per_km(frequency_ghz: f64, air: &SurfaceAir) -> f64 {
    let f = frequency_ghz;
    let (rp, rt) = air.ratios();
    let xi1 = phi(rp, rt, [0.0717, -1.8132, 0.0156, -1.6515]);
    let xi2 = phi(rp, rt, [0.5146, -4.6368, -0.1921, -5.7416]);
    let xi3 = phi(rp, rt, [0.3414, -6.5851, 0.2130, -8.5854]);
    let resonance_free = 7.2 * rt.powf(2.8) / (f * f + 0.34 * rp * rp * rt.powf(1.6));
    let band_edge = 0.62 * xi3 / ((54.0 - f).powf(1.16 * xi1) + 0.83 * xi2);
    (resonance_free + band_edge) * f * f * rp * rp * 1e-3
}

/// One water-vapour line of eq. (23a): `(strength, line GHz, rt exponent, width term or
/// None where the line has no width term, whether the shape factor g applies)`.
type VapourLine = (f64, f64, f64, Option<f64>, bool);

/// The lines of eq. (23a) in its order; the first uses η1 (the last, η2).
const VAPOUR_LINES: [VapourLine; 9] = [
    (3.98, 22.235, 2.23, Some(9.42), true),
    (11.96, 183.31, 0.7, Some(11.14), false),
    (0.081, 321.226, 6.44, Some(6.29), false),
    (3.66, 325.153, 1.6, Some(9.22), false),
    (25.37, 380.0, 1.09, None, false),
    (17.4, 448.0, 1.46, None, false),
    (844.6, 557.0, 0.17, None, true),
    (290.0, 752.0, 0.41, None, true),
    (8.3328e4, 1780.0, 0.99, None, true),
];

/// The specific attenuation of water vapour at the surface, dB/km (eq. (23a)).
pub fn water_vapour_db_per_km(frequency_ghz: f64, air: &SurfaceAir) -> f64 {
    let f = frequency_ghz;
    let (rp, rt) = air.ratios();
    let rho = air.water_vapour_density_g_per_m3;
    let eta1 = 0.955 * rp * rt.powf(0.68) + 0.006 * rho;
    let eta2 = 0.735 * rp * rt.powf(0.5) + 0.0353 * rt.powi(4) * rho;
    // The shape factor g(f, f_i) = 1 + ((f − f_i)/(f + f_i))²; the 22 GHz line takes f_i = 22.
    let shape = |fi: f64| 1.0 + ((f - fi) / (f + fi)).powi(2);
    let mut sum = 0.0;
    for (i, &(strength, line, exponent, width, shaped)) in VAPOUR_LINES.iter().enumerate() {
        let eta = if i + 1 == VAPOUR_LINES.len() {
            eta2
        } else {
            eta1
        };
        let mut term = strength * eta * (exponent * (1.0 - rt)).exp()
            / ((f - line).powi(2) + width.map_or(0.0, |w| w * eta1 * eta1));
        if shaped {
            term *= shape(if i == 0 { 22.0 } else { line });
        }
        sum += term;
    }
    sum * f * f * rt.powf(2.5) * rho * 1e-4
}

/// The equivalent heights `(h_o, h_w)` of oxygen and water vapour, km (eqs. (25a)–(25e) and
/// (26a)–(26b)), at `f ≤ 54 GHz`.
pub(crate) fn equivalent_heights_km(frequency_ghz: f64, air: &SurfaceAir) -> (f64, f64) {
    let f = frequency_ghz;
    let rp = air.total_pressure_hpa() / REFERENCE_PRESSURE_HPA;
    let t1 = 4.64 / (1.0 + 0.066 * rp.powf(-2.3))
        * (-((f - 59.7) / (2.87 + 12.4 * (-7.9 * rp).exp())).powi(2)).exp();
    let t2 = 0.14 * (2.21 * rp).exp() / ((f - 118.75).powi(2) + 0.031 * (2.2 * rp).exp());
    let t3 = 0.0114 / (1.0 + 0.14 * rp.powf(-2.6)) * f * (-0.0247 + 0.0001 * f + 1.61e-6 * f * f)
        / (1.0 - 0.0169 * f + 4.1e-5 * f * f + 3.2e-7 * f * f * f);
    // Below 70 GHz h_o is capped at 10.7 r_p^0.3 (eq. (25a)).
    let h_o = (6.1 / (1.0 + 0.17 * rp.powf(-1.1)) * (1.0 + t1 + t2 + t3)).min(10.7 * rp.powf(0.3));
    let sigma_w = 1.013 / (1.0 + (-8.6 * (rp - 0.57)).exp());
    let line = |fi: f64, a: f64, b: f64| a * sigma_w / ((f - fi).powi(2) + b * sigma_w);
    let h_w = 1.66
        * (1.0 + line(22.235, 1.39, 2.56) + line(183.31, 3.37, 4.69) + line(325.1, 1.58, 2.89));
    (h_o, h_w)
}

/// The gaseous absorption of one carrier, prepared once: each gas's surface attenuation and
/// equivalent height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasAbsorption {
    /// Oxygen at the surface, dB/km.
    pub oxygen_db_per_km: f64,
    /// Water vapour at the surface, dB/km.
    pub water_vapour_db_per_km: f64,
    /// Oxygen's equivalent height, km.
    pub oxygen_height_km: f64,
    /// Water vapour's equivalent height, km.
    pub water_vapour_height_km: f64,
}

impl GasAbsorption {
    /// At `frequency_ghz` (1–54 GHz) in `air`.
    pub fn new(frequency_ghz: f64, air: &SurfaceAir) -> GasAbsorption {
        let (h_o, h_w) = equivalent_heights_km(frequency_ghz, air);
        GasAbsorption {
            oxygen_db_per_km: oxygen_db_per_km(frequency_ghz, air),
            water_vapour_db_per_km: water_vapour_db_per_km(frequency_ghz, air),
            oxygen_height_km: h_o,
            water_vapour_height_km: h_w,
        }
    }

    /// The absorption, dB, along a straight path of `length_km` between the heights
    /// `low_km ≤ high_km`: each gas's column between the two heights,
    /// `γ h (e^{−low/h} − e^{−high/h})`, times the path's length over its rise. A level path
    /// (a rise under a metre) takes the specific attenuation at its height times its length.
    pub fn loss_db(&self, low_km: f64, high_km: f64, length_km: f64) -> f64 {
        let rise_km = high_km - low_km;
        let column = |gamma: f64, h: f64| {
            if rise_km < 1e-3 {
                gamma * (-low_km / h).exp() * length_km
            } else {
                gamma * h * ((-low_km / h).exp() - (-high_km / h).exp()) * length_km / rise_km
            }
        };
        column(self.oxygen_db_per_km, self.oxygen_height_km)
            + column(self.water_vapour_db_per_km, self.water_vapour_height_km)
    }

    /// The zenith absorption from the surface through the whole atmosphere, dB.
    pub fn zenith_db(&self) -> f64 {
        self.oxygen_db_per_km * self.oxygen_height_km
            + self.water_vapour_db_per_km * self.water_vapour_height_km
    }
}
