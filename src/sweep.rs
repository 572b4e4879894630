//! Parameter sweeps: the Cartesian product of a scenario's axes, replicated, run in
//! parallel, resumable, and splittable into shards that `merge` joins.
//!
//! Run `i`'s seed is `derive_seed(master, i)` and its results go to `runs/run-<i>.json`
//! (atomically), so the results are the same bytes whatever the thread count, the shard or
//! the number of interruptions. `sweep.csv` is always rebuilt from the run files, in index
//! order.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use ntnsim_engine::derive_seed;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::output::{OutputError, io_at, write_atomic};
use crate::run::run;
use crate::scenario::{Scenario, ScenarioError, SeedScheme};

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Its index in the sweep (axes outermost first, replications innermost).
    pub index: usize,
    /// Its replication number.
    pub replication: u32,
    /// Its seed.
    pub seed: u64,
    /// The value of each axis.
    pub values: Vec<serde_json::Value>,
}

/// What a run of a sweep leaves in `runs/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// The point.
    pub point: SweepPoint,
    /// The digest of the sweep's base scenario, so that runs of another sweep are never mixed in.
    pub sweep_digest: String,
    /// The run's summary, as JSON.
    pub summary: serde_json::Value,
}

pub use crate::merge::merge;
pub use crate::shard::Shard;

/// Errors of a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario is unusable (bad input).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The folder holds another sweep, or shards do not fit together (bad input).
    #[error("{0}")]
    Mismatch(String),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A run failed.
    #[error("run {index}: {message}")]
    Run {
        /// Which run.
        index: usize,
        /// What went wrong.
        message: String,
    },
}

/// Every run of `scenario`'s sweep, in index order.
pub fn expand(scenario: &Scenario) -> Vec<SweepPoint> {
    let Some(sweep) = &scenario.sweep else {
        return vec![SweepPoint {
            index: 0,
            replication: 0,
            seed: derive_seed(scenario.seed, 0),
            values: vec![],
        }];
    };
    let mut combos: Vec<Vec<serde_json::Value>> = vec![vec![]];
    for axis in &sweep.axes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                axis.values.iter().map(move |v| {
                    c.iter()
                        .cloned()
                        .chain(std::iter::once(v.clone()))
                        .collect()
                })
            })
            .collect();
    }
    let mut points = Vec::new();
    for values in combos {
        for replication in 0..sweep.replications.max(1) {
            let index = points.len();
            let stream = match sweep.seeds {
                SeedScheme::PerRun => index as u64,
                SeedScheme::PerReplication => u64::from(replication),
            };
            points.push(SweepPoint {
                index,
                replication,
                seed: derive_seed(scenario.seed, stream),
                values: values.clone(),
            });
        }
    }
    points
}

/// The scenario of one point: the base with each axis set to the point's value.
pub fn point_scenario(base: &Scenario, point: &SweepPoint) -> Result<Scenario, ScenarioError> {
    let mut s = base.clone();
    if let Some(sweep) = &base.sweep {
        for (axis, v) in sweep.axes.iter().zip(&point.values) {
            s = s.with_override(&axis.path, v.clone())?;
        }
    }
    s.sweep = None;
    Ok(s)
}

pub(crate) fn run_file(folder: &Path, index: usize) -> PathBuf {
    folder.join("runs").join(format!("run-{index:07}.json"))
}

/// A sweep folder claimed and ready to run: its base scenario and the points still to do.
pub struct Prepared<'a> {
    base: &'a Scenario,
    folder: PathBuf,
    digest: String,
    shard: Option<Shard>,
    todo: Vec<SweepPoint>,
    points: usize,
}

impl Prepared<'_> {
    /// Runs of this sweep (or shard) in all.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Runs still to do.
    pub fn todo(&self) -> usize {
        self.todo.len()
    }
}

/// Claims `folder` for `base`'s sweep (or one shard of it) and finds the runs not yet done:
/// a folder holding another sweep is refused, or replaced with `force`.
pub fn prepare<'a>(
    base: &'a Scenario,
    folder: &Path,
    shard: Option<Shard>,
    force: bool,
) -> Result<Prepared<'a>, SweepError> {
    let digest = base.digest();
    let stamp = folder.join("sweep.ron");
    claim_folder(folder, &stamp, &digest, force)?;
    let runs = folder.join("runs");
    std::fs::create_dir_all(&runs).map_err(io_at(&runs))?;
    crate::output::mark(folder)?;
    write_atomic(&stamp, base.to_ron().as_bytes())?;
    // Records already there must be this sweep's, each under its own name, before any is
    // counted as done.
    read_records(folder, base)?;
    let points: Vec<SweepPoint> = expand(base)
        .into_iter()
        .filter(|p| shard.is_none_or(|s| p.index % s.count == s.index))
        .collect();
    let total = points.len();
    let todo = points
        .into_iter()
        .filter(|p| !run_file(folder, p.index).exists())
        .collect();
    Ok(Prepared {
        base,
        folder: folder.to_owned(),
        digest,
        shard,
        todo,
        points: total,
    })
}

