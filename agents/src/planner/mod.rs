//! The age-aware plan that greedy and the classical schedulers share: which users get which
//! subchannels at what power, how each CPU is filled, how the backhaul is powered and where
//! the UAVs fly. The policies differ only in the order they serve users in (a [`Ranking`]):
//!
//! - radio (MODEL.md step 3): a UAV's waiting users in ranking order take orthogonal
//!   subchannels first (a second free one for the first-ranked users while some remain), NOMA
//!   cells once the UAV has more waiting users than subchannels, each user on its best
//!   estimated subchannel, at full power split over its subchannels;
//! - UAV CPU (step 4, `C5`): in ranking order, each task's share of what its links are
//!   expected to deliver this slot (the robust planned rate), as far as the CPU holds — a fill,
//!   not a proportional split (all or nothing in `Fixed` mode);
//! - backhaul (step 5): full power (what is forwarded first is the world's rule, oldest task
//!   first, MODEL.md "UAV → HAP link"; it is not an action);
//! - HAP CPU (step 6, `C6`): in ranking order, each task its queued plus buffered bits, as far
//!   as the CPU holds;
//! - motion (step 8): toward the AoI-weighted centroid of the UAV's waiting users, and down to
//!   the lowest altitude (a shorter link). The AoI literature says nothing of trajectories, so
//!   every ranking keeps this.

use std::cmp::Reverse;

use ntnsim_env::{Decision, Env, LinkChoice};
use ntnsim_models::compute::{TransmissionMode, encode_share};
use ntnsim_models::csi::planned_rate_bps;
use ntnsim_models::ids::{SubchannelId, UserId};
use ntnsim_models::world::{UserState, World, WorldConfig};

use crate::classical::index::{IndexInputs, IndexRule};

mod order;

pub use order::{Stage, TaskScorer};
use order::{sort_by_index, sort_by_score, sort_by_scorer};

/// The order in which users are served, at every decision of the plan.
#[derive(Clone, Copy)]
pub enum Ranking<'a> {
    /// MODEL.md's greedy: radio by largest AoI (then oldest task), CPUs by oldest task
    /// (earliest generation), optionally shifted by learned offsets.
    Greedy(Option<PriorityOffsets<'a>>),
    /// A classical scheduler: radio and every CPU by the rule's key, largest first.
    Index(IndexRule),
    /// A learned order ([`crate::learned::config::Decoding::Ranked`]): radio and every CPU by
    /// the agent's score at the task's share position (one vector per agent, laid out as its
    /// action), largest first; ties in greedy's order.
    Scores(&'a [Vec<f32>]),
    /// A learned index ([`crate::generalist`]): radio and every CPU by the scorer's score of
    /// each task's features at that decision, largest first; ties in greedy's order.
    Scorer(&'a dyn TaskScorer),
}

/// Shifts of the greedy CPU order: task `(m, s)`'s key, its generation slot `F` (oldest
/// first), becomes `F − slots · offsets[share(m, s)]`, where `share` is the task's share
/// position in the agent's action vector; so an offset of 1 moves a task ahead of every task
/// up to `slots` slots older.
#[derive(Debug, Clone, Copy)]
pub struct PriorityOffsets<'a> {
    /// One vector per agent, laid out as its action (only the share positions are read).
    pub offsets: &'a [Vec<f32>],
    /// How many slots of age an offset of 1 is worth.
    pub slots: f64,
}

impl PriorityOffsets<'_> {
    fn key(&self, agent: usize, share_index: usize, generated_slot: u64) -> f64 {
        let offset = self.offsets[agent].get(share_index).copied().unwrap_or(0.0);
        generated_slot as f64 - self.slots * f64::from(offset)
    }
}

/// Which CPU a decision is about (the index rules weigh a task by that CPU's capacity).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Cpu {
    Uav,
    Hap,
}

/// The free subchannel (fewer than `limit` users, not in `taken`) of best gain; ties to the
/// lower index.
fn best_free(gains: &[f64], load: &[usize], limit: usize, taken: &[usize]) -> Option<usize> {
    (0..gains.len())
        .filter(|&n| load[n] < limit && !taken.contains(&n))
        .max_by(|&x, &y| gains[x].total_cmp(&gains[y]).then(y.cmp(&x)))
}

/// A UAV's subchannel grid: how many subchannels, users a cell carries, subchannels a user
/// takes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cells {
    pub(crate) subchannels: usize,
    pub(crate) users_per_cell: usize,
    pub(crate) per_user: usize,
}

