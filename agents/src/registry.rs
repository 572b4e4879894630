//! The policy registry: every policy a scenario's `policy:` or `--policy` can name, under one
//! name each, parsed, listed and built here.
//!
//! A built-in's name is its type's own ([`GreedyPolicy::NAME`], [`RandomPolicy::NAME`],
//! [`IndexRule::name`], [`full_power_name`]), so the name a summary reports is the name that
//! selects it; a checkpoint is named by its folder. `full_power+NAME` is Baseline 1 over the
//! built-in `NAME`.

use std::path::Path;

use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;
use serde::{Deserialize, Serialize};

use crate::Policy;
use crate::baselines::{FullPower, GreedyPolicy, RandomPolicy, full_power_name};
use crate::classical::IndexPolicy;
use crate::classical::index::IndexRule;
use crate::generalist::{self, LearnedIndexPolicy, file::IndexFile};
use crate::learned::checkpoint::{self, CheckpointError};

/// Which policy drives the agents.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum PolicySpec {
    /// MODEL.md's age-aware heuristic.
    #[default]
    Greedy,
    /// Uniform random actions.
    Random,
    /// Baseline 1: full power, other decisions random.
    FullPower,
    /// Max-Age-First (Kadota et al. 2018) at every decision.
    MaxAge,
    /// Max-Weight on the drift of `Σ h²`, per remaining bit.
    MaxWeight,
    /// The Whittle index, adapted to multi-slot tasks.
    Whittle,
    /// The age drop per remaining CPU cycle.
    AgeDropPerCycle,
    /// Baseline 1 over another policy: full power, its other decisions kept.
    FullPowerOf(Box<PolicySpec>),
    /// A trained checkpoint folder (from `ntnsim train` or `ntnsim export`).
    Checkpoint(String),
    /// A learned index (`crate::generalist`): a folder holding `index.json`, or the name of
    /// a shipped one (`generalist`).
    LearnedIndex(String),
    /// A policy ntnsim ships, by name (`paper-shared`): the files of `policies/NAME/`,
    /// compiled in, so it runs away from the repository.
    Shipped(String),
}

/// An argument that names no policy.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "expected {}, full_power+NAME (Baseline 1 over a built-in), a shipped policy ({}), a checkpoint folder (one holding checkpoint.json, as `ntnsim train` and `ntnsim export` write) or a learned-index folder (one holding index.json, as `ntnsim train-generalist` writes), got {argument:?}",
    PolicySpec::built_in_names().join(", "),
    ntnsim_shipped::policy_names().join(", ")
)]
pub struct UnknownPolicy {
    /// What was given.
    pub argument: String,
}

/// The built-in policies, in the order `--policy`'s help lists them.
const BUILT_IN: [PolicySpec; 7] = [
    PolicySpec::Greedy,
    PolicySpec::Random,
    PolicySpec::FullPower,
    PolicySpec::MaxAge,
    PolicySpec::MaxWeight,
    PolicySpec::Whittle,
    PolicySpec::AgeDropPerCycle,
];

impl PolicySpec {
    /// Every built-in policy.
    pub fn built_in() -> &'static [PolicySpec] {
        &BUILT_IN
    }

    /// Every built-in's name, as `--policy` takes it.
    pub fn built_in_names() -> Vec<String> {
        BUILT_IN.iter().map(PolicySpec::name).collect()
    }

    /// The policy's one name: what `--policy` takes to select it, and, for a built-in, what
    /// the built policy reports ([`Policy::name`]). A checkpoint's is its folder.
    pub fn name(&self) -> String {
        let rule = |r: IndexRule| r.name().to_owned();
        match self {
            PolicySpec::Greedy => GreedyPolicy::NAME.to_owned(),
            PolicySpec::Random => RandomPolicy::NAME.to_owned(),
            PolicySpec::FullPower => full_power_name(RandomPolicy::NAME),
            PolicySpec::MaxAge => rule(IndexRule::MaxAge),
            PolicySpec::MaxWeight => rule(IndexRule::MaxWeight),
            PolicySpec::Whittle => rule(IndexRule::Whittle),
            PolicySpec::AgeDropPerCycle => rule(IndexRule::AgeDropPerCycle),
            PolicySpec::FullPowerOf(inner) => full_power_name(&inner.name()),
            PolicySpec::Checkpoint(path) | PolicySpec::LearnedIndex(path) => path.clone(),
            PolicySpec::Shipped(name) => name.clone(),
        }
    }

    /// The built-in named `name` (`full_power+NAME` composing Baseline 1 with the built-in
    /// `NAME`; over random, that is Baseline 1 itself), if there is one.
    pub fn built_in_named(name: &str) -> Option<PolicySpec> {
        let plain = |n: &str| BUILT_IN.iter().find(|spec| spec.name() == n).cloned();
        if let Some(spec) = plain(name) {
            return Some(spec);
        }
        let inner = plain(name.strip_prefix("full_power+")?)?;
        Some(match inner {
            PolicySpec::Random => PolicySpec::FullPower,
            other => PolicySpec::FullPowerOf(Box::new(other)),
        })
    }

    /// `--policy`'s parser: a built-in's name, a folder that holds a checkpoint, or a shipped
    /// policy's name (a folder of that name wins: it is what the user has at hand).
    pub fn parse(argument: &str) -> Result<PolicySpec, UnknownPolicy> {
        if let Some(spec) = PolicySpec::built_in_named(argument) {
            return Ok(spec);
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
            PolicySpec::FullPowerOf(inner) => inner.check_fits(cfg),
            PolicySpec::Checkpoint(_) | PolicySpec::Shipped(_) => self.load()?.check_fits(cfg),
            PolicySpec::LearnedIndex(name) => load_index(name).map(|_| ()),
            _ => Ok(()),
        }
    }

    /// The policy, built for `env`'s agents (a checkpoint is loaded and checked against them).
    pub fn build(&self, env: &Env) -> Result<Box<dyn Policy>, CheckpointError> {
        let index = |rule| -> Box<dyn Policy> { Box::new(IndexPolicy::new(rule)) };
        Ok(match self {
            PolicySpec::Greedy => Box::new(GreedyPolicy::default()),
            PolicySpec::Random => Box::new(RandomPolicy::default()),
            PolicySpec::FullPower => Box::new(FullPower::new(RandomPolicy::default())),
            PolicySpec::MaxAge => index(IndexRule::MaxAge),
            PolicySpec::MaxWeight => index(IndexRule::MaxWeight),
            PolicySpec::Whittle => index(IndexRule::Whittle),
            PolicySpec::AgeDropPerCycle => index(IndexRule::AgeDropPerCycle),
            PolicySpec::FullPowerOf(inner) => Box::new(FullPower::new(inner.build(env)?)),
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
