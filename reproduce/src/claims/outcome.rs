//! A claim's outcome in one setup ([`Outcome`]) and the report's written rules that make one
//! from a change: the sign ([`Verdict::of`]) and the number ([`magnitude_agrees`]), the
//! "marginal" band, and a power claim a policy at full power cannot test.

use super::{Verdict, magnitude_agrees};
use crate::results::{RunStats, pm};

/// One claim's outcome in one setup.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Our number, as the table prints it.
    pub text: String,
    /// The sign.
    pub verdict: Verdict,
    /// Whether the paper's number is inside our interval (none where it gives none).
    pub magnitude: Option<bool>,
}

impl Outcome {
    /// The outcome as a table's cell prints it: our number, the sign's verdict and, where the
    /// paper states a number, whether it agrees.
    pub fn cell_text(&self) -> String {
        let number = match self.magnitude {
            Some(true) => "; number **agrees**",
            Some(false) => "; number differs",
            None => "",
        };
        format!("{} — **{}**{number}", self.text, self.verdict.word())
    }

    /// The score: one for the sign, one for the number.
    pub fn score(&self) -> u32 {
        u32::from(self.verdict == Verdict::Agrees) + u32::from(self.magnitude == Some(true))
    }
}

/// The outcome of a change `d ± se` percent the paper says falls (or grows), by `paper`
/// percent where it says.
pub(super) fn change_outcome(d: f64, se: f64, falls: bool, paper: Option<f64>) -> Outcome {
    Outcome {
        text: pm(d, se, 2),
        verdict: Verdict::of(d, se, falls),
        magnitude: paper.map(|p| magnitude_agrees(p, d, se)),
    }
}

/// Whether two points played the same AoI on every seed.
pub(super) fn identical(a: &[RunStats], b: &[RunStats]) -> bool {
    a.iter().zip(b).all(|(a, b)| a.aoi == b.aoi)
}

/// A policy that plays as its Baseline 1 on every seed cannot test a power claim.
pub(super) fn same_at_full_power() -> Outcome {
    Outcome {
        text: "this policy sends at full power (the same AoI as its Baseline 1 on every seed): it cannot test the claim".into(),
        verdict: Verdict::Untestable,
        magnitude: None,
    }
}

/// The marginal rule on a change `d ± se`: agrees inside the band, opposite outside it, flat
/// astride an edge.
pub(super) fn band_verdict(d: f64, se: f64, within: f64) -> Verdict {
    if d.abs() + 1.96 * se <= within {
        Verdict::Agrees
    } else if d.abs() - 1.96 * se > within {
        Verdict::Opposite
    } else {
        Verdict::Flat
    }
}
