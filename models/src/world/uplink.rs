//! The uplink (MODEL.md steps 1–3, `(userdatarate)`): association, the projected link
//! requests, their NOMA rates under CSI uncertainty, and the delivery of the bits they carry.
//!
//! Users with bits to send are associated, each slot, with the UAV of best mean gain (at most
//! `L` per UAV, the next best otherwise, counted as a C-constraint clip). A link is planned at
//! the robust rate its estimate supports ([`planned_rate_bps`]); links below `R_min` are not
//! scheduled. The true gains (and, with inter-cell interference, every cross gain) are drawn
//! at their coordinates (`draws`), and the NOMA solver gives each link its rate and whether
//! the true channel could carry it (an outage otherwise).

use ntnsim_engine::{Scheduler, SimTime};

use super::draws::DrawAt;
use super::{ScheduledLink, Timing, World, WorldError, WorldEvent};
use crate::compute::TransmissionMode;
use crate::counters::Constraint;
use crate::csi::{CsiModel, planned_rate_bps};
use crate::ids::{SubchannelId, UavId, UserId};
use crate::noma::{LinkRequest, NomaCaps, NomaParams, Transmission, project_requests};

impl World {
    /// Step 1–2: associate users with tasks and draw their channel estimates.
    pub(super) fn start_slot(&mut self, slot: u64) {
        self.slot = slot;
        let users = self.users.len();
        let uavs = self.uavs.len();
        // Association by the large-scale gain, best first; ties to the lower UAV id.
        let mut load = std::mem::take(&mut self.scratch.load);
        load.clear();
        load.resize(uavs, 0);
        let cap = self.cfg.uavs.max_users.unwrap_or(usize::MAX);
        self.scratch.order.clear();
        self.scratch.order.extend((0..users).filter(|&m| {
            self.users[m]
                .task
                .as_ref()
                .is_some_and(|t| t.at_user_bits() > 0)
        }));
        for user in &mut self.users {
            user.serving = None;
        }
        let order = std::mem::take(&mut self.scratch.order);
        let mut ranked = std::mem::take(&mut self.scratch.ranked);
        for &m in &order {
            let ground = self.users[m].mobility.position;
            let mut best: Option<(f64, usize)> = None;
            ranked.clear();
            ranked.extend(
                (0..uavs).map(|u| (self.channel.mean_gain(&ground, &self.uavs[u].position), u)),
            );
            ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            for (rank, &(g, u)) in ranked.iter().enumerate() {
                if load[u] < cap {
                    if rank > 0 {
                        self.counters.record(Constraint::UsersPerUav);
                    }
                    best = Some((g, u));
                    break;
                }
            }
            if let Some((_, u)) = best {
                load[u] += 1;
                self.users[m].serving = UavId::from_index(u);
                let at = DrawAt {
                    user: m,
                    uav: u,
                    slot,
                };
                self.draw_estimates(at, self.cfg.radio.subchannels, None);
            }
        }
        self.scratch.order = order;
        self.scratch.load = load;
        self.scratch.ranked = ranked;
        self.awaiting_actions = true;
    }

    /// Applies a decoded plan: projects link requests, computes the NOMA rates, and for the
    /// slotted timing schedules the slot's events at its end.
    pub(super) fn apply_plan(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let slot = self.slot;
        let caps = NomaCaps {
            max_subchannels_per_user: self.cfg.radio.max_subchannels_per_user,
            max_users_per_subchannel: self.cfg.radio.max_users_per_subchannel,
            max_power_w: self.cfg.users.max_power_w,
        };
        for user in &mut self.users {
            user.sent_bits = 0;
            user.outage = false;
        }
        let mut requests = std::mem::take(&mut self.plan.requests);
        project_requests(&mut requests, &caps, &mut self.counters);
        self.compute_rates(&requests, slot, true);
        self.plan.requests = requests;
        match self.cfg.timing {
            Timing::Slotted => self.schedule_slotted(sched),
            Timing::Event => self.start_flows(sched),
        }
    }

