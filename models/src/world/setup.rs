//! What every stage of the slot reads and none changes: the configuration, the quantities
//! derived from it once, and the channel and mobility models it builds.

use ntnsim_engine::{Rounding, SimDuration, SimTime};

use super::{WorldConfig, WorldError};
use crate::backhaul::Backhaul;
use crate::channel::ChannelModel;
use crate::geometry::Aerial;
use crate::mobility::UserMobility;
use crate::units::noise_power_w;
use crate::validate::Issue;

/// Quantities derived once from the configuration.
#[derive(Debug, Clone, Copy)]
pub(super) struct Derived {
    pub(super) subchannel_bandwidth_hz: f64,
    pub(super) noise_w: f64,
    pub(super) robust_factor: f64,
    pub(super) slot: SimDuration,
    pub(super) hap: Aerial,
    pub(super) backhaul: Backhaul,
}

impl Derived {
    fn of(cfg: &WorldConfig) -> Result<Derived, Vec<Issue>> {
        let subchannel_bandwidth_hz = cfg
            .radio
            .subchannel_bandwidth
            .hz(cfg.radio.bandwidth_hz, cfg.radio.subchannels);
        let slot_issue = |message: String| {
            vec![Issue {
                path: "slot_s".into(),
                message,
            }]
        };
        let slot = SimDuration::from_secs(cfg.slot_s, Rounding::Nearest)
            .map_err(|e| slot_issue(format!("cannot be represented in nanoseconds: {e}")))?;
        if slot.as_nanos() == 0 {
            return Err(slot_issue("must be at least 1 ns".into()));
        }
        let [x, y, z] = cfg.hap.position_m;
        Ok(Derived {
            subchannel_bandwidth_hz,
            noise_w: noise_power_w(cfg.radio.noise_density, subchannel_bandwidth_hz),
            robust_factor: cfg.csi.robust_factor(),
            slot,
            hap: Aerial::new(x, y, z),
            backhaul: cfg.hap.backhaul.prepare(),
        })
    }
}

/// The world's read-only part, borrowed by every stage.
#[derive(Debug)]
pub(super) struct Setup {
    pub(super) cfg: WorldConfig,
    pub(super) derived: Derived,
    pub(super) mobility: Box<dyn UserMobility>,
    pub(super) channel: Box<dyn ChannelModel>,
}

impl Setup {
    /// The setup of a validated configuration.
    pub(super) fn of(cfg: WorldConfig) -> Result<Setup, Vec<Issue>> {
        Ok(Setup {
            derived: Derived::of(&cfg)?,
            mobility: cfg.users.mobility.build(),
            channel: cfg.channel.build(),
            cfg,
        })
    }

    /// The instant slot `slot` (1-based) starts: `(slot − 1) Δ`.
    pub(super) fn slot_start_time(&self, slot: u64) -> Result<SimTime, WorldError> {
        let offset = self
            .derived
            .slot
            .checked_mul(slot.saturating_sub(1))
            .map_err(|_| WorldError::Time(slot))?;
        SimTime::ZERO
            .checked_add(offset)
            .map_err(|_| WorldError::Time(slot))
    }

    /// The instant slot `slot` ends.
    pub(super) fn slot_end_time(&self, slot: u64) -> Result<SimTime, WorldError> {
        self.slot_start_time(slot + 1)
    }
}
