//! Running a sweep into its folder: the folder claimed for this sweep (or refused), the runs
//! not yet done run in parallel, each record written as it finishes, the tables rebuilt once
//! every run is there. Several sweeps run on one pool ([`execute`]): `ntnsim reproduce` is a
//! set of them.

use std::path::Path;

use rayon::prelude::*;

use super::records::{read_records, run_file, write_record};
use super::table::write_table;
use super::{Shard, SweepError, SweepPoint, SweepRecord, expand, point_scenario};
use crate::output::{
    Claim, FolderKind, OutputError, ResultFolder, io_at, refuse_existing, remove_stale_temporaries,
};
use crate::progress::Progress;
use crate::run::run;
use crate::scenario::Scenario;

/// A sweep folder claimed and ready to run: its base scenario and the points still to do.
pub struct Prepared<'a> {
    base: &'a Scenario,
    folder: ResultFolder,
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
/// a folder holding another sweep is refused, or replaced with `force`; one holding another
/// shard's runs is refused up front.
pub fn prepare<'a>(
    base: &'a Scenario,
    folder: &Path,
    shard: Option<Shard>,
    force: bool,
) -> Result<Prepared<'a>, SweepError> {
    let digest = base.digest();
    let mut claimed = claim_folder(folder, &digest, force)?;
    let root = claimed.root().to_owned();
    // The description first, then the records' folder: a folder killed at any point is one
    // the next run resumes.
    claimed.write("sweep.ron", base.to_ron().as_bytes())?;
    let runs = root.join("runs");
    std::fs::create_dir_all(&runs).map_err(io_at(&runs))?;
    remove_stale_temporaries(&root);
    // Records already there must be this sweep's, each under its own name, and this shard's,
    // before any is counted as done.
    let found = read_records(&root, base)?;
    let other = |s: Shard| found.iter().find(|r| !s.holds(r.point.index));
    if let Some((s, other)) = shard.and_then(|s| Some((s, other(s)?))) {
        return Err(SweepError::Mismatch(format!(
            "{}: holds run {} of another shard than {}/{}; give each shard its own --out",
            folder.display(),
            other.point.index,
            s.index,
            s.count
        )));
    }
    let points: Vec<SweepPoint> = expand(base)
        .into_iter()
        .filter(|p| shard.is_none_or(|s| s.holds(p.index)))
        .collect();
    let total = points.len();
    let todo = points
        .into_iter()
        .filter(|p| !run_file(&root, p.index).exists())
        .collect();
    Ok(Prepared {
        base,
        folder: claimed,
        digest,
        shard,
        todo,
        points: total,
    })
}

/// The sweep folder at `path` for the sweep of `digest`: a new one; one of this sweep (its
/// `sweep.ron` says so, or it has none yet: a start cut short) to resume; with `force`, any
/// folder ntnsim may replace, emptied. Anything else is refused.
fn claim_folder(path: &Path, digest: &str, force: bool) -> Result<ResultFolder, SweepError> {
    let replace = || ResultFolder::create(path, FolderKind::Sweep, true).map_err(SweepError::from);
    let existing = match ResultFolder::claim(path, FolderKind::Sweep) {
        Ok(Claim::New(folder)) => return Ok(folder),
        Ok(Claim::Existing(folder)) => folder,
        Err(OutputError::Refused { .. }) if force => return replace(),
        Err(OutputError::Refused { reason, .. }) => {
            // --force is suggested only where it would replace the folder.
            let advice = match refuse_existing(path, true) {
                Ok(()) => "pass --force to replace it, or --out another folder",
                Err(_) => "nothing was changed (choose another --out)",
            };
            return Err(SweepError::Mismatch(format!(
                "{}: exists and is not a sweep folder ({reason}); {advice}",
                path.display()
            )));
        }
        Err(e) => return Err(e.into()),
    };
    let stamp = path.join("sweep.ron");
    let same = match std::fs::read_to_string(&stamp) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => true,
        Ok(text) => Scenario::parse(&text, "sweep.ron").is_ok_and(|s| s.digest() == digest),
        Err(e) => return Err(io_at(&stamp)(e).into()),
    };
    match (same, force) {
        (true, _) => Ok(existing),
        (false, true) => {
            // The claim's lock goes before the replacement takes its own.
            drop(existing);
            replace()
        }
        (false, false) => Err(SweepError::Mismatch(format!(
            "{}: holds a different sweep; pass --force to replace it, or --out another folder",
            path.display()
        ))),
    }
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
                run_point(s.base, s.folder.root(), p, &s.digest)?;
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
    let mut sweeps = [prepared];
    let ran = execute(&sweeps, threads, progress);
    progress.finish();
    ran?;
    finish(&mut sweeps[0])?;
    Ok((todo, total - todo))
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
pub fn finish(prepared: &mut Prepared) -> Result<Vec<SweepRecord>, SweepError> {
    let (base, shard) = (prepared.base, prepared.shard);
    let folder = prepared.folder.root().to_owned();
    let records = read_records(&folder, base)?;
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
    write_table(base, &mut prepared.folder, &records)?;
    Ok(records)
}
