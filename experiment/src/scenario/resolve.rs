//! A scenario as every front end takes it: read from its file, `--set` overrides applied, the
//! seed replaced if asked, validated, and checked against the memory limit. The command line
//! and the Python package both go through [`resolve`], so a bad scenario gets the same
//! located message from either.

use std::path::Path;

use super::{Scenario, ScenarioError};

/// Loads `path`, applies `sets` (`PATH=VALUE`, JSON values, bare words are strings), replaces
/// the seed with `seed` if given, validates, and refuses a world whose memory estimate exceeds
/// `memory_limit_bytes`.
pub fn resolve(
    path: &Path,
    sets: &[String],
    seed: Option<u64>,
    memory_limit_bytes: u128,
) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let mut s = Scenario::load(path)?;
    s = s.apply_sets(sets).map_err(|e| match e {
        ScenarioError::Override(m) => ScenarioError::Override(format!("{file}: --set {m}")),
        other => other,
    })?;
    if let Some(seed) = seed {
        s.seed = seed;
    }
    s.validate(&file)?;
    if let Some(issue) = s.memory_issue(memory_limit_bytes) {
        return Err(ScenarioError::Invalid {
            file,
            issues: vec![issue],
        });
    }
    Ok(s)
}
