//! ntnsim-bench's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod median;
mod numpy_reference;
mod torch_reference;

use std::os::unix::fs::PermissionsExt;
use std::path::Path;

/// A stand-in "Python" in `dir` that runs `body` as a shell script: what a reference's runner
/// meets where Python, its module or its script misbehaves.
fn fake_python(dir: &Path, body: &str) -> String {
    let path = dir.join("python");
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).expect("write the stand-in");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    path.to_string_lossy().into_owned()
}
