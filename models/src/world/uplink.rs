//! The uplink (MODEL.md steps 2–3, `(userdatarate)`): the projected link requests, their NOMA
//! rates under CSI uncertainty, and the delivery of the bits they carry.
//!
//! A link is planned at
//! the robust rate its estimate supports ([`planned_rate_bps`]); links below `R_min` are not
//! scheduled. The true gains (and, with inter-cell interference, every cross gain) are drawn
//! at their coordinates (`draws`), and the NOMA solver gives each link its rate and whether
//! the true channel could carry it (an outage otherwise).

use super::draws::{DrawAt, draw_estimates, draw_true};
use super::setup::Setup;
use super::{ScheduledLink, SlotPlan, UavState, UserState, WorldError, WorldStats};
use crate::compute::TransmissionMode;
use crate::counters::{Constraint, ConstraintCounters};
use crate::csi::planned_rate_bps;
use crate::ids::{SubchannelId, UavId, UserId};
use crate::noma::{
    LinkRequest, NomaCaps, NomaGrid, NomaParams, NomaSolver, Transmission, project_requests,
};

/// The uplink stage: the NOMA grid and solver, and the slot's channel draws.
#[derive(Debug, Clone)]
pub(super) struct Uplink {
    grid: NomaGrid,
    solver: NomaSolver,
    /// The slot of the last first pass ([`Pass::First`]), which a recompute stays in.
    slot: u64,
    /// One user's cross-cell estimates (`[v][n]`), of the user `cross_of`, drawn once per
    /// user and slot however many of its links need them.
    cross: Vec<Vec<f64>>,
    cross_of: Option<usize>,
    /// The current link's `(estimated, true)` cross gains towards every UAV.
    pairs: Vec<(f64, f64)>,
    /// The slot's kept draws, for the recomputes within it.
    draws: LinkDraws,
}

/// Which computation of a slot's rates: the first (projections counted), or a recompute
/// within the slot on a subset of its requests (event timing, at every flow's end).
pub(super) enum Pass<'c> {
    /// The slot's first computation, counting its clips.
    First {
        /// The slot.
        slot: u64,
        /// Where the clips are counted.
        counters: &'c mut ConstraintCounters,
    },
    /// A recompute in the slot of the last first pass.
    Recompute,
}

impl Uplink {
    /// The stage of a world of this grid.
    pub(super) fn new(grid: NomaGrid) -> Uplink {
        Uplink {
            grid,
            solver: NomaSolver::new(),
            slot: 0,
            cross: Vec::new(),
            cross_of: None,
            pairs: Vec::new(),
            draws: LinkDraws::default(),
        }
    }

    /// Step 2's effect on the radio: projects the plan's link requests onto C3 and the caps,
    /// and computes their NOMA rates into `plan.links`; every user's `sent_bits` and `outage`
    /// start the slot at zero.
    pub(super) fn plan_links(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uavs: &[UavState],
        plan: &mut SlotPlan,
        counters: &mut ConstraintCounters,
        slot: u64,
    ) {
        let caps = NomaCaps {
            max_subchannels_per_user: setup.cfg.radio.max_subchannels_per_user,
            max_users_per_subchannel: setup.cfg.radio.max_users_per_subchannel,
            max_power_w: setup.cfg.users.max_power_w,
        };
        for user in users.iter_mut() {
            user.sent_bits = 0;
            user.outage = false;
        }
        project_requests(&mut plan.requests, &caps, counters);
        let pass = Pass::First { slot, counters };
        self.compute_rates(setup, users, uavs, &plan.requests, &mut plan.links, pass);
    }

