//! Result folders: claimed, replaced and committed whole.
//!
//! A run's files are written into a fresh temporary folder beside the target, which is then
//! renamed into place: an interrupted run leaves no torn file and no half folder. Every
//! result folder holds a marker file, [`MARKER_FILE`]; an existing folder is replaced only
//! when the caller forces it **and** it holds the marker (ntnsim wrote it), and never when it
//! is the working folder or one of its ancestors ([`check_replaceable`]), whichever command
//! asks.

use std::fs;
use std::path::{Path, PathBuf};

use super::{OutputError, io_at, write_atomic};

/// The marker file in every folder ntnsim writes.
pub const MARKER_FILE: &str = ".ntnsim";

/// Marks `folder` as a result folder ntnsim wrote (so `--force` may replace it later).
pub fn mark(folder: &Path) -> Result<(), OutputError> {
    write_atomic(
        &folder.join(MARKER_FILE),
        b"This folder was written by ntnsim; `--force` may replace it.\n",
    )
}

/// Whether `target` may be replaced: it does not exist, or it is a folder holding
/// [`MARKER_FILE`] that is neither the working folder nor one of its ancestors.
pub fn check_replaceable(target: &Path) -> Result<(), OutputError> {
    if !target.exists() {
        return Ok(());
    }
    let refused = |reason: &str| OutputError::Refused {
        path: target.to_owned(),
        reason: reason.to_owned(),
    };
    let canonical = target.canonicalize().map_err(io_at(target))?;
    let here = std::env::current_dir()
        .and_then(|d| d.canonicalize())
        .map_err(io_at(Path::new(".")))?;
    if here.starts_with(&canonical) {
        return Err(refused(
            "is the working folder or one of its ancestors, which --force never replaces",
        ));
    }
    if !canonical.is_dir() {
        return Err(refused("is a file, not a result folder"));
    }
    if !canonical.join(MARKER_FILE).is_file() {
        return Err(refused(&format!(
            "was not written by ntnsim (it holds no {MARKER_FILE} marker), so --force does not replace it"
        )));
    }
    Ok(())
}

/// Refuses an existing `target` unless `force` is given and it may be replaced.
pub fn refuse_existing(target: &Path, force: bool) -> Result<(), OutputError> {
    if target.is_file() {
        return Err(OutputError::Refused {
            path: target.to_owned(),
            reason: "is a file, not a result folder".to_owned(),
        });
    }
    match (target.exists(), force) {
        (false, _) => Ok(()),
        (true, false) => Err(OutputError::Exists(target.to_owned())),
        (true, true) => check_replaceable(target),
    }
}

fn temporary_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Removes the staging folders a killed run left beside `target` (`.NAME.tmp-PID` whose
/// process is gone, as `/proc` tells; elsewhere nothing is removed). Each holds the marker, so
/// only what ntnsim wrote is ever removed.
fn remove_stale_staging(target: &Path) {
    let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else {
        return;
    };
    let parent = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = file_name.strip_prefix(&prefix) else {
            continue;
        };
        let gone = Path::new("/proc").is_dir() && !Path::new("/proc").join(pid).exists();
        if gone && pid.parse::<u32>().is_ok() && entry.path().join(MARKER_FILE).is_file() {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// A folder being written: files go into a temporary sibling, and [`StagedFolder::commit`]
/// renames it into place.
pub struct StagedFolder {
    target: PathBuf,
    staging: PathBuf,
    force: bool,
}

impl StagedFolder {
    /// Starts writing `target`. Fails at once if it exists and `force` is false.
    pub fn new(target: &Path, force: bool) -> Result<StagedFolder, OutputError> {
        refuse_existing(target, force)?;
        if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent).map_err(io_at(parent))?;
        }
        let staging = temporary_sibling(target);
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(io_at(&staging))?;
        }
        remove_stale_staging(target);
        fs::create_dir_all(&staging).map_err(io_at(&staging))?;
        mark(&staging)?;
        Ok(StagedFolder {
            target: target.to_owned(),
            staging,
            force,
        })
    }

    /// The staging folder itself, for writers that take a folder.
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// The path of `name` inside the staging folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes one file into the folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        write_atomic(&self.path(name), bytes)
    }

    /// Moves the folder into place (replacing an existing one only if forced).
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        if self.target.exists() {
            if !self.force {
                return Err(OutputError::Exists(self.target.clone()));
            }
            check_replaceable(&self.target)?;
            fs::remove_dir_all(&self.target).map_err(io_at(&self.target))?;
        }
        fs::rename(&self.staging, &self.target).map_err(io_at(&self.target))?;
        Ok(self.target.clone())
    }
}

impl Drop for StagedFolder {
    fn drop(&mut self) {
        // A folder that was not committed is removed, so a failed run leaves nothing behind.
        if self.staging.exists() {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}
