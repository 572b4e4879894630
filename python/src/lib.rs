//! `ntnsim._ntnsim`: the Rust core as a Python extension (pyo3, abi3 for Python ≥ 3.9). The
//! Python package `ntnsim` wraps it in a PettingZoo `ParallelEnv`, a vectorised environment
//! and a few functions; this module holds what must be fast or must be the simulator's own:
//! the environment ([`env::Env`]), many of them stepped at once on all cores with the GIL
//! released ([`vector::VectorEnv`]), runs with a built-in or shipped policy, and checkpoints
//! read as arrays ([`runs`]).
//!
//! Errors cross the boundary as Python exceptions: bad input (a scenario, an action, an agent
//! name) as `ValueError` with the same located message as the command line, a failure as
//! `RuntimeError`; a Rust panic becomes pyo3's `PanicException`, never an abort.

mod bench;
mod env;
mod runs;
mod vector;

use std::path::Path;

use ntnsim::scenario::Scenario;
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

/// The scenario at `path`, with `sets` (`PATH=VALUE`, as `--set`) and `seed` applied, checked
/// as `ntnsim run` checks it.
pub(crate) fn load(path: &str, sets: &[String], seed: Option<u64>) -> PyResult<Scenario> {
    ntnsim::load::resolve(Path::new(path), sets, seed, ntnsim::memory::limit_bytes()).map_err(bad)
}

/// The seed of world `index` of a vectorised environment of master seed `seed`: the seed a
/// sweep gives its run `index` (`derive_seed(seed, index)`), so a world does not depend on how
/// many run beside it.
#[pyfunction]
fn world_seed(seed: u64, index: u64) -> u64 {
    ntnsim_engine::derive_seed(seed, index)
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
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::load_actors, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_rust_steps, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
