//! # ntnsim-reproduce: the paper study
//!
//! `ntnsim reproduce`: the paper's section V — every figure, the convergence figure, the table
//! `tab:performancereward` and a claims table — run and written up as `REPORT.md` with its
//! figures. The figures' runs are paired sweeps (see [`figures()`]) in one work folder,
//! resumable and parallel as every sweep is (one progress bar over all of them); the report is
//! rebuilt from the run files, so it is the same bytes at any thread count and after any
//! interruption, but for its first lines (the commit, the command and the wall time).

#![warn(missing_docs)]

pub mod by_method;
pub mod calibrate;
pub mod charts;
pub mod claims;
pub mod convergence;
pub mod figures;
pub mod horizon;
pub mod markdown;
pub mod paper_numbers;
pub mod per_seed;
pub mod results;
pub mod spread;
pub mod trajectory;
pub mod why;

use std::path::PathBuf;

use ntnsim_experiment::blame::Blame;
use ntnsim_experiment::output::{FolderKind, OutputError, StagedFolder};
use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::run::RunError;
use ntnsim_experiment::scenario::{PolicySpec, Scenario, ScenarioError};
use ntnsim_experiment::sweep::{self, Prepared, SweepError};
use ntnsim_experiment::threads::ThreadPoolError;

use figures::{Scale, Setup, USER_COUNTS, figures, sweep_scenario};
use results::Results;

/// Why a reproduction could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// A generated scenario or a training's scenario is unusable.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A sweep failed or its folder is another's.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// Writing failed, or the report folder is not ours to replace.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Evaluating a training's policy failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A policy or trainings folder asked for cannot be used.
    #[error("{path}: {reason}")]
    Input {
        /// The folder.
        path: PathBuf,
        /// Why it cannot be used.
        reason: String,
    },
    /// A thread pool could not be built.
    #[error(transparent)]
    Threads(#[from] ThreadPoolError),
}

impl Blame for ReproduceError {
    fn is_bad_input(&self) -> bool {
        match self {
            ReproduceError::Scenario(e) => e.is_bad_input(),
            ReproduceError::Sweep(e) => e.is_bad_input(),
            ReproduceError::Output(e) => e.is_bad_input(),
            ReproduceError::Run(e) => e.is_bad_input(),
            ReproduceError::Threads(e) => e.is_bad_input(),
            ReproduceError::Input { .. } => true,
        }
    }
}

/// What to reproduce, where.
#[derive(Debug, Clone)]
pub struct Options {
    /// The work folder: one sweep folder per figure and setup (resumed when run again).
    pub out: PathBuf,
    /// Where `REPORT.md` and its figures go (default `OUT/report`).
    pub report: Option<PathBuf>,
    /// A few seconds of small replications (2 seeds, 30 slots, two x values, 10 and 40
    /// users), for tests.
    pub quick: bool,
    /// Worker threads (default all cores); the results do not depend on it.
    pub threads: Option<usize>,
    /// The paper's methods, the full-action learners (on every figure of every setup): a folder
    /// holding `maddpg-sK-last/` and `vfrl-sK-last/` ([`METHODS`], [`METHOD_SEEDS`]), each a
    /// policy `ntnsim export` wrote (shared networks: they run at every user count).
    pub learned: PathBuf,
    /// Whether `learned` was asked for (then it must be usable) or is the default (then its
    /// absence is said, on standard error and in the report).
    pub learned_given: bool,
    /// The trainings of the convergence figure and table.
    pub trainings: PathBuf,
    /// Whether `trainings` was asked for (then it must hold some), or is the default.
    pub trainings_given: bool,
    /// Replications per point (the full run's default 50).
    pub replications: u32,
    /// Replace sweep folders holding another sweep.
    pub force: bool,
    /// What the report's header says: the command, the commit.
    pub provenance: Provenance,
}

/// The report's first lines: how it was made.
#[derive(Debug, Clone, Default)]
pub struct Provenance {
    /// The command line.
    pub command: String,
    /// The commit of the code (and whether the tree had changes).
    pub commit: String,
}

/// One sweep of the plan.
pub struct Experiment {
    /// Which figure (index into [`figures()`]).
    pub figure: usize,
    /// Which setup.
    pub setup: Setup,
    /// The sweep scenario.
    pub scenario: Scenario,
    /// Its folder.
    pub folder: PathBuf,
}

