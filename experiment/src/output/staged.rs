//! A folder written at once — a run's, a merge's, a report's, an exported policy's, a
//! study's: staged beside its target (`.NAME.tmp-PID`, its manifest first), every file listed
//! before it is written, and renamed into place whole by [`StagedFolder::commit`]. An empty
//! target folder (a mount point, `mktemp -d`) is filled in place instead: the staging folder
//! is made inside it and its files moved up one by one, each whole.
//!
//! A staging folder left by a killed run is removed by the next run in the same parent folder
//! once its process is gone and it holds only what ntnsim wrote; anything else stays.

use std::fs;
use std::path::{Path, PathBuf};

use super::folder::{check_replaceable, empty_owned, is_empty_folder, refuse_existing};
use super::manifest::{FolderKind, MARKER_FILE, Manifest};
use super::{OutputError, io_at, write_atomic};

/// A folder being written.
pub struct StagedFolder {
    target: PathBuf,
    staging: PathBuf,
    force: bool,
    /// The target was an empty folder: staged inside it, moved up file by file.
    in_place: bool,
    manifest: Manifest,
    committed: bool,
}

/// The staging folder name of `target` for process `pid`.
fn staging_name(target: &Path, pid: u32) -> String {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(".{name}.tmp-{pid}")
}

/// The process that made a staging folder named `name`, if it is one.
fn staging_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let (_, pid) = rest.rsplit_once(".tmp-")?;
    pid.parse().ok()
}

/// Removes the staging folders killed runs left in `parent` (their process gone; only what
/// ntnsim wrote in them). Nothing else is touched, and a failure to remove one is no error.
pub(crate) fn remove_stale_staging(parent: &Path) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let stale = staging_pid(&name).is_some_and(ntnsim_files::process_is_gone);
        if stale && entry.file_type().is_ok_and(|t| t.is_dir()) {
            let path = entry.path();
            if check_replaceable(&path).is_ok_and(|m| m.is_some()) {
                let _ = fs::remove_dir_all(&path);
            }
        }
    }
}

impl StagedFolder {
    /// Starts writing a folder of `kind` at `target`: refused at once if `target` exists, is
    /// not empty and `force` is false (or it is not ntnsim's to replace).
    pub fn new(target: &Path, force: bool, kind: FolderKind) -> Result<StagedFolder, OutputError> {
        refuse_existing(target, force)?;
        let parent = match target.parent().filter(|p| !p.as_os_str().is_empty()) {
            Some(p) => p.to_owned(),
            None => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(io_at(&parent))?;
        remove_stale_staging(&parent);
        // An empty target a killed run was filling in place holds only its staging folder.
        if target.is_dir() {
            remove_stale_staging(target);
        }
        let in_place = is_empty_folder(target);
        let name = staging_name(target, std::process::id());
        let staging = if in_place {
            target.join(name)
        } else {
            parent.join(name)
        };
        if staging.exists() {
            // Only a folder ntnsim wrote, under this process's id: a leftover of an earlier
            // process that had the same id.
            check_replaceable(&staging)?;
            fs::remove_dir_all(&staging).map_err(io_at(&staging))?;
        }
        // A folder that takes no new entry (read-only) is named as the user gave it.
        fs::create_dir_all(&staging).map_err(|e| OutputError::Io {
            path: target.to_owned(),
            source: std::io::Error::new(e.kind(), format!("cannot make the result folder ({e})")),
        })?;
        let manifest = Manifest::new(kind);
        manifest.write(&staging)?;
        Ok(StagedFolder {
            target: target.to_owned(),
            staging,
            force,
            in_place,
            manifest,
            committed: false,
        })
    }

    /// The staging folder, for a writer of files its kind writes by rule (a sweep's records).
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// The path of `relative` (`/`-separated) in the staging folder, listed in its manifest
    /// first, for a writer that writes the file itself.
    pub fn file(&mut self, relative: &str) -> Result<PathBuf, OutputError> {
        if !self.manifest.owns(relative) {
            self.manifest.files.insert(relative.to_owned());
            self.manifest.write(&self.staging)?;
        }
        let path = self.staging.join(relative);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(io_at(parent))?;
        }
        Ok(path)
    }

    /// Writes one file into the folder, whole.
    pub fn write(&mut self, relative: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.file(relative)?;
        write_atomic(&path, bytes)
    }

    /// Moves the folder into place (replacing an existing one only if forced and ntnsim's).
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        if self.in_place {
            self.move_up()?;
        } else {
            if self.target.exists() {
                if !self.force {
                    return Err(OutputError::Exists(self.target.clone()));
                }
                empty_owned(&self.target)?;
                fs::remove_dir(&self.target).map_err(io_at(&self.target))?;
            }
            ntnsim_files::rename_durable(&self.staging, &self.target)
                .map_err(io_at(&self.target))?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }

    /// Fills the empty target with the staged files, the manifest last.
    fn move_up(&mut self) -> Result<(), OutputError> {
        let mut names: Vec<_> = fs::read_dir(&self.staging)
            .map_err(io_at(&self.staging))?
            .filter_map(|e| e.ok().map(|e| e.file_name()))
            .collect();
        names.sort_by_key(|n| (n == MARKER_FILE, n.clone()));
        for name in names {
            let to = self.target.join(&name);
            ntnsim_files::rename_durable(&self.staging.join(&name), &to).map_err(io_at(&to))?;
        }
        fs::remove_dir(&self.staging).map_err(io_at(&self.staging))
    }
}

impl Drop for StagedFolder {
    fn drop(&mut self) {
        // A folder that was not committed is removed, so a failed run leaves nothing behind.
        if !self.committed && self.staging.exists() {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}
