//! A scenario as every front end takes it: read from its file (or, where no such file is, the
//! shipped scenario of that name, or given as RON or JSON text), `--set` overrides applied,
//! the seed replaced if asked, validated, and checked against the memory limit. The command
//! line and the Python package both go through [`resolve`], so a bad scenario gets the same
//! located message from either.

use std::path::Path;

use super::{Scenario, ScenarioError};

/// Where a scenario comes from.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// A file; or, if there is none at that path, the shipped scenario of that name (`paper`,
    /// `paper.ron`: [`ntnsim_shipped`]).
    Path(&'a Path),
    /// RON text, named `label` in errors.
    Ron {
        /// The text.
        text: &'a str,
        /// What errors call it.
        label: &'a str,
    },
    /// JSON text of the same structure (a Python dict), named `label` in errors.
    Json {
        /// The text.
        text: &'a str,
        /// What errors call it.
        label: &'a str,
    },
}

impl Source<'_> {
    /// The scenario, parsed (not yet validated), and the name its errors give it.
    fn parse(self) -> Result<(Scenario, String), ScenarioError> {
        match self {
            Source::Path(path) => {
                let stem = path.to_str().unwrap_or_default();
                match ntnsim_shipped::scenario(stem) {
                    Some(shipped) if !path.exists() => {
                        let label = format!("{} (shipped)", shipped.name);
                        Ok((Scenario::parse(shipped.text, &label)?, label))
                    }
                    None if !path.exists() => Err(ScenarioError::Read {
                        file: path.display().to_string(),
                        reason: format!(
                            "no such file, and no shipped scenario of this name (shipped: {})",
                            ntnsim_shipped::scenario_names().join(", ")
                        ),
                    }),
                    _ => Ok((Scenario::load(path)?, path.display().to_string())),
                }
            }
            Source::Ron { text, label } => Ok((Scenario::parse(text, label)?, label.to_owned())),
            Source::Json { text, label } => {
                Ok((Scenario::parse_json(text, label)?, label.to_owned()))
            }
        }
    }
}

/// Loads `path` (a file, or a shipped scenario's name), applies `sets` (`PATH=VALUE`, JSON
/// values, bare words are strings), replaces the seed with `seed` if given, validates, and
/// refuses a world whose memory estimate exceeds `memory_limit_bytes`.
pub fn resolve(
    path: &Path,
    sets: &[String],
    seed: Option<u64>,
    memory_limit_bytes: u128,
) -> Result<Scenario, ScenarioError> {
    resolve_source(Source::Path(path), sets, seed, memory_limit_bytes)
}

/// [`resolve`] for a scenario from any [`Source`].
pub fn resolve_source(
    source: Source<'_>,
    sets: &[String],
    seed: Option<u64>,
    memory_limit_bytes: u128,
) -> Result<Scenario, ScenarioError> {
    let (mut s, file) = source.parse()?;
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
