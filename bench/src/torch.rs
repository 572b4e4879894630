//! `ntnsim bench train --reference torch`: the same MADDPG update in PyTorch, the peer a
//! learner would otherwise pick, timed in the same invocation right after ntnsim's.
//!
//! The script (`bench/reference/torch_maddpg.py`) is compiled into the binary and written to
//! a temporary file, so an installed `ntnsim` needs no checkout. It runs under the Python the
//! caller names (`NTNSIM_TORCH_PYTHON`, else `/usr/bin/python3`, where Debian's
//! `python3-torch` installs); where that Python or its `torch` is missing the reference is
//! skipped with the reason, never failed.

use std::collections::BTreeMap;
use std::io::Write;
use std::process::Command;

use serde::{Deserialize, Serialize};

/// The script the reference runs.
const SCRIPT: &str = include_str!("../reference/torch_maddpg.py");

/// The Python a reference runs under when `NTNSIM_TORCH_PYTHON` is unset.
pub const DEFAULT_PYTHON: &str = "/usr/bin/python3";

/// What the PyTorch reference measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TorchReport {
    /// Median milliseconds per update.
    pub ms_per_update: f64,
    /// Every run's milliseconds per update.
    pub run_ms: Vec<f64>,
    /// `torch.__version__`.
    pub torch: String,
    /// The thread count of the fastest run (the script times one thread and one per core).
    pub threads: usize,
    /// Median milliseconds per update at each thread count timed.
    pub ms_by_threads: BTreeMap<String, f64>,
}

/// The reference's outcome: measured, or skipped with the reason.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// The script ran.
    Measured(TorchReport),
    /// It could not run here; why.
    Skipped(String),
}

/// Times the PyTorch update for agents of `obs_sizes`/`act_sizes`, `runs` runs of `updates`.
pub fn measure(
    python: &str,
    obs_sizes: &[usize],
    act_sizes: &[usize],
    batch: usize,
    updates: u64,
    runs: usize,
) -> Reference {
    match run_script(python, obs_sizes, act_sizes, batch, updates, runs) {
        Ok(report) => Reference::Measured(report),
        Err(reason) => Reference::Skipped(reason),
    }
}

fn run_script(
    python: &str,
    obs_sizes: &[usize],
    act_sizes: &[usize],
    batch: usize,
    updates: u64,
    runs: usize,
) -> Result<TorchReport, String> {
    let probe = Command::new(python)
        .args(["-c", "import torch"])
        .output()
        .map_err(|e| format!("{python} could not be started: {e}"))?;
    if !probe.status.success() {
        return Err(format!(
            "{python} has no torch (apt-get install python3-torch, or set NTNSIM_TORCH_PYTHON)"
        ));
    }
    let mut script = tempfile::Builder::new()
        .prefix("ntnsim-torch-")
        .suffix(".py")
        .tempfile()
        .map_err(|e| format!("could not write the script: {e}"))?;
    script
        .write_all(SCRIPT.as_bytes())
        .map_err(|e| format!("could not write the script: {e}"))?;
    let list = |v: &[usize]| v.iter().map(usize::to_string).collect::<Vec<_>>().join(",");
    let out = Command::new(python)
        .arg(script.path())
        .args(["--obs", &list(obs_sizes), "--act", &list(act_sizes)])
        .args([
            "--batch",
            &batch.to_string(),
            "--updates",
            &updates.to_string(),
        ])
        .args(["--runs", &runs.to_string()])
        .output()
        .map_err(|e| format!("{python} could not be started: {e}"))?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        return Err(format!("the PyTorch script failed: {}", stderr.trim()));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(stdout.trim()).map_err(|e| {
        format!(
            "the PyTorch script printed no report ({e}): {}",
            stdout.trim()
        )
    })
}
