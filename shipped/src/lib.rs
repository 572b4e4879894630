//! # ntnsim-shipped: what ntnsim ships, by name
//!
//! The repository's scenarios (`scenarios/*.ron`) and trained policies (`policies/NAME/` with
//! its `checkpoint.json` and `weights.safetensors`), compiled in by `build.rs`, so that an
//! installed binary or Python wheel — away from the repository — can run `paper` with
//! `paper-shared`. Nothing here parses them: the scenario and checkpoint readers do, as they
//! would the files.

#![warn(missing_docs)]

/// A shipped scenario: its name (the file's stem) and its RON text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedScenario {
    /// The file's stem: `paper` for `scenarios/paper.ron`.
    pub name: &'static str,
    /// The RON text.
    pub text: &'static str,
}

/// A shipped policy: its folder's name, its metadata and its weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedPolicy {
    /// The folder's name: `paper-shared` for `policies/paper-shared/`.
    pub name: &'static str,
    /// `checkpoint.json`'s text.
    pub checkpoint: &'static str,
    /// `weights.safetensors`'s bytes.
    pub weights: &'static [u8],
}

/// A shipped learned-index policy (`policies/NAME/index.json`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedIndex {
    /// The folder's name: `generalist` for `policies/generalist/`.
    pub name: &'static str,
    /// `index.json`'s text.
    pub index: &'static str,
}

include!(concat!(env!("OUT_DIR"), "/shipped.rs"));

/// The shipped scenario `name` (a file's stem, with or without `.ron`).
pub fn scenario(name: &str) -> Option<&'static ShippedScenario> {
    let stem = name.strip_suffix(".ron").unwrap_or(name);
    SCENARIOS.iter().find(|s| s.name == stem)
}

/// The shipped policy `name`.
pub fn policy(name: &str) -> Option<&'static ShippedPolicy> {
    POLICIES.iter().find(|p| p.name == name)
}

/// The shipped learned-index policy `name`.
pub fn index_policy(name: &str) -> Option<&'static ShippedIndex> {
    INDEX_POLICIES.iter().find(|p| p.name == name)
}

/// Every shipped scenario's name, in order.
pub fn scenario_names() -> Vec<&'static str> {
    SCENARIOS.iter().map(|s| s.name).collect()
}

/// Every shipped policy's name, in order.
pub fn policy_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = POLICIES.iter().map(|p| p.name).collect();
    names.extend(INDEX_POLICIES.iter().map(|p| p.name));
    names.sort_unstable();
    names
}
