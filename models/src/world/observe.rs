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

use serde::{Deserialize, Serialize};

use super::{World, WorldConfig};
use crate::csi::planned_rate_bps;

/// The sizes of every agent's vectors, known before the first step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct AgentSizes {
    /// Values in a UAV's observation.
    pub uav_observation: usize,
    /// Values in a UAV's action.
    pub uav_action: usize,
    /// Values in the HAP's observation.
    pub hap_observation: usize,
    /// Values in the HAP's action.
    pub hap_action: usize,
}

impl AgentSizes {
    /// An estimate of the memory one environment of `cfg` holds, bytes, meant as an upper
    /// bound (what refusing a world up front needs): a fixed 64 MiB for the program; every
    /// agent's observation and action vectors counted four times (the env's, a step's and a
    /// policy's copies, on the dense path; the sparse path allocates none of them); and per
    /// user an allowance of `24·U·N + 512` bytes for its state — its four stream generators,
    /// its estimated gains towards the serving UAV (`N` values), its task's per-UAV counters,
    /// the slot's link draws. Measured (peak RSS of `ntnsim bench slots --slots 3`, greedy,
    /// 2 UAVs, 8 subchannels): 10⁴ users estimate 93 MiB and ran in 43 MiB dense, 41 MiB
    /// sparse; 10⁵ users estimate 358 MiB and ran in 267 MiB dense, 255 MiB sparse.
    pub fn memory_estimate_bytes(cfg: &WorldConfig) -> u128 {
        let s = AgentSizes::of(cfg);
        let uavs = cfg.uavs.count as u128;
        let floats = uavs * (s.uav_observation + s.uav_action) as u128
            + (s.hap_observation + s.hap_action) as u128;
        let per_user = 24 * uavs * cfg.radio.subchannels as u128 + 512;
        (64 << 20) + 16 * floats + cfg.users.count as u128 * per_user
    }

    /// The sizes for a configuration.
    pub fn of(cfg: &WorldConfig) -> AgentSizes {
        AgentSizes::for_size(NetworkSize::of(cfg))
    }

    /// The sizes for these counts.
    pub fn for_size(size: NetworkSize) -> AgentSizes {
        let (u, m, n, s) = (size.uavs, size.users, size.subchannels, size.tasks_per_user);
        let ms = m.saturating_mul(s);
        AgentSizes {
            uav_observation: 3 * u + 2 * m + 4 * ms + m + m + m.saturating_mul(n),
            uav_action: 3 + 2 * m.saturating_mul(n) + ms,
            hap_observation: 3 * u + 3 * ms + m + u.saturating_mul(ms),
            hap_action: u + ms,
        }
    }
}

/// The counts every vector's layout depends on: users `M`, UAVs `U`, subchannels `N`, task
/// slots per user `S`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct NetworkSize {
    /// `M`.
    pub users: usize,
    /// `U`.
    pub uavs: usize,
    /// `N`.
    pub subchannels: usize,
    /// `S`.
    pub tasks_per_user: usize,
}

impl NetworkSize {
    /// The counts of a configuration.
    pub fn of(cfg: &WorldConfig) -> NetworkSize {
        NetworkSize {
            users: cfg.users.count,
            uavs: cfg.uavs.count,
            subchannels: cfg.radio.subchannels,
            tasks_per_user: cfg.tasks.tasks_per_user as usize,
        }
    }
}

/// Where each value sits in the observation vectors (the order the module doc gives; the
/// writers below fill them in that order). Per-task fields are indexed `m·S + s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObservationLayout {
    size: NetworkSize,
}

/// The per-task fields of a UAV's observation, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UavTaskField {
    /// `I_{m,s}`.
    Indicator = 0,
    /// UAV cycles spent, over one slot's capacity.
    UavCycles = 1,
    /// Bits left at the user, over `α`.
    AtUser = 2,
    /// Bits in this UAV's buffer, over `α`.
    Buffered = 3,
}

/// The per-task fields of the HAP's observation, in order (then the UAV buffers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HapTaskField {
    /// `I_{m,s}`.
    Indicator = 0,
    /// HAP cycles spent, over one slot's capacity.
    HapCycles = 1,
    /// Bits queued at the HAP, over `α`.
    AtHap = 2,
}

impl ObservationLayout {
    /// The layout for these counts.
    pub fn new(size: NetworkSize) -> ObservationLayout {
        ObservationLayout { size }
    }

    fn tasks(&self) -> usize {
        self.size.users * self.size.tasks_per_user
    }

    fn task(&self, m: usize, s: usize) -> usize {
        m * self.size.tasks_per_user + s
    }

    /// UAV or HAP observation: UAV `j`'s coordinate `axis` (0 = x, 1 = y, 2 = altitude).
    pub fn uav_position(&self, j: usize, axis: usize) -> usize {
        3 * j + axis
    }

