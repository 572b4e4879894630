//! The reproduction over several machines (`ntnsim reproduce --shard i/n`, then `--merge`):
//! every sweep of the plan is numbered into one index space — the plan's first sweep holds
//! runs `0..p₀`, the next `p₀..p₀+p₁`, … — and shard `i` of `n` runs the runs whose global
//! index is `i mod n`, so the machines get equal shares of the whole however the sweeps' sizes
//! fall. In each sweep that is an ordinary shard of it (`--shard` of `ntnsim sweep`, rotated
//! by the sweep's offset), so a shard's work folder holds one shard folder per sweep, and
//! `merge` joins them sweep by sweep into the work folder a one-machine run would have left;
//! the report is then written from it exactly as after one machine's run.

use std::path::{Path, PathBuf};

use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::scenario::Scenario;
use ntnsim_experiment::sweep::{self, Shard, expand};

use crate::{Experiment, Options, ReproduceError, plan, run_plan};

/// Each sweep's share of the global shard `global`: sweep `e`, whose runs begin at global
/// index `offset_e`, holds its run `k` in `global` when `(offset_e + k) mod n = i`, i.e. its
/// own shard `(i − offset_e) mod n` of `n`.
pub fn sweep_shards(sizes: &[usize], global: Shard) -> Vec<Shard> {
    let n = global.count;
    let mut offset = 0usize;
    sizes
        .iter()
        .map(|&size| {
            let index = (global.index + n - offset % n) % n;
            offset += size;
            Shard { index, count: n }
        })
        .collect()
}

/// The number of runs of each sweep of the plan, in plan order.
fn sizes(plan: &[Experiment]) -> Vec<usize> {
    plan.iter().map(|e| expand(&e.scenario).len()).collect()
}

/// Runs shard `global` of the whole reproduction into `opts.out` (one shard folder per sweep,
/// resumed when run again); writes no report. Returns the runs done now and found done.
pub fn run_shard(
    opts: &Options,
    global: Shard,
    progress: &dyn Progress,
) -> Result<(usize, usize), ReproduceError> {
    ntnsim_experiment::output::check_path(&opts.out)?;
    let plan = plan(opts)?;
    let shards: Vec<Option<Shard>> = sweep_shards(&sizes(&plan), global)
        .into_iter()
        .map(Some)
        .collect();
    let (mut prepared, runs) = run_plan(&plan, &shards, opts, progress)?;
    for p in &mut prepared {
        sweep::finish(p)?;
    }
    Ok(runs)
}

/// Joins the shards' work folders (`folders`, one per shard, every shard of one `n`) into
/// `opts.out`, sweep by sweep, as `ntnsim merge` does; a sweep folder already in `opts.out`
/// is refused unless `opts.force`. Returns the runs merged.
pub fn merge_shards(opts: &Options, folders: &[PathBuf]) -> Result<usize, ReproduceError> {
    ntnsim_experiment::output::check_path(&opts.out)?;
    let plan = plan(opts)?;
    check_shards(opts, &plan, folders)?;
    let mut runs = 0;
    for e in &plan {
        let name = sweep_name(&e.folder);
        let parts: Vec<PathBuf> = folders.iter().map(|f| f.join(name)).collect();
        runs += sweep::merge(&parts, &e.folder, opts.force)?;
    }
    Ok(runs)
}

/// Refuses, before anything is written, shards that are not this plan's: every shard must
/// hold every sweep of the plan, each of the plan's own scenario. Where the shards were made
/// with the other `--quick`, it says so.
fn check_shards(
    opts: &Options,
    plan: &[Experiment],
    folders: &[PathBuf],
) -> Result<(), ReproduceError> {
    let other = plan_of(&Options {
        quick: !opts.quick,
        ..opts.clone()
    });
    let hint = |digest: Option<String>| {
        let theirs = digest.is_some_and(|d| other.iter().any(|e| e.scenario.digest() == d));
        match (theirs, opts.quick) {
            (true, false) => "the shards were made with --quick: merge with --quick too".to_owned(),
            (true, true) => "the shards were made without --quick: merge without it too".to_owned(),
            _ => "the shards were made with other options (--quick, --replications, --learned, \
                  --trainings) than this merge: give the shards' own"
                .to_owned(),
        }
    };
    for e in plan {
        let name = sweep_name(&e.folder);
        for folder in folders {
            let stamp = folder.join(name).join("sweep.ron");
            let digest = std::fs::read_to_string(&stamp).ok().and_then(|text| {
                Scenario::parse(&text, &stamp.display().to_string())
                    .ok()
                    .map(|s| s.digest())
            });
            if digest.as_deref() != Some(e.scenario.digest().as_str()) {
                let what = if digest.is_none() {
                    "holds no"
                } else {
                    "holds another"
                };
                return Err(ReproduceError::Input {
                    path: folder.clone(),
                    reason: format!(
                        "{what} sweep {} of this reproduction; {}; nothing was written",
                        name.to_string_lossy(),
                        hint(digest)
                    ),
                });
            }
        }
    }
    Ok(())
}

/// The plan of `opts`, or none if it cannot be made.
fn plan_of(opts: &Options) -> Vec<Experiment> {
    plan(opts).unwrap_or_default()
}

/// A sweep folder's own name (the plan puts every sweep at `OUT/NAME`).
fn sweep_name(folder: &Path) -> &std::ffi::OsStr {
    folder.file_name().unwrap_or(folder.as_os_str())
}
