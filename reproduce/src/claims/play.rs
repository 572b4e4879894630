//! Plays the claims' points in one or more setups and checks them: every distinct world once,
//! on paired seeds (replication `r` on `derive_seed(master, r)` at every point), in parallel
//! and collected in a fixed order, so the outcomes do not depend on the thread count.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde_json::json;

use ntnsim_agents::lockstep::Lockstep;
use ntnsim_engine::SeedPlan;
use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::run::run_seeds;
use ntnsim_experiment::scenario::{PolicySpec, Scenario};

use super::Claim;
use super::check::{Outcome, Point, evaluate};
use crate::ReproduceError;
use crate::results::{RunStats, policy_label};

/// How the points are played.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Paired seeds per point.
    pub replications: u32,
    /// Their master seed.
    pub master: u64,
    /// A shorter horizon, for tests.
    pub horizon_slots: Option<u64>,
    /// The policy of the points that name none: MaxAge ([`super::CLAIMS_POLICY`]) for the
    /// headline and the calibration, the paper's method for section V's sweeps as it made them.
    pub claims_policy: PolicySpec,
}

/// The scenario of `point` in the setup `base`: its settings, users and policy.
fn point_scenario(base: &Scenario, point: &Point, plan: &Plan) -> Result<Scenario, ReproduceError> {
    let mut s = base.clone();
    s.seed = plan.master;
    s.policy = (point.policy.clone()).unwrap_or_else(|| plan.claims_policy.clone());
    s.record.per_slot = false;
    s.record.plots = false;
    s.sweep = None;
    let users = ("world.users.count", json!(point.users));
    for (path, value) in point.set.iter().cloned().chain([users]) {
        s = s.with_override(path, value)?;
    }
    if let Some(h) = plan.horizon_slots {
        s.world.horizon_slots = h;
    }
    s.validate("claims")?;
    Ok(s)
}

/// One world the claims played, on every paired seed.
#[derive(Debug, Clone)]
pub struct PlayedPoint {
    /// The first setup that played it (index into the bases; a point two setups share, such
    /// as a fixed B_n that equals B/N, is played once).
    pub setup: usize,
    /// The point, as the first claim that needs it states it.
    pub point: Point,
    /// The policy it was played by (the plan's claims policy where the point names none).
    pub policy: String,
    /// Its runs, in replication order.
    pub runs: Vec<RunStats>,
}

/// What the claims played and what they found.
#[derive(Debug, Clone)]
pub struct Played {
    /// `outcomes[setup][claim]`.
    pub outcomes: Vec<Vec<Outcome>>,
    /// Every distinct world played.
    pub points: Vec<PlayedPoint>,
    /// `index[setup][claim]`: the points the claim's test read there, in
    /// [`super::check::Test::points`] order.
    pub index: Vec<Vec<Vec<usize>>>,
}

/// Every claim's outcome in every setup of `bases` (outer: the setups, in order), with the
/// runs behind them.
pub fn outcomes(
    bases: &[Scenario],
    claims: &[Claim],
    plan: &Plan,
    progress: &dyn Progress,
) -> Result<Played, ReproduceError> {
    // Distinct (world, policy) pairs by their text: a point two claims or two readings share
    // (a fixed B_n is B/N at N = 8) runs once.
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut scenarios = Vec::new();
    let mut points = Vec::new();
    let mut index: Vec<Vec<Vec<usize>>> = Vec::new();
    for (setup, base) in bases.iter().enumerate() {
        let mut per_claim = Vec::new();
        for claim in claims {
            let mut ids = Vec::new();
            for p in claim.test.points() {
                let s = point_scenario(base, p, plan)?;
                let key = serde_json::to_string(&(&s.world, &s.policy)).map_err(|e| {
                    ReproduceError::Input {
                        path: "claims".into(),
                        reason: e.to_string(),
                    }
                })?;
                let next = scenarios.len();
                let id = *seen.entry(key).or_insert(next);
                if id == next {
                    scenarios.push(s);
                    points.push((setup, p.clone()));
                }
                ids.push(id);
            }
            per_claim.push(ids);
        }
        index.push(per_claim);
    }
    let runs = play(&scenarios, plan, progress)?;
    let outcomes = index
        .iter()
        .map(|per_claim| {
            per_claim
                .iter()
                .zip(claims)
                .map(|(ids, claim)| {
                    let of: Vec<&[RunStats]> = ids.iter().map(|&i| runs[i].as_slice()).collect();
                    evaluate(&claim.test, &of)
                })
                .collect()
        })
        .collect();
    let points = (points.into_iter().zip(runs).zip(&scenarios))
        .map(|(((setup, point), runs), s)| PlayedPoint {
            setup,
            point,
            policy: policy_label(&s.policy),
            runs,
        })
        .collect();
    Ok(Played {
        outcomes,
        points,
        index,
    })
}

/// Every scenario on the plan's paired seeds, in parallel, in a fixed order.
fn play(
    scenarios: &[Scenario],
    plan: &Plan,
    progress: &dyn Progress,
) -> Result<Vec<Vec<RunStats>>, ReproduceError> {
    let replications = u64::from(plan.replications);
    // A scenario's seeds in lockstep groups (a learned policy's worlds share its forward
    // passes), every group a job.
    let jobs: Vec<(usize, Vec<u64>)> = (0..scenarios.len())
        .flat_map(|s| {
            let seeds: Vec<u64> = (0..replications)
                .map(|r| SeedPlan::new(plan.master).replication(r))
                .collect();
            let worlds = Lockstep::worlds_for(&scenarios[s].policy, &scenarios[s].world);
            let groups: Vec<Vec<u64>> = seeds.chunks(worlds).map(<[u64]>::to_vec).collect();
            groups.into_iter().map(move |g| (s, g))
        })
        .collect();
    progress.start(scenarios.len() as u64 * replications, 0);
    let stats: Vec<Vec<RunStats>> = jobs
        .par_iter()
        .map(|(s, seeds)| {
            let outs = run_seeds(&scenarios[*s], seeds)?;
            progress.advance(seeds.len() as u64);
            Ok(outs
                .into_iter()
                .map(|out| RunStats {
                    aoi: out.summary.mean_slot_aoi,
                    completed: out.summary.tasks_completed,
                    generated: out.summary.tasks_generated,
                })
                .collect())
        })
        .collect::<Result<_, ReproduceError>>()?;
    let stats: Vec<RunStats> = stats.into_iter().flatten().collect();
    progress.finish();
    Ok(stats
        .chunks(plan.replications.max(1) as usize)
        .map(<[RunStats]>::to_vec)
        .collect())
}
