//! The calibration's score: every claim of section V that one setup's runs can test, each as
//! a test on paired points (the same seeds at every point), scored by the report's rules —
//! one point when the sign agrees ([`Verdict::of`]: beyond two standard errors), one more when
//! the paper states a number and it lies inside our 95 % interval ([`magnitude_agrees`]).

use serde_json::{Value, json};

use ntnsim_experiment::stats::mean_se;

use crate::claims::{Verdict, magnitude_agrees};
use crate::paper_numbers::{PAPER_USERS, SUBCHANNELS_CHANGE, UAV_POWER_CHANGE, USER_POWER_CHANGE};
use crate::results::{RunStats, change_percent, completed_percent, pm};

/// One world of a claim: overrides of the candidate's world, and its users.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// `world.…` paths and values (the mode among them where the claim needs Fixed).
    pub set: Vec<(&'static str, Value)>,
    /// Users.
    pub users: u32,
}

fn at(users: u32, set: &[(&'static str, Value)]) -> Point {
    Point {
        set: set.to_vec(),
        users,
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
    /// The ratio `a.1 / a.0` (per seed) is larger than `b.1 / b.0`.
    RatioGrows {
        /// The small case: (Elastic, Fixed).
        small: (Point, Point),
        /// The large case.
        large: (Point, Point),
    },
}

impl Test {
    /// Every point the test needs.
    pub fn points(&self) -> Vec<&Point> {
        match self {
            Test::Change { from, to, .. } => vec![from, to],
            Test::Fails(points) => points.iter().collect(),
            Test::Ratio { num, den, .. } => vec![num, den],
            Test::RatioGrows { small, large } => vec![&small.0, &small.1, &large.0, &large.1],
        }
    }
}

/// One scored claim.
#[derive(Debug, Clone)]
pub struct ScoredClaim {
    /// A short id (the calibration table's column).
    pub id: String,
    /// The paper's statement, as the report says it.
    pub text: String,
    /// The test.
    pub test: Test,
}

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
    /// The score: one for the sign, one for the number.
    pub fn score(&self) -> u32 {
        u32::from(self.verdict == Verdict::Agrees) + u32::from(self.magnitude == Some(true))
    }
}

const FIXED: (&str, &str) = ("world.mode", "Fixed");

/// A claim per user count: its id, what changes, the axis, its two values, the paper's changes.
type Family = (&'static str, &'static str, &'static str, [f64; 2], &'static [f64; 4]);

/// The claims one setup's runs test (the claims policy's runs: MaxAge).
pub fn scored_claims() -> Vec<ScoredClaim> {
    let mut claims = Vec::new();
    let families: [Family; 3] = [
        (
            "up",
            "users' power 0.1 → 0.2 W",
            "world.users.max_power_w",
            [0.1, 0.2],
            &USER_POWER_CHANGE,
        ),
        (
            "bp",
            "UAVs' power 0.1 → 0.5 W",
            "world.hap.backhaul.max_power_w",
            [0.1, 0.5],
            &UAV_POWER_CHANGE,
        ),
        (
            "n",
            "subchannels 2 → 16",
            "world.radio.subchannels",
            [2.0, 16.0],
            &SUBCHANNELS_CHANGE,
        ),
    ];
    for (id, what, path, [a, b], paper) in families {
        let value = |x: f64| {
            if path.ends_with("subchannels") {
                json!(x as u64)
            } else {
                json!(x)
            }
        };
        for (&u, &p) in PAPER_USERS.iter().zip(paper) {
            claims.push(ScoredClaim {
                id: format!("{id}{u}"),
                text: format!("{what}: AoI change, {u} users"),
                test: Test::Change {
                    from: at(u, &[(path, value(a))]),
                    to: at(u, &[(path, value(b))]),
                    falls: true,
                    paper: Some(p),
                },
            });
        }
    }
    claims.extend(trend_claims());
    claims
}

fn change(id: &str, text: &str, from: Point, to: Point, falls: bool) -> ScoredClaim {
    ScoredClaim {
        id: id.to_owned(),
        text: text.to_owned(),
        test: Test::Change {
            from,
            to,
            falls,
            paper: None,
        },
    }
}

/// The trends the paper states without a number, at 40 users.
fn trend_claims() -> Vec<ScoredClaim> {
    const UAV: &str = "world.uavs.cpu.cycles_per_slot";
    const HAP: &str = "world.hap.cpu.cycles_per_slot";
    const SIZE: &str = "world.tasks.size_bits";
    let u = 40;
    let size = |bits: u64, fixed: bool| {
        let mut set = vec![(SIZE, json!(bits))];
        if fixed {
            set.push((FIXED.0, json!(FIXED.1)));
        }
        at(u, &set)
    };
    vec![
        change(
            "uav",
            "UAV CPU 0.5 → 3·10⁹: AoI falls",
            at(u, &[(UAV, json!(0.5e9))]),
            at(u, &[(UAV, json!(3e9))]),
            true,
        ),
        change(
            "hap",
            "HAP CPU 2 → 10·10⁹: AoI falls (UAV CPU 10⁹)",
            at(u, &[(HAP, json!(2e9))]),
            at(u, &[(HAP, json!(10e9))]),
            true,
        ),
        change(
            "cpu",
            "the HAP's CPU matters more than the UAVs' (HAP ×2 below UAV ×2)",
            at(u, &[(UAV, json!(2e9))]),
            at(u, &[(HAP, json!(10e9))]),
            true,
        ),
        change(
            "size",
            "AoI grows with the task size 10⁵ → 10⁶ bits, Elastic",
            size(100_000, false),
            size(1_000_000, false),
            false,
        ),
        change(
            "csi",
            "AoI grows with CSI uncertainty 0 → 20 %",
            at(u, &[]),
            at(u, &[("world.csi.sigma_e", json!(0.2))]),
            false,
        ),
        ScoredClaim {
            id: "b2fails".into(),
            text: "Baseline 2 sends no 8·10⁵- or 10⁶-bit task".into(),
            test: Test::Fails(vec![size(800_000, true), size(1_000_000, true)]),
        },
        ScoredClaim {
            id: "halves".into(),
            text: "task scheduling roughly halves the AoI of 10⁵-bit tasks (Elastic/Fixed ≈ 0.5)"
                .into(),
            test: Test::Ratio {
                num: size(100_000, false),
                den: size(100_000, true),
                target: 0.5,
                tolerance: 0.1,
            },
        },
        ScoredClaim {
            id: "b2worse".into(),
            text:
                "Baseline 2 is the worse the larger the task (Fixed/Elastic grows 10⁵ → 10⁶ bits)"
                    .into(),
            test: Test::RatioGrows {
                small: (size(100_000, false), size(100_000, true)),
                large: (size(1_000_000, false), size(1_000_000, true)),
            },
        },
    ]
}

/// The per-seed ratio `a / b` of two points' AoI: its mean and standard error.
fn ratio(a: &[RunStats], b: &[RunStats]) -> (f64, f64) {
    let r: Vec<f64> = a.iter().zip(b).map(|(a, b)| a.aoi / b.aoi).collect();
    mean_se(&r)
}

/// Scores `test` on its points' runs: `runs[k]` are the replications, in seed order, of the
/// `k`-th of [`Test::points`].
pub fn evaluate(test: &Test, runs: &[&[RunStats]]) -> Outcome {
    match test {
        Test::Change { falls, paper, .. } => {
            let (d, se) = change_percent(runs[0], runs[1]);
            Outcome {
                text: pm(d, se, 2),
                verdict: Verdict::of(d, se, *falls),
                magnitude: paper.map(|p| magnitude_agrees(p, d, se)),
            }
        }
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
        Test::RatioGrows { .. } => {
            // Per seed, Fixed's AoI over Elastic's, at the small and the large task.
            let small: Vec<f64> = runs[1]
                .iter()
                .zip(runs[0])
                .map(|(f, e)| f.aoi / e.aoi)
                .collect();
            let large: Vec<f64> = runs[3]
                .iter()
                .zip(runs[2])
                .map(|(f, e)| f.aoi / e.aoi)
                .collect();
            let diff: Vec<f64> = large.iter().zip(&small).map(|(l, s)| l - s).collect();
            let (d, se) = mean_se(&diff);
            Outcome {
                text: format!(
                    "Fixed/Elastic {:.2} → {:.2}",
                    mean_se(&small).0,
                    mean_se(&large).0
                ),
                verdict: Verdict::of(d, se, false),
                magnitude: None,
            }
        }
    }
}
