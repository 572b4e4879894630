//! The resource optimiser (`--policy optimiser`): each slot's allocation chosen by solving
//! the slot's problem (MODEL.md "The slot's allocation problem") from what the agents
//! observe — estimated gains, queues, ages, positions — rather than by a fixed plan.
//!
//! **Objective.** Every bit a task moves (sent, or computed) is worth `v_m` (`worth.rs`:
//! its user's age, ties by the drop a completion buys and the bits left): the slot's
//! AoI-weighted progress, linear in the bits, the reading under which a CPU's problem is the
//! linear program it is. The slot's objective is the worth of the bits it sends and
//! computes; each stage solves its part of it:
//!
//! 1. radio (`power.rs`): uploads are paced to what the CPUs can take — each UAV's waiting
//!    users, in decreasing worth, are allotted its CPU's bits per slot and its part of what
//!    the HAP's pipeline lacks (`hap_demand_bits`): a UAV computes only what arrives in the
//!    same slot, so a bit sent early waits at the HAP instead of keeping a UAV's CPU busy
//!    later (the decision "compute here or forward", made at the source). Only users who
//!    could send their task within the pipeline's depth are held back: a slower user's bits
//!    cannot wait without delaying it (holding them lost 6.7 % to MaxAge in the calibrated
//!    setup at 0.8 W, where users are far; sparing them puts it 4.7 % below MaxAge there).
//!    The allotted users take subchannels (the plan's assignment,
//!    `planner::assign_subchannels`); then their powers maximise the worth of the bits delivered under C3, with SIC in the world's
//!    order and the other UAVs' users' interference predicted from their planned powers and
//!    mean gains;
//! 2. UAV CPU (C5, `knapsack.rs`): θ from the fractional knapsack over this slot's expected
//!    arrivals (the robust rates of the solved powers, without inter-cell interference: an
//!    upper bound, so the CPU is never over-asked) — computing at the UAV costs nothing the
//!    HAP needs, so every cycle the knapsack can fill is filled, and what is left over is
//!    forwarded;
//! 3. backhaul: full power. The rate `(rateU2U)` rises with the power and no other link hears
//!    it (MODEL.md "UAV → HAP link"), so full power is optimal whenever the backhaul carries
//!    anything: the UAV-power claims can move only where the backhaul binds, and there no
//!    lower power can help;
//! 4. HAP CPU (C6, `knapsack.rs`): η from the knapsack over what each task will have at the
//!    HAP this slot — its queue plus what each UAV forwards, predicted by the world's rule
//!    (oldest task first within the backhaul's budget);
//! 5. flight (`flight.rs`): the velocity over the reachable disk whose path serves the next
//!    slots' uploads best (the fewest worth-weighted slots to send what the users hold).
//!
//! In `Fixed` mode (Baseline 2) the radio keeps full power (its objective credits partial
//! sends, which that mode refuses), the knapsacks take whole tasks and the HAP one task.
//! With [`Policy::fix_full_power`] (what `full_power+optimiser` sets) every power is held at
//! its maximum and the rest is solved around it: Baseline 1 as the optimiser's twin.

pub(crate) mod flight;
pub(crate) mod knapsack;
pub(crate) mod power;
mod sic;
mod stamps;
#[cfg(test)]
mod tests;
mod worth;

pub use worth::MIN_SHIFTED_WORTH;

use std::cmp::Reverse;

use ntnsim_env::{Decision, Env, LinkChoice};
use ntnsim_models::compute::{TransmissionMode, encode_share};
use ntnsim_models::csi::planned_rate_bps;
use ntnsim_models::ids::{SubchannelId, UserId};
use ntnsim_models::world::World;
use serde::{Deserialize, Serialize};

use crate::Policy;
use crate::planner::{Cells, assign_subchannels, waiting_users};
use flight::{Flight, Waiting};
use knapsack::{CpuItem, fill};
use power::{PowerProblem, RadioConstants, RadioLink, RadioUser, SolveEnd};

/// Slack kept on each CPU's capacity, as a fraction: a share is an `f32` action, whose value
/// resolves about `6e-8`, and a task asked to compute more than the CPU holds is scaled down
/// with every other.
const CAPACITY_SLACK: f64 = 1e-6;

/// What a policy's solver did over an episode, with the limit it ran under (the run
/// summary's `solver`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolveCounts {
    /// Problems solved (the optimiser: one UAV's powers in one slot).
    pub solves: u64,
    /// Of those, how many stopped at the pass limit rather than converged (no move improving
    /// the objective): their result is the last pass's, still no worse than the start (full
    /// power), and played.
    pub stopped_at_limit: u64,
    /// The pass limit.
    pub max_passes: u64,
}

