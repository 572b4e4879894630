//! The studies from Python: `compare` (policies on paired seeds against the first and the AoI
//! bound), `bound`, and `sweep` (a scenario's sweep run into a folder, resumable, its records
//! returned) — the commands' own functions of `ntnsim-experiment`, with the same checks, the
//! GIL released while they run. The Python package turns what they return into DataFrames.

use std::path::Path;

use ntnsim_engine::SeedPlan;
use ntnsim_experiment::compare::{bound as aoi_bound, compare as paired, default_policies};
use ntnsim_experiment::progress::Silent;
use ntnsim_experiment::scenario::PolicySpec;
use ntnsim_experiment::sweep::{read_records, run_sweep};
use ntnsim_experiment::threads::thread_count_issue;
use pyo3::prelude::*;

use crate::runs::json_to_py;
use crate::{bad, blamed, failed, load};

/// `threads` checked as `--threads` is ([`thread_count_issue`]).
fn checked_threads(threads: Option<usize>) -> PyResult<Option<usize>> {
    match threads.and_then(thread_count_issue) {
        Some(why) => Err(bad(format!("threads: {why}"))),
        None => Ok(threads),
    }
}

/// Serialises `value` into the Python object `json.loads` would make of it.
fn to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    json_to_py(py, &serde_json::to_value(value).map_err(failed)?)
}

/// `ntnsim compare`: every policy of `policies` (names; none: `compare`'s default list, the
/// trivial baselines last) on the same `seeds` seeds from index `first_seed`
/// (default [`SeedPlan::COMPARISON_FIRST`]); returns the comparison `--json` prints.
#[pyfunction]
#[pyo3(signature = (scenario, policies = Vec::new(), seeds = 30, first_seed = None, threads = None, sets = Vec::new(), seed = None, kind = "path"))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one per flag of the command
pub(crate) fn compare<'py>(
    py: Python<'py>,
    scenario: &str,
    policies: Vec<String>,
    seeds: u64,
    first_seed: Option<u64>,
    threads: Option<usize>,
    sets: Vec<String>,
    seed: Option<u64>,
    kind: &str,
) -> PyResult<Bound<'py, PyAny>> {
    if !(2..=100_000).contains(&seeds) {
        return Err(bad(format!(
            "seeds: must be at least 2 (a standard error needs two) and at most 100000, got {seeds}"
        )));
    }
    let threads = checked_threads(threads)?;
    let s = load(scenario, kind, &sets, seed)?;
    let policies: Vec<PolicySpec> = if policies.is_empty() {
        default_policies()
    } else {
        policies
            .iter()
            .map(|p| PolicySpec::parse(p).map_err(blamed))
            .collect::<PyResult<_>>()?
    };
    let first = first_seed.unwrap_or(SeedPlan::COMPARISON_FIRST);
    let jobs = policies.len() * seeds as usize;
    let threads = threads.map(|n| n.min(jobs.max(1)));
    let comparison = py
        .detach(|| {
            ntnsim_experiment::threads::install(threads, || paired(&s, &policies, first, seeds))
        })
        .map_err(blamed)?
        .map_err(blamed)?;
    to_py(py, &comparison)
}

/// `ntnsim bound`: the lower bound on any policy's mean slot AoI in the scenario's world.
#[pyfunction]
#[pyo3(signature = (scenario, sets = Vec::new(), kind = "path"))]
pub(crate) fn bound<'py>(
    py: Python<'py>,
    scenario: &str,
    sets: Vec<String>,
    kind: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let s = load(scenario, kind, &sets, None)?;
    to_py(py, &aoi_bound(&s))
}

/// `ntnsim sweep`: runs the scenario's sweep into `folder` (resuming the runs already there;
/// a folder holding another sweep is refused unless `force`), then returns every run's
/// record (its point, axis values and summary), in point order, beside the axes' paths:
/// `{"axes": [...], "records": [...]}`.
#[pyfunction]
#[pyo3(signature = (scenario, folder, threads = None, force = false, sets = Vec::new(), seed = None, kind = "path"))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one per flag of the command
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    scenario: &str,
    folder: &str,
    threads: Option<usize>,
    force: bool,
    sets: Vec<String>,
    seed: Option<u64>,
    kind: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let threads = checked_threads(threads)?;
    let s = load(scenario, kind, &sets, seed)?;
    if s.sweep.is_none() {
        return Err(bad(format!("{}: has no sweep section; use run()", s.name)));
    }
    let folder = Path::new(folder);
    let records = py
        .detach(|| {
            run_sweep(&s, folder, None, threads, force, &Silent)?;
            read_records(folder, &s)
        })
        .map_err(blamed)?;
    let axes: Vec<&str> = s
        .sweep
        .iter()
        .flat_map(|sweep| sweep.axes.iter().map(|axis| axis.path.as_str()))
        .collect();
    to_py(py, &serde_json::json!({ "axes": axes, "records": records }))
}