/// What a reproduction did.
pub struct Outcome {
    /// Runs done now, and found done.
    pub runs: (usize, usize),
    /// The report's folder.
    pub report: PathBuf,
    /// What the report lacks, and why (a default policy or trainings folder not there).
    pub warnings: Vec<String>,
}

/// Refuses a policy or trainings folder asked for that cannot be used; says what the report
/// lacks where a default one is not there.
fn check_inputs(opts: &Options) -> Result<Vec<String>, ReproduceError> {
    let mut warnings = Vec::new();
    for name in METHODS.map(|m| method_folder(m.0, 1)) {
        let dir = opts.learned.join(&name);
        if let Err(e) = ntnsim_agents::learned::checkpoint::load(&dir) {
            if opts.learned_given {
                return Err(ReproduceError::Input {
                    path: dir,
                    reason: format!("not a policy the figures can play: {e}"),
                });
            }
            warnings.push(format!(
                "{}: no learned policy there (run from the repository, or give --learned): the figures have no {} lines",
                dir.display(),
                name.split('-').next().unwrap_or(&name)
            ));
        }
    }
    let names = convergence::training_names();
    let found = names
        .iter()
        .any(|n| opts.trainings.join(n).join("episodes.csv").is_file());
    if !found {
        if opts.trainings_given {
            return Err(ReproduceError::Input {
                path: opts.trainings.clone(),
                reason: format!(
                    "holds none of the trainings the convergence figure reads ({} … {})",
                    names[0],
                    names[names.len() - 1]
                ),
            });
        }
        warnings.push(format!(
            "{}: no trainings there (run from the repository, or give --trainings): the report has no convergence figure",
            opts.trainings.display()
        ));
    }
    Ok(warnings)
}

pub(crate) fn scale(opts: &Options) -> Scale {
    if opts.quick {
        Scale {
            replications: 2,
            horizon_slots: Some(30),
            reduced: true,
        }
    } else {
        Scale {
            replications: opts.replications,
            horizon_slots: None,
            reduced: false,
        }
    }
}

/// The paper's methods: (the prefix of their folders under `--learned`, the report's label).
/// Training seed `K`'s last actor is `PREFIX-sK-last` (what `docs/full-action.md`'s trainings
/// export); seed 1's plays the figures, every seed found the methods' rows of the claims.
pub const METHODS: [(&str, &str); 2] = [("maddpg", "maddpg"), ("vfrl", "p2p-vfrl")];

/// The training seeds of the paper's methods the grouped rows look for.
pub const METHOD_SEEDS: [u32; 3] = [1, 2, 3];

/// The folder of training seed `seed` of the method whose folders start with `prefix`.
pub fn method_folder(prefix: &str, seed: u32) -> String {
    format!("{prefix}-s{seed}-last")
}

/// The paper's methods found under `--learned`, as policies.
pub fn methods(opts: &Options) -> claims::methods::Methods {
    let at = |prefix: &str, seed: u32| {
        let dir = opts.learned.join(method_folder(prefix, seed));
        dir.join("checkpoint.json")
            .is_file()
            .then(|| PolicySpec::Checkpoint(dir.display().to_string()))
    };
    let runs = |prefix: &str| -> Vec<PolicySpec> {
        METHOD_SEEDS.iter().filter_map(|&k| at(prefix, k)).collect()
    };
    claims::methods::Methods {
        maddpg: at(METHODS[0].0, 1),
        vfrl: at(METHODS[1].0, 1),
        maddpg_runs: runs(METHODS[0].0),
        vfrl_runs: runs(METHODS[1].0),
    }
}