impl Cells {
    /// The grid of `cfg`'s radio.
    pub(crate) fn of(cfg: &WorldConfig) -> Cells {
        Cells {
            subchannels: cfg.radio.subchannels,
            users_per_cell: cfg.radio.max_users_per_subchannel,
            per_user: cfg.radio.max_subchannels_per_user,
        }
    }
}

/// The users UAV `u` (index) serves this slot that have bits to send, into `out`, by index.
pub(crate) fn waiting_users(users: &[UserState], u: usize, out: &mut Vec<usize>) {
    out.clear();
    out.extend((0..users.len()).filter(|&m| {
        users[m].serving.map(|s| s.index()) == Some(u)
            && users[m].task.as_ref().is_some_and(|t| t.at_user_bits() > 0)
    }));
}

/// Each of `waiting`'s users' subchannels (into `chosen[m]`, emptied first), in `waiting`'s
/// order, best estimated gain first: orthogonal ones (one user each, up to `per_user` passes,
/// a later pass only while some subchannel is free) while there are no more users than
/// subchannels, NOMA cells of up to `users_per_cell` users otherwise. `load` counts the users
/// of each subchannel.
pub(crate) fn assign_subchannels(
    waiting: &[usize],
    users: &[UserState],
    cells: Cells,
    load: &mut Vec<usize>,
    chosen: &mut Vec<Vec<usize>>,
) {
    load.clear();
    load.resize(cells.subchannels, 0);
    chosen.resize(users.len(), Vec::new());
    for &m in waiting {
        chosen[m].clear();
    }
    let (limit, passes) = if waiting.len() <= cells.subchannels {
        (1, cells.per_user)
    } else {
        (cells.users_per_cell, 1)
    };
    for pass in 0..passes {
        for &m in waiting {
            if pass > 0 && load.iter().all(|&l| l > 0) {
                break;
            }
            if let Some(n) = best_free(&users[m].gains_est, load, limit, &chosen[m]) {
                load[n] += 1;
                chosen[m].push(n);
            }
        }
    }
}

/// The index inputs of user `m`'s pending task, as seen by `cpu` at the current slot.
pub(crate) fn index_inputs(world: &World, m: usize, cpu: Cpu) -> Option<IndexInputs> {
    let cfg = world.config();
    let user = &world.users()[m];
    let task = user.task.as_ref()?;
    let cpu_cfg = match cpu {
        Cpu::Uav => &cfg.uavs.cpu,
        Cpu::Hap => &cfg.hap.cpu,
    };
    Some(IndexInputs {
        age_slots: user.slot_age.get(),
        slot: world.slot(),
        generated_slot: task.generated_slot(),
        remaining_bits: task.size_bits().saturating_sub(task.computed_bits()),
        capacity_bits_per_slot: cpu_cfg.bits_per_slot(),
        cycles_per_bit: cpu_cfg.cycles_per_bit,
    })
}

/// The reusable buffers of one plan (no allocation per slot once warm).
#[derive(Debug, Clone, Default)]
pub struct Planner {
    waiting: Vec<usize>,
    keys: Vec<f64>,
    load: Vec<usize>,
    chosen: Vec<Vec<usize>>,
    order: Vec<usize>,
    index_keys: Vec<Option<[f64; 3]>>,
    /// The decision the dense path encodes.
    decision: Decision,
}

impl Planner {
    /// Writes every agent's dense action vector for the current slot, serving users in
    /// `ranking`'s order: [`Planner::decide`]'s decision, encoded.
    pub fn plan(&mut self, env: &Env, ranking: Ranking<'_>, actions: &mut [Vec<f32>]) {
        let mut decision = std::mem::take(&mut self.decision);
        self.decide(env, ranking, &mut decision);
        decision.write_dense(env.world(), &env.layout(), actions);
        self.decision = decision;
    }

    /// Decides the current slot for every agent, serving users in `ranking`'s order.
    pub fn decide(&mut self, env: &Env, ranking: Ranking<'_>, decision: &mut Decision) {
        let world = env.world();
        let uavs = world.uavs().len();
        decision.clear(uavs, world.users().len());
        for u in 0..uavs {
            self.plan_uav(world, u, env, decision, ranking);
        }
        self.plan_hap(world, env, decision, ranking);
    }

