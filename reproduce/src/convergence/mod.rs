//! The paper's convergence figure (`reward`) and its table `tab:performancereward`, from
//! trainings made beforehand by `ntnsim train` — `reproduce` reads them and never trains:
//! MADDPG and P2P-VFRL at CSI errors of 0, 10 and 20 %, each from several training seeds
//! (folders `{maddpg,vfrl}-csi{0,10,20}-seed{S}`, each with `episodes.csv`, `scenario.ron` and
//! `last/`, the actors of the last episode as `ntnsim export DIR/final` writes them: what the
//! training reached, as the paper's curves and table report it).
//!
//! Every training's last actors, and MaxAge, greedy and random beside them, play the same
//! held-out seeds (`ntnsim train`'s evaluation indices under the report's master seed, apart
//! from every training's own), so the gaps are paired seed by seed. A case's AoI on a seed is
//! the mean of its trainings' there. The table's gap is the paper's: `(A_ref − A) / A_ref`
//! with `A_ref` MADDPG's at perfect CSI (negative: worse). A gap gets a verdict only where the
//! trainings of both cases beat random.
//!
//! The figure's curves are each training's own scores of its actors on its fixed validation
//! seeds as it learned (`episodes.csv`), so a point moves with the actors and not with a
//! training episode's world; the classical levels beside them are played on those same
//! validation seeds, greedy's checked against the score the training recorded there.

mod section;

use std::path::{Path, PathBuf};

use ntnsim_engine::SeedPlan;

use ntnsim_experiment::compare::compare;
use ntnsim_experiment::scenario::{PolicySpec, Scenario};
use ntnsim_experiment::stats::{mean_se, paired_difference};
use ntnsim_experiment::train::{TrainReport, read_rows};

pub use section::section;

use super::ReproduceError;
use super::claims::check::{Outcome, between_runs_se};
use super::claims::{Verdict, magnitude_agrees};
use super::figures::REPORT_MASTER;
use super::results::pm;

/// The methods: (folder prefix, name).
pub const ALGORITHMS: [(&str, &str); 2] = [("maddpg", "MADDPG"), ("vfrl", "P2P-VFRL")];

/// The CSI errors: (percent in the folder name, σ_e).
pub const SIGMAS: [(u32, f64); 3] = [(0, 0.0), (10, 0.1), (20, 0.2)];

/// The training seeds (`ntnsim train --seed`).
pub const TRAINING_SEEDS: [u64; 3] = [1, 11, 21];

/// The first held-out seed index: `ntnsim train`'s evaluation seeds.
pub const EVALUATION_SEEDS: u64 = SeedPlan::EVALUATION_FIRST;

/// The validation episodes of every training: `ntnsim train --select-episodes 10`, as the
/// trainings' README makes them. Checked when read: greedy on these seeds must score what the
/// training's `evaluation.json` says greedy scored on its validation seeds.
pub const VALIDATION_EPISODES: u64 = 10;

/// One training, read and evaluated.
pub struct Training {
    /// Its training seed.
    pub seed: u64,
    /// Its learning curve, from `episodes.csv`: every time `train` scored the actors on the
    /// training's fixed validation seeds.
    pub validation: Vec<Scored>,
    /// Its last actors' mean slot AoI per evaluation seed.
    pub per_seed: Vec<f64>,
}

/// The actors of a training scored on its validation seeds, after a training episode.
#[derive(Debug, Clone, Copy)]
pub struct Scored {
    /// The training episode.
    pub episode: u64,
    /// The updates made by then.
    pub updates: u64,
    /// The actors' mean slot AoI on the validation seeds.
    pub mean_slot_aoi: f64,
}

/// The trainings of one method at one CSI error.
pub struct Case {
    /// MADDPG or P2P-VFRL.
    pub algorithm: &'static str,
    /// The CSI error.
    pub sigma_e: f64,
    /// Its trainings found, in seed order.
    pub trainings: Vec<Training>,
    /// Per evaluation seed, the mean over the trainings.
    pub per_seed: Vec<f64>,
}

/// The classical levels at one CSI error.
pub struct Levels {
    /// The CSI error.
    pub sigma_e: f64,
    /// MaxAge's mean slot AoI per evaluation seed.
    pub max_age: Vec<f64>,
    /// Greedy's.
    pub greedy: Vec<f64>,
    /// Random's.
    pub random: Vec<f64>,
    /// Per training seed at this CSI error: MaxAge's, greedy's and random's mean slot AoI on
    /// that training's validation seeds, at its horizon — the worlds its learning curve was
    /// scored on.
    pub validation: Vec<(u64, [f64; 3])>,
}

