//! Paired comparisons of policies on one scenario (`ntnsim compare`): every policy plays the
//! same seeds — seed `r` is [`SeedPlan::replication`]`(first + r)`, the seed a sweep with
//! `seeds: PerReplication` gives replication `first + r` — so the difference between two
//! policies is measured on common random numbers (the same channels, arrivals and motion),
//! and its standard error is that of the paired differences, far smaller than the two means'.
//! By default `first` is [`SeedPlan::COMPARISON_FIRST`], a range no training, validation or
//! evaluation plays. The AoI lower bound of [`ntnsim_models::bound`] is reported beside them
//! ([`bound`]).
//!
//! Episodes run in parallel; results are gathered in (policy, seed) order, so the report is
//! the same bytes at any thread count.

use ntnsim_agents::Role;
use ntnsim_agents::lockstep::Lockstep;
use ntnsim_engine::SeedPlan;
use ntnsim_models::bound::{AoiBound, BoundInputs, lower_bound};
use rayon::prelude::*;
use serde::Serialize;

use crate::aggregate::{Interval, iqm_interval, probability_of_improvement};
use crate::run::RunError;
use crate::scenario::{PolicySpec, Scenario};
use crate::stats::{mean_se, paired_difference};

/// One policy's line of a comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolicyRow {
    /// The policy's name.
    pub policy: String,
    /// Mean over seeds of the episode's mean slot AoI, slots.
    pub mean_slot_aoi: f64,
    /// Its standard error.
    pub std_error: f64,
    /// The paired difference from the reference policy (the first), slots.
    pub difference: f64,
    /// Its standard error (of the paired differences).
    pub difference_std_error: f64,
    /// The difference relative to the reference's mean, percent.
    pub difference_percent: f64,
    /// How far above the episode bound, relative to it, percent.
    pub above_bound_percent: f64,
    /// Episodes whose AoI is below the bound (a bug if ever non-zero).
    pub below_bound: usize,
    /// Every seed's mean slot AoI, in seed order.
    pub per_seed: Vec<f64>,
    /// The users' mean transmit power over `p_max`, pooled over every transmitting user-slot
    /// of every seed (`None` if none transmitted).
    pub user_power_fraction: Option<f64>,
    /// The UAVs' mean backhaul power over its maximum, pooled over every UAV-slot with bits
    /// to forward (`None` if none had).
    pub backhaul_power_fraction: Option<f64>,
}

/// One episode of a comparison: its mean slot AoI and the power sums it booked.
#[derive(Debug, Clone, Copy)]
struct Played {
    mean_slot_aoi: f64,
    user_power: (f64, u64),
    backhaul_power: (f64, u64),
}

/// `sum / count` over every episode of `played`'s sums.
fn pooled(played: &[(String, Played)], sums: fn(&Played) -> (f64, u64)) -> Option<f64> {
    let (total, count) = played.iter().fold((0.0, 0u64), |(t, c), (_, p)| {
        let (s, n) = sums(p);
        (t + s, c + n)
    });
    (count > 0).then(|| total / count as f64)
}

/// A whole comparison (`ntnsim compare --json` writes it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The scenario's name.
    pub scenario: String,
    /// The digest of the resolved scenario.
    pub scenario_digest: String,
    /// The seed indices played: `first_seed .. first_seed + seeds`.
    pub first_seed: u64,
    /// How many paired seeds.
    pub seeds: u64,
    /// The policy every difference is taken from.
    pub reference: String,
    /// One row per policy, in the order given.
    pub rows: Vec<PolicyRow>,
    /// The lower bound on any policy's mean slot AoI.
    pub bound: AoiBound,
    /// Groups of training runs (`--group`), aggregated as rliable does ([`crate::aggregate`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupRow>,
    /// Every pair of groups, in the order given: the probability the first improves on the
    /// second.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub group_pairs: Vec<GroupPair>,
}

