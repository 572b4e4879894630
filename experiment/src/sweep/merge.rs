//! Joining shard folders of one sweep (`ntnsim merge`): every run exactly once, every record
//! checked to be the sweep's, the merged folder written as an unsharded sweep writes it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::records::{read_records, write_record};
use super::table::write_table;
use super::{SweepError, SweepRecord, expand};
use crate::output::{FolderKind, StagedFolder, io_at};
use crate::scenario::Scenario;

/// Joins shard folders into `out`: every run exactly once, all of one sweep.
pub fn merge(shards: &[PathBuf], out: &Path, force: bool) -> Result<usize, SweepError> {
    // Refused before any shard is read, so a bad target costs nothing.
    crate::output::refuse_existing(out, force)?;
    let mut base: Option<Scenario> = None;
    let mut all: BTreeMap<usize, SweepRecord> = BTreeMap::new();
    for folder in shards {
        let stamp = folder.join("sweep.ron");
        if !stamp.is_file() {
            return Err(SweepError::Mismatch(format!(
                "{}: not a sweep or shard folder (it holds no sweep.ron)",
                folder.display()
            )));
        }
        let text = std::fs::read_to_string(&stamp).map_err(io_at(&stamp))?;
        let s = Scenario::parse(&text, &stamp.display().to_string())?;
        if let Some(b) = &base
            && b.digest() != s.digest()
        {
            return Err(SweepError::Mismatch(format!(
                "{}: belongs to another sweep than {}",
                folder.display(),
                shards[0].display()
            )));
        }
        let base = base.get_or_insert(s);
        for r in read_records(folder, base)? {
            if let Some(prev) = all.get(&r.point.index)
                && prev != &r
            {
                return Err(SweepError::Mismatch(format!(
                    "run {} differs between shards",
                    r.point.index
                )));
            }
            all.insert(r.point.index, r);
        }
    }
    let base =
        base.ok_or_else(|| SweepError::Mismatch("merge needs at least one shard folder".into()))?;
    let total = expand(&base).len();
    let missing: Vec<usize> = (0..total).filter(|i| !all.contains_key(i)).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(SweepError::Mismatch(format!(
            "{} of {total} runs missing (first: {})",
            missing.len(),
            shown.join(", ")
        )));
    }
    // Written like a run's folder: staged beside `out` and renamed into place whole.
    let mut staged = StagedFolder::new(out, force, FolderKind::Sweep)?;
    staged.write("sweep.ron", base.to_ron().as_bytes())?;
    let folder = staged.dir().to_owned();
    let runs = folder.join("runs");
    std::fs::create_dir_all(&runs).map_err(io_at(&runs))?;
    for r in all.values() {
        write_record(&folder, r)?;
    }
    let records: Vec<SweepRecord> = all.into_values().collect();
    write_table(&base, &mut staged, &records)?;
    staged.commit()?;
    Ok(total)
}