impl Default for SolveCounts {
    fn default() -> Self {
        SolveCounts {
            solves: 0,
            stopped_at_limit: 0,
            max_passes: power::MAX_SWEEPS as u64,
        }
    }
}

/// The resource optimiser (see the module doc).
#[derive(Debug, Clone, Default)]
pub struct Optimiser {
    full_power: bool,
    counts: SolveCounts,
    worth: Vec<f64>,
    /// Per user, the worth the HAP's CPU weighs its bits by (`worth`, unless shifted).
    hap_worth: Vec<f64>,
    /// Per user, the learned shifts of its worth at its UAV and at the HAP, in slots of age
    /// ([`Optimiser::act_with_offsets`]); empty when none.
    shifts: Vec<(f64, f64)>,
    waiting: Vec<usize>,
    load: Vec<usize>,
    chosen: Vec<Vec<usize>>,
    /// Per UAV, its power problem (kept so each UAV sees the others' planned powers).
    problems: Vec<PowerProblem>,
    /// Per user, the bits its links are expected to deliver this slot.
    expected_bits: Vec<f64>,
    /// Per user, the bits the slot has a use for ([`power::RadioUser::useful_bits`]).
    useful: Vec<f64>,
    items: Vec<CpuItem>,
    owners: Vec<usize>,
    order: Vec<usize>,
    taken: Vec<f64>,
    flight: Flight,
    flying: Vec<Waiting>,
    /// The decision the dense path encodes.
    decision: Decision,
}

impl Optimiser {
    /// Its name in reports, scenarios' `--policy` and the registry.
    pub const NAME: &'static str = "optimiser";

    /// Writes the slot's decision (see the module doc).
    fn plan(&mut self, world: &World, d: &mut Decision) {
        let uavs = world.uavs().len();
        d.clear(uavs, world.users().len());
        self.rate_worth(world);
        self.problems.resize_with(uavs, PowerProblem::default);
        let per_uav =
            world.config().uavs.cpu.bits_per_slot() + hap_demand_bits(world) / uavs as f64;
        for u in 0..uavs {
            self.assign(world, u, per_uav);
        }
        self.expected_bits.clear();
        self.expected_bits.resize(world.users().len(), 0.0);
        for u in 0..uavs {
            self.solve_powers(world, u);
            self.write_links(world, u, d);
            self.plan_uav_cpu(world, u, d);
        }
        d.backhaul_power.fill(1.0);
        self.plan_hap_cpu(world, d);
        for u in 0..uavs {
            d.velocity[u] = self.fly(world, u);
        }
    }

    /// UAV `u`'s waiting users in decreasing worth are allotted the `target_bits` its CPU
    /// and its part of the HAP's demand can use — all of it to a user too slow to send its
    /// task within [`PIPELINE_SLOTS`] slots at its best link, who is never held back — and
    /// those with an allotment take their subchannels; its problem holds them at full power.
    fn assign(&mut self, world: &World, u: usize, target_bits: f64) {
        let cfg = world.config();
        let users = world.users();
        waiting_users(users, u, &mut self.waiting);
        let worth = &self.worth;
        self.waiting.sort_by(|&a, &b| {
            worth[b]
                .total_cmp(&worth[a])
                .then(Reverse(users[a].slot_age.get()).cmp(&Reverse(users[b].slot_age.get())))
                .then(a.cmp(&b))
        });
        let fixed = cfg.mode == TransmissionMode::Fixed;
        self.useful.clear();
        self.useful.resize(users.len(), 0.0);
        let mut left = target_bits;
        let q = world.robust_factor();
        let b_n = world.subchannel_bandwidth_hz();
        self.waiting.retain(|&m| {
            let Some(task) = users[m].task.as_ref() else {
                return false;
            };
            let bits = task.at_user_bits() as f64;
            let best_gain = users[m].gains_est.iter().copied().fold(0.0, f64::max);
            let reach = planned_rate_bps(b_n, q, best_gain, cfg.users.max_power_w) * cfg.slot_s;
            // A user who cannot send its task within the pipeline's depth is never held back:
            // its bits could not wait without delaying it further.
            let slow = reach * PIPELINE_SLOTS < bits;
            if left <= 0.0 && !slow {
                return false;
            }
            let useful = if fixed || slow { bits } else { bits.min(left) };
            self.useful[m] = useful;
            left -= useful.min(reach);
            true
        });
        assign_subchannels(
            &self.waiting,
            users,
            Cells::of(cfg),
            &mut self.load,
            &mut self.chosen,
        );
        let p = &mut self.problems[u];
        p.clear(cfg.radio.subchannels);
        for &m in &self.waiting {
            let Some(task) = users[m].task.as_ref() else {
                continue;
            };
            if self.chosen[m].is_empty() {
                continue;
            }
            let k = self.chosen[m].len() as f64;
            let index = p.users.len();
            p.users.push(RadioUser {
                id: m,
                worth_per_bit: worth[m],
                bits_left: task.at_user_bits() as f64,
                useful_bits: self.useful[m],
            });
            for &n in &self.chosen[m] {
                p.links.push(RadioLink {
                    user: index,
                    subchannel: n,
                    gain_est: users[m].gains_est[n],
                    power_w: cfg.users.max_power_w / k,
                });
            }
        }
    }

