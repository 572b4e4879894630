//! The sizes and layouts of every agent's vectors (the paper's `(uavstate)`, `(hapstate)`,
//! `(uavhapaction)`), known from the configuration before the first step; the order of the
//! values is `observe`'s module doc.

use serde::{Deserialize, Serialize};

use ntnsim_models::validate::{Checker, Issue};
use ntnsim_models::world::WorldConfig;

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
    /// the slot's link draws. It stays above the peak memory `ntnsim bench slots` measures
    /// (the figures: `CHANGELOG.md`).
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

/// The largest observation or action vector of one agent, in values.
pub const MAX_AGENT_VECTOR: usize = 50_000_000;

/// Every value of `cfg` out of its range ([`WorldConfig::validate`]); where there is none,
/// the agents' vectors, which grow with `M·S·U`: a world whose vectors would not fit memory
/// is refused.
pub fn check_config(cfg: &WorldConfig) -> Vec<Issue> {
    let issues = cfg.validate();
    if !issues.is_empty() {
        return issues;
    }
    let mut c = Checker::default();
    let sizes = AgentSizes::of(cfg);
    for (name, n) in [
        ("UAV observation", sizes.uav_observation),
        ("HAP observation", sizes.hap_observation),
        ("UAV action", sizes.uav_action),
        ("HAP action", sizes.hap_action),
    ] {
        if n > MAX_AGENT_VECTOR {
            c.push(
                "users.count",
                format!("the {name} would hold {n} values (more than {MAX_AGENT_VECTOR}): fewer users, tasks per user, UAVs or subchannels"),
            );
        }
    }
    c.issues
}

/// Ages are observed over this many slots.
pub(crate) const AOI_SCALE: f32 = 10.0;
/// Spectral efficiencies (bit/s/Hz) are observed over this scale.
pub(crate) const SPECTRAL_EFFICIENCY_SCALE: f64 = 10.0;
/// The highest spectral efficiency observed, over its scale: 100 bit/s/Hz, an SNR of 10³⁰
/// that no physical link reaches, so the observation space is bounded (`spaces`).
pub(crate) const SPECTRAL_EFFICIENCY_CAP: f32 = 10.0;
