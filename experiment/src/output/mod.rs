//! What ntnsim writes, written whole: every file through [`write_atomic`] (a temporary file,
//! fsync, rename), every result folder listed in its manifest ([`manifest`]) and claimed,
//! replaced and gone on writing into by the rules of [`folder`] and [`staged`], and the one
//! error type of writing ([`OutputError`]).

pub mod folder;
pub mod manifest;
pub mod staged;

use std::path::{Path, PathBuf};

pub(crate) use folder::lock;
pub use folder::{
    Claim, ResultFolder, check_path, check_replaceable, refuse_existing, remove_stale_temporaries,
};
pub use manifest::{FolderKind, MARKER_FILE, Manifest};
pub use staged::StagedFolder;

/// A result folder whose manifest lists each file before it is written.
pub trait Listing {
    /// The path of `relative` (`/`-separated) in the folder, listed first, for a writer that
    /// writes the file itself.
    fn file(&mut self, relative: &str) -> Result<PathBuf, OutputError>;
}

impl Listing for StagedFolder {
    fn file(&mut self, relative: &str) -> Result<PathBuf, OutputError> {
        StagedFolder::file(self, relative)
    }
}

impl Listing for ResultFolder {
    fn file(&mut self, relative: &str) -> Result<PathBuf, OutputError> {
        ResultFolder::file(self, relative)
    }
}

/// What can go wrong writing results.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and replacing it was not asked for (bad input: exit code 2).
    #[error("{0}: the result folder exists; pass --force to replace it, or --out another folder")]
    Exists(PathBuf),
    /// `--force` may not replace the target (bad input: exit code 2).
    #[error("{path}: {reason}; nothing was changed (choose another --out)")]
    Refused {
        /// The target.
        path: PathBuf,
        /// Why it is not ntnsim's to replace.
        reason: String,
    },
    /// Another writer holds the folder (bad input: exit code 2).
    #[error(
        "{path}: another ntnsim process is writing this folder; wait for it to finish (or stop it), or choose another --out"
    )]
    Busy {
        /// The folder.
        path: PathBuf,
    },
    /// A folder or file given as input is not what it should be: missing, not a result
    /// folder, not ntnsim's format (bad input: exit code 2).
    #[error("{path}: {reason}")]
    Input {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// An I/O failure, with the path.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The failure.
        source: std::io::Error,
    },
    /// A CSV failure.
    #[error("{path}: {source}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The failure.
        source: csv::Error,
    },
    /// A plotting failure.
    #[error("{path}: cannot draw: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// What the backend said.
        message: String,
    },
}

/// Attaches a path to an I/O error.
pub fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Writes `bytes` to `path` whole and durably (`ntnsim_files::write_atomic`), naming the path
/// in the error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    ntnsim_files::write_atomic(path, bytes).map_err(io_at(path))
}

/// Serializes `rows` as CSV with a header.
pub fn csv_bytes<T: serde::Serialize>(rows: &[T], path: &Path) -> Result<Vec<u8>, OutputError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|source| OutputError::Csv {
            path: path.to_owned(),
            source,
        })?;
    }
    w.into_inner().map_err(|e| OutputError::Io {
        path: path.to_owned(),
        source: e.into_error(),
    })
}