    /// UAV observation: user `m`'s coordinate `axis` (0 = x, 1 = y).
    pub fn user_position(&self, m: usize, axis: usize) -> usize {
        3 * self.size.uavs + 2 * m + axis
    }

    /// UAV observation: `field` of user `m`'s task slot `s`.
    pub fn uav_task(&self, field: UavTaskField, m: usize, s: usize) -> usize {
        3 * self.size.uavs + 2 * self.size.users + field as usize * self.tasks() + self.task(m, s)
    }

    /// UAV observation: user `m`'s AoI (over 10 slots).
    pub fn uav_age(&self, m: usize) -> usize {
        3 * self.size.uavs + 2 * self.size.users + 4 * self.tasks() + m
    }

    /// UAV observation: whether user `m` is associated with this UAV.
    pub fn associated(&self, m: usize) -> usize {
        self.uav_age(m) + self.size.users
    }

    /// UAV observation: user `m`'s spectral efficiency on subchannel `n` (over 10 bit/s/Hz).
    pub fn spectral_efficiency(&self, m: usize, n: usize) -> usize {
        self.uav_age(0) + 2 * self.size.users + m * self.size.subchannels + n
    }

    /// HAP observation: `field` of user `m`'s task slot `s`.
    pub fn hap_task(&self, field: HapTaskField, m: usize, s: usize) -> usize {
        3 * self.size.uavs + field as usize * self.tasks() + self.task(m, s)
    }

    /// HAP observation: user `m`'s AoI (over 10 slots).
    pub fn hap_age(&self, m: usize) -> usize {
        3 * self.size.uavs + 3 * self.tasks() + m
    }

    /// HAP observation: UAV `u`'s buffered bits of user `m`'s task slot `s` (over `α`).
    pub fn hap_buffered(&self, u: usize, m: usize, s: usize) -> usize {
        self.hap_age(0) + self.size.users + u * self.tasks() + self.task(m, s)
    }
}

/// Where each decision sits in the action vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActionLayout {
    users: usize,
    subchannels: usize,
    tasks_per_user: usize,
    uavs: usize,
}

impl ActionLayout {
    /// The layout for a configuration.
    pub fn of(cfg: &WorldConfig) -> ActionLayout {
        ActionLayout::new(NetworkSize::of(cfg))
    }

    /// The layout for these counts.
    pub fn new(size: NetworkSize) -> ActionLayout {
        ActionLayout {
            users: size.users,
            subchannels: size.subchannels,
            tasks_per_user: size.tasks_per_user,
            uavs: size.uavs,
        }
    }

    /// UAV action: velocity component `axis` (0 = x, 1 = y, 2 = altitude).
    pub fn velocity(&self, axis: usize) -> usize {
        axis
    }

    /// UAV action: the subchannel choice `K` of user `m` on subchannel `n`.
    pub fn subchannel_choice(&self, m: usize, n: usize) -> usize {
        3 + m * self.subchannels + n
    }

    /// UAV action: the power of user `m` on subchannel `n`.
    pub fn power(&self, m: usize, n: usize) -> usize {
        3 + self.users * self.subchannels + m * self.subchannels + n
    }

    /// UAV action: the share `θ` of user `m`'s task `s`.
    pub fn uav_share(&self, m: usize, s: usize) -> usize {
        3 + 2 * self.users * self.subchannels + m * self.tasks_per_user + s
    }

    /// UAV action: the positions of every share `θ` (the last `M·S` values).
    pub fn uav_shares(&self) -> std::ops::Range<usize> {
        let start = self.uav_share(0, 0);
        start..start + self.users * self.tasks_per_user
    }

    /// HAP action: the backhaul power of UAV `u`.
    pub fn backhaul_power(&self, u: usize) -> usize {
        u
    }

    /// HAP action: the share `η` of user `m`'s task `s`.
    pub fn hap_share(&self, m: usize, s: usize) -> usize {
        self.uavs + m * self.tasks_per_user + s
    }

    /// HAP action: the positions of every share `η` (the last `M·S` values).
    pub fn hap_shares(&self) -> std::ops::Range<usize> {
        let start = self.hap_share(0, 0);
        start..start + self.users * self.tasks_per_user
    }
}

/// Ages are observed over this many slots.
pub(super) const AOI_SCALE: f32 = 10.0;
/// Spectral efficiencies (bit/s/Hz) are observed over this scale.
const SPECTRAL_EFFICIENCY_SCALE: f64 = 10.0;
/// The highest spectral efficiency observed, over its scale: 100 bit/s/Hz, an SNR of 10³⁰
/// that no physical link reaches, so the observation space is bounded (`spaces`).
pub(super) const SPECTRAL_EFFICIENCY_CAP: f32 = 10.0;

