//! What every index of every agent's observation and action means, and the bounds it stays
//! in: named segments in the order `observe` writes them (its module doc), so a learner can
//! normalise, slice (`layout("uav_0").observation["aoi"]` in Python) and bound its spaces.
//!
//! The bounds hold by construction: positions over the area (UAVs stay within the users'
//! bounding box) and altitudes over the highest, bits of one task over its size, cycles spent
//! on one task at most its size times the cycles per bit over one slot's capacity, an age at
//! most the horizon (over 10 slots), spectral efficiencies capped at 100 bit/s/Hz (over 10; an
//! SNR of 10³⁰, never reached by a physical link).

use serde::Serialize;

use ntnsim_models::world::WorldConfig;

use crate::layout::{AOI_SCALE, NetworkSize, SPECTRAL_EFFICIENCY_CAP};

/// A run of values of one meaning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    /// Its name (`aoi`, `spectral_efficiency`, …).
    pub name: &'static str,
    /// Its first index.
    pub start: usize,
    /// How many values.
    pub len: usize,
    /// The lowest a value can be.
    pub low: f32,
    /// The highest.
    pub high: f32,
    /// What a value is, and in which order the values run.
    pub meaning: &'static str,
}

/// An agent's observation and action, segment by segment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentLayout {
    /// The observation's segments, in order.
    pub observation: Vec<Segment>,
    /// The action's segments, in order.
    pub action: Vec<Segment>,
}

/// Appends segments one after another.
struct Segments(Vec<Segment>);

impl Segments {
    fn push(
        &mut self,
        name: &'static str,
        len: usize,
        (low, high): (f32, f32),
        meaning: &'static str,
    ) -> &mut Self {
        let start = self.0.last().map_or(0, |s| s.start + s.len);
        self.0.push(Segment {
            name,
            start,
            len,
            low,
            high,
            meaning,
        });
        self
    }
}

const UNIT: (f32, f32) = (0.0, 1.0);
const ACTION: (f32, f32) = (-1.0, 1.0);

/// The bounds of an age observation: at most the horizon, over the scale.
fn age_bounds(cfg: &WorldConfig) -> (f32, f32) {
    (0.0, (cfg.horizon_slots as f32 + 1.0) / AOI_SCALE)
}

/// The bounds of a task's cycles spent over one slot's capacity.
fn cycle_bounds(size_bits: u64, cycles_per_bit: f64, cycles_per_slot: f64) -> (f32, f32) {
    (
        0.0,
        (size_bits as f64 * cycles_per_bit / cycles_per_slot) as f32,
    )
}

/// UAV `u`'s layout (the same for every UAV).
pub fn uav_layout(cfg: &WorldConfig) -> AgentLayout {
    let n = NetworkSize::of(cfg);
    let (u, m, ms, mn) = (
        n.uavs,
        n.users,
        n.users * n.tasks_per_user,
        n.users * n.subchannels,
    );
    let cpu = &cfg.uavs.cpu;
    let mut obs = Segments(Vec::new());
    obs.push(
        "uav_positions",
        3 * u,
        UNIT,
        "per UAV: x and y over the area, altitude over the highest",
    )
    .push(
        "user_positions",
        2 * m,
        UNIT,
        "per user: x and y over the area",
    )
    .push(
        "task_indicator",
        ms,
        UNIT,
        "per user task (m·S + s): 1 for the user's current task",
    )
    .push(
        "uav_cycles",
        ms,
        cycle_bounds(cfg.tasks.size_bits, cpu.cycles_per_bit, cpu.cycles_per_slot),
        "per user task: this UAV's cycles spent on it, over one slot's capacity",
    )
    .push(
        "bits_at_user",
        ms,
        UNIT,
        "per user task: bits left at the user, over the task size",
    )
    .push(
        "bits_buffered",
        ms,
        UNIT,
        "per user task: bits in this UAV's buffer, over the task size",
    )
    .push(
        "aoi",
        m,
        age_bounds(cfg),
        "per user: its age of information, over 10 slots",
    )
    .push(
        "associated",
        m,
        UNIT,
        "per user: 1 if this UAV serves it this slot",
    )
    .push(
        "spectral_efficiency",
        mn,
        (0.0, SPECTRAL_EFFICIENCY_CAP),
        "per user and subchannel (m·N + n): log2(1 + q·Ĝ·p_max) over 10 bit/s/Hz, 0 if not served",
    );
    AgentLayout {
        observation: obs.0,
        action: uav_action(mn, ms),
    }
}

/// A UAV's action segments.
fn uav_action(mn: usize, ms: usize) -> Vec<Segment> {
    let mut act = Segments(Vec::new());
    act.push("velocity", 3, ACTION, "vx, vy, vh as fractions of v_max")
        .push(
            "subchannel_choice",
            mn,
            ACTION,
            "per user and subchannel: chosen where ≥ 0",
        )
        .push(
            "power",
            mn,
            ACTION,
            "per user and subchannel: power, (a + 1)/2 of p_max",
        )
        .push(
            "uav_share",
            ms,
            ACTION,
            "per user task: the share θ computed at the UAV, (a + 1)/2",
        );
    act.0
}

/// The HAP's layout.
pub fn hap_layout(cfg: &WorldConfig) -> AgentLayout {
    let n = NetworkSize::of(cfg);
    let (u, m, ms) = (n.uavs, n.users, n.users * n.tasks_per_user);
    let cpu = &cfg.hap.cpu;
    let mut obs = Segments(Vec::new());
    obs.push(
        "uav_positions",
        3 * u,
        UNIT,
        "per UAV: x and y over the area, altitude over the highest",
    )
    .push(
        "task_indicator",
        ms,
        UNIT,
        "per user task (m·S + s): 1 for the user's current task",
    )
    .push(
        "hap_cycles",
        ms,
        cycle_bounds(cfg.tasks.size_bits, cpu.cycles_per_bit, cpu.cycles_per_slot),
        "per user task: the HAP's cycles spent on it, over one slot's capacity",
    )
    .push(
        "bits_at_hap",
        ms,
        UNIT,
        "per user task: bits queued at the HAP, over the task size",
    )
    .push(
        "aoi",
        m,
        age_bounds(cfg),
        "per user: its age of information, over 10 slots",
    )
    .push(
        "uav_buffered",
        u * ms,
        UNIT,
        "per UAV and user task (u·M·S + m·S + s): bits in that UAV's buffer, over the task size",
    );
    let mut act = Segments(Vec::new());
    act.push(
        "backhaul_power",
        u,
        ACTION,
        "per UAV: backhaul power, (a + 1)/2 of its maximum",
    )
    .push(
        "hap_share",
        ms,
        ACTION,
        "per user task: the share η computed at the HAP, (a + 1)/2",
    );
    AgentLayout {
        observation: obs.0,
        action: act.0,
    }
}