/// The plan: for every figure and setup, the sweep of the classical policies and the ES
/// policy (`generalist`) over every user count, and the sweep of the policies that allocate:
/// the optimiser and the paper's methods (the full-action learners, over it) in every setup,
/// with their Baseline 1 where the figure draws it.
pub fn plan(opts: &Options) -> Result<Vec<Experiment>, ReproduceError> {
    let scale = scale(opts);
    let users: Vec<u32> = if opts.quick {
        vec![USER_COUNTS[0], USER_COUNTS[3]]
    } else {
        USER_COUNTS.to_vec()
    };
    let m = methods(opts);
    let learned: Vec<PolicySpec> = [m.maddpg, m.vfrl].into_iter().flatten().collect();
    let optimiser = const { PolicySpec::built_in("optimiser") };
    let mut plan = Vec::new();
    for (k, figure) in figures().iter().enumerate() {
        for setup in figures::SETUPS {
            let classical = vec![
                const { PolicySpec::built_in("max_age") },
                const { PolicySpec::built_in("greedy") },
                PolicySpec::LearnedIndex("generalist".into()),
            ];
            let name = format!("reproduce_{}_{}", figure.id, setup.name());
            let s = sweep_scenario(figure, setup, &users, &classical, scale, &name)?;
            plan.push(Experiment {
                figure: k,
                setup,
                scenario: s,
                folder: opts.out.join(&name),
            });
            // The policies that allocate: the optimiser and the paper's methods over it. Slow:
            // first in the plan, so no core waits on them at the end.
            let mut policies = vec![optimiser.clone()];
            policies.extend(learned.iter().cloned());
            if figure.baseline1 {
                let twins: Vec<PolicySpec> = policies
                    .iter()
                    .map(|l| PolicySpec::FullPowerOf(Box::new(l.clone())))
                    .collect();
                policies.extend(twins);
            }
            let name = format!("{name}_allocating");
            let s = sweep_scenario(figure, setup, &users, &policies, scale, &name)?;
            plan.insert(
                0,
                Experiment {
                    figure: k,
                    setup,
                    scenario: s,
                    folder: opts.out.join(&name),
                },
            );
        }
    }
    Ok(plan)
}

/// Refuses a report folder that is not free and not a report ntnsim wrote (with nothing else
/// in it): a run's folder, a training's, one of the study's own sweeps, anything of the user's.
/// A report is made again on every run, so an earlier one is replaced without `--force`.
fn check_report_folder(report: &std::path::Path) -> Result<(), ReproduceError> {
    if let Some(manifest) = ntnsim_experiment::output::check_replaceable(report)?
        && manifest.kind != FolderKind::Report
    {
        return Err(OutputError::Refused {
            path: report.to_owned(),
            reason: format!(
                "holds a {} ntnsim wrote, not a report; give --report a folder of its own",
                manifest.kind.name()
            ),
        }
        .into());
    }
    Ok(())
}

/// Claims every sweep folder of `plan` (sweep `e` only its `shards[e]`, if given), runs what
/// is not done yet on all threads, one step of `progress` a run; returns the prepared sweeps
/// and the runs done now and found done.
pub(crate) fn run_plan<'a>(
    plan: &'a [Experiment],
    shards: &[Option<sweep::Shard>],
    opts: &Options,
    progress: &dyn Progress,
) -> Result<(Vec<Prepared<'a>>, (usize, usize)), ReproduceError> {
    let prepared: Vec<Prepared> = plan
        .iter()
        .zip(shards)
        .map(|(e, &s)| sweep::prepare(&e.scenario, &e.folder, s, opts.force))
        .collect::<Result<_, _>>()?;
    let total: usize = prepared.iter().map(Prepared::points).sum();
    let todo: usize = prepared.iter().map(Prepared::todo).sum();
    progress.start(total as u64, (total - todo) as u64);
    let ran = sweep::execute(&prepared, opts.threads, progress);
    progress.finish();
    ran?;
    Ok((prepared, (todo, total - todo)))
}

/// What the claims found: every claim and lever in every setup, and section V's sweeps by the
/// paper's method where it is given.
struct Found {
    claims: Vec<claims::Claim>,
    played: claims::play::Played,
    by_method: Option<by_method::ByMethod>,
}

/// Plays every claim and lever in every setup on the report's seeds (the table's rows, which
/// the convergence trainings measure in the reproduction setup only, take their outcomes),
/// then section V's sweeps by MADDPG where it is given.
fn check_claims(
    opts: &Options,
    convergence: &convergence::Convergence,
    progress: &dyn Progress,
) -> Result<Found, ReproduceError> {
    let methods = methods(opts);
    let mut claims = claims::methods::report_claims(&methods);
    claims.extend(why::levers());
    let sc = scale(opts);
    let bases = figures::SETUPS
        .iter()
        .map(|s| s.scenario())
        .collect::<Result<Vec<_>, _>>()?;
    let plan = claims::play::Plan {
        replications: sc.replications,
        master: figures::REPORT_MASTER,
        horizon_slots: sc.horizon_slots,
        claims_policy: PolicySpec::built_in(claims::CLAIMS_POLICY),
    };
    let work = || claims::play::outcomes(&bases, &claims, &plan, progress);
    let mut played = ntnsim_experiment::threads::install(opts.threads, work)??;
    for (id, outcome) in convergence::claim_outcomes(convergence) {
        if let Some(k) = claims.iter().position(|c| c.id == id) {
            played.outcomes[0][k] = outcome;
        }
    }
    let by_method = match methods.maddpg {
        Some(maddpg) => {
            let work = || by_method::play(&maddpg, &plan, progress);
            Some(ntnsim_experiment::threads::install(opts.threads, work)??)
        }
        None => None,
    };
    Ok(Found {
        claims,
        played,
        by_method,
    })
}

