//! `ntnsim reproduce`: the paper's section V run and written up as REPORT.md, with the
//! command and the commit it was made by.

use ntnsim_experiment::threads::MAX_THREADS;
use std::path::PathBuf;

use clap::Args;
use ntnsim_experiment::sweep::Shard;
use ntnsim_reproduce::spread::{merge_shards, run_shard};
use ntnsim_reproduce::{Options, Provenance, calibrate_setups, reproduce};

use super::{Failure, bad, blamed, say};
use crate::progress::Bar;

#[derive(Args, Debug)]
pub(crate) struct ReproduceArgs {
    /// The work folder: one sweep folder per figure and setup, resumed when run again.
    #[arg(long, default_value = "results/reproduction")]
    out: PathBuf,
    /// Where REPORT.md and its figures go (default: OUT/report). A folder ntnsim did not
    /// write is never replaced.
    #[arg(long)]
    report: Option<PathBuf>,
    /// A few seconds of tiny runs (2 seeds, 30 slots, two x values, 10 and 40 users): the
    /// whole path, for tests.
    #[arg(long)]
    quick: bool,
    /// Paired seeds per point of the full run.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    replications: u32,
    /// The paper's methods (the full-action learners): a folder holding maddpg-sK-last/ and
    /// vfrl-sK-last/ for training seeds K = 1, 2, 3, each a policy `ntnsim export` wrote; seed
    /// 1 plays the figures, every seed found the grouped rows [default: policies/full-action;
    /// given, seed 1 of both must be usable].
    #[arg(long)]
    learned: Option<PathBuf>,
    /// The trainings of the convergence figure (folders maddpg-csi0-seed1 … vfrl-csi20-seed21) [default:
    /// policies/convergence; given, it must hold some].
    #[arg(long)]
    trainings: Option<PathBuf>,
    /// Worker threads (default: all cores); the report does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_THREADS as u64))]
    threads: Option<u64>,
    /// Replace sweep folders that hold another sweep (ntnsim's own only).
    #[arg(long)]
    force: bool,
    /// Calibrate instead: score every candidate reading of what the paper leaves open (the
    /// area, whether a UAV computes its buffer, B_n = B/N or fixed) on every claim, choose
    /// the setup that reproduces the most, and write CALIBRATION.md, scores.csv and setup.ron
    /// into --report (default OUT/calibration).
    #[arg(long, conflicts_with_all = ["merge", "shard"])]
    calibrate: bool,
    /// Run only shard i of n of the whole study (its runs numbered across every figure's
    /// sweeps, shard i taking those ≡ i mod n) into OUT, without a report: one machine of n,
    /// e.g. a Slurm array task. Then --merge joins the shards' OUT folders.
    #[arg(long, conflicts_with_all = ["merge", "report"])]
    shard: Option<String>,
    /// Join the work folders of every shard (`--shard i/n` for i in 0..n) into OUT, then
    /// write the report as a one-machine run would (nothing is run again).
    #[arg(long, num_args = 1.., value_name = "SHARD_OUT")]
    merge: Vec<PathBuf>,
}

pub(crate) fn execute(a: ReproduceArgs, quiet: bool) -> Result<(), Failure> {
    let opts = Options {
        out: a.out.clone(),
        report: a.report.clone(),
        quick: a.quick,
        threads: a.threads.map(|n| n as usize),
        learned_given: a.learned.is_some(),
        learned: a.learned.unwrap_or_else(|| "policies/full-action".into()),
        trainings_given: a.trainings.is_some(),
        trainings: a.trainings.unwrap_or_else(|| "policies/convergence".into()),
        replications: a.replications,
        force: a.force,
        provenance: Provenance {
            command: std::env::args().collect::<Vec<_>>().join(" "),
            commit: commit(),
        },
    };
    if a.calibrate {
        let dir = calibrate_setups(&opts, &Bar::runs(quiet)).map_err(blamed)?;
        say(
            quiet,
            format!("calibration: {}\n", dir.join("CALIBRATION.md").display()),
        );
        return Ok(());
    }
    if let Some(text) = &a.shard {
        let shard: Shard = text.parse().map_err(bad)?;
        let (done, found) = run_shard(&opts, shard, &Bar::runs(quiet)).map_err(blamed)?;
        say(
            quiet,
            format!(
                "shard {}/{}: {done} runs done now, {found} found done, in {}\n\
                 once every shard is done: ntnsim reproduce --merge SHARD_OUT… --out OUT\n",
                shard.index,
                shard.count,
                opts.out.display()
            ),
        );
        return Ok(());
    }
    if !a.merge.is_empty() {
        let runs = merge_shards(&opts, &a.merge).map_err(blamed)?;
        say(
            quiet,
            format!("merged {runs} runs from {} shards\n", a.merge.len()),
        );
    }
    let outcome = reproduce(&opts, &Bar::runs(quiet)).map_err(blamed)?;
    for warning in &outcome.warnings {
        eprintln!("warning: {warning}");
    }
    say(
        quiet,
        format!(
            "{} runs done now, {} found done\nreport: {}\n",
            outcome.runs.0,
            outcome.runs.1,
            outcome.report.join("REPORT.md").display()
        ),
    );
    Ok(())
}

/// The commit of the working folder's repository (`git`), with a mark if its tracked files
/// changed since; "unknown" outside one.
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(head) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
            Some(changes) if !changes.is_empty() => format!("{head} (with uncommitted changes)"),
            _ => head,
        },
        None => "unknown".to_owned(),
    }
}
