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

use std::path::{Path, PathBuf};

use ntnsim_engine::SeedPlan;

use ntnsim_agents::lockstep::Lockstep;
use ntnsim_experiment::compare::compare;
use ntnsim_experiment::run::RunError;
use ntnsim_experiment::scenario::{PolicySpec, Scenario};
use ntnsim_experiment::stats::{mean_se, paired_difference};
use ntnsim_experiment::train::EpisodeRow;
use ntnsim_experiment::train::read_rows;
use rayon::prelude::*;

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

/// One training, read and evaluated.
pub struct Training {
    /// Its training seed.
    pub seed: u64,
    /// Its episodes.
    pub rows: Vec<EpisodeRow>,
    /// Its last actors' mean slot AoI per evaluation seed.
    pub per_seed: Vec<f64>,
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

/// The classical levels at one CSI error, on the same evaluation seeds.
pub struct Levels {
    /// The CSI error.
    pub sigma_e: f64,
    /// MaxAge's, greedy's and random's mean slot AoI per seed.
    pub max_age: Vec<f64>,
    /// Greedy's.
    pub greedy: Vec<f64>,
    /// Random's.
    pub random: Vec<f64>,
    /// MaxAge's, greedy's and random's episode reward (the sum of the slots' shared rewards,
    /// as a training's `episodes.csv` writes it) per seed, in that order, at the trainings'
    /// horizon (a quick run's shorter one would not compare with their curves).
    pub rewards: [Vec<f64>; 3],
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
    let scenario = evaluation_scenario(dir, at.horizon_slots)?;
    let policy = PolicySpec::Checkpoint(dir.join("last").display().to_string());
    let c = compare(&scenario, &[policy], EVALUATION_SEEDS, at.seeds)?;
    Ok(Training {
        seed,
        rows,
        per_seed: c.rows[0].per_seed.clone(),
    })
}

fn levels(dir: &Path, sigma_e: f64, at: Evaluation) -> Result<Levels, ReproduceError> {
    let scenario = evaluation_scenario(dir, at.horizon_slots)?;
    let policies = [
        const { PolicySpec::built_in("max_age") },
        const { PolicySpec::built_in("greedy") },
        const { PolicySpec::built_in("random") },
    ];
    let c = compare(&scenario, &policies, EVALUATION_SEEDS, at.seeds)?;
    // The rewards beside the trainings' curves are over as many slots as their episodes.
    let training_horizon = evaluation_scenario(dir, None)?;
    let [a, b, r] = &policies;
    Ok(Levels {
        sigma_e,
        max_age: c.rows[0].per_seed.clone(),
        greedy: c.rows[1].per_seed.clone(),
        random: c.rows[2].per_seed.clone(),
        rewards: [
            rewards(&training_horizon, a, at.seeds)?,
            rewards(&training_horizon, b, at.seeds)?,
            rewards(&training_horizon, r, at.seeds)?,
        ],
    })
}

/// `policy`'s episode reward on each evaluation seed (`compare`'s seeds), in seed order.
fn rewards(
    scenario: &Scenario,
    policy: &PolicySpec,
    seeds: u64,
) -> Result<Vec<f64>, ReproduceError> {
    let plan = SeedPlan::new(scenario.seed);
    let seeds: Vec<u64> = (0..seeds)
        .map(|r| plan.replication(EVALUATION_SEEDS + r))
        .collect();
    let groups: Vec<Vec<f64>> = seeds
        .par_chunks(Lockstep::worlds_for(policy, &scenario.world))
        .map(|group| {
            let mut lockstep =
                Lockstep::new(policy, &scenario.world, group).map_err(RunError::from)?;
            (lockstep.play().into_iter())
                .map(|e| Ok(e.map_err(RunError::from)?.total_reward))
                .collect::<Result<Vec<f64>, ReproduceError>>()
        })
        .collect::<Result<_, ReproduceError>>()?;
    Ok(groups.into_iter().flatten().collect())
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
                if !out.levels.iter().any(|l| l.sigma_e == sigma_e) {
                    out.levels.push(levels(&dir, sigma_e, at)?);
                }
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
