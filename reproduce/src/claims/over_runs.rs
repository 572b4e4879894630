//! A claim made by every training run of a method (`Test::OverRuns` in [`super::check`]):
//! the same test played with each run's policy on the same paired seeds, so the training
//! seeds' spread is in its interval and not only the evaluation seeds'.
//!
//! Each test it holds is linear in the AoIs seed by seed: run `k`'s statistic on seed `r` is
//! its paired change `z_kr = 100 (b_kr − a_kr) / ā_k` in percent of the run's first point's
//! mean (for a two-line test, the second line's change less the first's). The estimate is the
//! mean of `z` over runs and seeds. Its standard error adds, in quadrature, the evaluation
//! seeds' spread (the s.e. over seeds of each seed's mean over the runs) and the training
//! runs' spread (the s.e. over runs of each run's mean over the seeds). Under a two-way
//! random-effects model `z_kr = μ + a_k + b_r + e_kr` the two squares sum to
//! `σ_a²/K + σ_b²/n + 2 σ_e²/(K n)`: the mean's variance with the interaction counted once
//! more, so the error is conservative. The verdict is the single test's own rule
//! ([`Pooled`] names it) applied to that estimate. rliable's interquartile means of
//! the two worlds' AoIs (runs × seeds) and the probability that the second is below the first
//! stand beside it.

use ntnsim_experiment::aggregate::{Interval, iqm_interval, probability_of_improvement};
use ntnsim_experiment::stats::mean_se;

use super::Verdict;
use super::outcome::{Outcome, band_verdict, change_outcome, identical, same_at_full_power};
use crate::results::{RunStats, aois, pm, signed};

/// What a pooled test is, with the rule its verdict follows (the single-run tests' own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pooled {
    /// A change that falls (or grows), by `paper` percent where the paper says.
    Change {
        /// Whether the paper says the AoI falls.
        falls: bool,
        /// The paper's change, percent.
        paper: Option<f64>,
    },
    /// A policy against its Baseline 1: lower AoI.
    AgainstFullPower,
    /// Power allocation within ± `within_percent` of full power.
    Marginal {
        /// The band, percent.
        within_percent: f64,
    },
    /// A gain that grows: the second line's change below the first's (each line a pair of
    /// points); `full_power` where each line is a policy against its Baseline 1.
    GainGrows {
        /// Whether the lines are (Baseline 1, policy) pairs.
        full_power: bool,
    },
}

impl Pooled {
    /// How many points one run's test reads.
    fn width(self) -> usize {
        match self {
            Pooled::GainGrows { .. } => 4,
            _ => 2,
        }
    }
}

/// The paired change from `from` to `to` per seed, percent of `from`'s mean.
fn per_seed_change(from: &[RunStats], to: &[RunStats]) -> Vec<f64> {
    let base = mean_se(&aois(from)).0;
    from.iter()
        .zip(to)
        .map(|(a, b)| 100.0 * (b.aoi - a.aoi) / base)
        .collect()
}

/// One line's changes over the runs: `z[k][r]`, run `k`'s on seed `r`; their mean, its
/// two-way standard error, and each run's mean.
struct Line {
    z: Vec<Vec<f64>>,
    d: f64,
    se: f64,
    per_run: Vec<f64>,
}

impl Line {
    fn of(z: Vec<Vec<f64>>) -> Line {
        let seeds = z.iter().map(Vec::len).min().unwrap_or(0);
        let by_seed: Vec<f64> = (0..seeds)
            .map(|r| z.iter().map(|run| run[r]).sum::<f64>() / z.len() as f64)
            .collect();
        let per_run: Vec<f64> = z.iter().map(|run| mean_se(&run[..seeds]).0).collect();
        let (d, se_seeds) = mean_se(&by_seed);
        let se = se_seeds.hypot(mean_se(&per_run).1);
        Line { z, d, se, per_run }
    }