    /// NOMA rates of the projected `requests` into `links`.
    pub(super) fn compute_rates(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uavs: &[UavState],
        requests: &[LinkRequest],
        links: &mut Vec<ScheduledLink>,
        mut pass: Pass<'_>,
    ) {
        let q = setup.derived.robust_factor;
        let min_rate = setup.cfg.radio.min_rate_bps;
        let b_n = setup.derived.subchannel_bandwidth_hz;
        self.grid.clear();
        links.clear();
        self.cross.resize(uavs.len(), Vec::new());
        self.cross_of = None;
        let reuse = match pass {
            Pass::First { slot, .. } => {
                self.slot = slot;
                false
            }
            Pass::Recompute => self.draws.slot == Some(self.slot),
        };
        self.draws.start(self.slot, reuse);
        for (i, r) in requests.iter().enumerate() {
            let (m, n) = (r.user.index(), r.subchannel.index());
            if users[m].serving != Some(r.uav) || r.power_w <= 0.0 {
                continue;
            }
            let est = users[m].gains_est[n];
            if planned_rate_bps(b_n, q, est, r.power_w) < min_rate {
                if let Pass::First { counters, .. } = &mut pass {
                    counters.record(Constraint::MinRate);
                }
                continue;
            }
            let tru = self.link_gains(setup, users, uavs, &requests[i..], est, reuse);
            let tx = Transmission {
                user: r.user,
                power_w: r.power_w,
                gain_est: est,
                gain_plan: q * est,
                gain_true: tru,
            };
            let pairs = &self.pairs;
            let pushed = self.grid.push(r.uav, r.subchannel, tx, |v| {
                pairs.get(v.index()).copied().unwrap_or((0.0, 0.0))
            });
            if pushed.is_err() {
                // The projection keeps every cell within its cap; a refusal is counted, not fatal.
                if let Pass::First { counters, .. } = &mut pass {
                    counters.record(Constraint::UsersPerSubchannel);
                }
                continue;
            }
            links.push(ScheduledLink {
                user: r.user,
                uav: r.uav,
                subchannel: r.subchannel,
                power_w: r.power_w,
                rate_bps: 0.0,
                outage: false,
            });
        }
        let params = NomaParams {
            subchannel_bandwidth_hz: b_n,
            order: setup.cfg.radio.sic_order,
            inter_cell_interference: setup.cfg.radio.inter_cell_interference,
        };
        let rates = self.solver.solve(&self.grid, &params);
        for (link, rate) in links.iter_mut().zip(rates) {
            link.rate_bps = rate.rate_bps;
            link.outage = rate.outage;
        }
    }

    /// The true gain of the first of `requests` (estimated at `est`), its cross pairs left in
    /// `self.pairs`: from the slot's kept draws on a recompute (`reuse`), else drawn (and kept
    /// on the slot's first computation). The rest of `requests` is this user's run, whose
    /// highest subchannel bounds the cross-cell estimates drawn.
    fn link_gains(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uavs: &[UavState],
        requests: &[LinkRequest],
        est: f64,
        reuse: bool,
    ) -> f64 {
        let r = requests[0];
        let (m, u, n) = (r.user.index(), r.uav.index(), r.subchannel.index());
        let key = (r.uav, r.user, r.subchannel);
        self.pairs.clear();
        if let Some(k) = reuse.then(|| self.draws.find(key)).flatten() {
            self.pairs.extend_from_slice(self.draws.pairs_of(k));
            return self.draws.true_gain[k];
        }
        let at = DrawAt {
            user: m,
            uav: u,
            slot: self.slot,
        };
        let user = &mut users[m];
        let tru = draw_true(setup, user, uavs.len(), at, n, est);
        if setup.cfg.radio.inter_cell_interference && uavs.len() > 1 {
            if self.cross_of != Some(m) {
                // Up to the highest subchannel of this user's run of requests: a user's
                // requests are consecutive (the projection sorts them by user).
                let needed = requests
                    .iter()
                    .take_while(|x| x.user == r.user)
                    .map(|x| x.subchannel.index() + 1)
                    .max()
                    .unwrap_or(n + 1);
                self.draw_cross_estimates(setup, user, uavs, at, needed);
                self.cross_of = Some(m);
            }
            self.cross_pairs(setup, user, uavs.len(), at, n);
        }
        if !reuse {
            self.draws.push(key, tru, &self.pairs);
        }
        tru
    }

    /// The estimated gains of `user`'s link `own` towards every UAV but its own, on the first
    /// `subchannels` subchannels (`self.cross[v][n]`): drawn at their own coordinates, so they
    /// are the same whoever else transmits and however many are drawn.
    fn draw_cross_estimates(
        &mut self,
        setup: &Setup,
        user: &mut UserState,
        uavs: &[UavState],
        own: DrawAt,
        subchannels: usize,
    ) {
        for (v, gains) in self.cross.iter_mut().enumerate() {
            if v != own.uav {
                draw_estimates(setup, user, uavs, own.towards(v), subchannels, Some(gains));
            }
        }
    }

    /// `(estimated, true)` gains of `user`'s link `own` on subchannel `n` towards every UAV
    /// `v`, `(0, 0)` for its own, into `self.pairs`: the interference it causes at the other
    /// cells.
    fn cross_pairs(
        &mut self,
        setup: &Setup,
        user: &mut UserState,
        uavs: usize,
        own: DrawAt,
        n: usize,
    ) {
        for (v, gains) in self.cross.iter().enumerate() {
            if v == own.uav {
                self.pairs.push((0.0, 0.0));
                continue;
            }
            let e = gains[n];
            let t = draw_true(setup, user, uavs, own.towards(v), n, e);
            self.pairs.push((e, t));
        }
    }
}