    fn constants(world: &World) -> RadioConstants {
        let cfg = world.config();
        RadioConstants {
            bandwidth_hz: world.subchannel_bandwidth_hz(),
            robust_factor: world.robust_factor(),
            slot_s: cfg.slot_s,
            max_power_w: cfg.users.max_power_w,
            order: cfg.radio.sic_order,
        }
    }

    /// UAV `u`'s powers, the other UAVs' links held at their current powers; its expected
    /// deliveries (without inter-cell interference).
    fn solve_powers(&mut self, world: &World, u: usize) {
        let k = Self::constants(world);
        let fixed = world.config().mode == TransmissionMode::Fixed;
        self.predict_interference(world, u);
        let p = &mut self.problems[u];
        if !(self.full_power || fixed || p.links.is_empty()) {
            self.counts.solves += 1;
            if p.solve(&k) == SolveEnd::SweepLimit {
                self.counts.stopped_at_limit += 1;
            }
        }
        p.interference.fill(0.0);
        for l in 0..p.links.len() {
            let m = p.users[p.links[l].user].id;
            self.expected_bits[m] += p.link_rate_bps(&k, l) * k.slot_s;
        }
        for user in &p.users {
            let e = &mut self.expected_bits[user.id];
            *e = e.min(user.bits_left);
        }
    }

    /// `J_n` at UAV `u`: the other UAVs' links at their current powers, each user's mean
    /// gain to `u`.
    fn predict_interference(&mut self, world: &World, u: usize) {
        if !world.config().radio.inter_cell_interference {
            return;
        }
        let at = world.uavs()[u].position;
        let users = world.users();
        let mut interference = std::mem::take(&mut self.problems[u].interference);
        for (o, other) in self.problems.iter().enumerate() {
            if o == u {
                continue;
            }
            for l in &other.links {
                let ground = users[other.users[l.user].id].mobility.position;
                interference[l.subchannel] += l.power_w * world.mean_normalized_gain(&ground, &at);
            }
        }
        self.problems[u].interference = interference;
    }

    /// UAV `u`'s solved links into the decision.
    fn write_links(&self, world: &World, u: usize, d: &mut Decision) {
        let p_max = world.config().users.max_power_w;
        let p = &self.problems[u];
        for l in &p.links {
            d.links.push(LinkChoice {
                user: UserId::at(p.users[l.user].id),
                subchannel: SubchannelId::at(l.subchannel),
                power: encode_share(l.power_w / p_max),
            });
        }
    }

    /// θ at UAV `u`: the knapsack over its users' expected arrivals.
    fn plan_uav_cpu(&mut self, world: &World, u: usize, d: &mut Decision) {
        let cfg = world.config();
        self.items.clear();
        self.owners.clear();
        for user in &self.problems[u].users {
            self.items.push(CpuItem {
                worth_per_bit: user.worth_per_bit,
                bits: self.expected_bits[user.id],
            });
            self.owners.push(user.id);
        }
        let capacity = cfg.uavs.cpu.bits_per_slot() * (1.0 - CAPACITY_SLACK);
        let whole = cfg.mode == TransmissionMode::Fixed;
        fill(
            &self.items,
            capacity,
            whole,
            &mut self.order,
            &mut self.taken,
        );
        for ((&m, item), &x) in self.owners.iter().zip(&self.items).zip(&self.taken) {
            if x > 0.0 {
                let theta = if x >= item.bits { 1.0 } else { x / item.bits };
                d.uav_share[m] = encode_share(theta);
            }
        }
    }

