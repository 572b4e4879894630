//! Regime suites: named worlds, each a scenario with `--set` overrides, in one RON file
//! (`suites/regimes.ron`). `ntnsim suite` plays every policy against every
//! classical scheduler and the bound in each ([`table`]); `ntnsim train-generalist` trains one
//! learned index over the regimes marked `train: true` ([`training`]) and keeps the others
//! as held-out worlds.
//!
//! ```ron
//! (
//!     name: "regimes",
//!     regimes: [
//!         (name: "paper", scenario: "paper.ron"),
//!         (name: "users-10", scenario: "paper.ron", set: ["world.users.count=10"]),
//!         (name: "fixed", scenario: "paper.ron", set: ["world.mode=Fixed"], train: false),
//!     ],
//! )
//! ```
//!
//! A regime's `scenario` is a path relative to the suite file's folder, or a shipped
//! scenario's name; its own `sweep` is ignored (a regime is one world).

pub mod table;
pub mod training;
pub mod workers;

use std::path::{Path, PathBuf};

use ntnsim_agents::generalist::es::{EsConfig, TrainingWorld};
use serde::{Deserialize, Serialize};

use crate::output::OutputError;
use crate::run::RunError;
use crate::scenario::{Scenario, ScenarioError, parse_ron, read_text, resolve};

/// One regime as the file gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegimeSpec {
    /// Its name (unique in the suite; letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// Its scenario: a path relative to the suite file's folder, or a shipped scenario's name.
    pub scenario: String,
    /// `--set` overrides, applied in order.
    #[serde(default)]
    pub set: Vec<String>,
    /// Whether a generalist trains in it (`false`: held out, evaluated only).
    #[serde(default = "yes")]
    pub train: bool,
    /// What it is for.
    #[serde(default)]
    pub description: String,
}

fn yes() -> bool {
    true
}

/// How `ntnsim train-generalist` trains over the suite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainingSpec {
    /// The master seed of the search (its noise and its initial weights).
    pub seed: u64,
    /// Generations (1 to 100 000).
    pub generations: u64,
    /// Validate (and keep the best weights) every this many generations (1 to 100 000).
    pub validate_every: u64,
    /// Validation seeds per training regime (1 to 1 000).
    pub validation_seeds: u64,
}

impl Default for TrainingSpec {
    fn default() -> Self {
        TrainingSpec {
            seed: 1,
            generations: 300,
            validate_every: 10,
            validation_seeds: 4,
        }
    }
}

/// A suite file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// The suite's name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// The regimes, in the order tables list them.
    pub regimes: Vec<RegimeSpec>,
    /// The search's settings.
    #[serde(default)]
    pub generalist: EsConfig,
    /// The training's length and validation.
    #[serde(default)]
    pub training: TrainingSpec,
}

/// A regime, resolved.
#[derive(Debug, Clone)]
pub struct Regime {
    /// Its name.
    pub name: String,
    /// Its scenario, overrides applied and validated.
    pub scenario: Scenario,
    /// Whether a generalist trains in it.
    pub train: bool,
    /// What it is for.
    pub description: String,
}

/// A suite, every regime resolved.
#[derive(Debug, Clone)]
pub struct Suite {
    /// The file as read.
    pub file: SuiteFile,
    /// Its text (a training folder keeps a copy).
    pub text: String,
    /// Its regimes, in file order.
    pub regimes: Vec<Regime>,
    /// The digest of the file's contents (FNV-1a of its canonical JSON), for provenance.
    pub digest: String,
}

/// Why a suite could not be used (all bad input).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SuiteError {
    /// The file itself: unreadable or a syntax error.
    #[error(transparent)]
    File(#[from] ScenarioError),
    /// Values of the suite file out of range (all of them).
    #[error("{file}: invalid suite:\n{}", .issues.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// The suite file.
        file: String,
        /// Every problem, with its path.
        issues: Vec<ntnsim_models::validate::Issue>,
    },
    /// A regime's scenario does not resolve.
    #[error("{file}: regime {index} ({name:?}): {source}")]
    Regime {
        /// The suite file.
        file: String,
        /// The regime's position, from 0.
        index: usize,
        /// Its name.
        name: String,
        /// What its scenario said.
        source: Box<ScenarioError>,
    },
}

