//! The policy registry: every policy a scenario's `policy:` or `--policy` can name, under one
//! name each, parsed, listed and built here.
//!
//! The built-in policies are one table, [`BUILT_INS`]: each entry holds everything the
//! registry knows of a policy — the name `--policy` takes and the built policy reports, its
//! name in a scenario file, a line of help, its role (which decides where `compare` and
//! `suite` list it) and how it is built. Adding a built-in policy is adding one entry. A
//! checkpoint is named by its folder, a shipped policy by its name; `full_power+NAME` is
//! Baseline 1 over the policy `NAME`.

use std::path::Path;
use std::sync::OnceLock;

use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;

use crate::Policy;
use crate::baselines::{
    BASELINE_ONE_NAME, CENTROID_PREFIX, CentroidFlight, FULL_POWER_PREFIX, FullPower, GreedyPolicy,
    NoisePolicy, RandomPolicy, ZeroPolicy, full_power_name,
};
use crate::classical::IndexPolicy;
use crate::classical::index::IndexRule;
use crate::generalist::{self, LearnedIndexPolicy, file::IndexFile};
use crate::learned::checkpoint::{self, CheckpointError};
use crate::optimiser::Optimiser;

mod serde_form;

/// Where the studies list a built-in policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A classical scheduler (greedy among them): the yardstick `compare` and every regime of
    /// a suite hold a policy to, in the table's order.
    Classical,
    /// A per-slot optimiser: in `compare`'s default list after the classical schedulers,
    /// measured against them (not one of the yardsticks).
    Optimiser,
    /// A trivial baseline (random, Baseline 1): in `compare`'s default list last.
    Trivial,
}

/// One built-in policy: every fact the registry has of it.
#[derive(Debug, Clone, Copy)]
pub struct BuiltIn {
    /// The name `--policy` takes and the built policy reports ([`Policy::name`]).
    pub name: &'static str,
    /// Its name in a scenario file (`policy: MaxAge`).
    pub scenario_name: &'static str,
    /// One line of help.
    pub summary: &'static str,
    /// Where the studies list it.
    pub role: Role,
    /// The policy, built.
    pub build: fn() -> Box<dyn Policy>,
}

impl PartialEq for BuiltIn {
    fn eq(&self, other: &BuiltIn) -> bool {
        self.name == other.name
    }
}

impl Eq for BuiltIn {}

/// Every built-in policy, in the order `--policy`'s help and the studies list them.
pub const BUILT_INS: &[BuiltIn] = &[
    BuiltIn {
        name: GreedyPolicy::NAME,
        scenario_name: "Greedy",
        summary: "MODEL.md's age-aware heuristic",
        role: Role::Classical,
        build: || Box::new(GreedyPolicy::default()),
    },
    BuiltIn {
        name: RandomPolicy::NAME,
        scenario_name: "Random",
        summary: "uniform random actions",
        role: Role::Trivial,
        build: || Box::new(RandomPolicy::default()),
    },
    BuiltIn {
        name: BASELINE_ONE_NAME,
        scenario_name: "FullPower",
        summary: "Baseline 1: full power, other decisions random",
        role: Role::Trivial,
        build: || Box::new(FullPower::new(RandomPolicy::default())),
    },
    BuiltIn {
        name: ZeroPolicy::NAME,
        scenario_name: "Zero",
        summary: "every action value 0, the middle of its range",
        role: Role::Trivial,
        build: || Box::new(ZeroPolicy),
    },
    BuiltIn {
        name: NoisePolicy::NAME,
        scenario_name: "Noise",
        summary: "every action value N(0, 0.1²): small noise around zero",
        role: Role::Trivial,
        build: || Box::new(NoisePolicy::default()),
    },
    BuiltIn {
        name: IndexRule::MaxAge.name(),
        scenario_name: "MaxAge",
        summary: "Max-Age-First (Kadota et al. 2018) at every decision",
        role: Role::Classical,
        build: || Box::new(IndexPolicy::new(IndexRule::MaxAge)),
    },
    BuiltIn {
        name: IndexRule::MaxWeight.name(),
        scenario_name: "MaxWeight",
        summary: "Max-Weight on the drift of Σ h², per remaining bit",
        role: Role::Classical,
        build: || Box::new(IndexPolicy::new(IndexRule::MaxWeight)),
    },
    BuiltIn {
        name: IndexRule::Whittle.name(),
        scenario_name: "Whittle",
        summary: "the Whittle index, adapted to multi-slot tasks",
        role: Role::Classical,
        build: || Box::new(IndexPolicy::new(IndexRule::Whittle)),
    },
    BuiltIn {
        name: IndexRule::AgeDropPerCycle.name(),
        scenario_name: "AgeDropPerCycle",
        summary: "the age drop per remaining CPU cycle",
        role: Role::Classical,
        build: || Box::new(IndexPolicy::new(IndexRule::AgeDropPerCycle)),
    },
    BuiltIn {
        name: Optimiser::NAME,
        scenario_name: "Optimiser",
        summary: "the resource optimiser: each slot's powers, subchannels, CPU shares and flight solved",
        role: Role::Optimiser,
        build: || Box::new(Optimiser::default()),
    },
];