/// What the convergence section has.
pub struct Convergence {
    /// Where the trainings were read.
    pub folder: PathBuf,
    /// Every (method, CSI error) with at least one training, method-major.
    pub cases: Vec<Case>,
    /// The classical levels, one per CSI error with a case.
    pub levels: Vec<Levels>,
    /// The training folders missing.
    pub missing: Vec<String>,
    /// Evaluation seeds per policy.
    pub seeds: u64,
    /// The scenario of the trainings (its name), for the report.
    pub scenario: String,
}

/// A training's folder name.
pub fn folder_name(algo: &str, pct: u32, seed: u64) -> String {
    format!("{algo}-csi{pct}-seed{seed}")
}

/// Every training folder the section reads, in order.
pub fn training_names() -> Vec<String> {
    let mut names = Vec::new();
    for (algo, _) in ALGORITHMS {
        for (pct, _) in SIGMAS {
            for seed in TRAINING_SEEDS {
                names.push(folder_name(algo, pct, seed));
            }
        }
    }
    names
}

/// The evaluation scenario of a training: its own, on the report's master seed (and a
/// shorter horizon in a quick run).
fn evaluation_scenario(dir: &Path, horizon_slots: Option<u64>) -> Result<Scenario, ReproduceError> {
    let mut s = Scenario::load(&dir.join("scenario.ron"))?;
    s.seed = REPORT_MASTER;
    if let Some(h) = horizon_slots {
        s.world.horizon_slots = h;
    }
    Ok(s)
}

fn read_training(dir: &Path, seed: u64, at: Evaluation) -> Result<Training, ReproduceError> {
    let rows = read_rows(&dir.join("episodes.csv"))?;
    let validation = rows
        .iter()
        .filter_map(|r| {
            Some(Scored {
                episode: r.episode,
                updates: r.updates,
                mean_slot_aoi: r.validation_mean_slot_aoi?,
            })
        })
        .collect();
    let scenario = evaluation_scenario(dir, at.horizon_slots)?;
    let policy = PolicySpec::Checkpoint(dir.join("last").display().to_string());
    let c = compare(&scenario, &[policy], EVALUATION_SEEDS, at.seeds)?;
    Ok(Training {
        seed,
        validation,
        per_seed: c.rows[0].per_seed.clone(),
    })
}

/// The classical policies beside the trainings: MaxAge, greedy, random.
const CLASSICAL: [PolicySpec; 3] = [
    PolicySpec::built_in("max_age"),
    PolicySpec::built_in("greedy"),
    PolicySpec::built_in("random"),
];

/// MaxAge, greedy and random on the evaluation seeds (at the report's horizon), with no
/// validation levels yet.
fn levels(dir: &Path, sigma_e: f64, at: Evaluation) -> Result<Levels, ReproduceError> {
    let scenario = evaluation_scenario(dir, at.horizon_slots)?;
    let c = compare(&scenario, &CLASSICAL, EVALUATION_SEEDS, at.seeds)?;
    Ok(Levels {
        sigma_e,
        max_age: c.rows[0].per_seed.clone(),
        greedy: c.rows[1].per_seed.clone(),
        random: c.rows[2].per_seed.clone(),
        validation: Vec::new(),
    })
}

/// MaxAge's, greedy's and random's mean slot AoI on the validation seeds of the training in
/// `dir` (its own scenario and seed, as `train` scored its actors). Greedy's must be the score
/// the training recorded there, else the seeds are not the curve's and the folder is refused.
fn validation_levels(dir: &Path) -> Result<[f64; 3], ReproduceError> {
    let scenario = Scenario::load(&dir.join("scenario.ron"))?;
    let first = SeedPlan::VALIDATION_FIRST;
    let c = compare(&scenario, &CLASSICAL, first, VALIDATION_EPISODES)?;
    let level = |k: usize| mean_se(&c.rows[k].per_seed).0;
    let greedy = level(1);
    let path = dir.join("evaluation.json");
    let unusable = |reason: String| ReproduceError::Input {
        path: path.clone(),
        reason,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| unusable(e.to_string()))?;
    let report: TrainReport = serde_json::from_str(&text).map_err(|e| unusable(e.to_string()))?;
    let Some(recorded) = report.greedy_validation_mean_slot_aoi else {
        return Err(unusable(
            "no greedy_validation_mean_slot_aoi: the training scored no validation seeds \
             (train it with --select-every)"
                .into(),
        ));
    };
    if (greedy - recorded).abs() > 1e-9 * recorded.abs() {
        return Err(unusable(format!(
            "greedy scored {recorded} on the training's validation seeds, {greedy} on the first \
             {VALIDATION_EPISODES} here: the training had another number of validation episodes \
             (--select-episodes {VALIDATION_EPISODES} is the one read) or another scenario"
        )));
    }
    Ok([level(0), greedy, level(2)])
}