    fn text(&self, runs: usize) -> String {
        let each: Vec<String> = self.per_run.iter().map(|&v| signed(v, 2)).collect();
        let plural = if runs == 1 { "run" } else { "runs" };
        format!(
            "{} over {runs} training {plural} (each: {})",
            pm(self.d, self.se, 2),
            each.join(", ")
        )
    }
}

fn interval_text(i: Interval) -> String {
    format!("{:.2} [{:.2}, {:.2}]", i.estimate, i.low, i.high)
}

/// rliable's aggregates of a change's two worlds over the runs: `from[k]`, `to[k]` run `k`'s.
fn aggregates(from: &[&[RunStats]], to: &[&[RunStats]]) -> String {
    let scores = |g: &[&[RunStats]]| -> Vec<Vec<f64>> { g.iter().map(|r| aois(r)).collect() };
    let (a, b) = (scores(from), scores(to));
    format!(
        "IQM {} → {}; P(second below) {}",
        interval_text(iqm_interval(&a)),
        interval_text(iqm_interval(&b)),
        interval_text(probability_of_improvement(&b, &a))
    )
}

/// Scores a `kind` test made by `k` training runs on `runs`: each run's points in the single
/// test's order, the runs one after another.
pub fn evaluate(kind: Pooled, k: usize, runs: &[&[RunStats]]) -> Outcome {
    let w = kind.width();
    if k == 0 || runs.len() != w * k {
        return untestable("no training run's points to pool");
    }
    let per_run: Vec<&[&[RunStats]]> = runs.chunks(w).collect();
    let all_same = |pair: usize| (per_run.iter()).all(|r| identical(r[2 * pair], r[2 * pair + 1]));
    let lines: Vec<Line> = (0..w / 2)
        .map(|pair| {
            Line::of(
                (per_run.iter())
                    .map(|r| per_seed_change(r[2 * pair], r[2 * pair + 1]))
                    .collect(),
            )
        })
        .collect();
    let tail = || {
        let from: Vec<&[RunStats]> = per_run.iter().map(|r| r[w - 2]).collect();
        let to: Vec<&[RunStats]> = per_run.iter().map(|r| r[w - 1]).collect();
        aggregates(&from, &to)
    };
    let (d, se) = (lines[0].d, lines[0].se);
    let (mut outcome, band) = match kind {
        Pooled::Change { falls, paper } => (change_outcome(d, se, falls, paper), None),
        Pooled::AgainstFullPower | Pooled::Marginal { .. } if all_same(0) => {
            return same_at_full_power();
        }
        Pooled::AgainstFullPower => (change_outcome(d, se, true, None), None),
        Pooled::Marginal { within_percent } => {
            let verdict = band_verdict(d, se, within_percent);
            (
                Outcome {
                    text: String::new(),
                    verdict,
                    magnitude: None,
                },
                Some(within_percent),
            )
        }
        Pooled::GainGrows { full_power: true } if all_same(0) && all_same(1) => {
            return same_at_full_power();
        }
        Pooled::GainGrows { .. } => return two_lines(&lines, k, &tail()),
    };
    let band = band.map(|b| format!(" (band ± {b} %)")).unwrap_or_default();
    outcome.text = format!("{}{band}; {}", lines[0].text(k), tail());
    outcome
}

/// A two-line test (a gain that grows): the second line's change less the first's, run by
/// run and seed by seed, must fall.
fn two_lines(lines: &[Line], k: usize, tail: &str) -> Outcome {
    let (small, large) = (&lines[0].z, &lines[1].z);
    let z = (large.iter().zip(small))
        .map(|(l, s)| l.iter().zip(s).map(|(l, s)| l - s).collect())
        .collect();
    let Line { d, se, .. } = Line::of(z);
    Outcome {
        text: format!(
            "{} vs {}; the difference {}; {tail}",
            lines[1].text(k),
            pm(lines[0].d, lines[0].se, 2),
            pm(d, se, 2)
        ),
        verdict: Verdict::of(d, se, true),
        magnitude: None,
    }
}

fn untestable(why: &str) -> Outcome {
    Outcome {
        text: why.to_owned(),
        verdict: Verdict::Untestable,
        magnitude: None,
    }
}