/// Runs the plan (what is not done yet), one step of `progress` a run, and writes the report.
pub fn reproduce(opts: &Options, progress: &dyn Progress) -> Result<Outcome, ReproduceError> {
    let wall = std::time::Instant::now();
    let report_dir = opts
        .report
        .clone()
        .unwrap_or_else(|| opts.out.join("report"));
    // A report folder that is not a report ntnsim wrote is refused before anything runs.
    check_report_folder(&report_dir)?;
    ntnsim_experiment::output::check_path(&opts.out)?;
    let warnings = check_inputs(opts)?;
    let plan = plan(opts)?;
    let (mut prepared, (todo, found)) = run_plan(&plan, &vec![None; plan.len()], opts, progress)?;
    let total = todo + found;
    let all = figures();
    let mut results = Results::default();
    for (e, p) in plan.iter().zip(&mut prepared) {
        let records = sweep::finish(p)?;
        results.add(all[e.figure].id, e.setup, &e.scenario, &records)?;
    }
    let at = convergence::Evaluation {
        seeds: if opts.quick { 2 } else { 100 },
        horizon_slots: scale(opts).horizon_slots,
    };
    let work = || convergence::read(&opts.trainings, at);
    let convergence = ntnsim_experiment::threads::install(opts.threads, work)??;
    let Found {
        claims,
        played,
        by_method,
    } = check_claims(opts, &convergence, progress)?;
    let until_done = horizon::check_until_done(opts, &claims, progress)?;
    let mut staged = StagedFolder::new(&report_dir, true, FolderKind::Report)?;
    let page = markdown::Page {
        opts,
        figures: &all,
        results: &results,
        convergence: &convergence,
        claims: &claims,
        outcomes: &played.outcomes,
        played: &played,
        by_method: by_method.as_ref(),
        until_done: &until_done,
        wall_s: wall.elapsed().as_secs_f64(),
        runs: (todo, total - todo),
    };
    markdown::write(&page, &mut staged)?;
    let report = staged.commit()?;
    Ok(Outcome {
        runs: (todo, total - todo),
        report,
        warnings,
    })
}

/// `ntnsim reproduce --calibrate`: scores every candidate setup (see [`calibrate`]) and
/// writes `CALIBRATION.md`, `scores.csv` and `setup.ron` into the report folder (default
/// `OUT/calibration`); returns that folder.
pub fn calibrate_setups(
    opts: &Options,
    progress: &dyn Progress,
) -> Result<PathBuf, ReproduceError> {
    let dir = opts
        .report
        .clone()
        .unwrap_or_else(|| opts.out.join("calibration"));
    check_report_folder(&dir)?;
    let scale = calibrate::CalibrationScale {
        replications: if opts.quick { 2 } else { opts.replications },
        horizon_slots: opts.quick.then_some(30),
        quick: opts.quick,
    };
    let work = || calibrate::calibrate(scale, progress);
    let c = ntnsim_experiment::threads::install(opts.threads, work)??;
    let mut staged = StagedFolder::new(&dir, true, FolderKind::Report)?;
    let mut page = calibrate::table::markdown(&c);
    page.push_str(&format!(
        "\nMade at commit `{}` by `{}`.\n",
        opts.provenance.commit, opts.provenance.command
    ));
    staged.write("CALIBRATION.md", page.as_bytes())?;
    staged.write("scores.csv", calibrate::table::csv(&c).as_bytes())?;
    staged.write("setup.ron", calibrate::table::setup_ron(&c).as_bytes())?;
    Ok(staged.commit()?)
}
