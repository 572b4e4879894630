//! Observation and action vectors (the paper's `(uavstate)`, `(hapstate)`, `(uavhapaction)`).
//!
//! Observations are `f32`, scaled to moderate ranges: positions by the area (altitudes by
//! `h_max`), bits by the task size `α`, cycles by the CPU's capacity, AoI by 10 slots; each
//! segment's name and bounds are `spaces`'.
//!
//! UAV `u` sees, in this order: every UAV's position (3U), every user's position (2M), and
//! per user task (M·S each) the task indicator `I_{m,s}`, the UAV cycles spent on it so far
//! `C_usage^u` (over one slot's capacity), its bits left at the user `α^rem`, its bits in this
//! UAV's buffer `O^u`; then every user's AoI (M) — the paper's set — and, as an addition the paper lacks,
//! whether each user is associated with this UAV (M), without which a UAV cannot tell whom it
//! serves; and, a second addition, per user and subchannel (M·N) the spectral efficiency
//! `log2(1 + q·Ĝ·p_max)` (over 10 bit/s/Hz) that this slot's channel estimates promise at
//! full power, 0 for users it does not serve — the paper's state has no channel state, and
//! without it no actor can choose a good subchannel (the greedy baseline uses exactly this).
//!
//! The HAP sees every UAV's position (3U), per user task `I_{m,s}`, the HAP cycles spent on it
//! so far `C_usage^HAP` (over one slot's capacity), its bits queued at the HAP `O^HAP` (M·S each), every user's
//! AoI (M), and every UAV's buffered bits per user task `O^u(t−1)` (U·M·S).
//!
//! Actions lie in `[-1, 1]`. UAV `u`: velocity `(vx, vy, vh)` as fractions of `v_max` (3),
//! subchannel choices `K_m^{u,n}` (M·N, binary: 1 where `≥ 0`), powers `p_m^{u,n}` as
//! fractions of `p_max` (M·N), computing shares `θ_{m,s}` (M·S). HAP: backhaul power per UAV
//! as a fraction of its maximum (U), computing shares `η_{m,s}` (M·S).

use ntnsim_models::csi::planned_rate_bps;
use ntnsim_models::world::World;

use crate::layout::{AOI_SCALE, SPECTRAL_EFFICIENCY_CAP, SPECTRAL_EFFICIENCY_SCALE};

/// The index `s` of user `m`'s current task among its `S`.
fn task_slot(world: &World, m: usize) -> Option<usize> {
    let u = &world.users()[m];
    u.task
        .as_ref()
        .map(|t| t.id().share_index(world.config().tasks.tasks_per_user))
}

fn push_positions(world: &World, out: &mut Vec<f32>) {
    let (w, h, z) = (
        world.config().area.width_m,
        world.config().area.height_m,
        world.config().uavs.kinematics.altitude_max_m,
    );
    for uav in world.uavs() {
        out.extend([
            (uav.position.x / w) as f32,
            (uav.position.y / h) as f32,
            (uav.position.z / z) as f32,
        ]);
    }
}

/// UAV `u`'s observation, written into `out` (cleared first).
pub(crate) fn observe_uav(world: &World, u: usize, out: &mut Vec<f32>) {
    out.clear();
    let (m_count, s_count) = (
        world.users().len(),
        world.config().tasks.tasks_per_user as usize,
    );
    let alpha = world.config().tasks.size_bits as f64;
    push_positions(world, out);
    let (w, h) = (world.config().area.width_m, world.config().area.height_m);
    for user in world.users() {
        out.extend([
            (user.mobility.position.x / w) as f32,
            (user.mobility.position.y / h) as f32,
        ]);
    }
    let base = out.len();
    out.resize(base + 4 * m_count * s_count, 0.0);
    let ms = m_count * s_count;
    for m in 0..m_count {
        let (Some(s), Some(task)) = (task_slot(world, m), world.users()[m].task.as_ref()) else {
            continue;
        };
        let i = m * s_count + s;
        out[base + i] = 1.0;
        let cycles = task.computed_uav_bits() as f64 * world.config().uavs.cpu.cycles_per_bit;
        out[base + ms + i] = (cycles / world.config().uavs.cpu.cycles_per_slot) as f32;
        out[base + 2 * ms + i] = (task.at_user_bits() as f64 / alpha) as f32;
        out[base + 3 * ms + i] =
            ((task.buffered_bits()[u] + task.fresh_bits()[u]) as f64 / alpha) as f32;
    }
    for user in world.users() {
        out.push(user.slot_age.get() as f32 / AOI_SCALE);
    }
    for user in world.users() {
        out.push(f32::from(u8::from(
            user.serving.is_some_and(|s| s.index() == u),
        )));
    }
    // The spectral efficiency each served user could plan at full power on each
    // subchannel, from this slot's estimates (what the UAV measured; 0 for the others).
    let (q, p_max) = (world.robust_factor(), world.config().users.max_power_w);
    for user in world.users() {
        if user.serving.is_some_and(|s| s.index() == u) {
            out.extend(user.gains_est.iter().map(|&g| {
                ((planned_rate_bps(1.0, q, g, p_max) / SPECTRAL_EFFICIENCY_SCALE) as f32)
                    .min(SPECTRAL_EFFICIENCY_CAP)
            }));
        } else {
            out.extend(std::iter::repeat_n(0.0, world.config().radio.subchannels));
        }
    }
}

/// The HAP's observation, written into `out` (cleared first).
pub(crate) fn observe_hap(world: &World, out: &mut Vec<f32>) {
    out.clear();
    let (m_count, s_count, u_count) = (
        world.users().len(),
        world.config().tasks.tasks_per_user as usize,
        world.uavs().len(),
    );
    let alpha = world.config().tasks.size_bits as f64;
    let ms = m_count * s_count;
    push_positions(world, out);
    let base = out.len();
    out.resize(base + 3 * ms, 0.0);
    for m in 0..m_count {
        let (Some(s), Some(task)) = (task_slot(world, m), world.users()[m].task.as_ref()) else {
            continue;
        };
        let i = m * s_count + s;
        out[base + i] = 1.0;
        let cycles = task.computed_hap_bits() as f64 * world.config().hap.cpu.cycles_per_bit;
        out[base + ms + i] = (cycles / world.config().hap.cpu.cycles_per_slot) as f32;
        out[base + 2 * ms + i] = (task.at_hap_bits() as f64 / alpha) as f32;
    }
    for user in world.users() {
        out.push(user.slot_age.get() as f32 / AOI_SCALE);
    }
    let base = out.len();
    out.resize(base + u_count * ms, 0.0);
    for m in 0..m_count {
        let (Some(s), Some(task)) = (task_slot(world, m), world.users()[m].task.as_ref()) else {
            continue;
        };
        for u in 0..u_count {
            out[base + u * ms + m * s_count + s] =
                ((task.buffered_bits()[u] + task.fresh_bits()[u]) as f64 / alpha) as f32;
        }
    }
}