/// A table of built-in policies and every lookup over it: names, roles, composition with
/// Baseline 1, scenario names. [`PolicySpec`] reads [`Registry::STANDARD`], the table
/// [`BUILT_INS`]; another table (a test's, with one entry more) gets the same lookups.
#[derive(Debug, Clone, Copy)]
pub struct Registry {
    table: &'static [BuiltIn],
}

impl Registry {
    /// The registry of [`BUILT_INS`].
    pub const STANDARD: Registry = Registry { table: BUILT_INS };

    /// The registry of `table`.
    pub const fn new(table: &'static [BuiltIn]) -> Registry {
        Registry { table }
    }

    /// Every entry's name, as `--policy` takes it.
    pub fn names(&self) -> Vec<String> {
        self.table.iter().map(|b| b.name.to_owned()).collect()
    }

    /// The entries of `role`, in order: what `compare` and `suite` list.
    pub fn with_role(&self, role: Role) -> Vec<PolicySpec> {
        self.table
            .iter()
            .filter(|b| b.role == role)
            .map(PolicySpec::BuiltIn)
            .collect()
    }

    /// The entry named `name` (`full_power+NAME` composing Baseline 1 with the entry `NAME`;
    /// over random, that is Baseline 1 itself), if there is one.
    pub fn named(&self, name: &str) -> Option<PolicySpec> {
        let plain = |n: &str| self.table.iter().find(|b| b.name == n);
        if let Some(b) = plain(name) {
            return Some(PolicySpec::BuiltIn(b));
        }
        let inner = plain(name.strip_prefix(FULL_POWER_PREFIX)?)?;
        if inner.name == RandomPolicy::NAME
            && let Some(baseline) = plain(BASELINE_ONE_NAME)
        {
            return Some(PolicySpec::BuiltIn(baseline));
        }
        Some(PolicySpec::FullPowerOf(Box::new(PolicySpec::BuiltIn(
            inner,
        ))))
    }

    /// The entry a scenario file names `name` (`MaxAge`).
    pub fn in_scenario(&self, name: &str) -> Option<&'static BuiltIn> {
        self.table.iter().find(|b| b.scenario_name == name)
    }

    /// Every entry with its line of help: `greedy (MODEL.md's age-aware heuristic), …`.
    pub fn help(&self) -> String {
        let entries: Vec<String> = self
            .table
            .iter()
            .map(|b| format!("{} ({})", b.name, b.summary))
            .collect();
        entries.join(", ")
    }
}

/// Which policy drives the agents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PolicySpec {
    /// A built-in policy, an entry of [`BUILT_INS`].
    BuiltIn(&'static BuiltIn),
    /// Baseline 1 over another policy: full power, its other decisions kept.
    FullPowerOf(Box<PolicySpec>),
    /// The centroid rule's flight over another policy, its other decisions kept
    /// ([`CentroidFlight`]; `centroid+NAME`).
    CentroidFlightOf(Box<PolicySpec>),
    /// A trained checkpoint folder (from `ntnsim train` or `ntnsim export`).
    Checkpoint(String),
    /// A learned index (`crate::generalist`): a folder holding `index.json`, or the name of
    /// a shipped one (`generalist`).
    LearnedIndex(String),
    /// A policy ntnsim ships, by name (`paper-shared`): the files of `policies/NAME/`,
    /// compiled in, so it runs away from the repository.
    Shipped(String),
}

