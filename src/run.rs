//! Running one scenario: the episode, its summary and its per-slot records.

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::{FullPower, GreedyPolicy, RandomPolicy};
use ntnsim_agents::classical::IndexPolicy;
use ntnsim_agents::classical::index::IndexRule;
use ntnsim_agents::episode::try_run_episode;
use ntnsim_agents::learned::checkpoint::{self, CheckpointError};
use ntnsim_engine::SimTime;
use ntnsim_models::counters::ConstraintCounters;
use ntnsim_models::world::{Env, EnvError, World};
use serde::Serialize;

use crate::output::OutputError;
use crate::scenario::{PolicySpec, Scenario};

/// Why a run could not happen.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The environment refused (an invalid world is bad input).
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The policy's checkpoint is unusable (bad input).
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Streaming the per-slot rows failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The policy a scenario names, checked against the environment's agents.
pub fn build_policy(spec: &PolicySpec, env: &Env) -> Result<Box<dyn Policy>, CheckpointError> {
    Ok(match spec {
        PolicySpec::Greedy => Box::new(GreedyPolicy::default()),
        PolicySpec::Random => Box::new(RandomPolicy::default()),
        PolicySpec::FullPower => Box::new(FullPower::new(RandomPolicy::default())),
        PolicySpec::MaxAge => Box::new(IndexPolicy::new(IndexRule::MaxAge)),
        PolicySpec::MaxWeight => Box::new(IndexPolicy::new(IndexRule::MaxWeight)),
        PolicySpec::Whittle => Box::new(IndexPolicy::new(IndexRule::Whittle)),
        PolicySpec::AgeDropPerCycle => Box::new(IndexPolicy::new(IndexRule::AgeDropPerCycle)),
        PolicySpec::FullPowerOf(inner) => Box::new(FullPower::new(build_policy(inner, env)?)),
        PolicySpec::Checkpoint(path) => {
            let loaded = checkpoint::load(std::path::Path::new(path))?;
            Box::new(loaded.policy_for(env)?)
        }
    })
}

/// What a run reports (`summary.json`). No wall-clock time: equal inputs, equal bytes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The version of ntnsim that produced it.
    pub ntnsim_version: &'static str,
    /// The scenario's name.
    pub scenario: String,
    /// The digest of the resolved scenario.
    pub scenario_digest: String,
    /// The run's seed.
    pub seed: u64,
    /// The policy.
    pub policy: String,
    /// Slots played.
    pub slots: u64,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// The paper's objective: the mean over slots of the mean slot AoI, in slots.
    pub mean_slot_aoi: f64,
    /// The time-average continuous AoI, averaged over users, s.
    pub mean_continuous_aoi_s: f64,
    /// The mean peak AoI over every refresh of every user, s.
    pub mean_peak_aoi_s: Option<f64>,
    /// Tasks generated.
    pub tasks_generated: u64,
    /// Tasks completed.
    pub tasks_completed: u64,
    /// Every user completed every task before the horizon.
    pub terminated: bool,
    /// Link-slots in outage.
    pub outages: u64,
    /// Fixed-mode transmission failures.
    pub fixed_failures: u64,
    /// Constraint projections, per constraint.
    pub constraint_clips: ConstraintCounters,
    /// The fingerprint of the delivered events.
    pub fingerprint: String,
}

/// Which kind of entity a per-slot row is about (`user` or `uav` in the CSV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Entity {
    /// A ground user.
    User,
    /// A UAV base station.
    Uav,
}

/// One row of the tidy per-slot table: one entity at the end of one slot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlotRow {
    /// The slot (1-based).
    pub slot: u64,
    /// `user` or `uav`.
    pub entity: Entity,
    /// The entity's id.
    pub id: u32,
    /// Position, m.
    pub x_m: f64,
    /// Position, m.
    pub y_m: f64,
    /// Altitude, m (0 for users).
    pub z_m: f64,
    /// The paper's slot AoI (users).
    pub slot_aoi: Option<u64>,
    /// The continuous AoI at the slot's end, s (users).
    pub continuous_aoi_s: Option<f64>,
    /// The UAV the user transmitted to this slot (users).
    pub serving_uav: Option<u16>,
    /// The user's uplink rate summed over its links, or the UAV's backhaul rate, bit/s.
    pub rate_bps: f64,
    /// Bits the user sent, or the UAV forwarded, this slot.
    pub moved_bits: u64,
    /// A link of the user was in outage.
    pub outage: Option<bool>,
    /// Bits of its pending task still at the user (users) or in the UAV's buffer (UAVs).
    pub bits_waiting: u64,
    /// Bits of the user's pending task queued at the HAP (users).
    pub bits_at_hap: Option<u64>,
    /// Bits of the user's pending task computed so far (users).
    pub bits_computed: Option<u64>,
    /// The slot's reward.
    pub reward: f64,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The summary.
    pub summary: Summary,
    /// The delivered events, if the scenario records a trace.
    pub trace: Vec<ntnsim_engine::Record>,
    /// Events past `record.trace_limit`, not in the trace.
    pub trace_dropped: u64,
}