/// Delivers `bits` of `user`'s task to `uav` (step 3): as many as the user still holds.
pub(super) fn deliver(
    mode: TransmissionMode,
    users: &mut [UserState],
    uavs: &mut [UavState],
    user: usize,
    uav: UavId,
    bits: u64,
) -> Result<(), WorldError> {
    let Some(task) = users[user].task.as_mut() else {
        return Ok(());
    };
    let bits = bits.min(task.at_user_bits());
    if bits == 0 {
        return Ok(());
    }
    task.upload(mode, uav, bits, 0)?;
    users[user].sent_bits += bits;
    let arrivals = &mut uavs[uav.index()].arrivals;
    match arrivals.iter_mut().find(|(u, _)| u.index() == user) {
        Some(a) => a.1 += bits,
        None => arrivals.push((UserId::at(user), bits)),
    }
    Ok(())
}

/// Slotted step 3 for one user: the bits its `links` carried over the whole slot.
pub(super) fn deliver_slot(
    setup: &Setup,
    users: &mut [UserState],
    uavs: &mut [UavState],
    links: &[ScheduledLink],
    stats: &mut WorldStats,
    counters: &mut ConstraintCounters,
    user: UserId,
) -> Result<(), WorldError> {
    let m = user.index();
    let mut bits = 0u64;
    let mut uav = None;
    let mut outage = false;
    for l in links.iter().filter(|l| l.user == user) {
        uav = Some(l.uav);
        if l.outage {
            outage = true;
            stats.outages += 1;
        } else {
            bits += (l.rate_bps * setup.cfg.slot_s).floor() as u64;
        }
    }
    users[m].outage = outage;
    let Some(uav) = uav else { return Ok(()) };
    let Some(task) = users[m].task.as_ref() else {
        return Ok(());
    };
    if setup.cfg.mode == TransmissionMode::Fixed {
        if bits < task.at_user_bits() {
            // The whole task must go in one slot: a transmission failure.
            stats.fixed_failures += 1;
            counters.record(Constraint::FixedMode);
            return Ok(());
        }
        bits = task.at_user_bits();
    }
    deliver(setup.cfg.mode, users, uavs, m, uav, bits)
}

/// The draws of one slot's links (true gain, cross pairs), kept for the rate recomputes
/// within the slot (event timing, at every flow's end). Drawing again would give the same
/// values (draws are addressed by coordinates); keeping them makes a recompute cost O(links)
/// instead of O(links · UAVs · subchannels) draws.
#[derive(Debug, Clone, Default)]
struct LinkDraws {
    /// The slot they were drawn in.
    slot: Option<u64>,
    /// Each link's `(uav, user, subchannel)`, in the order drawn (the projected requests').
    keys: Vec<(UavId, UserId, SubchannelId)>,
    /// Each link's true gain.
    true_gain: Vec<f64>,
    /// Each link's cross pairs, `starts[k]..starts[k + 1]` in `pairs`.
    starts: Vec<usize>,
    pairs: Vec<(f64, f64)>,
    /// Where the next [`LinkDraws::find`] starts.
    cursor: usize,
}

impl LinkDraws {
    /// Starts a computation: keeps the draws for a recompute in their slot, else forgets them.
    fn start(&mut self, slot: u64, reuse: bool) {
        self.cursor = 0;
        if !reuse {
            self.slot = Some(slot);
            self.keys.clear();
            self.true_gain.clear();
            self.pairs.clear();
            self.starts.clear();
            self.starts.push(0);
        }
    }

    fn push(&mut self, key: (UavId, UserId, SubchannelId), true_gain: f64, pairs: &[(f64, f64)]) {
        self.keys.push(key);
        self.true_gain.push(true_gain);
        self.pairs.extend_from_slice(pairs);
        self.starts.push(self.pairs.len());
    }

    /// The index of `key`'s draws, searching forward from the last one found: a recompute's
    /// requests are a subsequence of the first's, in its order, so the search is O(1)
    /// amortised; `None` (and the cursor unmoved) if it was not drawn.
    fn find(&mut self, key: (UavId, UserId, SubchannelId)) -> Option<usize> {
        let k = self.cursor + self.keys[self.cursor..].iter().position(|&k| k == key)?;
        self.cursor = k + 1;
        Some(k)
    }

    fn pairs_of(&self, k: usize) -> &[(f64, f64)] {
        &self.pairs[self.starts[k]..self.starts[k + 1]]
    }
}
