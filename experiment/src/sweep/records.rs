//! A run's record in a sweep folder (`runs/run-<index>.json`): written whole, read back typed
//! and checked to be the run of this sweep its file name says.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{SweepError, SweepRecord, expand};
use crate::output::{io_at, write_atomic};
use crate::run::Summary;
use crate::scenario::Scenario;

/// The record file of run `index`.
pub(crate) fn run_file(folder: &Path, index: usize) -> PathBuf {
    folder.join("runs").join(format!("run-{index:07}.json"))
}

/// A summary written with its keys in sorted order, as a record's summary has always been
/// written (the run files of earlier versions stay the same bytes).
pub(crate) fn keys_sorted<S: serde::Serializer>(
    summary: &Summary,
    s: S,
) -> Result<S::Ok, S::Error> {
    serde_json::to_value(summary)
        .map_err(serde::ser::Error::custom)?
        .serialize(s)
}

/// Writes `record` to its file in `folder`, whole.
pub(crate) fn write_record(folder: &Path, record: &SweepRecord) -> Result<(), SweepError> {
    let bytes = serde_json::to_vec_pretty(record).map_err(|e| SweepError::Run {
        index: record.point.index,
        message: e.to_string(),
    })?;
    write_atomic(&run_file(folder, record.point.index), &bytes)?;
    Ok(())
}

/// Every run record of `folder`, each checked to be the run of `base`'s sweep its file name
/// says (its index, the sweep's digest and the point's seed): a record copied from another
/// sweep or over another run's file is an error naming the file.
pub fn read_records(folder: &Path, base: &Scenario) -> Result<Vec<SweepRecord>, SweepError> {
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
                Some(expected) if *expected == r.point => Ok(r),
                _ => Err(foreign(format!(
                    "run {} does not match this sweep's point {0}",
                    r.point.index
                ))),
            }
        })
        .collect()
}
