//! Writing a file so that a reader sees the old bytes or the new ones, never a torn file.
//!
//! Every file ntnsim writes goes through [`write_atomic`]: the bytes are written to a
//! uniquely named temporary file in the same folder (so the final rename never crosses a file
//! system), flushed to the disk with `fsync`, and renamed over the target. The folder is then
//! synced too, so that after a power cut the rename itself is not lost. A write that fails
//! leaves the target as it was and removes its temporary file. The file gets the permissions
//! a plain `File::create` would give it (`0666` less the umask). A staged folder is moved into
//! place by [`rename_durable`], synced the same way.
//!
//! A temporary file is named `.NAME.PID.XXXXXX.tmp` (its target's name, the writing process,
//! a random part): [`temporary_of`] reads such a name back, so a later run can tell a stale
//! temporary (its process gone) from one being written ([`process_is_gone`]).
//!
//! **Fault injection, for tests only**: with `NTNSIM_FAULT_AFTER_WRITES=k` in the environment
//! the process aborts right after its `k`-th durable write or rename (no destructor runs, as
//! after a `kill -9`), so a test can interrupt a sweep or a training at every step and check
//! that the next run resumes to the same bytes.

#![warn(missing_docs)]

use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to `path` atomically and durably (see the module doc).
///
/// The error is the underlying I/O error; callers attach the path they report.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let folder = parent_of(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.{}.", std::process::id());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // Created with the mode `File::create` uses; the umask applies, as to any new file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(folder)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    sync_folder(folder)?;
    count_durable_write();
    Ok(())
}

/// Renames `from` to `to` (a file or a folder, in one file system) and syncs the folder that
/// now holds it, so that the rename survives a power cut.
pub fn rename_durable(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::rename(from, to)?;
    sync_folder(parent_of(to))?;
    count_durable_write();
    Ok(())
}

/// The target name and the writing process of a temporary file [`write_atomic`] names
/// `file_name`, if it is one.
///
/// ```
/// use ntnsim_files::temporary_of;
/// assert_eq!(temporary_of(".run-0000001.json.4242.a1B2c3.tmp"), Some(("run-0000001.json", 4242)));
/// assert_eq!(temporary_of("run-0000001.json"), None);
/// ```
pub fn temporary_of(file_name: &str) -> Option<(&str, u32)> {
    let inner = file_name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (rest, _random) = inner.rsplit_once('.')?;
    let (target, pid) = rest.rsplit_once('.')?;
    Some((target, pid.parse().ok()?)).filter(|(t, _)| !t.is_empty())
}

/// Whether process `pid` has ended, where the system tells (`/proc`); elsewhere `false`, so
/// nothing is taken for stale that may be in use.
pub fn process_is_gone(pid: u32) -> bool {
    let proc = Path::new("/proc");
    proc.join("self").exists() && !proc.join(pid.to_string()).exists()
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Counts a durable write and, under `NTNSIM_FAULT_AFTER_WRITES=k`, aborts at the `k`-th.
fn count_durable_write() {
    static LIMIT: OnceLock<Option<u64>> = OnceLock::new();
    static WRITES: AtomicU64 = AtomicU64::new(0);
    let limit = LIMIT.get_or_init(|| {
        std::env::var("NTNSIM_FAULT_AFTER_WRITES")
            .ok()
            .and_then(|v| v.parse().ok())
    });
    if let Some(k) = *limit
        && WRITES.fetch_add(1, Ordering::SeqCst) + 1 >= k
    {
        std::process::abort();
    }
}

/// Syncs a folder's entries to disk, where the platform allows opening a folder.
fn sync_folder(folder: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        File::open(folder)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = folder;
        Ok(())
    }
}
