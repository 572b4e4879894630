//! `ntnsim train-generalist`: one learned index trained over a suite's regimes.

use ntnsim_experiment::threads::MAX_THREADS;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use ntnsim_experiment::suite::Suite;
use ntnsim_experiment::suite::training::{CurveRow, train_generalist};
use ntnsim_experiment::suite::workers::Exchange;

use super::{Failure, blamed, failed, say};

#[derive(Args, Debug)]
pub(crate) struct TrainGeneralistArgs {
    /// The suite file (RON): its `train: true` regimes, `generalist:` and `training:`.
    suite: PathBuf,
    /// The training folder (index.json, the policy; state.json; curve.csv; suite.ron).
    #[arg(long, required_unless_present = "worker", conflicts_with = "worker")]
    out: Option<PathBuf>,
    /// Coordinate: publish each generation in this shared folder and let workers play its
    /// candidates (the same bytes as playing them here).
    #[arg(long, value_name = "DIR", conflicts_with = "worker")]
    workers: Option<PathBuf>,
    /// Work: play candidates of the coordinator's generations published in this shared
    /// folder, those k with k mod --of = --index, until it finishes.
    #[arg(long, value_name = "DIR", requires_all = ["index", "of"])]
    worker: Option<PathBuf>,
    /// This worker's index, 0 to --of − 1 ($SLURM_ARRAY_TASK_ID).
    #[arg(long, requires = "worker")]
    index: Option<usize>,
    /// How many workers share the candidates ($SLURM_ARRAY_TASK_COUNT).
    #[arg(long, requires = "worker", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    of: Option<u64>,
    /// How long either side of the exchange waits for the other before it fails, seconds.
    #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u64).range(1..=604_800))]
    exchange_timeout_s: u64,
    /// Go on training the folder's search up to the suite's generations.
    #[arg(long)]
    resume: bool,
    /// Replace a folder ntnsim wrote.
    #[arg(long, conflicts_with = "resume")]
    force: bool,
    /// Override the suite's `training.generations`.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    generations: Option<u64>,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_THREADS as u64))]
    threads: Option<u64>,
}

pub(crate) fn execute(a: TrainGeneralistArgs, quiet: bool) -> Result<(), Failure> {
    let mut suite =
        Suite::load(&a.suite, ntnsim_experiment::memory::limit_bytes()).map_err(blamed)?;
    if let Some(g) = a.generations {
        suite.file.training.generations = g;
    }
    let timeout = std::time::Duration::from_secs(a.exchange_timeout_s);
    if let (Some(dir), Some(index), Some(of)) = (&a.worker, a.index, a.of) {
        let of = of as usize;
        if index >= of {
            return Err(super::bad(format!(
                "--index {index}: must be below --of {of}"
            )));
        }
        let exchange = Exchange::new(dir, timeout).map_err(blamed)?;
        let work = || exchange.work(&suite, index, of);
        let played = ntnsim_experiment::threads::install(a.threads.map(|n| n as usize), work)
            .map_err(blamed)?
            .map_err(blamed)?;
        say(
            quiet,
            format!("worker {index} of {of}: {played} candidates played\n"),
        );
        return Ok(());
    }
    let out = a
        .out
        .clone()
        .ok_or_else(|| super::bad("--out is required".into()))?;
    let exchange = match &a.workers {
        Some(dir) => Some(Exchange::new(dir, timeout).map_err(blamed)?),
        None => None,
    };
    let start = Instant::now();
    let mut on_generation = |row: &CurveRow| {
        if let (false, Some(mean), Some(worst)) = (quiet, row.validation_mean, row.validation_worst)
        {
            eprintln!(
                "generation {:>6}  training ln AoI {:.4}  validation vs best classical: mean {:+.2} %, worst regime {:+.2} %  ({:.0} s)",
                row.generation,
                row.mean_log_aoi,
                100.0 * mean.exp_m1(),
                100.0 * worst.exp_m1(),
                start.elapsed().as_secs_f64()
            );
        }
    };
    let work = || {
        train_generalist(
            &suite,
            &out,
            a.resume,
            a.force,
            exchange.as_ref(),
            &mut on_generation,
        )
    };
    let state = ntnsim_experiment::threads::install(a.threads.map(|n| n as usize), work)
        .map_err(blamed)?
        .map_err(blamed)?;
    let best = state
        .best
        .as_ref()
        .ok_or_else(|| failed(anyhow::anyhow!("no validation ran")))?;
    say(
        quiet,
        format!(
            "{} generations in {:.0} s; kept generation {} (selection score {:+.4}); the policy: {}\n",
            state.search.generation,
            start.elapsed().as_secs_f64(),
            best.generation,
            best.score,
            out.display()
        ),
    );
    Ok(())
}
