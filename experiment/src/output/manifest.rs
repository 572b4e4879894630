//! The manifest of a result folder (`.ntnsim`): what kind of folder ntnsim wrote there and
//! every file it wrote, so that `--force` can remove exactly those — and refuse, naming them,
//! when the folder holds anything else.
//!
//! A file is the folder's own ([`Manifest::owns`]) when it is listed, or when it is one that
//! the folder's kind writes by the thousand and names by rule (a sweep's `runs/run-NNNNNNN.json`,
//! a training's `checkpoints/episode-NNNNN/…` and its `best/`, `final/` and `policy/`), or the
//! temporary of a write to such a file. Every writer lists a file before it writes it, so a
//! folder interrupted at any point still lists all it holds.

use std::collections::BTreeSet;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{OutputError, io_at, write_atomic};

/// The manifest's file name in every folder ntnsim writes.
pub const MARKER_FILE: &str = ".ntnsim";

/// What a result folder is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FolderKind {
    /// One run (`ntnsim run`).
    Run,
    /// A sweep, a shard of one, or their merge.
    Sweep,
    /// A training (`ntnsim train`).
    Training,
    /// A trained policy alone (`ntnsim export`).
    Policy,
    /// `ntnsim reproduce`'s report.
    Report,
    /// `ntnsim bench scale`'s study.
    Scale,
    /// `ntnsim train-generalist`'s training of a learned index.
    Generalist,
}

impl FolderKind {
    /// The kind's name, as messages say it.
    pub fn name(self) -> &'static str {
        match self {
            FolderKind::Run => "run",
            FolderKind::Sweep => "sweep",
            FolderKind::Training => "training",
            FolderKind::Policy => "policy",
            FolderKind::Report => "report",
            FolderKind::Scale => "scaling study",
            FolderKind::Generalist => "generalist training",
        }
    }

    /// Whether the kind writes the file at `relative` (a `/`-separated path) by rule.
    fn writes_by_rule(self, relative: &str) -> bool {
        let parts: Vec<&str> = relative.split('/').collect();
        let checkpoint_file =
            |name: &str| matches!(name, "checkpoint.json" | "weights.safetensors");
        match (self, parts.as_slice()) {
            (FolderKind::Sweep, ["runs"]) => true,
            (FolderKind::Sweep, ["runs", name]) => numbered(name, "run-", 7, ".json"),
            (FolderKind::Training, ["checkpoints" | "best" | "final" | "policy"]) => true,
            (FolderKind::Training, ["checkpoints", dir]) => numbered(dir, "episode-", 5, ""),
            (FolderKind::Training, ["checkpoints", dir, file]) => {
                numbered(dir, "episode-", 5, "") && checkpoint_file(file)
            }
            (FolderKind::Training, ["best", "score.json"]) => true,
            (FolderKind::Training, ["best" | "final" | "policy", file]) => checkpoint_file(file),
            _ => false,
        }
    }
}

/// `prefix`, at least `digits` decimal digits, `suffix`.
fn numbered(name: &str, prefix: &str, digits: usize, suffix: &str) -> bool {
    name.strip_prefix(prefix)
        .and_then(|n| n.strip_suffix(suffix))
        .is_some_and(|n| n.len() >= digits && n.bytes().all(|b| b.is_ascii_digit()))
}

/// What ntnsim wrote into a folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The version that wrote the folder.
    pub written_by: String,
    /// The kind of folder.
    pub kind: FolderKind,
    /// Every file (and folder) written, `/`-separated paths relative to the folder, beyond
    /// those the kind writes by rule.
    pub files: BTreeSet<String>,
}

impl Manifest {
    /// An empty manifest of `kind`.
    pub fn new(kind: FolderKind) -> Manifest {
        Manifest {
            written_by: format!("ntnsim {}", env!("CARGO_PKG_VERSION")),
            kind,
            files: BTreeSet::new(),
        }
    }

    /// The manifest of `folder`: `Ok(None)` if it has none; an error naming what is wrong if
    /// its `.ntnsim` is not a manifest ntnsim wrote (a symbolic link, a folder, another
    /// format: such a folder is not ntnsim's to replace).
    pub fn read(folder: &Path) -> Result<Option<Manifest>, OutputError> {
        let path = folder.join(MARKER_FILE);
        let meta = match std::fs::symlink_metadata(&path) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(io_at(&path)(e)),
        };
        let refused = |reason: &str| OutputError::Refused {
            path: folder.to_owned(),
            reason: reason.to_owned(),
        };
        if !meta.is_file() {
            return Err(refused(
                "its .ntnsim is not a plain file (a link or a folder), so it is not ntnsim's",
            ));
        }
        let text = std::fs::read_to_string(&path).map_err(io_at(&path))?;
        serde_json::from_str(&text).map(Some).map_err(|_| {
            refused(
                "its .ntnsim is not a manifest of this version of ntnsim (an earlier version's \
                 marker lists no files, so --force cannot tell what ntnsim wrote there)",
            )
        })
    }

    /// Writes the manifest into `folder`, whole.
    pub fn write(&self, folder: &Path) -> Result<(), OutputError> {
        let path = folder.join(MARKER_FILE);
        let mut text = serde_json::to_string_pretty(self)
            .map_err(|e| io_at(&path)(std::io::Error::other(e)))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes())
    }

    /// Whether the entry at `relative` (`/`-separated, inside the folder) is ntnsim's: the
    /// manifest itself, a listed file or a folder above one, a file the kind writes by rule,
    /// or the temporary of a write to any of them.
    pub fn owns(&self, relative: &str) -> bool {
        let (dir, name) = match relative.rsplit_once('/') {
            Some((dir, name)) => (Some(dir), name),
            None => (None, relative),
        };
        let target = match ntnsim_files::temporary_of(name) {
            Some((target, _)) => match dir {
                Some(dir) => format!("{dir}/{target}"),
                None => target.to_owned(),
            },
            None => relative.to_owned(),
        };
        target == MARKER_FILE
            || self.files.contains(&target)
            || self.kind.writes_by_rule(&target)
            || self
                .files
                .iter()
                .any(|f| f.starts_with(&target) && f[target.len()..].starts_with('/'))
    }
}
