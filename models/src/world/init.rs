//! A world's first state: where the users and UAVs start (given, or uniform in the area from
//! the `"init"` stream, users first), and each user's substreams of the run's seed.

use ntnsim_engine::{RandomStreams, StreamRng};
use rand::RngExt;

use super::{UavState, UserState, WorldConfig};
use crate::aoi::{ContinuousAge, SlotAge};
use crate::geometry::{Aerial, Ground};
use crate::mobility::MobilityState;

/// The starting position of entity `i`: the given one, or uniform in the area.
fn initial_position(
    given: Option<&Vec<[f64; 2]>>,
    i: usize,
    area: &crate::geometry::Area,
    rng: &mut StreamRng,
) -> Ground {
    match given {
        Some(ps) => Ground::new(ps[i][0], ps[i][1]),
        None => Ground::new(
            rng.random::<f64>() * area.width_m,
            rng.random::<f64>() * area.height_m,
        ),
    }
}

/// Every user at its starting position, with its own substreams of the run's seed.
pub(super) fn initial_users(
    cfg: &WorldConfig,
    streams: &RandomStreams,
    init: &mut StreamRng,
    large_scale: &str,
) -> Vec<UserState> {
    (0..cfg.users.count)
        .map(|i| {
            let given = cfg.users.initial_positions_m.as_ref();
            let position = initial_position(given, i, &cfg.area, init);
            UserState {
                mobility: MobilityState::at(position),
                task: None,
                generated_tasks: 0,
                completed_tasks: 0,
                slot_age: SlotAge::default(),
                continuous_age: ContinuousAge::default(),
                serving: None,
                gains_est: vec![0.0; cfg.radio.subchannels],
                sent_bits: 0,
                outage: false,
                finished_task: None,
                rng_mobility: streams.substream("mobility", i as u64),
                rng_fading: streams.substream("fading", i as u64),
                rng_large_scale: streams.substream(large_scale, i as u64),
                rng_csi: streams.substream("csi", i as u64),
                rng_tasks: streams.substream("tasks", i as u64),
            }
        })
        .collect()
}

/// Every UAV at its starting position and altitude.
pub(super) fn initial_uavs(cfg: &WorldConfig, init: &mut StreamRng) -> Vec<UavState> {
    (0..cfg.uavs.count)
        .map(|i| {
            let given = cfg.uavs.initial_positions_m.as_ref();
            let g = initial_position(given, i, &cfg.area, init);
            UavState {
                position: Aerial::new(g.x, g.y, cfg.uavs.initial_altitude_m),
                arrivals: Vec::new(),
                cycles_used: 0.0,
                backhaul_rate_bps: 0.0,
                forwarded_bits: 0,
            }
        })
        .collect()
}
