//! Imperfect channel-state information and robust rate adaptation (MODEL.md, "CSI
//! uncertainty"; the paper's `(uncertainty of channel gains)` and C7).
//!
//! The receiver knows only the estimate `Ĝ`; the true gain is `G = Ĝ + ΔG` with
//! `ΔG ~ N(0, (σ_e Ĝ)²)` truncated so that `G ≥ 0`, i.e. `G = Ĝ(1 + σ_e Z)` with `Z` a
//! standard normal truncated to `Z ≥ −1/σ_e`.
//!
//! **Decision** (robust rate adaptation): a user transmits at the rate that the
//! `ε`-quantile `G_ε` of its true gain supports; if the true gain then cannot carry that rate,
//! the slot's transmission is lost (an outage). For a lone user the outage probability is
//! exactly `ε`, and a larger `σ_e` lowers the rate used.

use ntnsim_engine::StreamRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

use crate::units::shannon_rate_bps;
use crate::validate::Issue;

/// The CSI error model of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CsiModel {
    /// Relative standard deviation `σ_e` of the estimation error ("10 % uncertainty" is 0.1).
    pub sigma_e: f64,
    /// Target outage probability `ε` of the robust rate, in `(0, 1)`.
    pub outage_probability: f64,
}

impl Default for CsiModel {
    /// Perfect CSI; `ε = 0.05` (**Decision**: the paper gives none) once `σ_e > 0`.
    fn default() -> Self {
        CsiModel {
            sigma_e: 0.0,
            outage_probability: 0.05,
        }
    }
}

fn standard_normal() -> Normal {
    Normal::standard()
}

impl CsiModel {
    /// Every value out of its range, each with its path (relative to this part).
    pub fn validate(&self) -> Vec<Issue> {
        let mut bad = Vec::new();
        if !(self.sigma_e.is_finite() && self.sigma_e >= 0.0) {
            bad.push(Issue::new(
                "sigma_e",
                format!("must be a finite number ≥ 0, got {}", self.sigma_e),
            ));
        }
        if !(self.outage_probability > 0.0 && self.outage_probability < 1.0) {
            bad.push(Issue::new(
                "outage_probability",
                format!("must lie in (0, 1), got {}", self.outage_probability),
            ));
        }
        bad
    }

    /// Whether the receiver knows the gains exactly.
    pub(crate) fn is_perfect(&self) -> bool {
        self.sigma_e == 0.0
    }

    /// The `ε`-quantile factor `q` with `G_ε = q·Ĝ`: `q = 1 + σ_e z_ε`, where
    /// `z_ε = Φ⁻¹(Φ(a) + ε(1 − Φ(a)))` is the quantile of the standard normal truncated at
    /// `a = −1/σ_e`. It depends only on `σ_e` and `ε`: compute it once per scenario.
    ///
    /// ```
    /// use ntnsim_models::csi::CsiModel;
    /// // σ_e = 0.1, ε = 0.05: Φ(−10) ≈ 7.6e-24 is negligible, z = Φ⁻¹(0.05) = −1.644854,
    /// // q = 1 − 0.1644854 = 0.8355146.
    /// let q = CsiModel { sigma_e: 0.1, outage_probability: 0.05 }.robust_factor();
    /// assert!((q - 0.835_514_6).abs() < 1e-7);
    /// assert_eq!(CsiModel::default().robust_factor(), 1.0);
    /// ```
    pub fn robust_factor(&self) -> f64 {
        if self.is_perfect() {
            return 1.0;
        }
        let n = standard_normal();
        let a = -1.0 / self.sigma_e;
        let fa = n.cdf(a);
        let z = n.inverse_cdf(fa + self.outage_probability * (1.0 - fa));
        (1.0 + self.sigma_e * z).max(0.0)
    }

    /// One draw of the true gain around the estimate `estimate` (the truncated normal, by
    /// rejection: at least half the mass lies above the truncation point, so two draws are
    /// expected at worst).
    pub fn draw_true_gain(&self, estimate: f64, rng: &mut StreamRng) -> f64 {
        if self.is_perfect() {
            return estimate;
        }
        loop {
            let z: f64 = StandardNormal.sample(rng);
            let factor = 1.0 + self.sigma_e * z;
            if factor >= 0.0 {
                return estimate * factor;
            }
        }
    }
}

/// The robust (planned) rate `B_n log2(1 + q Ĝ p)` of a link of estimated normalized gain
/// `gain_est` at `power_w`: the rate that the `ε`-quantile `q Ĝ` of the true gain supports
/// (MODEL.md, "CSI uncertainty"). The one home of this formula: the world plans and checks
/// `R_min` with it, the observations and the baselines predict rates with it.
///
/// ```
/// use ntnsim_models::csi::planned_rate_bps;
/// // B_n = 1.25 MHz, q = 0.5, Ĝ = 6, p = 1 W: 1.25e6 × log2(1 + 3) = 2.5 Mbit/s.
/// assert_eq!(planned_rate_bps(1.25e6, 0.5, 6.0, 1.0), 2.5e6);
/// ```
#[inline]
pub fn planned_rate_bps(bandwidth_hz: f64, robust_factor: f64, gain_est: f64, power_w: f64) -> f64 {
    shannon_rate_bps(bandwidth_hz, robust_factor * gain_est * power_w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ntnsim_engine::RandomStreams;

    #[test]
    fn truncation_matters_for_large_errors() {
        // σ_e = 1, ε = 0.1: a = −1, Φ(−1) = 0.158655; target Φ(z) = 0.158655 + 0.1·0.841345
        // = 0.242790, z = −0.697; q = 1 − 0.697 = 0.303 (untruncated it would be −0.28).
        let q = CsiModel {
            sigma_e: 1.0,
            outage_probability: 0.1,
        }
        .robust_factor();
        assert!((q - 0.3026).abs() < 5e-4, "{q}");
    }

    #[test]
    fn true_gains_are_never_negative() {
        let m = CsiModel {
            sigma_e: 2.0,
            outage_probability: 0.1,
        };
        let mut rng = RandomStreams::new(5).stream("csi");
        for _ in 0..10_000 {
            assert!(m.draw_true_gain(3.0, &mut rng) >= 0.0);
        }
    }
}
