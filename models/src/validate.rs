//! Validation's vocabulary: an [`Issue`] names one bad value by its path and says what is
//! allowed; a [`Checker`] collects every issue of a configuration at once, so a user fixes a
//! file in one go. The world's configuration, the learners' and the scenario's all report
//! through this one type.

use serde::{Deserialize, Serialize};

/// One value out of its allowed range.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Issue {
    /// Its path (`uavs.count`; from a scenario's root, `world.uavs.count`).
    pub path: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl Issue {
    /// The issue of the value at `path`.
    pub fn new(path: &str, message: String) -> Issue {
        Issue {
            path: path.to_owned(),
            message,
        }
    }

    /// The same issue one level down: `prefix.path`.
    pub fn under(self, prefix: &str) -> Issue {
        Issue {
            path: format!("{prefix}.{}", self.path),
            message: self.message,
        }
    }
}

impl std::fmt::Display for Issue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

/// Collects issues, with the checks that recur.
#[derive(Debug, Default)]
pub struct Checker {
    /// The issues so far, in the order found.
    pub issues: Vec<Issue>,
}

/// A number as a person reads it: plain between 1e-4 and 1e6, scientific beyond (so `1e300`
/// is not printed as 301 digits).
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

impl Checker {
    /// Records an issue at `path`.
    pub fn push(&mut self, path: &str, message: String) {
        self.issues.push(Issue {
            path: path.to_owned(),
            message,
        });
    }

    /// `v` must be finite and `> 0`.
    pub fn positive(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.push(
                path,
                format!("must be a finite number > 0, got {}", readable(v)),
            );
        }
    }

    /// `v` must be finite and `≥ 0`.
    pub fn non_negative(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.push(
                path,
                format!("must be a finite number ≥ 0, got {}", readable(v)),
            );
        }
    }

    /// `v` must lie in the physically meaningful `[lo, hi]` (which the message states; a
    /// `1e300` is printed in scientific notation, not as 300 digits).
    pub fn within(&mut self, path: &str, v: f64, lo: f64, hi: f64) {
        if !(v.is_finite() && v >= lo && v <= hi) {
            let (lo, hi, v) = (readable(lo), readable(hi), readable(v));
            self.push(path, format!("must lie in [{lo}, {hi}], got {v}"));
        }
    }

    /// `v` must be finite.
    pub fn finite(&mut self, path: &str, v: f64) {
        if !v.is_finite() {
            self.push(path, format!("must be finite, got {v}"));
        }
    }

    /// A count in `[min, max]`.
    pub fn count(&mut self, path: &str, v: usize, min: usize, max: usize) {
        if v < min || v > max {
            self.push(
                path,
                format!("must be at least {min} and at most {max}, got {v}"),
            );
        }
    }

    /// The issues of a part (paths relative to it) under `prefix`.
    pub fn nested(&mut self, prefix: &str, issues: Vec<Issue>) {
        self.issues
            .extend(issues.into_iter().map(|issue| issue.under(prefix)));
    }
}
