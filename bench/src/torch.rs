//! `ntnsim bench train --reference torch`: the same MADDPG update in PyTorch, the peer a
//! learner would otherwise pick, timed in the same invocation right after ntnsim's.
//!
//! Two scripts, written independently ([`Script`]): `bench/reference/torch_maddpg.py`
//! (`--reference torch`) and `bench/reference/torch_ddpg.py` with PyTorch's fast paths on
//! (`--reference torch-tuned`), run by [`crate::python`] under the Python the caller names (`NTNSIM_TORCH_PYTHON`, else `/usr/bin/python3`, where Debian's
//! `python3-torch` installs); where that Python or its `torch` is missing the reference is
//! skipped with the reason, never failed.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Which PyTorch update a reference times (docs/performance.md, "Training", compares them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Script {
    /// `torch_maddpg.py`: the update as ntnsim's is written, PyTorch's defaults.
    Maddpg,
    /// `torch_ddpg.py --all`: an independent update with `foreach` Adam and soft updates,
    /// gradients set to `None`, and the critic frozen in the actor's backward pass.
    Tuned,
}

impl Script {
    fn text(self) -> &'static str {
        match self {
            Script::Maddpg => include_str!("../reference/torch_maddpg.py"),
            Script::Tuned => include_str!("../reference/torch_ddpg.py"),
        }
    }

    fn extra_args(self) -> &'static [&'static str] {
        match self {
            Script::Maddpg => &[],
            Script::Tuned => &["--all"],
        }
    }

    /// The script's file name, for reports.
    pub fn file(self) -> &'static str {
        match self {
            Script::Maddpg => "torch_maddpg.py",
            Script::Tuned => "torch_ddpg.py --all",
        }
    }
}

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
    /// The script that ran ([`Script::file`]).
    #[serde(default)]
    pub script: String,
    /// How far the updates moved the actors' weights (the sum of every weight's absolute
    /// change): what they computed, equal to rounding between the two scripts (the same
    /// networks, data and draws).
    #[serde(default)]
    pub actor_weight_change: Option<f64>,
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

/// What the reference times: the script, the agents' shapes and the run counts of `bench train`.
#[derive(Debug, Clone, Copy)]
pub struct TorchJob<'a> {
    /// Which update.
    pub script: Script,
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
    let mut report = run_python(python, job)?;
    report.script = job.script.file().to_owned();
    Ok(report)
}

fn run_python(python: &str, job: &TorchJob<'_>) -> Result<TorchReport, String> {
    let list = |v: &[usize]| v.iter().map(usize::to_string).collect::<Vec<_>>().join(",");
    let mut args = vec![
        "--obs".to_owned(),
        list(job.obs_sizes),
        "--act".to_owned(),
        list(job.act_sizes),
        "--batch".to_owned(),
        job.batch.to_string(),
        "--updates".to_owned(),
        job.updates.to_string(),
        "--runs".to_owned(),
        job.runs.to_string(),
    ];
    args.extend(job.script.extra_args().iter().map(|a| (*a).to_owned()));
    crate::python::run_json(&crate::python::ScriptRun {
        name: "PyTorch",
        python,
        module: "torch",
        install_hint: "apt-get install python3-torch, or set NTNSIM_TORCH_PYTHON",
        text: job.script.text(),
        args: &args,
        stdin: &[],
    })
}
