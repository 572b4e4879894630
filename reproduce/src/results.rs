//! The reproduction's runs read back into cells — one (figure, setup, x, users, policy, mode)
//! point each, its replications in seed order — and the paired statistics the report and
//! the claims are made of. Replication `r` of every cell of one setup ran on the same seed
//! (`seeds: PerReplication`), so two cells' difference is paired seed by seed.

use std::collections::BTreeMap;

use ntnsim_agents::baselines::full_power_name;
use ntnsim_experiment::scenario::{PolicySpec, Scenario};
use ntnsim_experiment::stats::{mean_ci95, mean_se, paired_difference};
use ntnsim_experiment::sweep::{SweepError, SweepRecord, point_scenario};
use serde_json::Value;

use super::figures::Setup;

/// What the report uses of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStats {
    /// The mean slot AoI, slots.
    pub aoi: f64,
    /// Tasks completed.
    pub completed: u64,
    /// Tasks generated.
    pub generated: u64,
}

/// A cell's address. `x_bits` is the x value's `f64` bits (every x is ≥ 0, so their order is
/// the numbers').
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct CellKey {
    /// The figure's id.
    pub figure: &'static str,
    /// The setup.
    pub setup: Setup,
    /// The x value's bits.
    pub x_bits: u64,
    /// Users.
    pub users: u32,
    /// The policy's label ([`policy_label`]).
    pub policy: String,
    /// `Elastic` or `Fixed`.
    pub mode: String,
}

/// A policy's label in the report: a built-in's registry name; a checkpoint of the paper's
/// methods by its folder's name (`maddpg`, `p2p-vfrl` for training seed 1, `maddpg-s2` …:
/// [`crate::METHODS`]); Baseline 1 over
/// either by the registry's rule.
pub fn policy_label(spec: &PolicySpec) -> String {
    match spec {
        PolicySpec::Checkpoint(path) => {
            let folder = std::path::Path::new(path)
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            crate::METHODS
                .iter()
                .find_map(|m| {
                    crate::METHOD_SEEDS.iter().find_map(|&k| {
                        (crate::method_folder(m.0, k) == folder).then(|| match k {
                            1 => m.1.to_owned(),
                            k => format!("{}-s{k}", m.1),
                        })
                    })
                })
                .unwrap_or(folder)
        }
        PolicySpec::FullPowerOf(inner) => full_power_name(&policy_label(inner)),
        other => other.name(),
    }
}

/// Every run of the reproduction, by cell.
#[derive(Debug, Default)]
pub struct Results {
    cells: BTreeMap<CellKey, Vec<RunStats>>,
}

impl Results {
    /// Adds the records of one sweep of `figure` in `setup` (`base`: its scenario; axes: x,
    /// users, policy, and the mode when the figure has it), in index order, so replications
    /// stay in seed order. Each record's cell is read from its point's own scenario; a point
    /// whose x is not a number is refused.
    pub fn add(
        &mut self,
        figure: &'static str,
        setup: Setup,
        base: &Scenario,
        records: &[SweepRecord],
    ) -> Result<(), SweepError> {
        for r in records {
            let point = point_scenario(base, &r.point)?;
            let x = r
                .point
                .values
                .first()
                .and_then(Value::as_f64)
                .ok_or_else(|| {
                    SweepError::Mismatch(format!(
                        "{}: run {} has no number on the figure's axis",
                        base.name, r.point.index
                    ))
                })?;
            let key = CellKey {
                figure,
                setup,
                x_bits: x.to_bits(),
                users: point.world.users.count as u32,
                policy: policy_label(&point.policy),
                mode: format!("{:?}", point.world.mode),
            };
            self.cells.entry(key).or_default().push(RunStats {
                aoi: r.summary.mean_slot_aoi,
                completed: r.summary.tasks_completed,
                generated: r.summary.tasks_generated,
            });
        }
        Ok(())
    }