/// How the trainings are evaluated: seeds per policy, and a shorter horizon for a quick run.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    /// Held-out seeds per policy.
    pub seeds: u64,
    /// Slots per episode, if not the trainings' own.
    pub horizon_slots: Option<u64>,
}

/// Reads and evaluates every training of `folder` (those missing are listed, not an error;
/// one present but unreadable is).
pub fn read(folder: &Path, at: Evaluation) -> Result<Convergence, ReproduceError> {
    let seeds = at.seeds;
    let mut out = Convergence {
        folder: folder.to_owned(),
        cases: Vec::new(),
        levels: Vec::new(),
        missing: Vec::new(),
        seeds,
        scenario: String::new(),
    };
    for (algo, algorithm) in ALGORITHMS {
        for (pct, sigma_e) in SIGMAS {
            let mut trainings = Vec::new();
            for seed in TRAINING_SEEDS {
                let name = folder_name(algo, pct, seed);
                let dir = folder.join(&name);
                if !dir.join("episodes.csv").is_file() {
                    out.missing.push(name);
                    continue;
                }
                add_levels(&mut out.levels, &dir, sigma_e, seed, at)?;
                if out.scenario.is_empty() {
                    out.scenario = evaluation_scenario(&dir, at.horizon_slots)?.name;
                }
                trainings.push(read_training(&dir, seed, at)?);
            }
            if trainings.is_empty() {
                continue;
            }
            let per_seed = (0..seeds as usize)
                .map(|e| {
                    trainings.iter().map(|t| t.per_seed[e]).sum::<f64>() / trainings.len() as f64
                })
                .collect();
            out.cases.push(Case {
                algorithm,
                sigma_e,
                trainings,
                per_seed,
            });
        }
    }
    Ok(out)
}

/// Adds the classical levels of `sigma_e` (once) and those on the validation seeds of the
/// training `seed` (once: both methods' trainings of a seed share their validation worlds).
fn add_levels(
    all: &mut Vec<Levels>,
    dir: &Path,
    sigma_e: f64,
    seed: u64,
    at: Evaluation,
) -> Result<(), ReproduceError> {
    if !all.iter().any(|l| l.sigma_e == sigma_e) {
        all.push(levels(dir, sigma_e, at)?);
    }
    let Some(l) = all.iter_mut().find(|l| l.sigma_e == sigma_e) else {
        return Ok(());
    };
    if !l.validation.iter().any(|(s, _)| *s == seed) {
        l.validation.push((seed, validation_levels(dir)?));
    }
    Ok(())
}

impl Convergence {
    /// The case of `algorithm` at `sigma_e`.
    pub fn case(&self, algorithm: &str, sigma_e: f64) -> Option<&Case> {
        self.cases
            .iter()
            .find(|c| c.algorithm == algorithm && c.sigma_e == sigma_e)
    }

    /// The classical levels at `sigma_e`.
    pub fn levels_at(&self, sigma_e: f64) -> Option<&Levels> {
        self.levels.iter().find(|l| l.sigma_e == sigma_e)
    }

    /// Whether every training of `case` is below random on the evaluation seeds, beyond two
    /// standard errors of the paired difference.
    pub fn beats_random(&self, case: &Case) -> bool {
        let Some(l) = self.levels_at(case.sigma_e) else {
            return false;
        };
        case.trainings.iter().all(|t| {
            let (d, se) = paired_difference(&t.per_seed, &l.random);
            d < -2.0 * se
        })
    }
}

