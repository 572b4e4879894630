//! Result folders: claimed, replaced and gone on writing into by one set of rules.
//!
//! - A target that does not exist, or is an empty folder (a mount point, `mktemp -d`), is
//!   free. A symbolic link, a file, or a path through a file is refused, naming it.
//! - An existing folder is replaced only when the caller forces it, when its manifest says
//!   ntnsim wrote it ([`Manifest`]) and when it holds nothing else: `--force` removes exactly
//!   the files ntnsim listed and refuses, naming them, if any other is there. Never the
//!   working folder or one of its ancestors.
//! - A folder written over time (a sweep, a training: [`ResultFolder`]) lists each file in
//!   its manifest before writing it, the manifest first of all.
//! - A folder written at once (a run, a merge, a report, an exported policy, a study:
//!   [`super::StagedFolder`]) is staged beside its target and renamed into place whole.

use std::fs;
use std::path::{Path, PathBuf};

use super::manifest::{FolderKind, MARKER_FILE, Manifest};
use super::{OutputError, io_at, write_atomic};

fn refused(path: &Path, reason: impl Into<String>) -> OutputError {
    OutputError::Refused {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

/// Refuses `target` if it, or a folder on the way to it, cannot be one: a symbolic link, a
/// file, a path through a file.
pub fn check_path(target: &Path) -> Result<(), OutputError> {
    for ancestor in target.ancestors().skip(1) {
        if ancestor.as_os_str().is_empty() {
            break;
        }
        if let Ok(meta) = fs::metadata(ancestor)
            && !meta.is_dir()
        {
            return Err(refused(
                target,
                format!("{} is a file, not a folder", ancestor.display()),
            ));
        }
    }
    match fs::symlink_metadata(target) {
        Ok(meta) if meta.file_type().is_symlink() => Err(refused(
            target,
            "is a symbolic link; give the folder itself",
        )),
        Ok(meta) if !meta.is_dir() => Err(refused(target, "is a file, not a result folder")),
        _ => Ok(()),
    }
}

/// Whether `folder` exists and holds nothing.
pub(crate) fn is_empty_folder(folder: &Path) -> bool {
    fs::read_dir(folder).is_ok_and(|mut entries| entries.next().is_none())
}

/// Every entry below `folder` (not following links), as `/`-separated relative paths with
/// whether each is a folder; deepest first within each folder.
fn entries(folder: &Path) -> Result<Vec<(String, bool)>, OutputError> {
    let mut out = Vec::new();
    let mut stack = vec![(folder.to_owned(), String::new())];
    while let Some((dir, prefix)) = stack.pop() {
        let mut names: Vec<_> = fs::read_dir(&dir)
            .map_err(io_at(&dir))?
            .filter_map(|e| e.ok())
            .collect();
        names.sort_by_key(|e| e.file_name());
        for entry in names {
            let name = entry.file_name().to_string_lossy().into_owned();
            let relative = format!("{prefix}{name}");
            let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
            if is_dir {
                stack.push((entry.path(), format!("{relative}/")));
            }
            out.push((relative, is_dir));
        }
    }
    Ok(out)
}

/// The entries of `folder` its manifest does not own, at most `limit` of them.
fn foreign(folder: &Path, manifest: &Manifest, limit: usize) -> Result<Vec<String>, OutputError> {
    Ok(entries(folder)?
        .into_iter()
        .filter(|(relative, _)| !manifest.owns(relative))
        .map(|(relative, _)| relative)
        .take(limit)
        .collect())
}

/// Whether `target` may be replaced, and the manifest of what ntnsim wrote there (`None` for
/// a target that does not exist or is empty).
pub fn check_replaceable(target: &Path) -> Result<Option<Manifest>, OutputError> {
    check_path(target)?;
    inspect(target)?.map_err(|why| refused(target, why.as_target()))
}

/// Why a folder that exists is not ntnsim's (to replace, to write into, to read back).
enum Unowned {
    /// The working folder or one of its ancestors.
    WorkingFolder,
    /// A folder without ntnsim's manifest.
    NoManifest,
    /// A folder of ntnsim's holding other files: the first few of them.
    Foreign {
        /// Up to five, with "…" after them if there are more.
        shown: String,
    },
}

impl Unowned {
    /// What the folder is, said of a folder given as input.
    fn fact(&self) -> String {
        match self {
            Unowned::WorkingFolder => "is the working folder or one of its ancestors".into(),
            Unowned::NoManifest => {
                format!("was not written by ntnsim (it holds no {MARKER_FILE} manifest)")
            }
            Unowned::Foreign { shown } => format!("holds files ntnsim did not write ({shown})"),
        }
    }

    /// The same, said of a folder given as input, with what to do about it.
    fn as_input(&self) -> String {
        match self {
            Unowned::Foreign { .. } => format!("{}; move them away first", self.fact()),
            _ => self.fact(),
        }
    }

    /// The same, said of an `--out` target: why `--force` leaves it alone.
    fn as_target(&self) -> String {
        match self {
            Unowned::WorkingFolder => format!("{}, which --force never replaces", self.fact()),
            Unowned::NoManifest => format!("{}, so --force does not replace it", self.fact()),
            Unowned::Foreign { .. } => {
                format!(
                    "{}, so --force does not replace it; move them away first",
                    self.fact()
                )
            }
        }
    }
}

/// The manifest of the folder at `target` (`None` if it is missing or empty), or why it is not
/// ntnsim's.
fn inspect(target: &Path) -> Result<Result<Option<Manifest>, Unowned>, OutputError> {
    if !target.exists() || is_empty_folder(target) {
        return Ok(Ok(None));
    }
    let canonical = target.canonicalize().map_err(io_at(target))?;
    let here = std::env::current_dir()
        .and_then(|d| d.canonicalize())
        .map_err(io_at(Path::new(".")))?;
    if here.starts_with(&canonical) {
        return Ok(Err(Unowned::WorkingFolder));
    }
    let Some(manifest) = Manifest::read(target)? else {
        return Ok(Err(Unowned::NoManifest));
    };
    let others = foreign(target, &manifest, 6)?;
    if !others.is_empty() {
        let listed: Vec<&str> = others.iter().take(5).map(String::as_str).collect();
        let more = if others.len() > 5 { ", …" } else { "" };
        let shown = format!("{}{more}", listed.join(", "));
        return Ok(Err(Unowned::Foreign { shown }));
    }
    Ok(Ok(Some(manifest)))
}

/// Refuses an existing `target` unless `force` is given and it may be replaced; an empty
/// folder is free.
pub fn refuse_existing(target: &Path, force: bool) -> Result<(), OutputError> {
    check_path(target)?;
    if !target.exists() || is_empty_folder(target) {
        return Ok(());
    }
    if !force {
        return Err(OutputError::Exists(target.to_owned()));
    }
    check_replaceable(target).map(|_| ())
}

/// Empties `target` of what ntnsim wrote there, once [`check_replaceable`] has said it holds
/// nothing else (it checks again: nothing is removed if anything else appeared); the folder
/// itself stays, empty.
pub(crate) fn empty_owned(target: &Path) -> Result<(), OutputError> {
    if check_replaceable(target)?.is_none() {
        return Ok(());
    }
    // Deepest first: files before the folders that hold them; the manifest last, so an
    // interrupted removal still lists what is left.
    let mut all = entries(target)?;
    all.sort_by_key(|(relative, _)| std::cmp::Reverse(relative.matches('/').count()));
    for (relative, is_dir) in all.iter().filter(|(r, _)| r != MARKER_FILE) {
        let path = target.join(relative);
        if *is_dir {
            fs::remove_dir(&path).map_err(io_at(&path))?;
        } else {
            fs::remove_file(&path).map_err(io_at(&path))?;
        }
    }
    let marker = target.join(MARKER_FILE);
    fs::remove_file(&marker).map_err(io_at(&marker))
}

/// Removes from `dir` and the folders below it the temporaries of writes whose process is
/// gone (a killed run's): ntnsim's own by their names ([`ntnsim_files::temporary_of`]);
/// nothing else is touched, links are not followed, and a failure to remove one is no error.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            remove_stale_temporaries(&entry.path());
            continue;
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        let stale = ntnsim_files::temporary_of(&name)
            .is_some_and(|(_, pid)| ntnsim_files::process_is_gone(pid));
        if stale && kind.is_file() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// A result folder written over time — a sweep's, a training's — whose manifest lists every
/// file before it is written.
#[derive(Debug)]
pub struct ResultFolder {
    root: PathBuf,
    manifest: Manifest,
    /// The folder held open with an exclusive advisory lock while this writer lives, so a
    /// second writer (another process, or another handle) is refused by name.
    _lock: fs::File,
}

/// Takes the exclusive advisory lock of the folder `root` (an `flock` on the folder itself,
/// which no rename of the files inside moves), or says that another writer holds it.
pub(crate) fn lock(root: &Path) -> Result<fs::File, OutputError> {
    let handle = fs::File::open(root).map_err(io_at(root))?;
    match handle.try_lock() {
        Ok(()) => Ok(handle),
        Err(fs::TryLockError::WouldBlock) => Err(OutputError::Busy {
            path: root.to_owned(),
        }),
        Err(fs::TryLockError::Error(e)) => Err(io_at(root)(e)),
    }
}

/// What [`ResultFolder::claim`] found at a path.
#[derive(Debug)]
pub enum Claim {
    /// Nothing (or an empty folder): a new folder of the kind, its manifest written.
    New(ResultFolder),
    /// A folder of the kind holding only what ntnsim wrote: go on writing into it.
    Existing(ResultFolder),
}

impl ResultFolder {
    /// A new folder of `kind` at `root`: `root` must be free, or (with `force`) one ntnsim
    /// may replace, whose files are removed first. Its manifest is its first file.
    pub fn create(root: &Path, kind: FolderKind, force: bool) -> Result<ResultFolder, OutputError> {
        refuse_existing(root, force)?;
        // The lock before anything is removed: a folder being written is never emptied.
        let held = if root.exists() {
            let held = lock(root)?;
            empty_owned(root)?;
            held
        } else {
            fs::create_dir_all(root).map_err(io_at(root))?;
            lock(root)?
        };
        let folder = ResultFolder {
            root: root.to_owned(),
            manifest: Manifest::new(kind),
            _lock: held,
        };
        folder.manifest.write(root)?;
        Ok(folder)
    }

    /// The folder of `kind` at `root`, to go on writing into, or a new one where `root` is
    /// free; refused (naming why) if it is another kind's or holds files ntnsim did not write.
    pub fn claim(root: &Path, kind: FolderKind) -> Result<Claim, OutputError> {
        check_path(root)?;
        if !root.exists() || is_empty_folder(root) {
            return ResultFolder::create(root, kind, false).map(Claim::New);
        }
        let Some(manifest) = check_replaceable(root)? else {
            return ResultFolder::create(root, kind, false).map(Claim::New);
        };
        if manifest.kind != kind {
            return Err(refused(
                root,
                format!(
                    "holds a {} ntnsim wrote, not a {}",
                    manifest.kind.name(),
                    kind.name()
                ),
            ));
        }
        Ok(Claim::Existing(ResultFolder {
            root: root.to_owned(),
            manifest,
            _lock: lock(root)?,
        }))
    }

    /// The existing folder of `kind` at `root` (one given as input: to redraw, to read),
    /// refused as bad input if it is missing, not ntnsim's, another kind's, or holds files
    /// ntnsim did not write.
    pub fn open(root: &Path, kind: FolderKind) -> Result<ResultFolder, OutputError> {
        let input = |reason: String| OutputError::Input {
            path: root.to_owned(),
            reason,
        };
        if !root.is_dir() {
            return Err(input(format!("no such {} folder", kind.name())));
        }
        let not_ours =
            |why: String| input(format!("not a {} folder ntnsim wrote ({why})", kind.name()));
        match check_path(root) {
            Err(OutputError::Refused { reason, .. }) => return Err(not_ours(reason)),
            other => other?,
        }
        let manifest = match inspect(root)? {
            Ok(Some(m)) => m,
            Ok(None) => {
                return Err(input(format!(
                    "an empty folder, not a {} folder",
                    kind.name()
                )));
            }
            Err(why) => return Err(not_ours(why.as_input())),
        };
        if manifest.kind != kind {
            return Err(input(format!(
                "a {} folder, not a {} folder",
                manifest.kind.name(),
                kind.name()
            )));
        }
        let held = lock(root)?;
        // What a killed writer left is removed whenever the folder is taken up again.
        remove_stale_temporaries(root);
        Ok(ResultFolder {
            root: root.to_owned(),
            manifest,
            _lock: held,
        })
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The path of `relative` (`/`-separated) in the folder, listed in the manifest first,
    /// for a writer that writes it itself (a plot, a checkpoint, a streamed table).
    pub fn file(&mut self, relative: &str) -> Result<PathBuf, OutputError> {
        if !self.manifest.owns(relative) {
            self.manifest.files.insert(relative.to_owned());
            self.manifest.write(&self.root)?;
        }
        Ok(self.root.join(relative))
    }

    /// Writes `bytes` to `relative`, whole (its folders made as needed).
    pub fn write(&mut self, relative: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.file(relative)?;
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(io_at(parent))?;
        }
        write_atomic(&path, bytes)
    }

    /// Removes `relative` (a file, or a folder with everything in it) if it is there; it
    /// must be the folder's own.
    pub fn remove(&mut self, relative: &str) -> Result<(), OutputError> {
        let path = self.root.join(relative);
        let Ok(meta) = fs::symlink_metadata(&path) else {
            return Ok(());
        };
        if !self.manifest.owns(relative) {
            return Err(refused(&path, "was not written by ntnsim; left as it is"));
        }
        if meta.is_dir() {
            let inside = entries(&path)?;
            if let Some((other, _)) = inside
                .iter()
                .find(|(r, _)| !self.manifest.owns(&format!("{relative}/{r}")))
            {
                return Err(refused(
                    &path,
                    format!("holds {other}, which ntnsim did not write; left as it is"),
                ));
            }
            fs::remove_dir_all(&path).map_err(io_at(&path))
        } else {
            fs::remove_file(&path).map_err(io_at(&path))
        }
    }
}
