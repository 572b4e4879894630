//! How a claim is checked: the worlds it compares ([`Point`]: settings over a setup's world,
//! a user count, a policy) and what it tests on their paired runs ([`Test`]), turned into an
//! [`Outcome`] by the report's written rules ([`Verdict::of`], [`super::magnitude_agrees`]).

use serde_json::Value;

use ntnsim_experiment::scenario::PolicySpec;
use ntnsim_experiment::stats::mean_se;

use super::Verdict;
pub use super::outcome::Outcome;
use super::outcome::{band_verdict, change_outcome, identical, same_at_full_power};
use super::over_runs::{self, Pooled};
use crate::results::{RunStats, aois, change_percent, completed_percent, pm};
use ntnsim_experiment::aggregate::{iqm_interval, probability_of_improvement};

/// One world of a claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// `world.…` paths and values over the setup's world (the mode among them for Fixed).
    pub set: Vec<(&'static str, Value)>,
    /// Users.
    pub users: u32,
    /// The policy (none: the claims policy, MaxAge).
    pub policy: Option<PolicySpec>,
}

impl Point {
    /// `users` users, the claims policy, the settings `set`.
    pub fn at(users: u32, set: &[(&'static str, Value)]) -> Point {
        Point {
            set: set.to_vec(),
            users,
            policy: None,
        }
    }

    /// The same world played by `policy`.
    pub fn by(&self, policy: &PolicySpec) -> Point {
        Point {
            policy: Some(policy.clone()),
            ..self.clone()
        }
    }
}

/// What a claim tests on its points' runs.
#[derive(Debug, Clone)]
pub enum Test {
    /// The AoI changes from `from` to `to`: falls (or grows), by `paper` percent if given.
    Change {
        /// The first world.
        from: Point,
        /// The second.
        to: Point,
        /// Whether the paper says the AoI falls.
        falls: bool,
        /// The paper's change, percent.
        paper: Option<f64>,
    },
    /// The mean over several lines of their changes (the paper's "overall"), percent.
    MeanChange {
        /// (from, to) of each line.
        lines: Vec<(Point, Point)>,
        /// The paper's overall change.
        paper: f64,
    },
    /// The change of `large` falls further than the change of `small` (a gain that grows).
    FallsFurther {
        /// The line where the paper's gain is smaller.
        small: (Point, Point),
        /// The line where it is larger.
        large: (Point, Point),
    },
    /// A policy against its own Baseline 1 (`to` its full-power version): lower AoI. When the
    /// two play the same on every seed the policy already sends at full power, and the claim
    /// cannot be tested with it.
    AgainstFullPower {
        /// The full-power version.
        full: Point,
        /// The policy.
        policy: Point,
    },
    /// A policy's gain over its Baseline 1 is larger at `large` users than at `small`:
    /// each a (full power, policy) pair; untestable where the policy plays the same at full
    /// power on every seed of both.
    FullPowerLossGrows {
        /// The smaller network's pair.
        small: (Point, Point),
        /// The larger network's.
        large: (Point, Point),
    },
    /// Power allocation has a marginal effect against full power: the policy's change from
    /// its full-power version lies within ± `within_percent` (our tolerance).
    Marginal {
        /// The full-power version.
        full: Point,
        /// The policy.
        policy: Point,
        /// The band, percent.
        within_percent: f64,
    },
    /// Two levers pulled from one world, the second lowering the AoI more than the first
    /// (both changes paired on the same seeds).
    LargerFall {
        /// The world both start from.
        base: Point,
        /// The first lever pulled.
        small: Point,
        /// The second, which the paper says lowers the AoI more.
        large: Point,
        /// The two levers' names, as the table prints them.
        labels: [&'static str; 2],
    },
    /// The AoI from one method's training runs to another's on one world: per run the mean
    /// over the paired seeds, the training runs' spread in the standard error.
    GroupChange {
        /// The first method's runs (one point each).
        from: Vec<Point>,
        /// The second's.
        to: Vec<Point>,
        /// Whether the paper says the AoI falls.
        falls: bool,
        /// The paper's change, percent.
        paper: Option<f64>,
    },
    /// Baseline 2 sends no task at these points: under 1 % of the tasks complete.
    Fails(Vec<Point>),
    /// `num`'s AoI over `den`'s is `target` (within `tolerance`), `num` lower.
    Ratio {
        /// The numerator's world.
        num: Point,
        /// The denominator's.
        den: Point,
        /// The paper's ratio.
        target: f64,
        /// How far from it still agrees (the paper gives no number).
        tolerance: f64,
    },
    /// Fixed's AoI over Elastic's (per seed) grows from the small task to the large one.
    RatioGrows {
        /// The small task: (Elastic, Fixed).
        small: (Point, Point),
        /// The large task.
        large: (Point, Point),
    },
    /// The same test made with each training run of a method, one test a run, all of one
    /// kind (a change, or two lines' changes): the estimate and its verdict over the runs,
    /// the training seeds' spread in its standard error ([`super::over_runs`]).
    OverRuns(Vec<Test>),
    /// Nothing here can test it; why.
    Untestable(&'static str),
}

impl Test {
    /// Every point the test needs, in the order [`evaluate`] reads their runs.
    pub fn points(&self) -> Vec<&Point> {
        match self {
            Test::Change { from, to, .. } => vec![from, to],
            Test::MeanChange { lines, .. } => lines.iter().flat_map(|(a, b)| [a, b]).collect(),
            Test::FallsFurther { small, large } => vec![&small.0, &small.1, &large.0, &large.1],
            Test::AgainstFullPower { full, policy } => vec![full, policy],
            Test::FullPowerLossGrows { small, large } => {
                vec![&small.0, &small.1, &large.0, &large.1]
            }
            Test::Marginal { full, policy, .. } => vec![full, policy],
            Test::LargerFall {
                base, small, large, ..
            } => vec![base, small, large],
            Test::GroupChange { from, to, .. } => from.iter().chain(to).collect(),
            Test::Fails(points) => points.iter().collect(),
            Test::Ratio { num, den, .. } => vec![num, den],
            Test::RatioGrows { small, large } => vec![&small.0, &small.1, &large.0, &large.1],
            Test::OverRuns(tests) => tests.iter().flat_map(Test::points).collect(),
            Test::Untestable(_) => vec![],
        }
    }

    /// The paper's number, where it states one (a change in percent, or a ratio).
    pub fn paper_number(&self) -> Option<f64> {
        match self {
            Test::Change { paper, .. } | Test::GroupChange { paper, .. } => *paper,
            Test::MeanChange { paper, .. } => Some(*paper),
            Test::Ratio { target, .. } => Some(*target),
            Test::OverRuns(tests) => tests.first().and_then(Test::paper_number),
            _ => None,
        }
    }
}

/// How a test pools over training runs ([`over_runs`]), where it is linear in the AoIs seed
/// by seed.
fn pooled(test: &Test) -> Option<Pooled> {
    Some(match test {
        Test::Change { falls, paper, .. } => Pooled::Change {
            falls: *falls,
            paper: *paper,
        },
        Test::AgainstFullPower { .. } => Pooled::AgainstFullPower,
        Test::Marginal { within_percent, .. } => Pooled::Marginal {
            within_percent: *within_percent,
        },
        Test::FullPowerLossGrows { .. } => Pooled::GainGrows { full_power: true },
        Test::FallsFurther { .. } => Pooled::GainGrows { full_power: false },
        _ => return None,
    })
}

/// The ratio of two points' mean AoIs, `mean(a) / mean(b)` (what "halves the AoI" compares),
/// and per seed its linearisation `(a_r − R b_r) / mean(b)`, whose mean is zero and whose
/// standard error is the ratio's (the delta method on paired seeds).
fn ratio_of_means(a: &[RunStats], b: &[RunStats]) -> (f64, Vec<f64>) {
    let (ma, mb) = (mean_se(&aois(a)).0, mean_se(&aois(b)).0);
    let r = ma / mb;
    let z = a
        .iter()
        .zip(b)
        .map(|(a, b)| (a.aoi - r * b.aoi) / mb)
        .collect();
    (r, z)
}

/// The ratio of two points' mean AoIs and its standard error.
fn ratio(a: &[RunStats], b: &[RunStats]) -> (f64, f64) {
    let (r, z) = ratio_of_means(a, b);
    (r, mean_se(&z).1)
}

/// Per seed, the changes of several lines from their first point, percent of each line's
/// mean there, averaged over the lines.
fn mean_of_changes(runs: &[&[RunStats]]) -> (f64, f64) {
    let lines: Vec<(&[RunStats], &[RunStats])> = runs.chunks(2).map(|p| (p[0], p[1])).collect();
    let n = lines
        .iter()
        .map(|l| l.0.len().min(l.1.len()))
        .min()
        .unwrap_or(0);
    // Each line's first point's mean, once: the base its changes are relative to.
    let bases: Vec<f64> = lines
        .iter()
        .map(|(a, _)| mean_se(&a.iter().map(|s| s.aoi).collect::<Vec<_>>()).0)
        .collect();
    let per_seed: Vec<f64> = (0..n)
        .map(|r| {
            lines
                .iter()
                .zip(&bases)
                .map(|((a, b), base)| 100.0 * (b[r].aoi - a[r].aoi) / base)
                .sum::<f64>()
                / lines.len() as f64
        })
        .collect();
    mean_se(&per_seed)
}

/// Scores `test` on its points' runs: `runs[k]` are the replications, in seed order, of the
/// `k`-th of [`Test::points`].
pub fn evaluate(test: &Test, runs: &[&[RunStats]]) -> Outcome {
    match test {
        Test::Change { falls, paper, .. } => {
            let (d, se) = change_percent(runs[0], runs[1]);
            change_outcome(d, se, *falls, *paper)
        }
        Test::MeanChange { paper, .. } => {
            let (d, se) = mean_of_changes(runs);
            change_outcome(d, se, true, Some(*paper))
        }
        Test::FullPowerLossGrows { .. } => {
            if identical(runs[0], runs[1]) && identical(runs[2], runs[3]) {
                return same_at_full_power();
            }
            falls_further(runs)
        }
        Test::FallsFurther { .. } => falls_further(runs),
        Test::AgainstFullPower { .. } => {
            if identical(runs[0], runs[1]) {
                return same_at_full_power();
            }
            let (d, se) = change_percent(runs[0], runs[1]);
            change_outcome(d, se, true, None)
        }
        Test::Marginal { within_percent, .. } => marginal(runs, *within_percent),
        Test::LargerFall { labels, .. } => larger_fall(runs, *labels),
        Test::GroupChange {
            from, falls, paper, ..
        } => group_change(runs, from.len(), *falls, *paper),
        Test::Fails(_) => {
            let all: Vec<RunStats> = runs.iter().flat_map(|r| r.to_vec()).collect();
            let done = completed_percent(&all);
            Outcome {
                text: format!("{done:.1} % of tasks completed"),
                verdict: Verdict::of_share_failed(done),
                magnitude: None,
            }
        }
        Test::Ratio {
            target, tolerance, ..
        } => {
            let (r, se) = ratio(runs[0], runs[1]);
            let (d, dse) = change_percent(runs[1], runs[0]);
            Outcome {
                text: format!("{r:.2} ± {se:.2}"),
                verdict: Verdict::of(d, dse, true),
                magnitude: Some((r - target).abs() <= *tolerance),
            }
        }
        Test::RatioGrows { .. } => ratio_grows(runs),
        Test::OverRuns(tests) => match tests.first().and_then(pooled) {
            Some(kind) => over_runs::evaluate(kind, tests.len(), runs),
            None => Outcome {
                text: "no per-seed statistic to pool over the training runs".into(),
                verdict: Verdict::Untestable,
                magnitude: None,
            },
        },
        Test::Untestable(why) => Outcome {
            text: (*why).to_owned(),
            verdict: Verdict::Untestable,
            magnitude: None,
        },
    }
}

/// The change of the second line (`runs[2]` → `runs[3]`) against the first's.
fn falls_further(runs: &[&[RunStats]]) -> Outcome {
    let (ds, ss) = change_percent(runs[0], runs[1]);
    let (dl, sl) = change_percent(runs[2], runs[3]);
    // Different user counts: their changes are not paired, so the variances add.
    let se = (ss * ss + sl * sl).sqrt();
    Outcome {
        text: format!("{} vs {}", pm(dl, sl, 2), pm(ds, ss, 2)),
        verdict: Verdict::of(dl - ds, se, true),
        magnitude: None,
    }
}

/// Fixed's mean AoI over Elastic's at the small and the large task; the change of the ratio,
/// its standard error from the two ratios' paired linearisations.
fn ratio_grows(runs: &[&[RunStats]]) -> Outcome {
    let (small, zs) = ratio_of_means(runs[1], runs[0]);
    let (large, zl) = ratio_of_means(runs[3], runs[2]);
    let diff: Vec<f64> = zl.iter().zip(&zs).map(|(l, s)| l - s).collect();
    let se = mean_se(&diff).1;
    Outcome {
        text: format!("Fixed/Elastic {small:.2} → {large:.2} (± {se:.2})"),
        verdict: Verdict::of(large - small, se, false),
        magnitude: None,
    }
}

/// Agrees when the 95 % interval of the change from full power lies inside the band,
/// opposite when it lies outside it, flat (undecided) when it straddles an edge.
fn marginal(runs: &[&[RunStats]], within: f64) -> Outcome {
    if identical(runs[0], runs[1]) {
        return same_at_full_power();
    }
    let (d, se) = change_percent(runs[0], runs[1]);
    Outcome {
        text: format!("{} (band ± {within} %)", pm(d, se, 2)),
        verdict: band_verdict(d, se, within),
        magnitude: None,
    }
}

/// The second lever's change against the first's, both from `runs[0]`: the claim needs the
/// second to lower the AoI at all, then to lower it further (per seed, paired).
fn larger_fall(runs: &[&[RunStats]], labels: [&str; 2]) -> Outcome {
    let (ds, ss) = change_percent(runs[0], runs[1]);
    let (dl, sl) = change_percent(runs[0], runs[2]);
    let text = format!(
        "{} {} vs {} {}",
        labels[1],
        pm(dl, sl, 2),
        labels[0],
        pm(ds, ss, 2)
    );
    let falls = Verdict::of(dl, sl, true);
    if falls != Verdict::Agrees {
        return Outcome {
            text: format!("{text}: {} does not lower the AoI", labels[1]),
            verdict: falls,
            magnitude: None,
        };
    }
    let base = mean_se(&aois(runs[0])).0;
    let gap: Vec<f64> = runs[2]
        .iter()
        .zip(runs[1])
        .map(|(l, s)| 100.0 * (l.aoi - s.aoi) / base)
        .collect();
    let (d, se) = mean_se(&gap);
    Outcome {
        text,
        verdict: Verdict::of(d, se, true),
        magnitude: None,
    }
}

/// The standard error of the difference of two methods' mean AoIs over their training runs,
/// from the spread of the runs' means `a` and `b` (each run's mean carries its evaluation
/// seeds' noise, so the training seeds' spread is in it); `None` with fewer than two runs a
/// side.
pub fn between_runs_se(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() < 2 || b.len() < 2 {
        return None;
    }
    let (sa, sb) = (mean_se(a).1, mean_se(b).1);
    Some((sa * sa + sb * sb).sqrt())
}

/// `runs[..n]` one method's training runs, `runs[n..]` the other's, on the same seeds: the
/// change of the runs' mean AoI, its standard error from the spread of the runs' means (each
/// run's mean carries its seeds' noise), beside rliable's aggregates. With one run a side
/// the spread is the seeds' alone, and the text says so.
fn group_change(runs: &[&[RunStats]], n: usize, falls: bool, paper: Option<f64>) -> Outcome {
    let (a, b) = runs.split_at(n);
    let means = |g: &[&[RunStats]]| -> Vec<f64> { g.iter().map(|r| mean_se(&aois(r)).0).collect() };
    let (means_a, means_b) = (means(a), means(b));
    let Some(se) = between_runs_se(&means_a, &means_b) else {
        let (d, se) = change_percent(a[0], b[0]);
        let mut o = change_outcome(d, se, falls, paper);
        o.text = format!(
            "gap {} (one training run a side: the seeds' spread alone)",
            o.text
        );
        return o;
    };
    let (ma, mb) = (mean_se(&means_a).0, mean_se(&means_b).0);
    let d = 100.0 * (mb - ma) / ma;
    let se = 100.0 * se / ma;
    let scores = |g: &[&[RunStats]]| -> Vec<Vec<f64>> { g.iter().map(|r| aois(r)).collect() };
    let (ia, ib) = (iqm_interval(&scores(a)), iqm_interval(&scores(b)));
    let poi = probability_of_improvement(&scores(a), &scores(b));
    let mut o = change_outcome(d, se, falls, paper);
    o.text = format!(
        "gap {} over {} × {} training runs; IQM {:.2} [{:.2}, {:.2}] vs {:.2} [{:.2}, {:.2}]; P(first below) {:.2} [{:.2}, {:.2}]",
        o.text,
        a.len(),
        b.len(),
        ia.estimate,
        ia.low,
        ia.high,
        ib.estimate,
        ib.low,
        ib.high,
        poi.estimate,
        poi.low,
        poi.high
    );
    o
}