    /// Sorts `users` (indices) into ranking order for `cpu`, the first served first.
    fn rank(&mut self, world: &World, ranking: Ranking<'_>, cpu: Cpu, agent: usize, env: &Env) {
        match ranking {
            Ranking::Greedy(priorities) => {
                self.sort_oldest_first(world, agent, cpu, env, priorities)
            }
            Ranking::Index(rule) => {
                let mut order = std::mem::take(&mut self.order);
                sort_by_index(world, rule, cpu, &mut order, &mut self.index_keys);
                self.order = order;
            }
            Ranking::Scores(scores) => {
                // Greedy's order first, so that the stable sort leaves ties in it.
                self.sort_oldest_first(world, agent, cpu, env, None);
                let mut order = std::mem::take(&mut self.order);
                sort_by_score(world, &scores[agent], cpu, env, &mut order, &mut self.keys);
                self.order = order;
            }
            Ranking::Scorer(scorer) => {
                self.sort_oldest_first(world, agent, cpu, env, None);
                let stage = match cpu {
                    Cpu::Uav => Stage::UavCpu,
                    Cpu::Hap => Stage::HapCpu,
                };
                let mut order = std::mem::take(&mut self.order);
                sort_by_scorer(world, scorer, stage, &mut order, &mut self.keys);
                self.order = order;
            }
        }
    }

    /// Greedy's CPU order: oldest task first (earliest generation slot), shifted by the
    /// priority offsets of `agent`, whose share of user `m`'s task `s` sits at the share
    /// position of `cpu`.
    fn sort_oldest_first(
        &mut self,
        world: &World,
        agent: usize,
        cpu: Cpu,
        env: &Env,
        priorities: Option<PriorityOffsets<'_>>,
    ) {
        let layout = env.layout();
        let users = world.users();
        let tasks_per_user = world.config().tasks.tasks_per_user;
        self.keys.clear();
        self.keys.resize(users.len(), f64::INFINITY);
        for &m in &self.order {
            if let Some(t) = users[m].task.as_ref() {
                let s = t.id().share_index(tasks_per_user);
                let share = match cpu {
                    Cpu::Uav => layout.uav_share(m, s),
                    Cpu::Hap => layout.hap_share(m, s),
                };
                self.keys[m] = match priorities {
                    Some(p) => p.key(agent, share, t.generated_slot()),
                    None => t.generated_slot() as f64,
                };
            }
        }
        let keys = &self.keys;
        self.order
            .sort_by(|&x, &y| keys[x].total_cmp(&keys[y]).then(x.cmp(&y)));
    }

    fn plan_uav(
        &mut self,
        world: &World,
        u: usize,
        env: &Env,
        d: &mut Decision,
        ranking: Ranking<'_>,
    ) {
        let cfg = world.config();
        let users = world.users();
        waiting_users(users, u, &mut self.waiting);
        // Greedy's radio order first: the order the learned rankings' ties fall to.
        if !matches!(ranking, Ranking::Index(_)) {
            self.waiting.sort_by_key(|&m| {
                let t = users[m].task.as_ref().map(|t| t.generated_at());
                (Reverse(users[m].slot_age.get()), t, m)
            });
        }
        match ranking {
            Ranking::Greedy(_) => {}
            // A user's uplink is worth what the UAV's CPU makes of it first.
            Ranking::Index(rule) => sort_by_index(
                world,
                rule,
                Cpu::Uav,
                &mut self.waiting,
                &mut self.index_keys,
            ),
            Ranking::Scorer(scorer) => sort_by_scorer(
                world,
                scorer,
                Stage::Radio,
                &mut self.waiting,
                &mut self.keys,
            ),
            Ranking::Scores(scores) => sort_by_score(
                world,
                &scores[u],
                Cpu::Uav,
                env,
                &mut self.waiting,
                &mut self.keys,
            ),
        }
        assign_subchannels(
            &self.waiting,
            users,
            Cells::of(cfg),
            &mut self.load,
            &mut self.chosen,
        );
        // Full power split over the chosen subchannels; the expected bits for the CPU plan.
        self.order.clear();
        for &m in &self.waiting {
            let k = self.chosen[m].len();
            for &n in &self.chosen[m] {
                d.links.push(LinkChoice {
                    user: UserId::at(m),
                    subchannel: SubchannelId::at(n),
                    power: encode_share(1.0 / k as f64),
                });
            }
            if k > 0 {
                self.order.push(m);
            }
        }
        self.rank(world, ranking, Cpu::Uav, u, env);
        self.plan_uav_cpu(world, d);
        self.steer(world, u, d, ranking);
    }

