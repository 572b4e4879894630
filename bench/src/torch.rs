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

impl Reference {
    /// The measured milliseconds per update; `None` if skipped.
    pub fn ms_per_update(&self) -> Option<f64> {
        match self {
            Reference::Measured(r) => Some(r.ms_per_update),
            Reference::Skipped(_) => None,
        }
    }
}

/// What the reference times: the agents' shapes and the run counts of `bench train`.
#[derive(Debug, Clone, Copy)]
pub struct TorchJob<'a> {
    /// Every agent's observation size.
    pub obs_sizes: &'a [usize],
    /// Every agent's action size.
    pub act_sizes: &'a [usize],
    /// Mini-batch size.
    pub batch: usize,
    /// Updates per timed run.
    pub updates: u64,
    /// Timed runs; the median is reported.
    pub runs: usize,
}

/// Times the PyTorch update of `job` under `python`: measured, or skipped with the reason.
pub fn measure(python: &str, job: &TorchJob<'_>) -> Reference {
    match run_script(python, job) {
        Ok(report) => Reference::Measured(report),
        Err(reason) => Reference::Skipped(reason),
    }
}

fn run_script(python: &str, job: &TorchJob<'_>) -> Result<TorchReport, String> {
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
        .args(["--obs", &list(job.obs_sizes), "--act", &list(job.act_sizes)])
        .args(["--batch", &job.batch.to_string()])
        .args(["--updates", &job.updates.to_string()])
        .args(["--runs", &job.runs.to_string()])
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