/// Why a generalist training stopped (the folder or a world: see [`crate::blame`]).
#[derive(Debug, thiserror::Error)]
pub enum GeneralistError {
    /// The folder.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A world or a policy.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A file of the workers' exchange that is another suite's or not the exchange's (bad
    /// input).
    #[error("{path}: {reason}")]
    Exchange {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The other side of the exchange did not answer in time (a failure).
    #[error("{0}")]
    Workers(String),
    /// A `--resume` that cannot continue (bad input).
    #[error("{path}: cannot resume: {reason}")]
    Resume {
        /// The state file.
        path: String,
        /// Why.
        reason: String,
    },
}

impl Suite {
    /// Reads `path` and resolves every regime (each refused beyond `memory_limit_bytes`).
    pub fn load(path: &Path, memory_limit_bytes: u128) -> Result<Suite, SuiteError> {
        let label = path.display().to_string();
        let text = read_text(path)?;
        let file: SuiteFile = parse_ron(&text, &label)?;
        check_file(&file, &label)?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let regimes = file
            .regimes
            .iter()
            .enumerate()
            .map(|(index, r)| {
                let scenario = resolve(
                    &scenario_path(folder, &r.scenario),
                    &r.set,
                    None,
                    memory_limit_bytes,
                )
                .map_err(|e| SuiteError::Regime {
                    file: label.clone(),
                    index,
                    name: r.name.clone(),
                    source: Box::new(e),
                })?;
                Ok(Regime {
                    name: r.name.clone(),
                    scenario,
                    train: r.train,
                    description: r.description.clone(),
                })
            })
            .collect::<Result<Vec<_>, SuiteError>>()?;
        let canonical = serde_json::to_vec(&file).unwrap_or_default();
        let digest = format!(
            "{:016x}",
            ntnsim_engine::streams::fnv1a(0xcbf2_9ce4_8422_2325, &canonical)
        );
        Ok(Suite {
            file,
            text,
            regimes,
            digest,
        })
    }

    /// The regimes a generalist trains in.
    pub fn training_regimes(&self) -> impl Iterator<Item = &Regime> {
        self.regimes.iter().filter(|r| r.train)
    }

    /// The training regimes as the search plays them (each with its scenario's seeds).
    pub(crate) fn training_worlds(&self) -> Vec<TrainingWorld> {
        self.training_regimes()
            .map(|r| TrainingWorld {
                name: r.name.clone(),
                world: r.scenario.world.clone(),
                seeds: ntnsim_engine::SeedPlan::new(r.scenario.seed),
            })
            .collect()
    }
}

/// A regime's scenario: the file beside the suite if there is one, else the name as given
/// (a shipped scenario's).
fn scenario_path(folder: &Path, scenario: &str) -> PathBuf {
    let beside = folder.join(scenario);
    if beside.exists() {
        beside
    } else {
        PathBuf::from(scenario)
    }
}

/// Every problem of the file's own fields, all at once.
fn check_file(file: &SuiteFile, label: &str) -> Result<(), SuiteError> {
    let mut issues = Vec::new();
    let mut push = |path: String, message: String| {
        issues.push(ntnsim_models::validate::Issue { path, message });
    };
    if file.regimes.is_empty() {
        push("regimes".into(), "must list at least one regime".into());
    }
    for (i, r) in file.regimes.iter().enumerate() {
        let ok = !r.name.is_empty()
            && r.name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !ok {
            push(
                format!("regimes[{i}].name"),
                format!("must be letters, digits, '-', '_' or '.', got {:?}", r.name),
            );
        }
        if file.regimes[..i].iter().any(|o| o.name == r.name) {
            push(
                format!("regimes[{i}].name"),
                format!("{:?} is named twice", r.name),
            );
        }
    }
    for (field, range, value) in file.generalist.problems() {
        push(
            format!("generalist.{field}"),
            format!("must be {range}, got {value}"),
        );
    }
    let t = &file.training;
    for (field, max, value) in [
        ("generations", 100_000, t.generations),
        ("validate_every", 100_000, t.validate_every),
        ("validation_seeds", 1_000, t.validation_seeds),
    ] {
        if value == 0 || value > max {
            push(
                format!("training.{field}"),
                format!("must be 1 to {max}, got {value}"),
            );
        }
    }
    if issues.is_empty() {
        Ok(())
    } else {
        Err(SuiteError::Invalid {
            file: label.to_owned(),
            issues,
        })
    }
}