    /// NOMA rates of the projected requests: fills `plan.links`. `count` is false when the
    /// rates are recomputed within a slot (the projections were counted the first time).
    pub(super) fn compute_rates(&mut self, requests: &[LinkRequest], slot: u64, count: bool) {
        let q = self.derived.robust_factor;
        let min_rate = self.cfg.radio.min_rate_bps;
        let b_n = self.derived.subchannel_bandwidth_hz;
        self.grid.clear();
        self.plan.links.clear();
        let mut cross = std::mem::take(&mut self.scratch.cross);
        cross.resize(self.uavs.len(), Vec::new());
        let mut draws = std::mem::take(&mut self.scratch.link_draws);
        let reuse = !count && draws.slot == Some(slot);
        draws.start(slot, reuse);
        let mut b = RateBuffers {
            slot,
            reuse,
            cross,
            pairs: std::mem::take(&mut self.scratch.pairs),
            draws,
            cross_of: None,
        };
        for (i, r) in requests.iter().enumerate() {
            let (m, n) = (r.user.index(), r.subchannel.index());
            if self.users[m].serving != Some(r.uav) || r.power_w <= 0.0 {
                continue;
            }
            let est = self.users[m].gains_est[n];
            if planned_rate_bps(b_n, q, est, r.power_w) < min_rate {
                if count {
                    self.counters.record(Constraint::MinRate);
                }
                continue;
            }
            let tru = self.link_gains(&requests[i..], est, &mut b);
            let pairs = &b.pairs;
            let tx = Transmission {
                user: r.user,
                power_w: r.power_w,
                gain_est: est,
                gain_plan: q * est,
                gain_true: tru,
            };
            let pushed = self.grid.push(r.uav, r.subchannel, tx, |v| {
                pairs.get(v.index()).copied().unwrap_or((0.0, 0.0))
            });
            if pushed.is_err() {
                // The projection keeps every cell within its cap; a refusal is counted, not fatal.
                self.counters.record(Constraint::UsersPerSubchannel);
                continue;
            }
            self.plan.links.push(ScheduledLink {
                user: r.user,
                uav: r.uav,
                subchannel: r.subchannel,
                power_w: r.power_w,
                rate_bps: 0.0,
                outage: false,
            });
        }
        self.scratch.cross = b.cross;
        self.scratch.pairs = b.pairs;
        self.scratch.link_draws = b.draws;
        let params = NomaParams {
            subchannel_bandwidth_hz: b_n,
            order: self.cfg.radio.sic_order,
            inter_cell_interference: self.cfg.radio.inter_cell_interference,
        };
        let rates = self.solver.solve(&self.grid, &params);
        for (link, rate) in self.plan.links.iter_mut().zip(rates) {
            link.rate_bps = rate.rate_bps;
            link.outage = rate.outage;
        }
    }

    /// The true gain of the first of `requests` (estimated at `est`), its cross pairs left in
    /// `b.pairs`: from the slot's kept draws on a recompute, else drawn (and kept on the slot's
    /// first computation). The rest of `requests` is this user's run, whose highest subchannel
    /// bounds the cross-cell estimates drawn.
    fn link_gains(&mut self, requests: &[LinkRequest], est: f64, b: &mut RateBuffers) -> f64 {
        let r = requests[0];
        let (m, u, n) = (r.user.index(), r.uav.index(), r.subchannel.index());
        let key = (r.uav, r.user, r.subchannel);
        b.pairs.clear();
        if let Some(k) = b.reuse.then(|| b.draws.find(key)).flatten() {
            b.pairs.extend_from_slice(b.draws.pairs_of(k));
            return b.draws.true_gain[k];
        }
        let csi = self.cfg.csi;
        let at = DrawAt {
            user: m,
            uav: u,
            slot: b.slot,
        };
        let tru = self.draw_true(&csi, at, n, est);
        if self.cfg.radio.inter_cell_interference && self.uavs.len() > 1 {
            if b.cross_of != Some(m) {
                // Up to the highest subchannel of this user's run of requests: a user's
                // requests are consecutive (the projection sorts them by user).
                let needed = requests
                    .iter()
                    .take_while(|x| x.user == r.user)
                    .map(|x| x.subchannel.index() + 1)
                    .max()
                    .unwrap_or(n + 1);
                self.draw_cross_estimates(at, needed, &mut b.cross);
                b.cross_of = Some(m);
            }
            self.cross_pairs(&csi, at, n, &b.cross, &mut b.pairs);
        }
        if !b.reuse {
            b.draws.push(key, tru, &b.pairs);
        }
        tru
    }

    /// The estimated gains of the user of link `own` towards every UAV but its own, on the
    /// first `subchannels` subchannels (`cross[v][n]`): drawn at their own coordinates, so
    /// they are the same whoever else transmits and however many are drawn, and once per
    /// user and slot however many of its links need them.
    fn draw_cross_estimates(&mut self, own: DrawAt, subchannels: usize, cross: &mut [Vec<f64>]) {
        for (v, gains) in cross.iter_mut().enumerate() {
            if v != own.uav {
                self.draw_estimates(own.towards(v), subchannels, Some(gains));
            }
        }
    }

