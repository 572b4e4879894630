//! The runs of a sweep: every combination of the axes' values (the first axis outermost),
//! each replicated, with its seed from the [`SeedPlan`] — per run (`PerRun`), per replication
//! (`PerReplication`: every point of replication `r` on one seed, paired), or, for a sweep
//! without axes, the scenario's own episodes (replication 0 is `ntnsim run`'s seed).

use ntnsim_engine::SeedPlan;

use super::SweepPoint;
use crate::scenario::{Scenario, ScenarioError, SeedScheme};

/// Every run of `scenario`'s sweep, in index order (a scenario without a sweep is one run, on
/// its own seed).
pub fn expand(scenario: &Scenario) -> Vec<SweepPoint> {
    let plan = SeedPlan::new(scenario.seed);
    let Some(sweep) = &scenario.sweep else {
        return vec![SweepPoint {
            index: 0,
            replication: 0,
            seed: plan.run(),
            values: vec![],
        }];
    };
    let mut combos: Vec<Vec<serde_json::Value>> = vec![vec![]];
    for axis in &sweep.axes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                axis.values.iter().map(move |v| {
                    c.iter()
                        .cloned()
                        .chain(std::iter::once(v.clone()))
                        .collect()
                })
            })
            .collect();
    }
    let no_axes = sweep.axes.is_empty();
    let mut points = Vec::new();
    for values in combos {
        for replication in 0..sweep.replications.max(1) {
            let index = points.len();
            let r = u64::from(replication);
            let seed = match sweep.seeds {
                _ if no_axes => plan.episode(r),
                SeedScheme::PerRun => plan.sweep_run(index as u64),
                SeedScheme::PerReplication => plan.replication(r),
            };
            points.push(SweepPoint {
                index,
                replication,
                seed,
                values: values.clone(),
            });
        }
    }
    points
}

/// The scenario of one point: the base with each axis set to the point's value.
pub fn point_scenario(base: &Scenario, point: &SweepPoint) -> Result<Scenario, ScenarioError> {
    let mut s = base.clone();
    if let Some(sweep) = &base.sweep {
        for (axis, v) in sweep.axes.iter().zip(&point.values) {
            s = s.with_override(&axis.path, v.clone())?;
        }
    }
    s.sweep = None;
    Ok(s)
}
