//! Association (MODEL.md steps 1–2): each user with bits to send is associated, each slot,
//! with the UAV of best mean gain (at most `L` per UAV, the next best otherwise, counted as a
//! C-constraint clip), and its estimated gains `Ĝ` towards that UAV are drawn.

use super::draws::{DrawAt, draw_estimates};
use super::setup::Setup;
use super::{UavState, UserState};
use crate::counters::{Constraint, ConstraintCounters};
use crate::ids::UavId;

/// The association stage and its scratch.
#[derive(Debug, Clone, Default)]
pub(super) struct Association {
    /// Users associated with each UAV so far.
    load: Vec<usize>,
    /// The users with bits to send, in id order.
    senders: Vec<usize>,
    /// `(mean gain, UAV)` of one user, best first.
    ranked: Vec<(f64, usize)>,
}

impl Association {
    /// Associates the users of slot `slot` and draws their estimates; writes each user's
    /// `serving` and `gains_est`.
    pub(super) fn run(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uavs: &[UavState],
        counters: &mut ConstraintCounters,
        slot: u64,
    ) {
        self.load.clear();
        self.load.resize(uavs.len(), 0);
        let cap = setup.cfg.uavs.max_users.unwrap_or(usize::MAX);
        self.senders.clear();
        self.senders.extend(
            (0..users.len())
                .filter(|&m| users[m].task.as_ref().is_some_and(|t| t.at_user_bits() > 0)),
        );
        for user in users.iter_mut() {
            user.serving = None;
        }
        for &m in &self.senders {
            let ground = users[m].mobility.position;
            self.ranked.clear();
            self.ranked.extend(
                (0..uavs.len()).map(|u| (setup.channel.mean_gain(&ground, &uavs[u].position), u)),
            );
            // Best first; ties to the lower UAV id.
            self.ranked
                .sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let Some(rank) = self.ranked.iter().position(|&(_, u)| self.load[u] < cap) else {
                continue;
            };
            if rank > 0 {
                counters.record(Constraint::UsersPerUav);
            }
            let u = self.ranked[rank].1;
            self.load[u] += 1;
            users[m].serving = UavId::from_index(u);
            let at = DrawAt {
                user: m,
                uav: u,
                slot,
            };
            draw_estimates(
                setup,
                &mut users[m],
                uavs,
                at,
                setup.cfg.radio.subchannels,
                None,
            );
        }
    }
}
