//! The rest of the product from Python: a run of a scenario with a built-in or shipped policy
//! (the summary `ntnsim run` writes, and optionally its per-slot rows), and a checkpoint's
//! actors read as arrays.

use std::path::Path;

use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::run::{RunSink, SlotRow, run_streaming};
use ntnsim_experiment::scenario::{PolicySpec, Scenario};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::{bad, blamed, failed, load};

/// A JSON value as the Python object `json.loads` would make of it.
pub(crate) fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_bound_py_any(py)?,
            (None, Some(i)) => i.into_bound_py_any(py)?,
            _ => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?,
        },
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, json_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// Bytes a per-slot row takes as a Python dict of its 17 columns (its measured size, rounded
/// up: `CHANGELOG.md`).
const ROW_BYTES: u128 = 4600;

/// Refuses a per-slot table that would not fit this machine's memory: one row per slot and
/// entity, held whole (a run's `slots.csv` streams to disk instead).
fn check_rows_fit(s: &Scenario) -> PyResult<()> {
    let w = &s.world;
    let rows = u128::from(w.horizon_slots) * (w.users.count + w.uavs.count) as u128;
    let limit = ntnsim_experiment::memory::limit_bytes();
    if rows.saturating_mul(ROW_BYTES) > limit {
        return Err(PyMemoryError::new_err(format!(
            "per_slot: up to {rows} rows ({} MiB as Python objects), more than the {} MiB this \
             machine has; run it with `ntnsim run` (slots.csv streams to disk), or a shorter \
             horizon",
            rows.saturating_mul(ROW_BYTES) >> 20,
            limit >> 20
        )));
    }
    Ok(())
}

/// The per-slot rows of a run, kept.
struct Rows(Vec<SlotRow>);

impl RunSink for Rows {
    fn slot(&mut self, slot: &[SlotRow]) -> Result<(), OutputError> {
        self.0.extend_from_slice(slot);
        Ok(())
    }
}

/// Runs the scenario `scenario` (of `kind` `path`, `ron` or `json`; with `sets` and `seed` applied, and `policy` instead of
/// its own if given) as `ntnsim run` does; returns `(summary, rows)`, the rows (one dict per
/// slot and entity, the columns of `slots.csv`) only if `per_slot`.
#[pyfunction]
#[pyo3(signature = (scenario, policy = None, seed = None, sets = Vec::new(), per_slot = false, kind = "path"))]
pub(crate) fn run<'py>(
    py: Python<'py>,
    scenario: &str,
    policy: Option<&str>,
    seed: Option<u64>,
    sets: Vec<String>,
    per_slot: bool,
    kind: &str,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    let mut s = load(scenario, kind, &sets, seed)?;
    if let Some(name) = policy {
        s.policy = PolicySpec::parse(name).map_err(blamed)?;
    }
    if per_slot {
        check_rows_fit(&s)?;
    }
    let mut rows = Rows(Vec::new());
    let out = py
        .detach(|| {
            let sink: Option<&mut dyn RunSink> = if per_slot { Some(&mut rows) } else { None };
            run_streaming(&s, s.seed, sink)
        })
        .map_err(blamed)?;
    let rows = rows.0;
    let summary = serde_json::to_value(&out.summary).map_err(failed)?;
    let rows = if per_slot {
        let value = serde_json::to_value(&rows).map_err(failed)?;
        Some(json_to_py(py, &value)?)
    } else {
        None
    };
    Ok((json_to_py(py, &summary)?, rows))
}

/// The tensors of the checkpoint or policy folder `path` (`weights.safetensors`) as float32
/// arrays of their shapes, by name, and its `checkpoint.json` as a dict.
#[pyfunction]
pub(crate) fn load_actors<'py>(
    py: Python<'py>,
    path: &str,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let folder = Path::new(path);
    let weights_path = folder.join("weights.safetensors");
    let bytes = std::fs::read(&weights_path)
        .map_err(|e| bad(format!("{}: {e}", weights_path.display())))?;
    let tensors = safetensors::SafeTensors::deserialize(&bytes)
        .map_err(|e| bad(format!("{}: not safetensors: {e}", weights_path.display())))?;
    let out = PyDict::new(py);
    let mut names: Vec<String> = tensors.names().into_iter().map(str::to_owned).collect();
    names.sort();
    for name in names {
        let view = tensors.tensor(&name).map_err(failed)?;
        if view.dtype() != safetensors::Dtype::F32 {
            return Err(bad(format!(
                "{}: tensor {name} is {:?}, not F32",
                weights_path.display(),
                view.dtype()
            )));
        }
        let values: Vec<f32> = view
            .data()
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        let array = PyArray1::from_vec(py, values).reshape(view.shape().to_vec())?;
        out.set_item(name, array)?;
    }
    let meta_path = folder.join("checkpoint.json");
    let text = std::fs::read_to_string(&meta_path)
        .map_err(|e| bad(format!("{}: {e}", meta_path.display())))?;
    let meta: Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("{}: not JSON: {e}", meta_path.display())))?;
    Ok((out, json_to_py(py, &meta)?))
}
