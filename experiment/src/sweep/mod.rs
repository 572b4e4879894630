//! Parameter sweeps: the Cartesian product of a scenario's axes, replicated, run in
//! parallel, resumable, and splittable into shards that `merge` joins.
//!
//! Run `i`'s seed comes from the [`ntnsim_engine::SeedPlan`] ([`expand`]) and its record goes
//! to `runs/run-<i>.json` (atomically), so the results are the same bytes whatever the thread
//! count, the shard or the number of interruptions. `sweep.csv` (and `paired.csv`, the plot)
//! are always rebuilt from the run files, in index order.
//!
//! | step | module |
//! |---|---|
//! | the runs of a sweep, their seeds and scenarios | `expand` |
//! | one shard of them (`--shard i/n`) | `shard` |
//! | a run's record file, written and read back checked | `records` |
//! | claiming a folder, running what is left, finishing | `execute` |
//! | `sweep.csv` from the records | `table` |
//! | `paired.csv` of a paired sweep | `paired` |
//! | the sweep's plot | `plot` |
//! | joining shard folders | `merge` |

mod execute;
mod expand;
mod merge;
mod paired;
pub mod plan;
mod plot;
mod records;
mod shard;
mod table;

use serde::{Deserialize, Serialize};

pub use execute::{Prepared, execute, finish, prepare, run_sweep};
pub use expand::{expand, point_scenario};
pub use merge::merge;
pub use records::read_records;
pub use shard::Shard;
pub use table::refresh;

use crate::output::OutputError;
use crate::run::Summary;
use crate::scenario::ScenarioError;

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPoint {
    /// Its index in the sweep (axes outermost first, replications innermost).
    pub index: usize,
    /// Its replication number.
    pub replication: u32,
    /// Its seed.
    pub seed: u64,
    /// The value of each axis (numbers, booleans, strings, policies: whatever the axis' path
    /// takes).
    pub values: Vec<serde_json::Value>,
}

/// What a run of a sweep leaves in `runs/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRecord {
    /// The point.
    pub point: SweepPoint,
    /// The digest of the sweep's base scenario, so that runs of another sweep are never mixed in.
    pub sweep_digest: String,
    /// The run's summary.
    #[serde(serialize_with = "records::keys_sorted")]
    pub summary: Summary,
}

/// Errors of a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario is unusable (bad input).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The folder holds another sweep, or shards do not fit together (bad input).
    #[error("{0}")]
    Mismatch(String),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A run failed.
    #[error("run {index}: {message}")]
    Run {
        /// Which run.
        index: usize,
        /// What went wrong.
        message: String,
    },
    /// The worker threads could not be started.
    #[error(transparent)]
    Threads(#[from] crate::threads::ThreadPoolError),
}

/// An axis value as a table or a label shows it: a string as itself, anything else as JSON.
pub(crate) fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}