impl PolicySpec {
    /// Whether the policy acts through actor networks (a checkpoint or a shipped policy, alone
    /// or under a composition): what batched evaluation stacks ([`crate::lockstep`]).
    pub fn acts_through_networks(&self) -> bool {
        match self {
            PolicySpec::Checkpoint(_) | PolicySpec::Shipped(_) => true,
            PolicySpec::FullPowerOf(inner) | PolicySpec::CentroidFlightOf(inner) => {
                inner.acts_through_networks()
            }
            PolicySpec::BuiltIn(_) | PolicySpec::LearnedIndex(_) => false,
        }
    }
}

impl Default for PolicySpec {
    /// The first built-in: greedy.
    fn default() -> Self {
        PolicySpec::BuiltIn(&BUILT_INS[0])
    }
}

/// A composition's constructor: the policy over `inner`.
type Compose = fn(Box<PolicySpec>) -> PolicySpec;

/// An argument that names no policy.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "expected {}, full_power+NAME (Baseline 1 over any of these), centroid+NAME (the centroid rule's flight over any of these), a shipped policy ({}), a checkpoint folder (one holding checkpoint.json, as `ntnsim train` and `ntnsim export` write) or a learned-index folder (one holding index.json, as `ntnsim train-generalist` writes), got {argument:?}",
    PolicySpec::built_in_names().join(", "),
    ntnsim_shipped::policy_names().join(", ")
)]
pub struct UnknownPolicy {
    /// What was given.
    pub argument: String,
}

/// The entry of [`BUILT_INS`] named `name`; a name no entry has fails to compile where this
/// runs in a constant (`const { PolicySpec::built_in("max_age") }`).
const fn entry(name: &str) -> &'static BuiltIn {
    let mut i = 0;
    while i < BUILT_INS.len() {
        if same(BUILT_INS[i].name.as_bytes(), name.as_bytes()) {
            return &BUILT_INS[i];
        }
        i += 1;
    }
    panic!("no built-in policy of this name")
}

/// Byte-wise equality, in a constant.
const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

impl PolicySpec {
    /// The built-in named `name`, for code that names one: write it in a constant
    /// (`const { PolicySpec::built_in("max_age") }`) so that a wrong name fails to compile.
    pub const fn built_in(name: &str) -> PolicySpec {
        PolicySpec::BuiltIn(entry(name))
    }

    /// Every built-in policy.
    pub fn built_ins() -> impl Iterator<Item = PolicySpec> {
        BUILT_INS.iter().map(PolicySpec::BuiltIn)
    }

    /// The built-ins of `role`, in the table's order.
    pub fn with_role(role: Role) -> Vec<PolicySpec> {
        Registry::STANDARD.with_role(role)
    }

    /// Every built-in's name, as `--policy` takes it.
    pub fn built_in_names() -> Vec<String> {
        Registry::STANDARD.names()
    }

    /// The policy's one name: what `--policy` takes to select it, and, for a built-in, what
    /// the built policy reports ([`Policy::name`]). A checkpoint's is its folder.
    pub fn name(&self) -> String {
        match self {
            PolicySpec::BuiltIn(b) => b.name.to_owned(),
            PolicySpec::FullPowerOf(inner) => full_power_name(&inner.name()),
            PolicySpec::CentroidFlightOf(inner) => format!("{CENTROID_PREFIX}{}", inner.name()),
            PolicySpec::Checkpoint(path) | PolicySpec::LearnedIndex(path) => path.clone(),
            PolicySpec::Shipped(name) => name.clone(),
        }
    }

    /// The built-in named `name` (`full_power+NAME` composing Baseline 1 with the built-in
    /// `NAME`; over random, that is Baseline 1 itself), if there is one.
    pub(crate) fn built_in_named(name: &str) -> Option<PolicySpec> {
        Registry::STANDARD.named(name)
    }

