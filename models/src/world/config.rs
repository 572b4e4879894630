//! The world's configuration: plain serde structs whose defaults are MODEL.md's paper
//! scenario, so that a scenario file only states what it changes.

use serde::{Deserialize, Serialize};

use crate::backhaul::BackhaulLink;
use crate::channel::{ChannelConfig, Reach};
use crate::compute::{Cpu, TransmissionMode};
use crate::csi::CsiModel;
use crate::geometry::Area;
use crate::kinematics::UavKinematics;
use crate::mobility::MobilityConfig;
use crate::noma::{MAX_USERS_PER_CELL, SicOrder};
use crate::subchannel::SubchannelBandwidth;
use crate::units::Dbm;
use crate::validate::{Checker, Issue};

/// How time advances within a slot (MODEL.md, "Time").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Timing {
    /// The paper's: allocations fixed per slot, bits move in per-slot amounts at slot end.
    #[default]
    Slotted,
    /// The same allocations per slot, but every transfer and computation is a fluid flow whose
    /// completion is an event at its exact instant; rates are recomputed when a flow ends.
    Event,
}

/// The HAP.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HapConfig {
    /// Position `[x, y, h]`, m (the paper: 20 km up; **Decision** above the area's centre).
    pub position_m: [f64; 3],
    /// Its CPU (`C_HAP^max = 5e9` cycles per slot, `c_HAP = 500` cycles/bit).
    #[serde(deserialize_with = "Cpu::deserialize_hap")]
    pub cpu: Cpu,
    /// The UAV → HAP link.
    pub backhaul: BackhaulLink,
}

impl Default for HapConfig {
    fn default() -> Self {
        HapConfig {
            position_m: [1000.0, 1000.0, 20_000.0],
            cpu: Cpu::PAPER_HAP,
            backhaul: BackhaulLink::default(),
        }
    }
}

/// The UAV base stations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavConfig {
    /// How many (`U`; the paper: 2).
    pub count: usize,
    /// Altitude at the start, m (the paper: 400).
    pub initial_altitude_m: f64,
    /// Ground positions `[x, y]` at the start; `None`: uniform in the area (the paper).
    pub initial_positions_m: Option<Vec<[f64; 2]>>,
    /// Speed, altitude and separation limits.
    pub kinematics: UavKinematics,
    /// Its CPU (`C_u^max = 1e9` cycles per slot, `c_u = 200` cycles/bit).
    #[serde(deserialize_with = "Cpu::deserialize_uav")]
    pub cpu: Cpu,
    /// At most this many users associated with one UAV (`L`); `None`: no limit (**Decision**).
    pub max_users: Option<usize>,
    /// Whether a UAV may compute its buffered bits in later slots (the paper: no).
    pub compute_buffered: bool,
}

impl Default for UavConfig {
    fn default() -> Self {
        UavConfig {
            count: 2,
            initial_altitude_m: 400.0,
            initial_positions_m: None,
            kinematics: UavKinematics::default(),
            cpu: Cpu::PAPER_UAV,
            max_users: None,
            compute_buffered: false,
        }
    }
}

/// The ground users.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UserConfig {
    /// How many (`M`; the paper: up to 40).
    pub count: usize,
    /// How they move.
    pub mobility: MobilityConfig,
    /// Total transmit power over a user's subchannels, W (C3; the paper: 0.2).
    pub max_power_w: f64,
    /// Ground positions at the start; `None`: uniform in the area (the paper).
    pub initial_positions_m: Option<Vec<[f64; 2]>>,
}

impl Default for UserConfig {
    fn default() -> Self {
        UserConfig {
            count: 40,
            mobility: MobilityConfig::default(),
            max_power_w: 0.2,
            initial_positions_m: None,
        }
    }
}

