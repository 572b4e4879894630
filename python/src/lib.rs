//! `ntnsim._ntnsim`: the Rust core as a Python extension (pyo3, abi3 for Python ≥ 3.9). The
//! Python package `ntnsim` wraps it in a PettingZoo `ParallelEnv`, a vectorised environment
//! and a few functions; this module holds what must be fast or must be the simulator's own:
//! the environment ([`env::Env`]), many of them stepped at once on all cores with the GIL
//! released ([`vector::VectorEnv`]), runs with a built-in or shipped policy, and checkpoints
//! read as arrays ([`runs`]), and the studies: compare, bound and sweep ([`studies`]).
//!
//! Errors cross the boundary as Python exceptions: bad input (a scenario, an action, an agent
//! name) as `ValueError` with the same located message as the command line, a failure as
//! `RuntimeError`; a Rust panic becomes pyo3's `PanicException`, never an abort.

mod bench;
mod env;
mod runs;
mod studies;
mod vector;

use std::path::Path;

use ntnsim_engine::SeedPlan;
use ntnsim_experiment::blame::Blame;
use ntnsim_experiment::scenario::{Scenario, Source};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// A bad-input error as Python's `ValueError`.
pub(crate) fn bad(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A failure as Python's `RuntimeError`.
pub(crate) fn failed(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A library error as the exception its [`Blame`] says: `ValueError` for bad input,
/// `RuntimeError` for a failure (the command line's exit codes 2 and 1).
pub(crate) fn blamed(e: impl Blame + std::fmt::Display) -> PyErr {
    if e.is_bad_input() { bad(e) } else { failed(e) }
}

/// The scenario `scenario` — a file or a shipped scenario's name (`kind` `"path"`), RON text
/// (`"ron"`) or JSON text (`"json"`, a Python dict) — with `sets` (`PATH=VALUE`, as `--set`)
/// and `seed` applied, checked as `ntnsim run` checks it.
pub(crate) fn load(
    scenario: &str,
    kind: &str,
    sets: &[String],
    seed: Option<u64>,
) -> PyResult<Scenario> {
    let limit = ntnsim_experiment::memory::limit_bytes();
    let source = match kind {
        "path" => Source::Path(Path::new(scenario)),
        "ron" => Source::Ron {
            text: scenario,
            label: "<scenario text>",
        },
        "json" => Source::Json {
            text: scenario,
            label: "<scenario dict>",
        },
        other => {
            return Err(bad(format!(
                "kind: expected path, ron or json, got {other:?}"
            )));
        }
    };
    ntnsim_experiment::scenario::resolve_source(source, sets, seed, limit).map_err(blamed)
}

/// The shipped scenarios' names (`ntnsim.scenarios()`).
#[pyfunction]
fn shipped_scenarios() -> Vec<&'static str> {
    ntnsim_shipped::scenario_names()
}

/// The shipped policies' names (`ntnsim.policies()`).
#[pyfunction]
fn shipped_policies() -> Vec<&'static str> {
    ntnsim_shipped::policy_names()
}

/// The action interfaces an env can be made with: `(name, summary)` each
/// (`ntnsim.action_interfaces()`).
#[pyfunction]
fn action_interfaces() -> Vec<(&'static str, &'static str)> {
    ntnsim_agents::interface::INTERFACES
        .iter()
        .map(|e| (e.name, e.summary))
        .collect()
}

/// The RON text of the shipped scenario `name`.
#[pyfunction]
fn shipped_scenario_text(name: &str) -> PyResult<&'static str> {
    ntnsim_shipped::scenario(name)
        .map(|s| s.text)
        .ok_or_else(|| {
            bad(format!(
                "no shipped scenario {name:?}; shipped: {}",
                ntnsim_shipped::scenario_names().join(", ")
            ))
        })
}

/// Episode `k` of the sequence that starts on `seed` ([`SeedPlan::episode`]: `seed` itself
/// for `k = 0`, `derive_seed(seed, k)` after): the seeds a `ParallelEnv` resets to, and, with
/// `seed` a vector world's own, that world's episodes.
#[pyfunction]
fn episode_seed(seed: u64, k: u64) -> u64 {
    SeedPlan::new(seed).episode(k)
}

/// The master seed of world `index` of a vector env of master seed `seed`
/// ([`SeedPlan::vector_world`]), so a world does not depend on how many run beside it.
#[pyfunction]
fn world_seed(seed: u64, index: u64) -> u64 {
    SeedPlan::new(seed).vector_world(index).master()
}

/// Panics, so that the tests can check that a panic becomes a Python exception.
#[pyfunction]
fn _panic_for_test() {
    panic!("a deliberate panic, for the tests");
}

/// The extension module.
#[pymodule]
fn _ntnsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::Env>()?;
    m.add_class::<vector::VectorEnv>()?;
    m.add_function(wrap_pyfunction!(world_seed, m)?)?;
    m.add_function(wrap_pyfunction!(episode_seed, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::load_actors, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_rust_steps, m)?)?;
    m.add_function(wrap_pyfunction!(studies::compare, m)?)?;
    m.add_function(wrap_pyfunction!(studies::bound, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_policies, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_scenario_text, m)?)?;
    m.add_function(wrap_pyfunction!(action_interfaces, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
