//! A lower bound on the mean slot AoI (the paper's objective, `(aooi)`) that no policy can
//! beat, on any seed: the yardstick's floor. The proof is in `docs/bound.md`; in short, it
//! relaxes the world to its computing bottleneck.
//!
//! Every task's `α` bits must be computed, at a UAV or at the HAP, and all CPUs together
//! compute at most `K = U·C_u + min(C_HAP, F)` bits per slot (`C = cycles per slot / cycles
//! per bit`), where `F = U · R_max · Δ` is what the backhaul can bring the HAP in a slot at
//! full power from the nearest a UAV can be (straight below it at the highest altitude): the
//! HAP computes nothing it has not received.
//! Three facts follow, for any policy and any channel or arrival draw:
//!
//! 1. **A completion lowers the age to at least `d_min`.** A task generated at `F` is
//!    computed in slots `F+1, …`: in its first slot only its UAV can compute it (the HAP sees
//!    bits one slot after they are uplinked, MODEL.md step 5), at most `C_u` bits; later at
//!    most `K` a slot. So `t − F ≥ d_min = 1` if `α ≤ C_u`, else `1 + ⌈(α − C_u)/K⌉`.
//! 2. **Work.** By the end of slot `τ` at most `⌊K τ / α⌋` tasks are complete. The user whose
//!    second task completes `j`-th has, with the `j − 1` before it, `2j` tasks done by then,
//!    so its age is `A(t) = t` for at least `ℓ_j = max(2·d_min, ⌈2jα/K⌉) − 1` slots.
//! 3. **Sawtooth.** Between completions the age grows by one a slot; a user's first task
//!    (`F = 0`) lowers nothing. With its `S − 1` later completions the episode of `T` slots
//!    splits into a first stretch `L_0` (area `L_0(L_0+1)/2`) and `S − 1` stretches `L_k`
//!    (area at least `seg(L) = L·d_min + L(L−1)/2`), `Σ L = T`. `seg` is convex, so by
//!    Jensen the stretches cost at least `(S−1)·seg((T − L_0)/(S−1))`; minimising over real
//!    `L_0 ≥ ℓ_j` only lowers the bound.
//!
//! An episode lasts `T ≥ T_min = ⌈M S α / K⌉` slots (all work done) unless the horizon `H`
//! ends it first, so the bound is the minimum over `T ∈ [min(T_min, H), H]` of
//! `Σ_j cost_j(T) / (M T)`; `cost_j(T)/T ≥ (T/S + 1)/2` grows with `T`, which ends the scan.
//!
//! The long-run bound (tasks forever, a stationary policy) is Kadota's argument with these
//! resources: user `m` completes at rate `r_m`, `Σ r_m ≤ K/α`, each stretch between drops
//! lasts at least `d_min + (1 − p_gen)/p_gen` slots on average (no new task until the last one
//! completes); its time-average age is at least `d_min + (L̄_m − 1)/2` with `L̄_m = 1/r_m`, and
//! `Σ 1/L̄_m ≤ K/α` gives `mean L̄ ≥ M α / K`.

use serde::Serialize;

use crate::geometry::Aerial;
use crate::world::WorldConfig;

/// What the bound reads of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundInputs {
    /// `M`.
    pub users: u64,
    /// `S`.
    pub tasks_per_user: u64,
    /// `α`, bits.
    pub task_bits: f64,
    /// One UAV's CPU, bits per slot (`C_u`).
    pub uav_bits_per_slot: f64,
    /// `K`, every CPU together, bits per slot (the HAP's capped by what the backhaul brings).
    pub pooled_bits_per_slot: f64,
    /// `p_gen`.
    pub generation_probability: f64,
    /// `H`, slots.
    pub horizon_slots: u64,
}

impl BoundInputs {
    /// The inputs of a world configuration.
    pub fn of(cfg: &WorldConfig) -> BoundInputs {
        let uav = cfg.uavs.cpu.bits_per_slot();
        let backhaul = &cfg.hap.backhaul;
        // The best a UAV's backhaul can do: straight below the HAP, as high as UAVs fly.
        let [x, y, z] = cfg.hap.position_m;
        let below = Aerial::new(x, y, cfg.uavs.kinematics.altitude_max_m);
        let feed = cfg.uavs.count as f64
            * backhaul.rate_bps(backhaul.max_power_w, &below, &Aerial::new(x, y, z))
            * cfg.slot_s;
        let hap = cfg.hap.cpu.bits_per_slot().min(feed);
        BoundInputs {
            users: cfg.users.count as u64,
            tasks_per_user: u64::from(cfg.tasks.tasks_per_user),
            task_bits: cfg.tasks.size_bits as f64,
            uav_bits_per_slot: uav,
            pooled_bits_per_slot: cfg.uavs.count as f64 * uav + hap,
            generation_probability: cfg.tasks.generation_probability,
            horizon_slots: cfg.horizon_slots,
        }
    }
}