/// The users' tasks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// Size `α` of every task, bits (the paper: 10 Mbit).
    pub size_bits: u64,
    /// Probability that a user without a pending task gets one at a slot start (**Decision** 0.5).
    pub generation_probability: f64,
    /// Tasks per user `S`; the episode ends when every user has completed them (the paper: 5).
    pub tasks_per_user: u32,
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig {
            size_bits: 10_000_000,
            generation_probability: 0.5,
            tasks_per_user: 5,
        }
    }
}

/// The user → UAV radio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RadioConfig {
    /// Bandwidth `B` of each UAV, Hz (the paper: 10 MHz).
    pub bandwidth_hz: f64,
    /// Subchannels `N` per UAV (the paper: 8).
    pub subchannels: usize,
    /// Noise density `N0` (the paper: −174 dBm/Hz).
    pub noise_density: Dbm,
    /// Subchannels per user per slot (**Decision**: 2, the figures').
    pub max_subchannels_per_user: usize,
    /// Users per subchannel of one UAV (**Decision**: 4, the figures').
    pub max_users_per_subchannel: usize,
    /// SIC decoding order (the paper: ascending gain).
    pub sic_order: SicOrder,
    /// Whether users of other UAVs on the same subchannel index interfere.
    pub inter_cell_interference: bool,
    /// C7: a link whose robust rate is below this is not scheduled, bit/s (default 0).
    pub min_rate_bps: f64,
    /// How a subchannel's bandwidth `B_n` follows from `bandwidth_hz` (the paper: `B/N`).
    pub subchannel_bandwidth: SubchannelBandwidth,
}

impl Default for RadioConfig {
    fn default() -> Self {
        RadioConfig {
            bandwidth_hz: 10e6,
            subchannels: 8,
            noise_density: Dbm(-174.0),
            max_subchannels_per_user: 2,
            max_users_per_subchannel: 4,
            sic_order: SicOrder::AscendingGain,
            inter_cell_interference: true,
            min_rate_bps: 0.0,
            subchannel_bandwidth: SubchannelBandwidth::Split,
        }
    }
}

/// A whole world. Every field has MODEL.md's paper-scenario default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// Slot length `Δ`, s (**Decision**: 1).
    pub slot_s: f64,
    /// Horizon `T`, slots: the episode is truncated there.
    pub horizon_slots: u64,
    /// Slotted (the paper) or event timing.
    pub timing: Timing,
    /// Elastic (the paper's proposal) or Fixed (Baseline 2).
    pub mode: TransmissionMode,
    /// The users' area (**Decision**: 2 km × 2 km).
    pub area: Area,
    /// The HAP.
    pub hap: HapConfig,
    /// The UAVs.
    pub uavs: UavConfig,
    /// The users.
    pub users: UserConfig,
    /// The tasks.
    pub tasks: TaskConfig,
    /// The radio.
    pub radio: RadioConfig,
    /// The user → UAV channel.
    pub channel: ChannelConfig,
    /// CSI uncertainty.
    pub csi: CsiModel,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            slot_s: 1.0,
            horizon_slots: 200,
            timing: Timing::Slotted,
            mode: TransmissionMode::Elastic,
            area: Area::default(),
            hap: HapConfig::default(),
            uavs: UavConfig::default(),
            users: UserConfig::default(),
            tasks: TaskConfig::default(),
            radio: RadioConfig::default(),
            channel: ChannelConfig::default(),
            csi: CsiModel::default(),
        }
    }
}

/// Limits that keep a world within memory: observations grow with `M·S·U`.
pub const MAX_USERS: usize = 100_000;
/// The most UAVs.
pub const MAX_UAVS: usize = 1024;
/// The most subchannels.
pub const MAX_SUBCHANNELS: usize = 4096;
/// The most bits one episode may generate (`2^62`: sums of them never overflow a u64).
pub(crate) const MAX_EPISODE_BITS: u128 = 1 << 62;
/// The most tasks per user.
pub const MAX_TASKS_PER_USER: u32 = 10_000;