    /// The runs of one cell.
    pub fn cell(&self, at: &Cell<'_>, x: f64) -> Option<&[RunStats]> {
        self.cells
            .get(&CellKey {
                figure: at.figure,
                setup: at.setup,
                x_bits: x.to_bits(),
                users: at.users,
                policy: at.policy.to_owned(),
                mode: at.mode.to_owned(),
            })
            .map(Vec::as_slice)
    }

    /// The x values a line has, ascending.
    pub fn xs(&self, at: &Cell<'_>) -> Vec<f64> {
        self.cells
            .keys()
            .filter(|k| {
                k.figure == at.figure
                    && k.setup == at.setup
                    && k.users == at.users
                    && k.policy == at.policy
                    && k.mode == at.mode
            })
            .map(|k| f64::from_bits(k.x_bits))
            .collect()
    }

    /// The policies `figure` ran in `setup`, in the order of their first cell.
    pub fn policies(&self, figure: &str, setup: Setup) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for k in self.cells.keys() {
            if k.figure == figure && k.setup == setup && !out.contains(&k.policy) {
                out.push(k.policy.clone());
            }
        }
        out
    }

    /// How many runs in all.
    pub fn runs(&self) -> usize {
        self.cells.values().map(Vec::len).sum()
    }
}

/// A line of a figure: everything of a cell's address but x.
#[derive(Debug, Clone, Copy)]
pub struct Cell<'a> {
    /// The figure's id.
    pub figure: &'static str,
    /// The setup.
    pub setup: Setup,
    /// Users.
    pub users: u32,
    /// The policy's label.
    pub policy: &'a str,
    /// `Elastic` or `Fixed`.
    pub mode: &'a str,
}

impl<'a> Cell<'a> {
    /// The Elastic line of `policy` at `users` users in `figure`, `setup`.
    pub fn new(figure: &'static str, setup: Setup, users: u32, policy: &'a str) -> Cell<'a> {
        Cell {
            figure,
            setup,
            users,
            policy,
            mode: "Elastic",
        }
    }

    /// The same line in `mode` (`Elastic` or `Fixed`).
    pub fn in_mode(self, mode: &'a str) -> Cell<'a> {
        Cell { mode, ..self }
    }
}

/// The runs' mean slot AoIs, in seed order.
pub fn aois(runs: &[RunStats]) -> Vec<f64> {
    runs.iter().map(|r| r.aoi).collect()
}

/// A cell's mean AoI and its 95 % half-width.
pub fn mean_interval(runs: &[RunStats]) -> (f64, f64) {
    mean_ci95(&aois(runs))
}

/// The AoI's change from `from` to `to`, relative to `from`'s mean, percent (negative: AoI
/// fell), and its standard error from the paired differences.
pub fn change_percent(from: &[RunStats], to: &[RunStats]) -> (f64, f64) {
    let (base, _) = mean_se(&aois(from));
    let (d, se) = paired_difference(&aois(to), &aois(from));
    (100.0 * d / base, 100.0 * se / base)
}

/// The fraction of generated tasks that completed, percent.
pub fn completed_percent(runs: &[RunStats]) -> f64 {
    let done: u64 = runs.iter().map(|r| r.completed).sum();
    let made: u64 = runs.iter().map(|r| r.generated).sum();
    100.0 * done as f64 / made.max(1) as f64
}

/// An x value as the report prints it: `5e8` for large ones, as written otherwise.
pub fn fmt_x(x: f64) -> String {
    if x.abs() >= 1e4 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A change `d ± se` in percent as the report prints it: `digits` decimals, a true minus
/// sign, and no sign of its own on a change that rounds to zero.
pub fn pm(d: f64, se: f64, digits: usize) -> String {
    format!("{} ± {se:.digits$} %", signed(d, digits))
}

/// `v` with `digits` decimals and its sign: a true minus, `+` on a value that rounds to zero.
pub fn signed(v: f64, digits: usize) -> String {
    let value = format!("{:.*}", digits, v.abs());
    let zero = value.chars().all(|c| c == '0' || c == '.');
    let sign = if v < 0.0 && !zero { '−' } else { '+' };
    format!("{sign}{value}")
}
