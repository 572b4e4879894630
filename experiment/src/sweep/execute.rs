//! Running a sweep into its folder: the folder claimed for this sweep (or refused), the runs
//! not yet done run in parallel, each record written as it finishes, the tables rebuilt once
//! every run is there. Several sweeps run on one pool ([`execute`]): `ntnsim reproduce` is a
//! set of them.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::records::{read_records, run_file, write_record};
use super::table::write_table;
use super::{Shard, SweepError, SweepPoint, SweepRecord, expand, point_scenario};
use crate::output::{io_at, write_atomic};
use crate::progress::Progress;
use crate::run::run;
use crate::scenario::Scenario;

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
        .filter(|p| shard.is_none_or(|s| s.holds(p.index)))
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
/// `threads` (all cores if none), advancing `progress` by one per run.
pub fn execute(
    sweeps: &[Prepared],
    threads: Option<usize>,
    progress: &dyn Progress,
) -> Result<(), SweepError> {
    let jobs: Vec<(&Prepared, &SweepPoint)> = sweeps
        .iter()
        .flat_map(|s| s.todo.iter().map(move |p| (s, p)))
        .collect();
    let work = || {
        jobs.par_iter()
            .try_for_each(|(s, p)| -> Result<(), SweepError> {
                run_point(s.base, &s.folder, p, &s.digest)?;
                progress.advance(1);
                Ok(())
            })
    };
    // No more threads than runs to do: a thousand threads for four runs only cost memory.
    let threads = threads.map(|n| n.min(jobs.len().max(1)));
    crate::threads::install(threads, work)?
}

/// Runs the sweep (or one shard of it) into `folder`, skipping runs already there, and
/// writes its tables. Returns the number of runs done now and the number found done.
pub fn run_sweep(
    base: &Scenario,
    folder: &Path,
    shard: Option<Shard>,
    threads: Option<usize>,
    force: bool,
    progress: &dyn Progress,
) -> Result<(usize, usize), SweepError> {
    let prepared = prepare(base, folder, shard, force)?;
    let (total, todo) = (prepared.points(), prepared.todo());
    progress.start(total as u64, (total - todo) as u64);
    let sweeps = [prepared];
    let ran = execute(&sweeps, threads, progress);
    progress.finish();
    ran?;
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
    let scenario = point_scenario(base, p)?;
    let out = run(&scenario, p.seed).map_err(|e| SweepError::Run {
        index: p.index,
        message: e.to_string(),
    })?;
    let record = SweepRecord {
        point: p.clone(),
        sweep_digest: digest.to_owned(),
        summary: out.summary,
    };
    write_record(folder, &record)
}

/// Writes `sweep.csv` (and `paired.csv`, the sweep plot) from the run files, once every run
/// of the sweep (or shard) is there; returns the records in index order.
pub fn finish(prepared: &Prepared) -> Result<Vec<SweepRecord>, SweepError> {
    let (base, folder, shard) = (prepared.base, prepared.folder.as_path(), prepared.shard);
    let records = read_records(folder, base)?;
    let total = expand(base).len();
    let expected = (0..total)
        .filter(|&i| shard.is_none_or(|s| s.holds(i)))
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