impl WorldConfig {
    /// Every value out of its range, each with its path and the allowed range; empty if the
    /// configuration is valid.
    pub fn validate(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        c.within("slot_s", self.slot_s, 1e-3, 3600.0);
        if self.horizon_slots == 0 {
            c.push("horizon_slots", "must be at least 1, got 0".into());
        }
        c.within("area.width_m", self.area.width_m, 1.0, 1e7);
        c.within("area.height_m", self.area.height_m, 1.0, 1e7);
        self.check_hap(&mut c);
        self.check_uavs(&mut c);
        let m = &self.users;
        c.count("users.count", m.count, 1, MAX_USERS);
        c.nested("users.mobility", m.mobility.validate());
        c.within("users.max_power_w", m.max_power_w, 1e-9, 1e3);
        self.check_positions(
            &mut c,
            "users.initial_positions_m",
            m.initial_positions_m.as_deref(),
            m.count,
        );
        self.check_tasks(&mut c);
        self.check_radio(&mut c);
        c.nested("channel", self.channel.validate());
        c.nested("csi", self.csi.validate());
        if c.issues.is_empty() {
            self.check_reach(&mut c);
        }
        c.issues
    }

    fn check_hap(&self, c: &mut Checker) {
        // The HAP may stand off the area, not beyond where a link budget means anything.
        for i in 0..2 {
            c.within(
                &format!("hap.position_m[{i}]"),
                self.hap.position_m[i],
                -1e8,
                1e8,
            );
        }
        c.within("hap.position_m[2]", self.hap.position_m[2], 1.0, 1e6);
        c.within(
            "hap.cpu.cycles_per_slot",
            self.hap.cpu.cycles_per_slot,
            1.0,
            1e15,
        );
        c.within(
            "hap.cpu.cycles_per_bit",
            self.hap.cpu.cycles_per_bit,
            1e-3,
            1e9,
        );
        c.nested("hap.backhaul", self.hap.backhaul.validate());
    }

    /// The standard's models against where the UAVs can fly.
    fn check_reach(&self, c: &mut Checker) {
        let k = &self.uavs.kinematics;
        let reach = Reach {
            altitude_min_m: k.altitude_min_m,
            altitude_max_m: k.altitude_max_m,
            max_horizontal_m: self.area.width_m.hypot(self.area.height_m),
        };
        c.issues
            .extend(self.channel.validate_reach(reach, "world.channel"));
        c.issues.extend(self.hap.backhaul.validate_reach(
            self.hap.position_m,
            &self.area,
            k.altitude_max_m,
        ));
    }

    fn check_uavs(&self, c: &mut Checker) {
        let u = &self.uavs;
        c.count("uavs.count", u.count, 1, MAX_UAVS);
        let k = &u.kinematics;
        c.within("uavs.kinematics.v_max_m_per_s", k.v_max_m_per_s, 0.0, 1e4);
        c.within(
            "uavs.kinematics.altitude_min_m",
            k.altitude_min_m,
            1e-3,
            1e6,
        );
        c.within(
            "uavs.kinematics.altitude_max_m",
            k.altitude_max_m,
            1e-3,
            1e6,
        );
        c.within(
            "uavs.kinematics.separation_min_m",
            k.separation_min_m,
            0.0,
            1e6,
        );
        if k.altitude_max_m < k.altitude_min_m {
            c.push(
                "uavs.kinematics.altitude_max_m",
                format!(
                    "must be at least altitude_min_m ({}), got {}",
                    k.altitude_min_m, k.altitude_max_m
                ),
            );
        }
        if !(u.initial_altitude_m >= k.altitude_min_m && u.initial_altitude_m <= k.altitude_max_m) {
            c.push(
                "uavs.initial_altitude_m",
                format!(
                    "must lie in [{}, {}] (the altitude bounds), got {}",
                    k.altitude_min_m, k.altitude_max_m, u.initial_altitude_m
                ),
            );
        }
        self.check_positions(
            c,
            "uavs.initial_positions_m",
            u.initial_positions_m.as_deref(),
            u.count,
        );
        c.within("uavs.cpu.cycles_per_slot", u.cpu.cycles_per_slot, 1.0, 1e15);
        c.within("uavs.cpu.cycles_per_bit", u.cpu.cycles_per_bit, 1e-3, 1e9);
        if let Some(l) = u.max_users
            && l == 0
        {
            c.push(
                "uavs.max_users",
                "must be at least 1 (or absent for no limit), got 0".into(),
            );
        }
        if let Some(l) = u.max_users
            && l.saturating_mul(u.count) < self.users.count
        {
            c.push(
                "uavs.max_users",
                format!(
                    "{} UAVs × {} users each cannot serve {} users",
                    u.count, l, self.users.count
                ),
            );
        }
    }