    /// η: the knapsack over what each task will have at the HAP this slot.
    fn plan_hap_cpu(&mut self, world: &World, d: &mut Decision) {
        let cfg = world.config();
        let users = world.users();
        self.items.clear();
        self.owners.clear();
        for (m, user) in users.iter().enumerate() {
            if let Some(t) = user.task.as_ref() {
                self.items.push(CpuItem {
                    worth_per_bit: self.hap_worth[m],
                    bits: t.at_hap_bits() as f64,
                });
                self.owners.push(m);
            }
        }
        self.add_forwarded(world);
        let capacity = cfg.hap.cpu.bits_per_slot();
        if cfg.mode == TransmissionMode::Fixed {
            // The HAP computes one task a slot, as much of it as its capacity holds: the one
            // of most worth with bits there.
            let best = (0..self.items.len())
                .filter(|&i| self.items[i].bits > 0.0)
                .max_by(|&a, &b| {
                    let (x, y) = (&self.items[a], &self.items[b]);
                    x.worth_per_bit.total_cmp(&y.worth_per_bit).then(b.cmp(&a))
                });
            if let Some(i) = best {
                d.hap_share[self.owners[i]] = 1.0;
            }
            return;
        }
        let usable = capacity * (1.0 - CAPACITY_SLACK * (self.items.len() as f64 + 1.0));
        fill(&self.items, usable, false, &mut self.order, &mut self.taken);
        for (&m, &x) in self.owners.iter().zip(&self.taken) {
            if x > 0.0 {
                d.hap_share[m] = encode_share(x / capacity + CAPACITY_SLACK);
            }
        }
    }

    /// Adds to each item the bits the UAVs forward to the HAP this slot at full power, by
    /// the world's rule (oldest task first within each backhaul's budget; whole tasks in
    /// Fixed mode).
    fn add_forwarded(&mut self, world: &World) {
        let cfg = world.config();
        let users = world.users();
        let fixed = cfg.mode == TransmissionMode::Fixed;
        for u in 0..world.uavs().len() {
            let rate = world.backhaul_rate_bps(u, cfg.hap.backhaul.max_power_w);
            let mut budget = (rate * cfg.slot_s).floor() as u64;
            self.order.clear();
            self.order.extend((0..self.owners.len()).filter(|&i| {
                users[self.owners[i]]
                    .task
                    .as_ref()
                    .is_some_and(|t| t.buffered_bits()[u] > 0)
            }));
            let owners = &self.owners;
            self.order.sort_by_key(|&i| {
                let m = owners[i];
                (users[m].task.as_ref().map(|t| t.generated_at()), m)
            });
            for &i in &self.order {
                let held = users[self.owners[i]]
                    .task
                    .as_ref()
                    .map_or(0, |t| t.buffered_bits()[u]);
                let bits = if fixed {
                    if held > budget {
                        continue;
                    }
                    held
                } else {
                    held.min(budget)
                };
                budget -= bits;
                self.items[i].bits += bits as f64;
            }
        }
    }

    /// UAV `u`'s velocity for the users that will still have bits to send.
    fn fly(&mut self, world: &World, u: usize) -> [f32; 3] {
        let users = world.users();
        self.flying.clear();
        for (m, user) in users.iter().enumerate() {
            let Some(task) = user.task.as_ref() else {
                continue;
            };
            let left = task.at_user_bits() as f64 - self.expected_bits[m];
            if left > 0.0 {
                self.flying.push(Waiting {
                    at: user.mobility.position,
                    worth_per_bit: self.worth[m],
                    bits_left: left,
                });
            }
        }
        self.flight.plan(world, u, &self.flying)
    }
}

/// How many slots of the HAP's capacity its pipeline (its queue and the UAVs' buffers) is
/// kept stocked with: **Decision** 3. Bits sent now reach the HAP next slot at the earliest,
/// so 2 is the least that keeps it busy; 3 leaves a slot's slack for the tasks the fill
/// leaves part-done (selected on 40 seeds from 2^42 in the paper scenario's regimes: 2 lost
/// 4 % to MaxAge with 2 Mbit tasks, 3 and 4 were level elsewhere).
const PIPELINE_SLOTS: f64 = 3.0;

/// The bits the HAP's pipeline can take this slot: `PIPELINE_SLOTS · C − K`, `C` its
/// capacity per slot and `K` its backlog (its queue and the UAVs' buffers), and nothing when
/// the backlog covers that — a bit sent beyond it waits at the HAP, where it could have
/// waited at its user for a UAV's CPU (a UAV computes only what arrives in the same slot).
fn hap_demand_bits(world: &World) -> f64 {
    let backlog: u64 = world
        .users()
        .iter()
        .filter_map(|u| u.task.as_ref())
        .map(|t| t.at_hap_bits() + t.buffered_total_bits())
        .sum();
    (PIPELINE_SLOTS * world.config().hap.cpu.bits_per_slot() - backlog as f64).max(0.0)
}

impl Policy for Optimiser {
    fn name(&self) -> &str {
        Self::NAME
    }

    fn reset(&mut self, _seed: u64) {
        self.counts = SolveCounts::default();
    }

    fn fix_full_power(&mut self) {
        self.full_power = true;
    }

    fn solve_counts(&self) -> Option<SolveCounts> {
        Some(self.counts)
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        let mut d = std::mem::take(&mut self.decision);
        self.plan(env.world(), &mut d);
        d.write_dense(env.world(), &env.layout(), actions);
        self.decision = d;
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        self.plan(env.world(), decision);
        true
    }
}
