//! `--set path=value` and sweep axes: a field of a scenario replaced by its dotted path, the
//! result still a scenario of the right types.

use super::{Scenario, ScenarioError};

impl Scenario {
    /// A copy with the field at dotted `path` set to `value` (a JSON value: enum variants are
    /// strings). The path must exist; the result must still be a valid scenario type.
    pub fn with_override(
        &self,
        path: &str,
        value: serde_json::Value,
    ) -> Result<Scenario, ScenarioError> {
        let mut tree =
            serde_json::to_value(self).map_err(|e| ScenarioError::Override(e.to_string()))?;
        let mut node = &mut tree;
        let parts: Vec<&str> = path.split('.').collect();
        for (depth, part) in parts.iter().enumerate() {
            let at = parts[..depth].join(".");
            if let serde_json::Value::Object(map) = &*node
                && !map.contains_key(*part)
            {
                let mut fields: Vec<&str> = map.keys().map(String::as_str).collect();
                fields.sort_unstable();
                return Err(ScenarioError::Override(format!(
                    "{path}: no field {part:?}{} (fields: {})",
                    if at.is_empty() {
                        String::new()
                    } else {
                        format!(" in {at}")
                    },
                    fields.join(", ")
                )));
            }
            node = match node {
                serde_json::Value::Object(map) => map
                    .get_mut(*part)
                    .ok_or_else(|| ScenarioError::Override(format!("{path}: no field {part:?}")))?,
                serde_json::Value::Array(items) => {
                    let index: usize = part.parse().map_err(|_| {
                        ScenarioError::Override(format!(
                            "{path}: {at} is a list: expected an index, got {part:?}"
                        ))
                    })?;
                    let len = items.len();
                    items.get_mut(index).ok_or_else(|| {
                        ScenarioError::Override(format!(
                            "{path}: index {index} out of range (the list has {len})"
                        ))
                    })?
                }
                _ => {
                    return Err(ScenarioError::Override(format!(
                        "{path}: {at} has no fields"
                    )));
                }
            };
        }
        *node = value;
        serde_json::from_value(tree).map_err(|e| ScenarioError::Override(format!("{path}: {e}")))
    }

    /// Applies `--set path=value` overrides in order. The value is JSON (`3`, `true`, `0.5`,
    /// `[1, 2]`, `"text"`); a bare word is taken as a string (`timing=Event`).
    pub fn apply_sets(&self, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let mut s = self.clone();
        for set in sets {
            let (path, raw) = set.split_once('=').ok_or_else(|| {
                ScenarioError::Override(format!("--set {set:?}: expected path=value"))
            })?;
            let value = serde_json::from_str(raw.trim())
                .unwrap_or_else(|_| serde_json::Value::String(raw.trim().to_owned()));
            s = s.with_override(path.trim(), value)?;
        }
        Ok(s)
    }
}