/// Several training runs of one algorithm (one per training seed), compared as one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Group {
    /// The group's name.
    pub name: String,
    /// Its runs, each a policy.
    pub members: Vec<PolicySpec>,
}

/// A group's aggregates over its runs × the paired seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupRow {
    /// The group's name.
    pub name: String,
    /// Its runs' names (their rows in [`Comparison::rows`]).
    pub members: Vec<String>,
    /// The interquartile mean of the mean slot AoI, with its stratified bootstrap interval.
    pub iqm: Interval,
    /// The probability that a run of the group has a lower AoI than the reference on a seed.
    pub improvement_over_reference: Interval,
}

/// The probability that a run of `better` has a lower AoI than a run of `than` on a seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupPair {
    /// The first group.
    pub better: String,
    /// The second.
    pub than: String,
    /// The probability, with its stratified bootstrap interval.
    pub probability: Interval,
}

/// [`compare`] with groups of runs: every member is played as a policy after `policies`
/// (its row named by its folder), and each group aggregated over its members
/// ([`crate::aggregate`]; the reference is the first of `policies`, or of the first group).
pub fn compare_groups(
    scenario: &Scenario,
    policies: &[PolicySpec],
    groups: &[Group],
    first_seed: u64,
    seeds: u64,
) -> Result<Comparison, RunError> {
    let mut all = policies.to_vec();
    let mut ranges = Vec::with_capacity(groups.len());
    for g in groups {
        ranges.push(all.len()..all.len() + g.members.len());
        all.extend(g.members.iter().cloned());
    }
    let mut c = compare(scenario, &all, first_seed, seeds)?;
    let matrix = |rows: &[PolicyRow], r: &std::ops::Range<usize>| -> Vec<Vec<f64>> {
        rows[r.clone()]
            .iter()
            .map(|row| row.per_seed.clone())
            .collect()
    };
    let reference = c.rows.first().map(|r| vec![r.per_seed.clone()]);
    for (g, r) in groups.iter().zip(&ranges) {
        for (row, spec) in c.rows[r.clone()].iter_mut().zip(&g.members) {
            row.policy = spec.name();
        }
        let scores = matrix(&c.rows, r);
        c.groups.push(GroupRow {
            name: g.name.clone(),
            members: g.members.iter().map(PolicySpec::name).collect(),
            iqm: iqm_interval(&scores),
            improvement_over_reference: probability_of_improvement(
                &scores,
                reference.as_deref().unwrap_or_default(),
            ),
        });
    }
    for (i, (a, ra)) in groups.iter().zip(&ranges).enumerate() {
        for (b, rb) in groups.iter().zip(&ranges).skip(i + 1) {
            c.group_pairs.push(GroupPair {
                better: a.name.clone(),
                than: b.name.clone(),
                probability: probability_of_improvement(&matrix(&c.rows, ra), &matrix(&c.rows, rb)),
            });
        }
    }
    Ok(c)
}

/// Greedy and the classical schedulers, in the order tables list them: the yardstick every
/// comparison and every regime of a suite holds a policy to.
pub fn classical() -> Vec<PolicySpec> {
    PolicySpec::with_role(Role::Classical)
}

/// What `ntnsim compare` plays when no `--policy` is given: greedy first (the reference),
/// the classical schedulers, the resource optimiser and its Baseline-1 twin, and the trivial
/// baselines (random, Baseline 1, zero, noise).
pub fn default_policies() -> Vec<PolicySpec> {
    let mut all = classical();
    for optimiser in PolicySpec::with_role(Role::Optimiser) {
        all.push(PolicySpec::FullPowerOf(Box::new(optimiser.clone())));
        all.insert(all.len() - 1, optimiser);
    }
    all.extend(PolicySpec::with_role(Role::Trivial));
    all
}

/// The lower bound on any policy's mean slot AoI in `scenario`'s world (`ntnsim bound`).
pub fn bound(scenario: &Scenario) -> AoiBound {
    lower_bound(&BoundInputs::of(&scenario.world))
}