/// The paper's gap of `case` against `reference`: `(A_ref − A) / A_ref`, percent, and its
/// standard error from the spread of the trainings' means (each training's mean carries its
/// evaluation seeds' noise); with one training a side, paired over the evaluation seeds.
pub fn gap(reference: &Case, case: &Case) -> (f64, f64) {
    let (base, _) = mean_se(&reference.per_seed);
    let (d, paired_se) = paired_difference(&reference.per_seed, &case.per_seed);
    let se =
        between_runs_se(&training_means(reference), &training_means(case)).unwrap_or(paired_se);
    (100.0 * d / base, 100.0 * se / base)
}

/// Each of a case's trainings' mean AoI over the evaluation seeds.
fn training_means(case: &Case) -> Vec<f64> {
    case.trainings
        .iter()
        .map(|t| mean_se(&t.per_seed).0)
        .collect()
}

/// How far a case's reward per slot rose on its validation seeds from the first scored point
/// to the last, in percent of the first (`(A_first − A_last) / A_first`: positive is learning),
/// the mean over its trainings and its standard error over them; `None` without two scored
/// points.
pub fn rise(case: &Case) -> Option<(f64, f64)> {
    let rises: Vec<f64> = (case.trainings.iter())
        .map(|t| match (t.validation.first(), t.validation.last()) {
            (Some(a), Some(b)) if t.validation.len() > 1 => {
                Some(100.0 * (a.mean_slot_aoi - b.mean_slot_aoi) / a.mean_slot_aoi)
            }
            _ => None,
        })
        .collect::<Option<_>>()?;
    (!rises.is_empty()).then(|| mean_se(&rises))
}

/// The spread of a case's trainings: the standard deviation of their mean AoI.
pub fn spread(case: &Case) -> f64 {
    let means = training_means(case);
    let (_, se) = mean_se(&means);
    se * (means.len() as f64).sqrt()
}

/// The table's rows as claims' outcomes (ids of [`crate::claims::list`]): each gap against
/// MADDPG at perfect CSI and the trend with the CSI error (MADDPG against P2P-VFRL is the
/// claims' own row, over the report's methods' training runs); a row whose trainings do not
/// beat random gets no verdict.
pub fn claim_outcomes(c: &Convergence) -> Vec<(&'static str, Outcome)> {
    let no_verdict = |why: String| Outcome {
        text: why,
        verdict: Verdict::Untestable,
        magnitude: None,
    };
    let Some(reference) = c.case("MADDPG", 0.0) else {
        return vec![];
    };
    let mut out = Vec::new();
    for (id, algorithm, sigma_e, paper) in [
        ("t_m10", "MADDPG", 0.1, -5.0),
        ("t_m20", "MADDPG", 0.2, -25.0),
        ("t_v10", "P2P-VFRL", 0.1, -35.0),
        ("t_v20", "P2P-VFRL", 0.2, -38.0),
    ] {
        let Some(case) = c.case(algorithm, sigma_e) else {
            continue;
        };
        let outcome = if !(c.beats_random(reference) && c.beats_random(case)) {
            no_verdict(format!(
                "no verdict: the trainings of {algorithm} at σ_e = {sigma_e} or of MADDPG at 0 do not all beat random"
            ))
        } else {
            let (d, se) = gap(reference, case);
            Outcome {
                text: format!("gap {}", pm(d, se, 2)),
                verdict: Verdict::of(d, se, true),
                magnitude: Some(magnitude_agrees(paper, d, se)),
            }
        };
        out.push((id, outcome));
    }
    // The trend: both methods' mean AoI at 20 % against theirs at 0.
    let both = |sigma_e: f64| -> Option<Vec<f64>> {
        let (a, b) = (c.case("MADDPG", sigma_e)?, c.case("P2P-VFRL", sigma_e)?);
        Some(
            a.per_seed
                .iter()
                .zip(&b.per_seed)
                .map(|(x, y)| (x + y) / 2.0)
                .collect(),
        )
    };
    if let (Some(zero), Some(twenty)) = (both(0.0), both(0.2)) {
        let all_beat = c.cases.iter().all(|k| c.beats_random(k));
        let outcome = if all_beat {
            let (base, _) = mean_se(&zero);
            let (d, se) = paired_difference(&twenty, &zero);
            let (d, se) = (100.0 * d / base, 100.0 * se / base);
            Outcome {
                text: pm(d, se, 2),
                verdict: Verdict::of(d, se, false),
                magnitude: None,
            }
        } else {
            no_verdict("no verdict: not every training beats random".into())
        };
        out.push(("t_trend", outcome));
    }
    out
}