    /// The UAV's CPU in `self.order`: each task's share of what its links are expected to
    /// deliver this slot, as much as the CPU holds (all or nothing in Fixed mode).
    fn plan_uav_cpu(&self, world: &World, d: &mut Decision) {
        let cfg = world.config();
        let users = world.users();
        let p_max = cfg.users.max_power_w;
        let b_n = world.subchannel_bandwidth_hz();
        let q = world.robust_factor();
        let mut capacity = cfg.uavs.cpu.bits_per_slot();
        let fixed = cfg.mode == TransmissionMode::Fixed;
        for &m in &self.order {
            let Some(task) = users[m].task.as_ref() else {
                continue;
            };
            let k = self.chosen[m].len() as f64;
            let rate: f64 = self.chosen[m]
                .iter()
                .map(|&n| planned_rate_bps(b_n, q, users[m].gains_est[n], p_max / k))
                .sum();
            let expected = (rate * cfg.slot_s).min(task.at_user_bits() as f64);
            let theta = if expected <= 0.0 {
                0.0
            } else if fixed {
                if expected <= capacity { 1.0 } else { 0.0 }
            } else {
                ((capacity / expected) * (1.0 - 1e-5)).min(1.0)
            };
            capacity -= theta * expected;
            d.uav_share[m] = encode_share(theta);
        }
    }

    /// Fly toward the AoI-weighted centroid of the waiting users, and down. A learned index
    /// ([`Ranking::Scorer`]) scales each user's weight `h + 1` by `exp(s)`, `s` its score at
    /// [`Stage::Steer`] (clamped to ±20; a score of 0 keeps greedy's centroid exactly).
    fn steer(&self, world: &World, u: usize, d: &mut Decision, ranking: Ranking<'_>) {
        let cfg = world.config();
        let users = world.users();
        let me = world.uavs()[u].position;
        let (mut wx, mut wy, mut wsum) = (0.0, 0.0, 0.0);
        for &m in &self.waiting {
            let mut w = users[m].slot_age.get() as f64 + 1.0;
            if let Ranking::Scorer(scorer) = ranking
                && let Some(inputs) = index_inputs(world, m, Cpu::Uav)
            {
                let s = scorer.score(world, m, Stage::Steer, &inputs);
                if s.is_finite() {
                    w *= s.clamp(-20.0, 20.0).exp();
                }
            }
            wx += w * users[m].mobility.position.x;
            wy += w * users[m].mobility.position.y;
            wsum += w;
        }
        let v_max = cfg.uavs.kinematics.v_max_m_per_s;
        let step = (v_max * cfg.slot_s).max(f64::MIN_POSITIVE);
        if wsum > 0.0 {
            let (dx, dy) = (wx / wsum - me.x, wy / wsum - me.y);
            let dist = (dx * dx + dy * dy).sqrt();
            let speed = (dist / step).min(1.0);
            // At the centroid exactly (dist = 0) the UAV holds still.
            let (vx, vy) = if dist > 0.0 {
                (dx / dist * speed, dy / dist * speed)
            } else {
                (0.0, 0.0)
            };
            d.velocity[u][0] = vx as f32;
            d.velocity[u][1] = vy as f32;
        } else {
            d.velocity[u][0] = 0.0;
            d.velocity[u][1] = 0.0;
        }
        d.velocity[u][2] =
            ((cfg.uavs.kinematics.altitude_min_m - me.z) / step).clamp(-1.0, 1.0) as f32;
    }

    fn plan_hap(&mut self, world: &World, env: &Env, d: &mut Decision, ranking: Ranking<'_>) {
        let cfg = world.config();
        d.backhaul_power.fill(1.0);
        let users = world.users();
        self.order.clear();
        self.order
            .extend((0..users.len()).filter(|&m| users[m].task.is_some()));
        self.rank(world, ranking, Cpu::Hap, cfg.uavs.count, env);
        let capacity = cfg.hap.cpu.bits_per_slot();
        let mut left = capacity;
        let fixed = cfg.mode == TransmissionMode::Fixed;
        for &m in &self.order {
            let Some(task) = users[m].task.as_ref() else {
                continue;
            };
            // What can reach the HAP's queue this slot: its queue plus the UAV buffers.
            let expected = (task.at_hap_bits() + task.buffered_bits().iter().sum::<u64>()) as f64;
            if expected <= 0.0 || left <= 0.0 {
                continue;
            }
            // A little slack: an action is an f32, whose share resolves ~1e-7 of the CPU, and
            // a task left one bit short would wait for a share too small to express.
            let eta = if fixed {
                1.0
            } else {
                ((expected + 1e-5 * capacity).min(left) / capacity).min(1.0)
            };
            left -= eta * capacity;
            d.hap_share[m] = encode_share(eta);
            if fixed {
                break;
            }
        }
    }
}
