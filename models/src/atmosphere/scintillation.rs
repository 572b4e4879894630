//! Tropospheric scintillation (TR 38.811 §6.6.6.2, by ITU-R P.618 §2.4.1): the fade depth
//! exceeded for a percentage `p` of the time, from the wet refractivity of the surface air,
//! the elevation, the carrier and the antenna's aperture (a large dish averages the
//! turbulence out).
//!
//! P.618 models the turbulence as a thin layer `h_L = 1000 m` up. **Decision**: a path that
//! does not cross that layer (a ground user's link to a UAV below it, or a link wholly above
//! it) sees no scintillation; ionospheric scintillation (§6.6.6.1) is not modelled at all,
//! since a HAP (tens of kilometres up) sits below the ionosphere (above about 60 km).

/// The height of P.618's turbulent layer, m.
pub(crate) const TURBULENT_LAYER_M: f64 = 1000.0;

/// The wet refractivity `N_wet = 3.732·10⁵ e / T²` (P.618 step 2, P.453), from the
/// vapour pressure `e` (hPa) and the temperature `T` (K).
pub fn wet_refractivity(vapour_pressure_hpa: f64, temperature_k: f64) -> f64 {
    3.732e5 * vapour_pressure_hpa / (temperature_k * temperature_k)
}

/// P.618's time-percentage factor `a(p)`, for `0.01 ≤ p ≤ 50` (step 10).
pub(crate) fn percentage_factor(exceedance_percent: f64) -> f64 {
    let l = exceedance_percent.log10();
    -0.061 * l.powi(3) + 0.072 * l * l - 1.71 * l + 3.0
}

/// The antenna-averaging factor `g(x)` (step 8); 0 where its square root's argument is
/// negative (`x ≥ 7`: the aperture averages all scintillation out, as P.618 says).
fn averaging_factor(x: f64) -> f64 {
    let arg = 3.86 * (x * x + 1.0).powf(11.0 / 12.0) * ((11.0 / 6.0) * (1.0 / x).atan()).sin()
        - 7.08 * x.powf(5.0 / 6.0);
    if arg > 0.0 { arg.sqrt() } else { 0.0 }
}

/// The fade depth, dB, exceeded `exceedance_percent` of the time on a path at
/// `elevation_deg` (≥ 5°) at `frequency_ghz`, for an antenna of effective diameter
/// `effective_diameter_m` (`√η D`), in air of wet refractivity `wet_refractivity`.
pub fn fade_depth_db(
    wet_refractivity: f64,
    frequency_ghz: f64,
    elevation_deg: f64,
    effective_diameter_m: f64,
    exceedance_percent: f64,
) -> f64 {
    let sigma_ref = 3.6e-3 + 1e-4 * wet_refractivity;
    let s = elevation_deg.to_radians().sin();
    // The effective path length through the turbulent layer, m (step 5).
    let path_m = 2.0 * TURBULENT_LAYER_M / ((s * s + 2.35e-4).sqrt() + s);
    let x = 1.22 * effective_diameter_m * effective_diameter_m * frequency_ghz / path_m;
    let sigma = sigma_ref * frequency_ghz.powf(7.0 / 12.0) * averaging_factor(x) / s.powf(1.2);
    percentage_factor(exceedance_percent) * sigma
}

/// Whether a path between the heights `low_m ≤ high_m` crosses the turbulent layer.
pub(crate) fn crosses_turbulent_layer(low_m: f64, high_m: f64) -> bool {
    low_m < TURBULENT_LAYER_M && high_m > TURBULENT_LAYER_M
}

/// The effective diameter `√η D` of an aperture antenna of gain `gain` (linear) at
/// `frequency_ghz`, m: from `G = η (π D f / c)²`.
pub fn effective_diameter_m(gain: f64, frequency_ghz: f64) -> f64 {
    let wavelength_m = crate::units::SPEED_OF_LIGHT_M_PER_S / (frequency_ghz * 1e9);
    wavelength_m / std::f64::consts::PI * gain.sqrt()
}