/// Runs every point still to do of every sweep in `sweeps`, in parallel on one pool of
/// `threads` (all cores if none), advancing `bar` by one per run.
pub fn execute(
    sweeps: &[Prepared],
    threads: Option<usize>,
    bar: &ProgressBar,
) -> Result<(), SweepError> {
    let jobs: Vec<(&Prepared, &SweepPoint)> = sweeps
        .iter()
        .flat_map(|s| s.todo.iter().map(move |p| (s, p)))
        .collect();
    let work = || {
        jobs.par_iter()
            .try_for_each(|(s, p)| -> Result<(), SweepError> {
                run_point(s.base, &s.folder, p, &s.digest)?;
                bar.inc(1);
                Ok(())
            })
    };
    // No more threads than runs to do: a thousand threads for four runs only cost memory.
    let threads = threads.map(|n| n.min(jobs.len().max(1)));
    crate::threads::install(threads, work).map_err(SweepError::Mismatch)?
}

/// A progress bar over `total` runs, `done` of them already done (hidden if `quiet`).
pub fn progress_bar(total: usize, done: usize, quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  eta {eta}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(done as u64);
    bar
}

/// Runs the sweep (or one shard of it) into `folder`, skipping runs already there.
/// Returns the number of runs done now and the number found done.
pub fn run_sweep(
    base: &Scenario,
    folder: &Path,
    shard: Option<Shard>,
    threads: Option<usize>,
    quiet: bool,
    force: bool,
) -> Result<(usize, usize), SweepError> {
    let prepared = prepare(base, folder, shard, force)?;
    let (total, todo) = (prepared.points(), prepared.todo());
    let bar = progress_bar(total, total - todo, quiet);
    let sweeps = [prepared];
    execute(&sweeps, threads, &bar)?;
    bar.finish_and_clear();
    finish(&sweeps[0])?;
    Ok((todo, total - todo))
}

/// Checks that `folder`, if it exists, holds this sweep (its `sweep.ron` has `digest`); with
/// `force` a folder holding anything else is removed.
fn claim_folder(folder: &Path, stamp: &Path, digest: &str, force: bool) -> Result<(), SweepError> {
    if folder.exists() {
        match std::fs::read_to_string(stamp) {
            Ok(text)
                if Scenario::parse(&text, "sweep.ron")
                    .map(|s| s.digest())
                    .ok()
                    .as_deref()
                    == Some(digest) => {}
            _ if force => {
                crate::output::check_replaceable(folder)?;
                std::fs::remove_dir_all(folder).map_err(io_at(folder))?
            }
            Ok(_) => {
                return Err(SweepError::Mismatch(format!(
                    "{}: holds a different sweep; pass --force to replace it, or --out another folder",
                    folder.display()
                )));
            }
            Err(_) => {
                return Err(SweepError::Mismatch(format!(
                    "{}: exists and is not a sweep folder; pass --force to replace it",
                    folder.display()
                )));
            }
        }
    }
    Ok(())
}

/// Runs one point of the sweep and writes its record.
fn run_point(
    base: &Scenario,
    folder: &Path,
    p: &SweepPoint,
    digest: &str,
) -> Result<(), SweepError> {
    let failed = |e: &dyn std::fmt::Display| SweepError::Run {
        index: p.index,
        message: e.to_string(),
    };
    let scenario = point_scenario(base, p)?;
    let out = run(&scenario, p.seed).map_err(|e| failed(&e))?;
    let record = SweepRecord {
        point: p.clone(),
        sweep_digest: digest.to_owned(),
        summary: serde_json::to_value(&out.summary).map_err(|e| failed(&e))?,
    };
    let bytes = serde_json::to_vec_pretty(&record).map_err(|e| failed(&e))?;
    write_atomic(&run_file(folder, p.index), &bytes)?;
    Ok(())
}

