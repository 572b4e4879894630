//! Physical constants and unit conversions, in one place.
//!
//! Every quantity in ntnsim carries its unit in its name (`power_w`, `bandwidth_hz`,
//! `distance_m`) or is one of the two newtypes here, [`Db`] and [`Dbm`], which exist so that a
//! configuration can say "-60 dB" and mean it; the conversion to linear happens here only.

use serde::{Deserialize, Serialize};

/// Speed of light in vacuum, m/s (exact, SI).
pub(crate) const SPEED_OF_LIGHT_M_PER_S: f64 = 299_792_458.0;
/// Boltzmann's constant, J/K (exact, SI 2019).
pub(crate) const BOLTZMANN_J_PER_K: f64 = 1.380_649e-23;

/// A power ratio in decibels.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Db(pub f64);

/// An absolute power (or power density) in dB relative to 1 mW.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Dbm(pub f64);

impl Db {
    /// The linear ratio: `10^(dB/10)`.
    ///
    /// ```
    /// use ntnsim_models::units::Db;
    /// assert!((Db(-60.0).linear() - 1e-6).abs() < 1e-18);
    /// assert!((Db(3.0).linear() - 1.995_262_3).abs() < 1e-6);
    /// ```
    pub fn linear(self) -> f64 {
        10f64.powf(self.0 / 10.0)
    }

    /// The decibels of a linear ratio.
    pub fn from_linear(ratio: f64) -> Db {
        Db(10.0 * ratio.log10())
    }
}

impl Dbm {
    /// The power in watts: `10^((dBm − 30)/10)`.
    ///
    /// ```
    /// use ntnsim_models::units::Dbm;
    /// assert!((Dbm(30.0).watts() - 1.0).abs() < 1e-15);
    /// ```
    pub fn watts(self) -> f64 {
        10f64.powf((self.0 - 30.0) / 10.0)
    }

    /// The dBm of a power in watts.
    pub fn from_watts(power_w: f64) -> Dbm {
        Dbm(10.0 * power_w.log10() + 30.0)
    }
}

/// Thermal noise power `N0 · B` in watts, for a density `N0` in dBm/Hz.
///
/// ```
/// use ntnsim_models::units::{Dbm, noise_power_w};
/// // -174 dBm/Hz over 1.25 MHz: 10^(-20.4) W/Hz × 1.25e6 Hz ≈ 4.976e-15 W.
/// let n = noise_power_w(Dbm(-174.0), 1.25e6);
/// assert!((n - 4.976e-15).abs() < 1e-18);
/// ```
pub fn noise_power_w(density_dbm_per_hz: Dbm, bandwidth_hz: f64) -> f64 {
    density_dbm_per_hz.watts() * bandwidth_hz
}

/// Thermal noise `k_B · T · B` in watts, for a noise temperature in kelvin.
pub(crate) fn thermal_noise_w(temperature_k: f64, bandwidth_hz: f64) -> f64 {
    BOLTZMANN_J_PER_K * temperature_k * bandwidth_hz
}

/// Shannon capacity `B log2(1 + snr)` in bit/s: the one home of the formula every rate
/// (uplink, backhaul, the optimiser's predictions) is computed with.
#[inline]
pub fn shannon_rate_bps(bandwidth_hz: f64, snr: f64) -> f64 {
    bandwidth_hz * (1.0 + snr).log2()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_trip() {
        for x in [-174.0, -60.0, 0.0, 15.0, 33.0] {
            assert!((Db::from_linear(Db(x).linear()).0 - x).abs() < 1e-12);
            assert!((Dbm::from_watts(Dbm(x).watts()).0 - x).abs() < 1e-12);
        }
        // 0.2 W = 23.0103 dBm.
        assert!((Dbm::from_watts(0.2).0 - 23.010_299_956_6).abs() < 1e-9);
    }

    #[test]
    fn thermal_noise_of_the_backhaul() {
        // k_B T B = 1.380649e-23 × 1000 K × 20e6 Hz = 2.761298e-13 W.
        assert!((thermal_noise_w(1000.0, 20e6) - 2.761_298e-13).abs() < 1e-19);
    }
}