    fn check_tasks(&self, c: &mut Checker) {
        let t = &self.tasks;
        if t.size_bits == 0 {
            c.push("tasks.size_bits", "must be at least 1, got 0".into());
        }
        // Every bit an episode generates is counted in u64 sums: their total must fit.
        let total =
            u128::from(t.size_bits) * u128::from(t.tasks_per_user) * self.users.count as u128;
        if total > MAX_EPISODE_BITS {
            c.push(
                "tasks.size_bits",
                format!(
                    "users × tasks_per_user × size_bits = {total} bits exceeds the {MAX_EPISODE_BITS} \
                     an episode's bit counters hold, got size_bits {}",
                    t.size_bits
                ),
            );
        }
        if !(0.0..=1.0).contains(&t.generation_probability) {
            c.push(
                "tasks.generation_probability",
                format!("must lie in [0, 1], got {}", t.generation_probability),
            );
        }
        if t.tasks_per_user == 0 || t.tasks_per_user > MAX_TASKS_PER_USER {
            c.push(
                "tasks.tasks_per_user",
                format!(
                    "must be at least 1 and at most {MAX_TASKS_PER_USER}, got {}",
                    t.tasks_per_user
                ),
            );
        }
    }

    fn check_radio(&self, c: &mut Checker) {
        let r = &self.radio;
        c.within("radio.bandwidth_hz", r.bandwidth_hz, 1.0, 1e12);
        if let SubchannelBandwidth::Fixed(hz) = r.subchannel_bandwidth {
            c.within("radio.subchannel_bandwidth.Fixed", hz, 1.0, 1e12);
        }
        c.count("radio.subchannels", r.subchannels, 1, MAX_SUBCHANNELS);
        c.within("radio.noise_density", r.noise_density.0, -300.0, 0.0);
        c.count(
            "radio.max_subchannels_per_user",
            r.max_subchannels_per_user,
            1,
            r.subchannels.max(1),
        );
        c.count(
            "radio.max_users_per_subchannel",
            r.max_users_per_subchannel,
            1,
            MAX_USERS_PER_CELL,
        );
        c.non_negative("radio.min_rate_bps", r.min_rate_bps);
    }

    fn check_positions(
        &self,
        c: &mut Checker,
        path: &str,
        positions: Option<&[[f64; 2]]>,
        count: usize,
    ) {
        let Some(ps) = positions else { return };
        if ps.len() != count {
            c.push(
                path,
                format!(
                    "must list one position per entity ({count}), got {}",
                    ps.len()
                ),
            );
        }
        for (i, p) in ps.iter().enumerate() {
            let inside = p[0].is_finite()
                && p[1].is_finite()
                && p[0] >= 0.0
                && p[1] >= 0.0
                && p[0] <= self.area.width_m
                && p[1] <= self.area.height_m;
            if !inside {
                c.push(
                    &format!("{path}[{i}]"),
                    format!(
                        "must lie in the area [0, {}] × [0, {}], got {:?}",
                        self.area.width_m, self.area.height_m, p
                    ),
                );
            }
        }
    }
}
