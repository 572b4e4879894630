//! The tidy per-slot table of a run (`slots.csv`): one row per slot and entity (user or UAV),
//! its position, AoI, rates, bits moved and bits waiting, taken from the world at each slot's
//! end.

use ntnsim_engine::{Record, SimTime};
use ntnsim_models::world::World;
use serde::Serialize;

use crate::output::OutputError;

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

/// Where a streaming run hands what it records as it goes: each slot's rows and, when the
/// scenario records a trace, the events delivered since the last slot. Nothing is held for
/// the whole run, whatever its horizon.
pub trait RunSink {
    /// One slot's rows.
    fn slot(&mut self, rows: &[SlotRow]) -> Result<(), OutputError>;

    /// Trace events delivered since the last call.
    fn events(&mut self, events: &[Record]) -> Result<(), OutputError> {
        let _ = events;
        Ok(())
    }
}

/// Appends the rows of `world` at the end of slot `slot` (at time `now`) to `rows`.
pub(crate) fn record(world: &World, now: SimTime, slot: u64, reward: f64, rows: &mut Vec<SlotRow>) {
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