/// Every run record of `folder`, each checked to be the run of `base`'s sweep its file name
/// says (its index, the sweep's digest and the point's seed): a record copied from another
/// sweep or over another run's file is an error naming the file.
pub(crate) fn read_records(folder: &Path, base: &Scenario) -> Result<Vec<SweepRecord>, SweepError> {
    let runs = folder.join("runs");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&runs)
        .map_err(io_at(&runs))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    names.sort();
    let digest = base.digest();
    let points = expand(base);
    names
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).map_err(io_at(p))?;
            let r: SweepRecord = serde_json::from_str(&text).map_err(|e| {
                SweepError::Mismatch(format!("{}: not a run record: {e}", p.display()))
            })?;
            let foreign = |why: String| SweepError::Mismatch(format!("{}: {why}", p.display()));
            if r.sweep_digest != digest {
                return Err(foreign(format!(
                    "a run of another sweep (digest {}, this sweep's is {digest})",
                    r.sweep_digest
                )));
            }
            if run_file(folder, r.point.index).file_name() != p.file_name() {
                return Err(foreign(format!(
                    "holds run {}, not the run its name says",
                    r.point.index
                )));
            }
            match points.get(r.point.index) {
                Some(expected) if expected.seed == r.point.seed => Ok(r),
                _ => Err(foreign(format!(
                    "run {} does not match this sweep's point {0}",
                    r.point.index
                ))),
            }
        })
        .collect()
}

/// Writes `sweep.csv` (and `paired.csv`, the sweep plot) from the run files, once every run
/// of the sweep (or shard) is there; returns the records in index order.
pub fn finish(prepared: &Prepared) -> Result<Vec<SweepRecord>, SweepError> {
    let (base, folder, shard) = (prepared.base, prepared.folder.as_path(), prepared.shard);
    let records = read_records(folder, base)?;
    let total = expand(base).len();
    let expected = (0..total)
        .filter(|i| shard.is_none_or(|s| i % s.count == s.index))
        .count();
    if records.len() != expected {
        return Err(SweepError::Mismatch(format!(
            "{}: {} of {} runs present",
            folder.display(),
            records.len(),
            expected
        )));
    }
    write_table(base, folder, &records)?;
    Ok(records)
}

pub(crate) fn number(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

const COLUMNS: [&str; 10] = [
    "mean_slot_aoi",
    "mean_continuous_aoi_s",
    "mean_peak_aoi_s",
    "tasks_generated",
    "tasks_completed",
    "terminated",
    "outages",
    "fixed_failures",
    "slots",
    "fingerprint",
];

pub(crate) fn write_table(
    base: &Scenario,
    folder: &Path,
    records: &[SweepRecord],
) -> Result<(), SweepError> {
    let axes: Vec<String> = base
        .sweep
        .as_ref()
        .map(|s| s.axes.iter().map(|a| a.path.clone()).collect())
        .unwrap_or_default();
    let path = folder.join("sweep.csv");
    let csv_err = |source| OutputError::Csv {
        path: path.clone(),
        source,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["index".to_owned(), "replication".into(), "seed".into()];
    header.extend(axes.iter().cloned());
    header.extend(COLUMNS.iter().map(|c| (*c).to_owned()));
    w.write_record(&header).map_err(csv_err)?;
    for r in records {
        let mut row = vec![
            r.point.index.to_string(),
            r.point.replication.to_string(),
            r.point.seed.to_string(),
        ];
        row.extend(r.point.values.iter().map(number));
        row.extend(
            COLUMNS
                .iter()
                .map(|c| r.summary.get(*c).map(number).unwrap_or_default()),
        );
        w.write_record(&row).map_err(csv_err)?;
    }
    let bytes = w.into_inner().map_err(|e| OutputError::Io {
        path: path.clone(),
        source: e.into_error(),
    })?;
    write_atomic(&path, &bytes)?;
    if base
        .sweep
        .as_ref()
        .is_some_and(|s| s.seeds == SeedScheme::PerReplication)
    {
        crate::paired::write_paired(folder, records, &axes)?;
    }
    if base.record.plots && !axes.is_empty() {
        crate::sweep_plot::plot_sweep(&axes, records, folder)?;
    }
    Ok(())
}

/// Rebuilds `sweep.csv` and the sweep plot of a sweep folder from its run files.
pub fn refresh(folder: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let stamp = folder.join("sweep.ron");
    let text = std::fs::read_to_string(&stamp).map_err(io_at(&stamp))?;
    let base = Scenario::parse(&text, &stamp.display().to_string())?;
    let records = read_records(folder, &base)?;
    write_table(&base, folder, &records)?;
    Ok(["sweep.csv", "sweep.png", "sweep.svg"]
        .iter()
        .map(|n| folder.join(n))
        .collect())
}
