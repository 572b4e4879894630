//! The learned index's inputs: what one pending task looks like at one decision of the plan,
//! in numbers that mean the same at every network size and load — ages and gains in slots
//! (logarithms, so 50 reads like 5 reads to a network: one step further, not ten times the
//! input), work in slots of the CPU deciding, radio in slots of upload, and the world's
//! resources as ratios (users per subchannel, offered load per CPU bit). Nothing counts users,
//! UAVs or subchannels absolutely, so the same world at twice the users and twice the
//! resources reads the same (a test checks it).
//!
//! The classical rules' own inputs are among them (age `h`, gain `g`, work left `r/C`,
//! Kadota's Whittle index), so the network can play any of MaxAge, MaxWeight, Whittle or the
//! age drop per cycle, and mix them by regime through the context features.

use ntnsim_models::compute::TransmissionMode;
use ntnsim_models::csi::planned_rate_bps;
use ntnsim_models::world::{World, WorldConfig};

use crate::classical::index::{IndexInputs, whittle_index};
use crate::planner::Stage;

/// Features of one task at one decision.
pub const TASK_FEATURES: usize = 9;
/// Features of the world and the slot, the same for every task of a slot.
pub(crate) const CONTEXT_FEATURES: usize = 6;
/// Every input of the network: the task's, then the context's.
pub const INPUTS: usize = TASK_FEATURES + CONTEXT_FEATURES;

/// Logarithms of ratios are clamped here: no input can grow without bound.
const LOG_LIMIT: f64 = 12.0;

fn ln_ratio(numerator: f64, denominator: f64) -> f64 {
    if denominator <= 0.0 || numerator <= 0.0 {
        return if numerator > 0.0 {
            LOG_LIMIT
        } else {
            -LOG_LIMIT
        };
    }
    (numerator / denominator).ln().clamp(-LOG_LIMIT, LOG_LIMIT)
}

/// The world's resources as ratios: the context features but the slot's progress and its
/// mean age, which [`SlotContext`] adds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldContext {
    /// `ln(M / (U·N))`: users per subchannel.
    pub users_per_subchannel: f64,
    /// `ln(M·q·α / (U·C_uav + C_hap))`: bits offered per slot over the bits every CPU computes.
    pub offered_load: f64,
    /// `ln(C_hap / (U·C_uav))`: how much of the computing the HAP holds.
    pub hap_share: f64,
    /// `ln(α / C_uav)`: a task in slots of one UAV's CPU.
    pub task_in_uav_slots: f64,
    /// 1 in `Fixed` mode (a task computed whole where it is), 0 in `Elastic`.
    pub fixed: f64,
}

impl WorldContext {
    /// The ratios of a world's configuration.
    pub fn of(cfg: &WorldConfig) -> WorldContext {
        let (m, u, n) = (
            cfg.users.count as f64,
            cfg.uavs.count as f64,
            cfg.radio.subchannels as f64,
        );
        let (c_uav, c_hap) = (cfg.uavs.cpu.bits_per_slot(), cfg.hap.cpu.bits_per_slot());
        let size = cfg.tasks.size_bits as f64;
        WorldContext {
            users_per_subchannel: ln_ratio(m, u * n),
            offered_load: ln_ratio(
                m * cfg.tasks.generation_probability * size,
                u * c_uav + c_hap,
            ),
            hap_share: ln_ratio(c_hap, u * c_uav),
            task_in_uav_slots: ln_ratio(size, c_uav),
            fixed: f64::from(u8::from(cfg.mode == TransmissionMode::Fixed)),
        }
    }
}

/// The context of one slot: the world's ratios, how far the episode is, and the mean
/// `ln(1 + h)` over the users with a pending task (against which each task's age is read).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotContext {
    /// The world's ratios.
    pub world: WorldContext,
    /// `t / T`.
    pub progress: f64,
    /// Mean `ln(1 + h)` over users with a pending task (0 if none).
    pub mean_log_age: f64,
}

impl SlotContext {
    /// The context of `world`'s current slot.
    pub fn of(world: &World, ctx: WorldContext) -> SlotContext {
        let (mut sum, mut count) = (0.0, 0u64);
        // In user order: the mean is the same bits on every run.
        for user in world.users().iter().filter(|u| u.task.is_some()) {
            sum += (1.0 + user.slot_age.get() as f64).ln();
            count += 1;
        }
        let horizon = world.config().horizon_slots.max(1) as f64;
        SlotContext {
            world: ctx,
            progress: (world.slot() as f64 / horizon).min(1.0),
            mean_log_age: if count > 0 { sum / count as f64 } else { 0.0 },
        }
    }
}

/// The inputs for user `m`'s pending task at `stage` (`inputs` as the index rules read it).
pub fn task_inputs(
    world: &World,
    m: usize,
    stage: Stage,
    inputs: &IndexInputs,
    slot: &SlotContext,
) -> [f64; INPUTS] {
    let cfg = world.config();
    let user = &world.users()[m];
    let log_age = (1.0 + inputs.age_slots as f64).ln();
    let gain = inputs.gain_slots();
    let remaining = inputs.remaining_bits.max(1) as f64;
    let capacity = inputs.capacity_bits_per_slot;
    let p = (capacity / remaining).min(1.0);
    let (size, at_user, downstream) = user.task.as_ref().map_or((1.0, 0.0, 0.0), |t| {
        let buffered: u64 = t.buffered_bits().iter().sum();
        (
            t.size_bits().max(1) as f64,
            t.at_user_bits() as f64,
            (t.at_hap_bits() + buffered) as f64,
        )
    });
    // The best estimated subchannel at full power: what one slot of upload can move.
    let best_gain = user.gains_est.iter().copied().fold(0.0, f64::max);
    let upload_bits = planned_rate_bps(
        world.subchannel_bandwidth_hz(),
        world.robust_factor(),
        best_gain,
        cfg.users.max_power_w,
    ) * cfg.slot_s;
    let w = slot.world;
    [
        log_age,
        (1.0 + gain).ln(),
        f64::from(u8::from(inputs.generated_slot == 0)),
        ln_ratio(remaining, capacity),
        (1.0 + whittle_index(gain, p)).ln(),
        log_age - slot.mean_log_age,
        at_user / size,
        downstream / size,
        match stage {
            Stage::Radio | Stage::UavCpu | Stage::Steer => ln_ratio(upload_bits, at_user.max(1.0)),
            Stage::HapCpu => ln_ratio(downstream.max(1.0), capacity),
        },
        w.users_per_subchannel,
        w.offered_load,
        w.hap_share,
        w.task_in_uav_slots,
        w.fixed,
        slot.progress,
    ]
}