impl World {
    /// The index `s` of user `m`'s current task among its `S`.
    fn task_slot(&self, m: usize) -> Option<usize> {
        let u = &self.state.users[m];
        u.task
            .as_ref()
            .map(|t| t.id().share_index(self.setup.cfg.tasks.tasks_per_user))
    }

    fn push_positions(&self, out: &mut Vec<f32>) {
        let (w, h, z) = (
            self.setup.cfg.area.width_m,
            self.setup.cfg.area.height_m,
            self.setup.cfg.uavs.kinematics.altitude_max_m,
        );
        for uav in &self.state.uavs {
            out.extend([
                (uav.position.x / w) as f32,
                (uav.position.y / h) as f32,
                (uav.position.z / z) as f32,
            ]);
        }
    }

    /// UAV `u`'s observation, written into `out` (cleared first).
    pub fn observe_uav(&self, u: usize, out: &mut Vec<f32>) {
        out.clear();
        let (m_count, s_count) = (
            self.state.users.len(),
            self.setup.cfg.tasks.tasks_per_user as usize,
        );
        let alpha = self.setup.cfg.tasks.size_bits as f64;
        self.push_positions(out);
        let (w, h) = (self.setup.cfg.area.width_m, self.setup.cfg.area.height_m);
        for user in &self.state.users {
            out.extend([
                (user.mobility.position.x / w) as f32,
                (user.mobility.position.y / h) as f32,
            ]);
        }
        let base = out.len();
        out.resize(base + 4 * m_count * s_count, 0.0);
        let ms = m_count * s_count;
        for m in 0..m_count {
            let (Some(s), Some(task)) = (self.task_slot(m), self.state.users[m].task.as_ref())
            else {
                continue;
            };
            let i = m * s_count + s;
            out[base + i] = 1.0;
            let cycles = task.computed_uav_bits() as f64 * self.setup.cfg.uavs.cpu.cycles_per_bit;
            out[base + ms + i] = (cycles / self.setup.cfg.uavs.cpu.cycles_per_slot) as f32;
            out[base + 2 * ms + i] = (task.at_user_bits() as f64 / alpha) as f32;
            out[base + 3 * ms + i] =
                ((task.buffered_bits()[u] + task.fresh_bits()[u]) as f64 / alpha) as f32;
        }
        for user in &self.state.users {
            out.push(user.slot_age.get() as f32 / AOI_SCALE);
        }
        for user in &self.state.users {
            out.push(f32::from(u8::from(
                user.serving.is_some_and(|s| s.index() == u),
            )));
        }
        // The spectral efficiency each served user could plan at full power on each
        // subchannel, from this slot's estimates (what the UAV measured; 0 for the others).
        let (q, p_max) = (
            self.setup.derived.robust_factor,
            self.setup.cfg.users.max_power_w,
        );
        for user in &self.state.users {
            if user.serving.is_some_and(|s| s.index() == u) {
                out.extend(user.gains_est.iter().map(|&g| {
                    ((planned_rate_bps(1.0, q, g, p_max) / SPECTRAL_EFFICIENCY_SCALE) as f32)
                        .min(SPECTRAL_EFFICIENCY_CAP)
                }));
            } else {
                out.extend(std::iter::repeat_n(0.0, self.setup.cfg.radio.subchannels));
            }
        }
    }

    /// The HAP's observation, written into `out` (cleared first).
    pub fn observe_hap(&self, out: &mut Vec<f32>) {
        out.clear();
        let (m_count, s_count, u_count) = (
            self.state.users.len(),
            self.setup.cfg.tasks.tasks_per_user as usize,
            self.state.uavs.len(),
        );
        let alpha = self.setup.cfg.tasks.size_bits as f64;
        let ms = m_count * s_count;
        self.push_positions(out);
        let base = out.len();
        out.resize(base + 3 * ms, 0.0);
        for m in 0..m_count {
            let (Some(s), Some(task)) = (self.task_slot(m), self.state.users[m].task.as_ref())
            else {
                continue;
            };
            let i = m * s_count + s;
            out[base + i] = 1.0;
            let cycles = task.computed_hap_bits() as f64 * self.setup.cfg.hap.cpu.cycles_per_bit;
            out[base + ms + i] = (cycles / self.setup.cfg.hap.cpu.cycles_per_slot) as f32;
            out[base + 2 * ms + i] = (task.at_hap_bits() as f64 / alpha) as f32;
        }
        for user in &self.state.users {
            out.push(user.slot_age.get() as f32 / AOI_SCALE);
        }
        let base = out.len();
        out.resize(base + u_count * ms, 0.0);
        for m in 0..m_count {
            let (Some(s), Some(task)) = (self.task_slot(m), self.state.users[m].task.as_ref())
            else {
                continue;
            };
            for u in 0..u_count {
                out[base + u * ms + m * s_count + s] =
                    ((task.buffered_bits()[u] + task.fresh_bits()[u]) as f64 / alpha) as f32;
            }
        }
    }
}
