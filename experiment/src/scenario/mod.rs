//! Scenario files: one RON file describes a whole experiment.
//!
//! A [`Scenario`] holds a seed, the world (every field defaulting to MODEL.md's paper scenario),
//! the policy, what to record and, optionally, a sweep. Loading reports a syntax error with the
//! file, line and column; validation reports every bad value at once with its path and the
//! allowed range (`checks`). `--set path=value` overrides any field before validation
//! (`overrides`). Every front end — the command line, the Python package — takes a scenario
//! through [`resolve`]: read, overridden, validated, its memory estimated.

mod checks;
mod overrides;
mod resolve;

use std::path::Path;

pub use ntnsim_agents::PolicySpec;
use ntnsim_models::validate::Issue;
use ntnsim_models::world::WorldConfig;
use serde::{Deserialize, Serialize};

pub use resolve::{Source, resolve, resolve_source};

/// The largest scenario file read (16 MiB).
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// What a run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordConfig {
    /// The per-slot CSV (one row per slot and entity).
    pub per_slot: bool,
    /// PNG and SVG plots.
    pub plots: bool,
    /// An event trace, `trace.jsonl`: one JSON object per delivered event.
    pub trace: bool,
    /// At most this many events in the trace.
    pub trace_limit: usize,
}

impl Default for RecordConfig {
    fn default() -> Self {
        RecordConfig {
            per_slot: true,
            plots: true,
            trace: false,
            trace_limit: 1_000_000,
        }
    }
}

/// One swept parameter: a path into the scenario and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// A dotted path, e.g. `"world.uavs.cpu.cycles_per_slot"`.
    pub path: String,
    /// The values it takes (numbers, booleans, or strings for enum variants like `"Fixed"`).
    pub values: Vec<serde_json::Value>,
}

/// How a sweep seeds its runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SeedScheme {
    /// Every run its own seed, `derive_seed(seed, run index)`: independent samples.
    #[default]
    PerRun,
    /// Every point of replication `r` on the seed `derive_seed(seed, r)` (common random
    /// numbers, OMNeT++'s `seed-set = ${repetition}`): two policies or parameter values at one
    /// replication face the same channels, arrivals and motion, so their difference is paired.
    PerReplication,
}

/// A parameter sweep: the Cartesian product of the axes, each point replicated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepSpec {
    /// The axes, outermost first.
    pub axes: Vec<Axis>,
    /// Runs per point.
    pub replications: u32,
    /// How the runs are seeded.
    pub seeds: SeedScheme,
}

impl Default for SweepSpec {
    fn default() -> Self {
        SweepSpec {
            axes: Vec::new(),
            replications: 1,
            seeds: SeedScheme::PerRun,
        }
    }
}

/// A whole experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// A short name, used for the default result folder.
    pub name: String,
    /// What it is for.
    pub description: String,
    /// The master seed.
    pub seed: u64,
    /// The world (defaults: MODEL.md's paper scenario).
    pub world: WorldConfig,
    /// The policy.
    pub policy: PolicySpec,
    /// What to record.
    pub record: RecordConfig,
    /// A sweep, for `ntnsim sweep`.
    pub sweep: Option<SweepSpec>,
    /// Hyperparameters of the learned agents, for `ntnsim train` (defaults: the paper's).
    pub learn: ntnsim_agents::learned::config::LearnConfig,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "scenario".into(),
            description: String::new(),
            seed: 1,
            world: WorldConfig::default(),
            policy: PolicySpec::default(),
            record: RecordConfig::default(),
            sweep: None,
            learn: ntnsim_agents::learned::config::LearnConfig::default(),
        }
    }
}

/// Why a scenario could not be used. Every variant is bad input (exit code 2).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Read {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// A syntax or type error, with its position.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// Values out of range (all of them).
    #[error("{file}: invalid scenario:\n{}", .issues.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// The file.
        file: String,
        /// Every problem, with its path.
        issues: Vec<Issue>,
    },
    /// A `--set` or sweep override that does not fit.
    #[error("{0}")]
    Override(String),
}

/// Reads a RON file of ntnsim's (a scenario, a suite) as text; one over
/// [`MAX_SCENARIO_BYTES`] is refused without reading it all.
pub(crate) fn read_text(path: &Path) -> Result<String, ScenarioError> {
    use std::io::Read;
    let file = path.display().to_string();
    let read_error = |e: std::io::Error| ScenarioError::Read {
        file: file.clone(),
        reason: e.to_string(),
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_SCENARIO_BYTES + 1).read_to_end(&mut bytes))
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(ScenarioError::Read {
            file,
            reason: format!(
                "larger than {} MiB; a scenario file is a few kilobytes",
                MAX_SCENARIO_BYTES >> 20
            ),
        });
    }
    String::from_utf8(bytes).map_err(|e| ScenarioError::Read {
        file: file.clone(),
        reason: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })
}

/// Parses RON `text` (a scenario's, a suite's) with ntnsim's options; `file` names it in
/// errors, with the line and column.
pub(crate) fn parse_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, ScenarioError> {
    // A byte-order mark is not part of the RON; editors on some systems add one.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(text)
        .map_err(|e: ron::error::SpannedError| ScenarioError::Syntax {
            file: file.to_owned(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: match e.code {
                ron::error::Error::ExceededRecursionLimit => {
                    "nested deeper than a scenario can be (more than 128 levels)".to_owned()
                }
                code => code.to_string(),
            },
        })
}

/// The most runs one sweep may expand to.
pub(crate) const MAX_SWEEP_RUNS: usize = 1_000_000;

impl Scenario {
    /// Parses RON `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        parse_ron(text, file)
    }

    /// Parses JSON `text` of the scenario's structure (what a Python dict becomes; every
    /// field optional, enums as `{"Variant": {...}}` or `"Variant"`); `label` names it in
    /// errors.
    pub fn parse_json(text: &str, label: &str) -> Result<Scenario, ScenarioError> {
        serde_json::from_str(text).map_err(|e| ScenarioError::Syntax {
            file: label.to_owned(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })
    }

    /// Reads and parses a scenario file (not yet validated); a file over
    /// [`MAX_SCENARIO_BYTES`] is refused without reading it all.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Scenario::parse(&read_text(path)?, &path.display().to_string())
    }

    /// The scenario as RON with every default filled in.
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .indentor("  ".to_owned());
        ron::ser::to_string_pretty(self, config)
            .unwrap_or_else(|e| format!("// cannot serialize: {e}\n"))
    }

    /// A 64-bit digest (FNV-1a over the resolved RON), naming the exact experiment.
    pub fn digest(&self) -> String {
        let h = ntnsim_engine::fnv1a(ntnsim_engine::FNV_OFFSET, self.to_ron().as_bytes());
        format!("{h:016x}")
    }
}