    /// `--policy`'s parser: a built-in's name, a folder that holds a checkpoint, or a shipped
    /// policy's name (a folder of that name wins: it is what the user has at hand).
    pub fn parse(argument: &str) -> Result<PolicySpec, UnknownPolicy> {
        if let Some(spec) = PolicySpec::built_in_named(argument) {
            return Ok(spec);
        }
        // A composition over any policy (a folder of that name wins, as below).
        let compositions: [(&str, Compose); 2] = [
            (CENTROID_PREFIX, PolicySpec::CentroidFlightOf),
            (FULL_POWER_PREFIX, PolicySpec::FullPowerOf),
        ];
        for (prefix, compose) in compositions {
            if let Some(inner) = argument.strip_prefix(prefix)
                && !Path::new(argument).exists()
            {
                let inner = PolicySpec::parse(inner).map_err(|_| UnknownPolicy {
                    argument: argument.to_owned(),
                })?;
                return Ok(compose(Box::new(inner)));
            }
        }
        if Path::new(argument).join("checkpoint.json").is_file() {
            return Ok(PolicySpec::Checkpoint(argument.to_owned()));
        }
        if Path::new(argument)
            .join(generalist::file::FILE_NAME)
            .is_file()
            || (!Path::new(argument).exists() && ntnsim_shipped::index_policy(argument).is_some())
        {
            return Ok(PolicySpec::LearnedIndex(argument.to_owned()));
        }
        if ntnsim_shipped::policy(argument).is_some() {
            return Ok(PolicySpec::Shipped(argument.to_owned()));
        }
        Err(UnknownPolicy {
            argument: argument.to_owned(),
        })
    }

    /// Whether the policy can play a world of `cfg` (a built-in can; a checkpoint must load and
    /// fit its agents), without building the world: what `check` refuses, a run would.
    pub fn check_fits(&self, cfg: &WorldConfig) -> Result<(), CheckpointError> {
        match self {
            PolicySpec::FullPowerOf(inner) | PolicySpec::CentroidFlightOf(inner) => {
                inner.check_fits(cfg)
            }
            PolicySpec::Checkpoint(_) | PolicySpec::Shipped(_) => self.load()?.check_fits(cfg),
            PolicySpec::LearnedIndex(name) => load_index(name).map(|_| ()),
            PolicySpec::BuiltIn(_) => Ok(()),
        }
    }

    /// The policy, built for `env`'s agents (a checkpoint is loaded and checked against them).
    pub fn build(&self, env: &Env) -> Result<Box<dyn Policy>, CheckpointError> {
        Ok(match self {
            PolicySpec::BuiltIn(b) => (b.build)(),
            PolicySpec::FullPowerOf(inner) => Box::new(FullPower::new(inner.build(env)?)),
            PolicySpec::CentroidFlightOf(inner) => Box::new(CentroidFlight::new(inner.build(env)?)),
            PolicySpec::Checkpoint(_) | PolicySpec::Shipped(_) => {
                Box::new(self.load()?.policy_for(env)?)
            }
            PolicySpec::LearnedIndex(name) => {
                Box::new(LearnedIndexPolicy::new(name.clone(), load_index(name)?.net))
            }
        })
    }

    /// The checkpoint a learned spec names, read (a folder's files, or a shipped policy's).
    fn load(&self) -> Result<checkpoint::Loaded, CheckpointError> {
        match self {
            PolicySpec::Shipped(name) => match ntnsim_shipped::policy(name) {
                Some(p) => checkpoint::load_shipped(p),
                None => Err(CheckpointError::Io {
                    path: Path::new("shipped").join(name),
                    reason: format!(
                        "no shipped policy of this name (shipped: {})",
                        ntnsim_shipped::policy_names().join(", ")
                    ),
                }),
            },
            PolicySpec::Checkpoint(path) => checkpoint::load(Path::new(path)),
            other => Err(CheckpointError::Io {
                path: Path::new(&other.name()).to_owned(),
                reason: "a built-in policy has no checkpoint".into(),
            }),
        }
    }
}

/// The names a scenario file's `policy:` takes, in order: every built-in's, then the
/// composed and learned forms (what a misspelt one is told).
fn scenario_names() -> &'static [&'static str] {
    static NAMES: OnceLock<Vec<&'static str>> = OnceLock::new();
    NAMES.get_or_init(|| {
        let mut names: Vec<&'static str> = BUILT_INS.iter().map(|b| b.scenario_name).collect();
        names.extend(serde_form::COMPOSED);
        names
    })
}

/// The learned index `name` names: its folder's `index.json`, or the shipped one of that name.
fn load_index(name: &str) -> Result<IndexFile, CheckpointError> {
    let folder = Path::new(name);
    if folder.exists() {
        return IndexFile::load(folder);
    }
    match ntnsim_shipped::index_policy(name) {
        Some(p) => IndexFile::parse(p.index, &Path::new("shipped").join(name).join("index.json")),
        None => Err(CheckpointError::Io {
            path: folder.join(generalist::file::FILE_NAME),
            reason: "no such folder, and no shipped learned index of this name".into(),
        }),
    }
}