/// The bound and the quantities it rests on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AoiBound {
    /// The bound on an episode's mean slot AoI (finite tasks, every seed), slots.
    pub episode_mean_slot_aoi: f64,
    /// The episode length at which the relaxation attains it, slots.
    pub episode_slots: u64,
    /// The bound on the long-run mean slot AoI (tasks forever), slots.
    pub long_run_mean_slot_aoi: f64,
    /// `K / α`: completions per slot the CPUs allow.
    pub completions_per_slot: f64,
    /// `d_min`: the least age a completion can leave, slots.
    pub min_age_after_completion_slots: u64,
    /// `T_min`: the shortest episode that completes every task, slots.
    pub min_episode_slots: u64,
}

/// `⌈x⌉`, rounded down by a hair first, so floating-point noise only ever loosens the bound.
fn ceil_down(x: f64) -> f64 {
    (x - 1e-9 * x.abs().max(1.0)).ceil().max(0.0)
}

/// The area of a stretch of `len` slots that starts at age `d`: `len·d + len(len−1)/2`.
fn stretch_area(len: f64, d: f64) -> f64 {
    len * d + len * (len - 1.0) / 2.0
}

/// The least area of one user's episode of `t` slots with `drops` later completions, a first
/// stretch of at least `first_min` slots, and ages of at least `d` after each drop.
fn user_area(t: f64, drops: f64, first_min: f64, d: f64) -> f64 {
    if drops == 0.0 {
        return t * (t + 1.0) / 2.0;
    }
    // The unconstrained minimiser of L0(L0+1)/2 + drops·seg((t − L0)/drops).
    let free = (drops * (d - 1.0) + t) / (drops + 1.0);
    let first = free.max(first_min).clamp(0.0, t);
    first * (first + 1.0) / 2.0 + drops * stretch_area((t - first) / drops, d)
}

/// The bound of [`BoundInputs`] (see the module doc).
pub fn lower_bound(i: &BoundInputs) -> AoiBound {
    // A millionth of slack: the slotted CPUs round bits down, and event timing's nanosecond
    // rounding of completion instants gives a task at most a few bits' worth more.
    let k = i.pooled_bits_per_slot * (1.0 + 1e-6);
    let alpha = i.task_bits.max(1.0);
    let d = if alpha <= i.uav_bits_per_slot {
        1.0
    } else {
        1.0 + ceil_down((alpha - i.uav_bits_per_slot) / k)
    };
    let m = i.users.max(1) as f64;
    let s = i.tasks_per_user.max(1) as f64;
    let horizon = i.horizon_slots.max(1);
    let t_min = (ceil_down(m * s * alpha / k) as u64).max(1);
    let first_min: Vec<f64> = (1..=i.users.max(1))
        .map(|j| (2.0 * d).max(ceil_down(2.0 * j as f64 * alpha / k)) - 1.0)
        .collect();
    let mean_at = |t: u64| {
        let t = t as f64;
        let total: f64 = first_min.iter().map(|&l| user_area(t, s - 1.0, l, d)).sum();
        total / (m * t)
    };
    let mut best = (mean_at(t_min.min(horizon)), t_min.min(horizon));
    for t in t_min.min(horizon) + 1..=horizon {
        if (t as f64 / s + 1.0) / 2.0 >= best.0 {
            break;
        }
        let v = mean_at(t);
        if v < best.0 {
            best = (v, t);
        }
    }
    let p = i.generation_probability.clamp(f64::MIN_POSITIVE, 1.0);
    let stretch = (d + (1.0 - p) / p).max(m * alpha / k);
    AoiBound {
        episode_mean_slot_aoi: best.0,
        episode_slots: best.1,
        long_run_mean_slot_aoi: d + (stretch - 1.0) / 2.0,
        completions_per_slot: i.pooled_bits_per_slot / alpha,
        min_age_after_completion_slots: d as u64,
        min_episode_slots: t_min,
    }
}
