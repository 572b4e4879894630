//! The one way a reference script runs: compiled into the binary, written to a temporary file
//! (an installed `ntnsim` needs no checkout), run under the Python the caller names after a
//! probe that its module imports, its standard output parsed as one JSON report. Any failure
//! is a reason to skip the reference, said in words, never a failed benchmark.

use std::io::Write;
use std::process::{Command, Stdio};

/// One reference script to run.
#[derive(Debug, Clone, Copy)]
pub struct ScriptRun<'a> {
    /// The reference's name in messages (`PyTorch`, `numpy`).
    pub name: &'a str,
    /// The Python to run under.
    pub python: &'a str,
    /// The module the script needs (`torch`, `numpy`).
    pub module: &'a str,
    /// What to say where the module is missing (how to install it, which variable names
    /// another Python).
    pub install_hint: &'a str,
    /// The script's text.
    pub text: &'a str,
    /// Its arguments.
    pub args: &'a [String],
    /// What it reads on standard input.
    pub stdin: &'a [u8],
}

/// Runs `run` and parses its report; `Err` holds why it could not run.
pub fn run_json<T: serde::de::DeserializeOwned>(run: &ScriptRun<'_>) -> Result<T, String> {
    let python = run.python;
    let probe = Command::new(python)
        .args(["-c", &format!("import {}", run.module)])
        .output()
        .map_err(|e| format!("{python} could not be started: {e}"))?;
    if !probe.status.success() {
        return Err(format!(
            "{python} has no {} ({})",
            run.module, run.install_hint
        ));
    }
    let mut script = tempfile::Builder::new()
        .prefix(&format!("ntnsim-{}-", run.module))
        .suffix(".py")
        .tempfile()
        .map_err(|e| format!("could not write the script: {e}"))?;
    script
        .write_all(run.text.as_bytes())
        .map_err(|e| format!("could not write the script: {e}"))?;
    let mut child = Command::new(python)
        .arg(script.path())
        .args(run.args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{python} could not be started: {e}"))?;
    if let Some(mut stdin) = child.stdin.take() {
        // A script that exits before reading says why on its standard error, read below.
        let _ = stdin.write_all(run.stdin);
    }
    let out = child
        .wait_with_output()
        .map_err(|e| format!("{python} could not be waited for: {e}"))?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        return Err(format!("the {} script failed: {}", run.name, stderr.trim()));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(stdout.trim()).map_err(|e| {
        format!(
            "the {} script printed no report ({e}): {}",
            run.name,
            stdout.trim()
        )
    })
}