/// Plays every policy on the same `seeds` seeds from index `first_seed` (parallel, on the
/// current rayon pool) and compares them with the first.
pub fn compare(
    scenario: &Scenario,
    policies: &[PolicySpec],
    first_seed: u64,
    seeds: u64,
) -> Result<Comparison, RunError> {
    if seeds > 0 && first_seed.checked_add(seeds - 1).is_none() {
        return Err(RunError::SeedRange { first_seed, seeds });
    }
    let plan = SeedPlan::new(scenario.seed);
    // Each policy's seeds in lockstep groups (a learned policy's worlds share its forward
    // passes), every group a job; results in (policy, seed) order.
    let seed_list: Vec<u64> = (0..seeds)
        .map(|r| plan.replication(first_seed + r))
        .collect(); // checked above
    let jobs: Vec<(usize, &[u64])> = (0..policies.len())
        .flat_map(|p| {
            let worlds = Lockstep::worlds_for(&policies[p], &scenario.world);
            seed_list.chunks(worlds).map(move |g| (p, g))
        })
        .collect();
    let results: Vec<Vec<(String, Played)>> = jobs
        .par_iter()
        .map(|&(p, group)| play_group(scenario, &policies[p], group))
        .collect::<Result<_, RunError>>()?;
    let results: Vec<(String, Played)> = results.into_iter().flatten().collect();
    let bound = bound(scenario);
    let chunks: Vec<&[(String, Played)]> = results.chunks(seeds.max(1) as usize).collect();
    let per_policy: Vec<(&str, Vec<f64>)> = chunks
        .iter()
        .map(|c| {
            (
                c[0].0.as_str(),
                c.iter().map(|x| x.1.mean_slot_aoi).collect(),
            )
        })
        .collect();
    let reference = per_policy.first().map(|p| p.1.clone()).unwrap_or_default();
    let (reference_mean, _) = mean_se(&reference);
    let rows = per_policy
        .iter()
        .zip(&chunks)
        .map(|((name, xs), played)| {
            let (mean, se) = mean_se(xs);
            let (d, d_se) = paired_difference(xs, &reference);
            let floor = bound.episode_mean_slot_aoi;
            PolicyRow {
                policy: (*name).to_owned(),
                mean_slot_aoi: mean,
                std_error: se,
                difference: d,
                difference_std_error: d_se,
                difference_percent: 100.0 * d / reference_mean,
                above_bound_percent: 100.0 * (mean - floor) / floor,
                below_bound: xs.iter().filter(|&&x| x < floor - 1e-9).count(),
                per_seed: xs.clone(),
                user_power_fraction: pooled(played, |p| p.user_power),
                backhaul_power_fraction: pooled(played, |p| p.backhaul_power),
            }
        })
        .collect();
    Ok(Comparison {
        scenario: scenario.name.clone(),
        scenario_digest: scenario.digest(),
        first_seed,
        seeds,
        reference: per_policy
            .first()
            .map(|p| p.0.to_owned())
            .unwrap_or_default(),
        rows,
        bound,
        groups: Vec::new(),
        group_pairs: Vec::new(),
    })
}

/// `spec` played on `seeds` in lockstep: each world's policy name and what it played.
fn play_group(
    scenario: &Scenario,
    spec: &PolicySpec,
    seeds: &[u64],
) -> Result<Vec<(String, Played)>, RunError> {
    let mut lockstep = Lockstep::new(spec, &scenario.world, seeds)?;
    let episodes = lockstep.play();
    (lockstep.lanes().iter().zip(episodes))
        .map(|(lane, episode)| {
            let stats = lane.env().world().stats();
            let played = Played {
                mean_slot_aoi: episode?.mean_slot_aoi,
                user_power: (stats.user_power_fraction_sum, stats.transmitting_user_slots),
                backhaul_power: (
                    stats.backhaul_power_fraction_sum,
                    stats.forwarding_uav_slots,
                ),
            };
            Ok((lane.policy().name().to_owned(), played))
        })
        .collect()
}
