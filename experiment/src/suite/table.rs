//! `ntnsim suite`: in every regime, every classical scheduler and every given
//! policy on the same paired seeds (from [`ntnsim_engine::SeedPlan::COMPARISON_FIRST`] by default: no
//! training or validation plays them), the lower bound beside them, and each policy's paired
//! difference from the regime's best classical scheduler.
//!
//! The best classical scheduler is the one of lowest mean on these same seeds, so the choice
//! is biased in its favour (the minimum of five noisy means is optimistic): a policy that is
//! level with it is at least as good as the best rule one could have picked knowing the seeds.
//!
//! A given policy that is one of the classical schedulers is played once, among them.
//!
//! Verdict of a policy in a regime, `d ± s` its paired difference from the best classical:
//! **below** if `d + 2s < 0` (significantly better), **level** if `d ≤ s` (at or below within
//! one standard error, the learner issue's target), **above** otherwise.

use serde::Serialize;

use super::Suite;
use crate::compare::{PolicyRow, classical, compare};
use crate::run::RunError;
use crate::scenario::PolicySpec;
use crate::stats::paired_difference;

/// A policy's standing against the best classical scheduler of a regime.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Significantly below: `d + 2s < 0`.
    Below,
    /// At or below within one standard error: `d ≤ s`.
    Level,
    /// Above by more than one standard error.
    Above,
}

impl Verdict {
    /// The verdict of a paired difference `d ± s` (see the module doc).
    pub fn of(d: f64, s: f64) -> Verdict {
        if d + 2.0 * s < 0.0 {
            Verdict::Below
        } else if d <= s {
            Verdict::Level
        } else {
            Verdict::Above
        }
    }

    /// As tables print it.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Below => "below",
            Verdict::Level => "level",
            Verdict::Above => "above",
        }
    }
}

/// One policy against the regime's best classical scheduler.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VsBest {
    /// The policy.
    pub policy: String,
    /// Paired difference (policy − best classical), slots.
    pub difference: f64,
    /// Its standard error.
    pub difference_std_error: f64,
    /// Relative to the best classical's mean, percent.
    pub difference_percent: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// One regime's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegimeResult {
    /// The regime.
    pub regime: String,
    /// Whether the suite's generalist trains in it.
    pub trained: bool,
    /// The lower bound on any policy's mean slot AoI.
    pub bound: f64,
    /// Every policy's line (the classical schedulers first), as `ntnsim compare` gives it.
    pub policies: Vec<PolicyRow>,
    /// The classical scheduler of lowest mean.
    pub best_classical: String,
    /// Its mean.
    pub best_classical_mean: f64,
    /// Every given policy against it.
    pub versus_best: Vec<VsBest>,
}

/// A whole suite's table (`--json` writes it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteTable {
    /// The suite's name.
    pub suite: String,
    /// Its digest.
    pub suite_digest: String,
    /// Seeds played: indices `first_seed .. first_seed + seeds` of each regime's scenario.
    pub first_seed: u64,
    /// Paired seeds per regime.
    pub seeds: u64,
    /// One result per regime, in the file's order.
    pub regimes: Vec<RegimeResult>,
}

/// Plays the classical schedulers and `policies` in every regime of `suite`, calling
/// `done(i, result)` after each regime.
pub fn run_suite(
    suite: &Suite,
    policies: &[PolicySpec],
    first_seed: u64,
    seeds: u64,
    mut done: impl FnMut(usize, &RegimeResult),
) -> Result<SuiteTable, RunError> {
    let classical = classical();
    let mut all = classical.clone();
    all.extend(policies.iter().filter(|p| !classical.contains(p)).cloned());
    let mut regimes = Vec::with_capacity(suite.regimes.len());
    for (i, regime) in suite.regimes.iter().enumerate() {
        let c = compare(&regime.scenario, &all, first_seed, seeds)?;
        let best = c.rows[..classical.len()]
            .iter()
            .min_by(|a, b| a.mean_slot_aoi.total_cmp(&b.mean_slot_aoi))
            .cloned()
            .unwrap_or_else(|| c.rows[0].clone());
        let versus_best = c.rows[classical.len()..]
            .iter()
            .map(|row| {
                let (d, s) = paired_difference(&row.per_seed, &best.per_seed);
                VsBest {
                    policy: row.policy.clone(),
                    difference: d,
                    difference_std_error: s,
                    difference_percent: 100.0 * d / best.mean_slot_aoi,
                    verdict: Verdict::of(d, s),
                }
            })
            .collect();
        let result = RegimeResult {
            regime: regime.name.clone(),
            trained: regime.train,
            bound: c.bound.episode_mean_slot_aoi,
            policies: c.rows,
            best_classical: best.policy.clone(),
            best_classical_mean: best.mean_slot_aoi,
            versus_best,
        };
        done(i, &result);
        regimes.push(result);
    }
    Ok(SuiteTable {
        suite: suite.file.name.clone(),
        suite_digest: suite.digest.clone(),
        first_seed,
        seeds,
        regimes,
    })
}

impl SuiteTable {
    /// The table as Markdown: a row per regime, each classical scheduler's mean, the best,
    /// each policy's difference from it and verdict, the bound.
    pub fn markdown(&self) -> String {
        let Some(first) = self.regimes.first() else {
            return String::new();
        };
        let n_classical = first.policies.len() - first.versus_best.len();
        let mut head = vec!["regime".to_owned(), "trained".to_owned()];
        head.extend(
            first.policies[..n_classical]
                .iter()
                .map(|p| p.policy.clone()),
        );
        head.push("best classical".into());
        head.extend(
            first
                .versus_best
                .iter()
                .map(|v| format!("{} vs best", v.policy)),
        );
        head.push("bound".into());
        let mut out = format!(
            "{} paired seeds per regime (indices {}..{}), mean slot AoI in slots; verdicts: below = d + 2 s.e. < 0, level = d ≤ 1 s.e., above otherwise\n\n",
            self.seeds,
            self.first_seed,
            u128::from(self.first_seed) + u128::from(self.seeds)
        );
        out += &format!("| {} |\n", head.join(" | "));
        out += &format!("|{}\n", "---|".repeat(head.len()));
        for r in &self.regimes {
            let mut cells = vec![
                r.regime.clone(),
                if r.trained { "yes" } else { "held out" }.into(),
            ];
            cells.extend(
                r.policies[..n_classical]
                    .iter()
                    .map(|p| format!("{:.2}", p.mean_slot_aoi)),
            );
            cells.push(format!("{} {:.2}", r.best_classical, r.best_classical_mean));
            for (v, p) in r.versus_best.iter().zip(&r.policies[n_classical..]) {
                cells.push(format!(
                    "{:.2}: {:+.2} ± {:.2} ({:+.1} %) {}",
                    p.mean_slot_aoi,
                    v.difference,
                    v.difference_std_error,
                    v.difference_percent,
                    v.verdict.name()
                ));
            }
            cells.push(format!("{:.2}", r.bound));
            out += &format!("| {} |\n", cells.join(" | "));
        }
        out
    }
}