fn record(world: &World, now: SimTime, slot: u64, reward: f64, rows: &mut Vec<SlotRow>) {
    let links = &world.plan().links;
    for (m, u) in world.users().iter().enumerate() {
        let task = u.task.as_ref();
        rows.push(SlotRow {
            slot,
            entity: Entity::User,
            id: m as u32,
            x_m: u.mobility.position.x,
            y_m: u.mobility.position.y,
            z_m: 0.0,
            slot_aoi: Some(u.slot_age.get()),
            continuous_aoi_s: Some(u.continuous_age.at(now).as_secs_f64()),
            serving_uav: links.iter().find(|l| l.user.index() == m).map(|l| l.uav.0),
            rate_bps: links
                .iter()
                .filter(|l| l.user.index() == m && !l.outage)
                .map(|l| l.rate_bps)
                .sum(),
            moved_bits: u.sent_bits,
            outage: Some(u.outage),
            bits_waiting: task.map_or(0, |t| t.at_user_bits()),
            bits_at_hap: Some(task.map_or(0, |t| t.at_hap_bits())),
            bits_computed: Some(task.map_or(0, |t| t.computed_bits())),
            reward,
        });
    }
    for (i, uav) in world.uavs().iter().enumerate() {
        let buffered: u64 = world
            .users()
            .iter()
            .filter_map(|u| u.task.as_ref())
            .map(|t| t.buffered_bits()[i] + t.fresh_bits()[i])
            .sum();
        rows.push(SlotRow {
            slot,
            entity: Entity::Uav,
            id: i as u32,
            x_m: uav.position.x,
            y_m: uav.position.y,
            z_m: uav.position.z,
            slot_aoi: None,
            continuous_aoi_s: None,
            serving_uav: None,
            rate_bps: uav.backhaul_rate_bps,
            moved_bits: uav.forwarded_bits,
            outage: None,
            bits_waiting: buffered,
            bits_at_hap: None,
            bits_computed: None,
            reward,
        });
    }
}

/// Where a streaming run hands each slot's rows.
pub type RowSink<'a> = dyn FnMut(&[SlotRow]) -> Result<(), OutputError> + 'a;

/// Runs `scenario`'s episode from `seed` with its policy, summary only.
pub fn run(scenario: &Scenario, seed: u64) -> Result<RunOutput, RunError> {
    run_streaming(scenario, seed, None)
}

/// Runs `scenario`'s episode from `seed`, handing each slot's rows to `rows` as the run goes
/// (so memory does not grow with the horizon) and recording the trace if the scenario asks.
pub fn run_streaming(
    scenario: &Scenario,
    seed: u64,
    mut rows: Option<&mut RowSink<'_>>,
) -> Result<RunOutput, RunError> {
    let mut env = Env::new(scenario.world.clone())?;
    if scenario.record.trace && rows.is_some() {
        env.set_trace(Some(scenario.record.trace_limit));
    }
    let mut policy = build_policy(&scenario.policy, &env)?;
    let mut slot_rows = Vec::new();
    let episode = try_run_episode(&mut env, policy.as_mut(), seed, |env, step| {
        if let Some(sink) = rows.as_mut() {
            slot_rows.clear();
            let reward = f64::from(step.rewards[0]);
            record(
                env.world(),
                env.now(),
                step.info.slot,
                reward,
                &mut slot_rows,
            );
            sink(&slot_rows)?;
        }
        Ok::<(), RunError>(())
    })?;
    let world = env.world();
    let users = world.users();
    let mean_continuous_aoi_s =
        users.iter().map(|u| u.continuous_age.mean_s()).sum::<f64>() / users.len() as f64;
    let (peak_sum, peaks) = users.iter().fold((0.0, 0u64), |(s, n), u| {
        match u.continuous_age.mean_peak_s() {
            Some(p) => (
                s + p * u.continuous_age.peaks() as f64,
                n + u.continuous_age.peaks(),
            ),
            None => (s, n),
        }
    });
    let stats = world.stats();
    let summary = Summary {
        ntnsim_version: env!("CARGO_PKG_VERSION"),
        scenario: scenario.name.clone(),
        scenario_digest: scenario.digest(),
        seed,
        policy: policy.name().to_owned(),
        slots: episode.slots,
        simulated_s: env.now().as_secs_f64(),
        mean_slot_aoi: episode.mean_slot_aoi,
        mean_continuous_aoi_s,
        mean_peak_aoi_s: (peaks > 0).then(|| peak_sum / peaks as f64),
        tasks_generated: stats.tasks_generated,
        tasks_completed: stats.tasks_completed,
        terminated: episode.terminated,
        outages: stats.outages,
        fixed_failures: stats.fixed_failures,
        constraint_clips: *world.counters(),
        fingerprint: env.fingerprint().map(|f| f.hex()).unwrap_or_default(),
    };
    let trace = env.trace().map(<[_]>::to_vec).unwrap_or_default();
    Ok(RunOutput {
        summary,
        trace,
        trace_dropped: env.trace_dropped(),
    })
}