    /// `(estimated, true)` gains of the link `own` on subchannel `n` towards every UAV `v`,
    /// `(0, 0)` for its own: the interference it causes at the other cells.
    fn cross_pairs(
        &mut self,
        csi: &CsiModel,
        own: DrawAt,
        n: usize,
        cross: &[Vec<f64>],
        pairs: &mut Vec<(f64, f64)>,
    ) {
        for (v, gains) in cross.iter().enumerate() {
            if v == own.uav {
                pairs.push((0.0, 0.0));
                continue;
            }
            let e = gains[n];
            let t = self.draw_true(csi, own.towards(v), n, e);
            pairs.push((e, t));
        }
    }

    /// Slotted timing: every uplink ends, and the slot's tail runs, at the slot's end.
    fn schedule_slotted(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let end = self.slot_end_time(self.slot)?;
        let mut last_user = None;
        for link in &self.plan.links {
            if last_user != Some(link.user) {
                sched.at(
                    end,
                    WorldEvent::TransmissionEnd {
                        user: link.user,
                        uav: link.uav,
                    },
                )?;
                last_user = Some(link.user);
            }
        }
        self.schedule_slot_tail(sched, end)
    }

    /// The slot's end at `end`: the UAVs compute (and, slotted, forward), the HAP computes,
    /// the slot ends.
    pub(super) fn schedule_slot_tail(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
        end: SimTime,
    ) -> Result<(), WorldError> {
        for u in 0..self.uavs.len() {
            let uav = UavId::at(u);
            sched.at(end, WorldEvent::UavCompute { uav })?;
            if self.cfg.timing == Timing::Slotted {
                sched.at(end, WorldEvent::Forward { uav })?;
            }
        }
        sched.at(end, WorldEvent::HapCompute)?;
        sched.at(end, WorldEvent::SlotEnd { slot: self.slot })?;
        Ok(())
    }

    /// Delivers `bits` of `user`'s task to `uav` (step 3).
    pub(super) fn deliver(&mut self, user: usize, uav: UavId, bits: u64) -> Result<(), WorldError> {
        let mode = self.cfg.mode;
        let Some(task) = self.users[user].task.as_mut() else {
            return Ok(());
        };
        let bits = bits.min(task.at_user_bits());
        if bits == 0 {
            return Ok(());
        }
        task.upload(mode, uav, bits, 0)?;
        self.users[user].sent_bits += bits;
        let arrivals = &mut self.uavs[uav.index()].arrivals;
        match arrivals.iter_mut().find(|(u, _)| u.index() == user) {
            Some(a) => a.1 += bits,
            None => arrivals.push((UserId::at(user), bits)),
        }
        Ok(())
    }

    /// Slotted step 3 for one user: the bits its links carried this slot.
    pub(super) fn transmission_end_slotted(&mut self, user: UserId) -> Result<(), WorldError> {
        let m = user.index();
        let slot_s = self.cfg.slot_s;
        let mut bits = 0u64;
        let mut uav = None;
        let mut outage = false;
        for l in self.plan.links.iter().filter(|l| l.user == user) {
            uav = Some(l.uav);
            if l.outage {
                outage = true;
                self.stats.outages += 1;
            } else {
                bits += (l.rate_bps * slot_s).floor() as u64;
            }
        }
        self.users[m].outage = outage;
        let Some(uav) = uav else { return Ok(()) };
        let Some(task) = self.users[m].task.as_ref() else {
            return Ok(());
        };
        if self.cfg.mode == TransmissionMode::Fixed {
            if bits < task.at_user_bits() {
                // The whole task must go in one slot: a transmission failure.
                self.stats.fixed_failures += 1;
                self.counters.record(Constraint::FixedMode);
                return Ok(());
            }
            bits = task.at_user_bits();
        }
        self.deliver(m, uav, bits)
    }
}

/// The buffers of one rate computation.
struct RateBuffers {
    /// The slot.
    slot: u64,
    /// Whether this is a recompute within the slot, reading `draws`.
    reuse: bool,
    /// One user's cross-cell estimates (`[v][n]`), of the user `cross_of`.
    cross: Vec<Vec<f64>>,
    cross_of: Option<usize>,
    /// The current link's `(estimated, true)` cross gains towards every UAV.
    pairs: Vec<(f64, f64)>,
    /// The slot's kept draws.
    draws: LinkDraws,
}

/// The draws of one slot's links (true gain, cross pairs), kept for the rate recomputes
/// within the slot (event timing, at every flow's end). Drawing again would give the same
/// values (draws are addressed by coordinates); keeping them makes a recompute cost O(links)
/// instead of O(links · UAVs · subchannels) draws.
#[derive(Debug, Clone, Default)]
pub(super) struct LinkDraws {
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
