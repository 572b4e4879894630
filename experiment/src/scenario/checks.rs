//! Validation of a whole scenario: every bad value at once, each with its path and the allowed
//! range — the world's and the learners' own checks, the scenario's name, every point of its
//! sweep, and the memory its world needs.

use ntnsim_models::validate::Issue;

use super::{MAX_SWEEP_RUNS, Scenario, ScenarioError, SweepSpec};

/// Why a scenario's name cannot name its result folder, if it cannot: it must be a plain file
/// name (letters, digits, `_`, `-`, `.`; not starting with `.`; at most 100 characters), so
/// `results/<name>` is always a new folder inside `results/`.
fn name_issue(name: &str) -> Option<Issue> {
    let plain = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    (!plain).then(|| Issue {
        path: "name".into(),
        message: format!(
            "must be a plain file name (letters, digits, _ - . and not starting with .; at most 100 characters), got {name:?}"
        ),
    })
}

impl Scenario {
    /// Every bad value, each with its path; empty if the scenario can run.
    pub fn issues(&self) -> Vec<Issue> {
        let mut issues: Vec<Issue> = ntnsim_env::check_config(&self.world)
            .into_iter()
            .map(|i| i.under("world"))
            .collect();
        issues.extend(self.learn.validate().into_iter().map(|i| i.under("learn")));
        if let Some(issue) = name_issue(&self.name) {
            issues.push(issue);
        }
        // A checkpoint that is not there or does not fit the world is refused here, as the
        // run would refuse it (once the world itself is valid: its sizes are what is checked).
        if issues.is_empty()
            && let Err(e) = self.policy.check_fits(&self.world)
        {
            issues.push(Issue::new("policy", e.to_string()));
        }
        if let Some(sweep) = &self.sweep {
            self.sweep_issues(sweep, &mut issues);
        }
        issues
    }

    /// The sweep's own issues: replications, empty or unsweepable axes, values that do not
    /// fit their path, and too many runs.
    fn sweep_issues(&self, sweep: &SweepSpec, issues: &mut Vec<Issue>) {
        if sweep.replications == 0 {
            issues.push(Issue {
                path: "sweep.replications".into(),
                message: "must be at least 1, got 0".into(),
            });
        }
        let runs = sweep
            .axes
            .iter()
            .fold(sweep.replications.max(1) as usize, |n, a| {
                n.saturating_mul(a.values.len().max(1))
            });
        if runs > MAX_SWEEP_RUNS {
            issues.push(Issue {
                path: "sweep".into(),
                message: format!("expands to {runs} runs, more than {MAX_SWEEP_RUNS}"),
            });
            return;
        }
        // Each value is checked against the scenario without its sweep, so checking is linear
        // in the number of values (the sweep itself would be copied for every one).
        let base = Scenario {
            sweep: None,
            ..self.clone()
        };
        let base_issues = base.issues();
        for (i, axis) in sweep.axes.iter().enumerate() {
            // One field swept twice, or a field and a part of it (`world.users` and
            // `world.users.count`): the later axis would set what the earlier one set.
            let within = |a: &str, b: &str| a == b || b.starts_with(&format!("{a}."));
            if let Some(earlier) = sweep.axes[..i]
                .iter()
                .find(|a| within(&a.path, &axis.path) || within(&axis.path, &a.path))
            {
                let message = if earlier.path == axis.path {
                    format!("{:?} is swept twice", axis.path)
                } else {
                    format!(
                        "{:?} and {:?} sweep the same field (one holds the other)",
                        earlier.path, axis.path
                    )
                };
                issues.push(Issue {
                    path: format!("sweep.axes[{i}].path"),
                    message,
                });
            }
            if axis.values.is_empty() {
                issues.push(Issue {
                    path: format!("sweep.axes[{i}].values"),
                    message: "must list at least one value".into(),
                });
            }
            if axis.path.starts_with("sweep") || axis.path == "seed" {
                issues.push(Issue {
                    path: format!("sweep.axes[{i}].path"),
                    message: format!("cannot sweep {:?}", axis.path),
                });
                continue;
            }
            for (j, v) in axis.values.iter().enumerate() {
                let at = format!("sweep.axes[{i}].values[{j}]");
                match base.with_override(&axis.path, v.clone()) {
                    Err(e) => issues.push(Issue {
                        path: at,
                        message: e.to_string(),
                    }),
                    // The point's own scenario must be valid too: `check` refuses what a run
                    // of the sweep would.
                    Ok(point) => issues.extend(
                        point
                            .issues()
                            .into_iter()
                            .filter(|issue| !base_issues.contains(issue))
                            .map(|issue| Issue {
                                path: at.clone(),
                                message: format!("{}: {}", issue.path, issue.message),
                            }),
                    ),
                }
            }
        }
    }

    /// The scenario's estimated memory, if it is over `limit_bytes`: an issue with the estimate
    /// and the limit (`run` and `sweep` check it; `--max-memory` sets the limit).
    pub(crate) fn memory_issue(&self, limit_bytes: u128) -> Option<Issue> {
        let needed = ntnsim_env::AgentSizes::memory_estimate_bytes(&self.world);
        (needed > limit_bytes).then(|| Issue {
            path: "world.users.count".into(),
            message: format!(
                "a world of this size needs about {} MiB, more than the limit of {} MiB \
                 (--max-memory, default: this machine's memory): fewer users, UAVs or \
                 subchannels",
                needed >> 20,
                limit_bytes >> 20
            ),
        })
    }

    /// Checks the scenario; `file` names it in the error.
    pub fn validate(&self, file: &str) -> Result<(), ScenarioError> {
        let issues = self.issues();
        if issues.is_empty() {
            Ok(())
        } else {
            Err(ScenarioError::Invalid {
                file: file.to_owned(),
                issues,
            })
        }
    }
}
