//! Multi-carrier uplink NOMA with successive interference cancellation (MODEL.md, "Uplink
//! NOMA"; the paper's `(userdatarate)`).
//!
//! On subchannel `n` of UAV `u`, user `m` with normalized gain `G_m = g_m/σ²` and power `p_m`
//! gets `R_m = B_n log2(1 + G_m p_m / (I_intra + I_inter + 1))`, where
//! - `I_intra` sums `G_i p_i` over the users of the same cell decoded after `m`: with the
//!   paper's [`SicOrder::AscendingGain`] those of stronger gain, with
//!   [`SicOrder::DescendingGain`] those of weaker gain. The order follows the *estimated*
//!   gains, all the receiver knows; ties go to the lower user id first.
//! - `I_inter` sums, over the users that other UAVs serve on the same subchannel index, their
//!   power times their gain **to this UAV** (the physical gain; the paper indexes it to their
//!   own UAV).
//!
//! Every rate is computed twice from one code path: *planned* (own gain at the robust
//! quantile, interferers at their estimates) and *true* (all true gains); the link is in
//! outage when the true SINR falls below the planned one. Since `log2` is monotone only the
//! planned rate needs a logarithm.
//!
//! [`NomaGrid`] holds one slot's transmissions cell by cell (`[subchannel][uav][k]`, at most
//! `max_users_per_subchannel` per cell) and is reused from slot to slot: no allocation per
//! call, and a cost of `O(cells + active links × UAVs)`, independent of the number of users.

use serde::{Deserialize, Serialize};

use crate::counters::{Constraint, ConstraintCounters};
use crate::ids::{SubchannelId, UavId, UserId};

/// Who is decoded first on a subchannel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SicOrder {
    /// The paper's order: ascending estimated gain, so each user is interfered with by the
    /// stronger users of its cell.
    #[default]
    AscendingGain,
    /// Strongest first: each user is interfered with by the weaker users of its cell.
    DescendingGain,
}

/// One user's transmission on one subchannel of its serving UAV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transmission {
    /// The user.
    pub user: UserId,
    /// Transmit power on this subchannel, W.
    pub power_w: f64,
    /// Estimated normalized gain `Ĝ` to the serving UAV (decides the SIC order).
    pub gain_est: f64,
    /// The normalized gain the rate is planned on (the robust quantile; `Ĝ` with perfect CSI).
    pub gain_plan: f64,
    /// True normalized gain `G` to the serving UAV.
    pub gain_true: f64,
}

/// The outcome for one transmission.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkRate {
    /// The rate the user transmits at, bit/s.
    pub rate_bps: f64,
    /// Planned SINR (linear).
    pub sinr_plan: f64,
    /// True SINR (linear).
    pub sinr_true: f64,
    /// The true channel cannot carry the planned rate: nothing gets through this slot.
    pub outage: bool,
}

/// The most users one cell (a subchannel of a UAV) can carry: SIC beyond a handful of users
/// is not practical, and the decoding order is sorted on the stack.
pub const MAX_USERS_PER_CELL: usize = 16;

/// Why a grid could not be built or a transmission added to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum GridError {
    /// The cap of users per cell is out of range.
    #[error("users per subchannel must lie in 1..={MAX_USERS_PER_CELL}, got {cap}")]
    Cap {
        /// The cap asked for.
        cap: usize,
    },
    /// The UAV or subchannel index is outside the grid.
    #[error("{uav}/{subchannel} is outside the grid of {uavs} UAVs × {subchannels} subchannels")]
    OutOfRange {
        /// The UAV asked for.
        uav: UavId,
        /// The subchannel asked for.
        subchannel: SubchannelId,
        /// UAVs in the grid.
        uavs: usize,
        /// Subchannels in the grid.
        subchannels: usize,
    },
    /// The cell already carries its maximum number of users.
    #[error("{subchannel} of {uav} already carries {cap} users")]
    CellFull {
        /// The UAV.
        uav: UavId,
        /// The subchannel.
        subchannel: SubchannelId,
        /// The cap.
        cap: usize,
    },
}

/// One slot's transmissions, cell by cell.
#[derive(Debug, Clone)]
pub struct NomaGrid {
    uavs: usize,
    subchannels: usize,
    cap: usize,
    /// `[n][u][k]`.
    tx: Vec<Transmission>,
    /// `[n][u]`.
    counts: Vec<u8>,
    /// `[n][u][k][u']`: the gain of that transmission's user to UAV `u'`, estimated and true.
    cross_est: Vec<f64>,
    cross_true: Vec<f64>,
    /// Insertion order → slot in `tx`.
    inserted: Vec<u32>,
}

impl NomaGrid {
    /// An empty grid of `uavs × subchannels` cells of at most `cap` users each
    /// (`1 ≤ cap ≤` [`MAX_USERS_PER_CELL`]).
    pub fn new(uavs: usize, subchannels: usize, cap: usize) -> Result<Self, GridError> {
        if !(1..=MAX_USERS_PER_CELL).contains(&cap) {
            return Err(GridError::Cap { cap });
        }
        let slots = uavs * subchannels * cap;
        let empty = Transmission {
            user: UserId(0),
            power_w: 0.0,
            gain_est: 0.0,
            gain_plan: 0.0,
            gain_true: 0.0,
        };
        Ok(NomaGrid {
            uavs,
            subchannels,
            cap,
            tx: vec![empty; slots],
            counts: vec![0; uavs * subchannels],
            cross_est: vec![0.0; slots * uavs],
            cross_true: vec![0.0; slots * uavs],
            inserted: Vec::with_capacity(slots),
        })
    }

    /// UAVs, subchannels and the cap of users per cell.
    pub fn shape(&self) -> (usize, usize, usize) {
        (self.uavs, self.subchannels, self.cap)
    }

    /// Removes every transmission (keeps the memory).
    pub fn clear(&mut self) {
        self.counts.fill(0);
        self.inserted.clear();
    }

    /// Transmissions added since the last clear.
    pub fn len(&self) -> usize {
        self.inserted.len()
    }

    /// Whether no transmission is in the grid.
    pub fn is_empty(&self) -> bool {
        self.inserted.is_empty()
    }

    /// Adds `tx` on `subchannel` of `uav`. `cross(v)` gives the estimated and true gain of
    /// `tx.user` to UAV `v` on that subchannel; it is called for every UAV `v ≠ uav` (the
    /// serving UAV's gains are `tx`'s own). Returns the insertion index, the position of the
    /// transmission's result in [`NomaSolver::solve`]'s output.
    pub fn push(
        &mut self,
        uav: UavId,
        subchannel: SubchannelId,
        tx: Transmission,
        mut cross: impl FnMut(UavId) -> (f64, f64),
    ) -> Result<usize, GridError> {
        let (u, n) = (uav.index(), subchannel.index());
        if u >= self.uavs || n >= self.subchannels {
            return Err(GridError::OutOfRange {
                uav,
                subchannel,
                uavs: self.uavs,
                subchannels: self.subchannels,
            });
        }
        let cell = n * self.uavs + u;
        let k = usize::from(self.counts[cell]);
        if k >= self.cap {
            return Err(GridError::CellFull {
                uav,
                subchannel,
                cap: self.cap,
            });
        }
        let slot = cell * self.cap + k;
        self.tx[slot] = tx;
        let base = slot * self.uavs;
        for v in 0..self.uavs {
            // A user does not interfere with its own cell from outside: zero, so the solver
            // can sum over every UAV without a branch.
            let (est, tru) = if v == u {
                (0.0, 0.0)
            } else {
                cross(UavId::at(v))
            };
            self.cross_est[base + v] = est;
            self.cross_true[base + v] = tru;
        }
        self.counts[cell] += 1;
        self.inserted.push(slot as u32);
        Ok(self.inserted.len() - 1)
    }

    /// The transmissions of one cell, in insertion order.
    pub fn cell(&self, uav: UavId, subchannel: SubchannelId) -> &[Transmission] {
        let cell = subchannel.index() * self.uavs + uav.index();
        let start = cell * self.cap;
        &self.tx[start..start + usize::from(self.counts[cell])]
    }
}

/// Parameters of the rate computation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NomaParams {
    /// Bandwidth of one subchannel `B_n = B/N`, Hz.
    pub subchannel_bandwidth_hz: f64,
    /// The SIC decoding order.
    pub order: SicOrder,
    /// Whether users of other UAVs on the same subchannel interfere.
    pub inter_cell_interference: bool,
}

/// Computes a grid's rates, reusing its buffers from call to call.
#[derive(Debug, Clone, Default)]
pub struct NomaSolver {
    /// Results by grid slot.
    by_slot: Vec<LinkRate>,
    /// Results in insertion order.
    ordered: Vec<LinkRate>,
    inter_est: Vec<f64>,
    inter_true: Vec<f64>,
}

impl NomaSolver {
    /// A solver with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// The rate of every transmission in `grid`, in insertion order.
    pub fn solve(&mut self, grid: &NomaGrid, params: &NomaParams) -> &[LinkRate] {
        let (uavs, cap) = (grid.uavs, grid.cap);
        self.by_slot.clear();
        self.by_slot.resize(grid.tx.len(), LinkRate::default());
        self.inter_est.resize(uavs, 0.0);
        self.inter_true.resize(uavs, 0.0);
        for n in 0..grid.subchannels {
            let cells = n * uavs..(n + 1) * uavs;
            let counts = &grid.counts[cells.clone()];
            if counts.iter().all(|&c| c == 0) {
                continue;
            }
            self.inter_est.fill(0.0);
            self.inter_true.fill(0.0);
            if params.inter_cell_interference && uavs > 1 {
                // What each UAV receives on n from the users other UAVs serve there (the
                // serving UAV's own entries are zero).
                for (src, &count) in counts.iter().enumerate() {
                    let first = (cells.start + src) * cap;
                    for slot in first..first + usize::from(count) {
                        let p = grid.tx[slot].power_w;
                        let row = slot * uavs..(slot + 1) * uavs;
                        let (est, tru) = (&grid.cross_est[row.clone()], &grid.cross_true[row]);
                        let (acc_est, acc_true) =
                            (&mut self.inter_est[..uavs], &mut self.inter_true[..uavs]);
                        for d in 0..uavs {
                            acc_est[d] += est[d] * p;
                            acc_true[d] += tru[d] * p;
                        }
                    }
                }
            }
            for (u, &count) in counts.iter().enumerate() {
                if count == 0 {
                    continue;
                }
                let first = (cells.start + u) * cap;
                let cell = &grid.tx[first..first + usize::from(count)];
                solve_cell(
                    cell,
                    params,
                    self.inter_est[u],
                    self.inter_true[u],
                    &mut self.by_slot[first..first + usize::from(count)],
                );
            }
        }
        self.ordered.clear();
        self.ordered.extend(
            grid.inserted
                .iter()
                .map(|&slot| self.by_slot[slot as usize]),
        );
        &self.ordered
    }
}

/// The SIC rates of one cell; `out[k]` is the rate of `cell[k]`.
#[inline]
fn solve_cell(
    cell: &[Transmission],
    params: &NomaParams,
    inter_est: f64,
    inter_true: f64,
    out: &mut [LinkRate],
) {
    // Decoding order: at most a handful of users, so an insertion sort of indices.
    let mut order = [0usize; MAX_USERS_PER_CELL];
    let len = cell.len();
    for i in 0..len {
        order[i] = i;
        let mut j = i;
        while j > 0 && decoded_before(&cell[i], &cell[order[j - 1]], params.order) {
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = i;
    }
    // Walk from the last decoded user back: each sees the users decoded after it.
    let mut later_est = 0.0;
    let mut later_true = 0.0;
    for &k in order[..len].iter().rev() {
        let t = &cell[k];
        let sinr_plan = t.gain_plan * t.power_w / (later_est + inter_est + 1.0);
        let sinr_true = t.gain_true * t.power_w / (later_true + inter_true + 1.0);
        out[k] = LinkRate {
            rate_bps: crate::units::shannon_rate_bps(params.subchannel_bandwidth_hz, sinr_plan),
            sinr_plan,
            sinr_true,
            outage: sinr_true < sinr_plan,
        };
        later_est += t.gain_est * t.power_w;
        later_true += t.gain_true * t.power_w;
    }
}

/// Whether `a` is decoded before `b` under `order` (ties: lower user id first).
#[inline]
fn decoded_before(a: &Transmission, b: &Transmission, order: SicOrder) -> bool {
    match order {
        SicOrder::AscendingGain => (a.gain_est, a.user) < (b.gain_est, b.user),
        SicOrder::DescendingGain => {
            a.gain_est > b.gain_est || (a.gain_est == b.gain_est && a.user < b.user)
        }
    }
}

/// The caps on who may transmit where (MODEL.md; C3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NomaCaps {
    /// Subchannels one user may use in a slot, all at one UAV (the paper's figures: 2).
    pub max_subchannels_per_user: usize,
    /// Users one subchannel of one UAV may carry (the paper's figures: 4).
    pub max_users_per_subchannel: usize,
    /// A user's total transmit power over its subchannels, W (C3; the paper: 0.2).
    pub max_power_w: f64,
}

/// A policy's wish: `user` on `subchannel` of `uav` at `power_w`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkRequest {
    /// The user.
    pub user: UserId,
    /// Its serving UAV.
    pub uav: UavId,
    /// The subchannel.
    pub subchannel: SubchannelId,
    /// Requested power, W.
    pub power_w: f64,
}

/// Projects `requests` onto the caps, in place, counting each projection:
/// - a user keeps only the UAV of its strongest request, and at most
///   `max_subchannels_per_user` subchannels there, the strongest ([`Constraint::SubchannelsPerUser`]);
/// - a cell keeps at most `max_users_per_subchannel` users, the strongest
///   ([`Constraint::UsersPerSubchannel`]);
/// - a user's powers are scaled down in proportion to sum to at most `max_power_w`
///   ([`Constraint::UserPower`]); a negative or non-finite power counts as zero.
///
/// Ties go to the lower user, UAV and subchannel ids, so the result does not depend on the
/// order of `requests`; it comes out sorted by `(user, subchannel)`.
pub fn project_requests(
    requests: &mut Vec<LinkRequest>,
    caps: &NomaCaps,
    counters: &mut ConstraintCounters,
) {
    for r in requests.iter_mut() {
        if !(r.power_w.is_finite() && r.power_w > 0.0) {
            r.power_w = 0.0;
        }
    }
    let by_strength = |a: &LinkRequest, b: &LinkRequest| {
        b.power_w
            .total_cmp(&a.power_w)
            .then(a.user.cmp(&b.user))
            .then(a.uav.cmp(&b.uav))
            .then(a.subchannel.cmp(&b.subchannel))
    };
    // Per user: strongest first.
    requests.sort_by(|a, b| a.user.cmp(&b.user).then_with(|| by_strength(a, b)));
    requests.dedup_by(|b, a| a.user == b.user && a.uav == b.uav && a.subchannel == b.subchannel);
    let mut kept = 0;
    let mut i = 0;
    while i < requests.len() {
        let user = requests[i].user;
        let uav = requests[i].uav;
        let mut taken = 0;
        let mut j = i;
        let mut power_sum = 0.0;
        let start = kept;
        while j < requests.len() && requests[j].user == user {
            let r = requests[j];
            if r.uav != uav || taken >= caps.max_subchannels_per_user {
                counters.record(Constraint::SubchannelsPerUser);
            } else {
                requests[kept] = r;
                kept += 1;
                taken += 1;
                power_sum += r.power_w;
            }
            j += 1;
        }
        if power_sum > caps.max_power_w {
            counters.record(Constraint::UserPower);
            let scale = caps.max_power_w / power_sum;
            for r in &mut requests[start..kept] {
                r.power_w *= scale;
            }
        }
        i = j;
    }
    requests.truncate(kept);
    // Per cell: strongest first.
    requests.sort_by(|a, b| {
        a.uav
            .cmp(&b.uav)
            .then(a.subchannel.cmp(&b.subchannel))
            .then_with(|| by_strength(a, b))
    });
    let mut kept = 0;
    let mut in_cell = 0;
    for i in 0..requests.len() {
        let r = requests[i];
        let same = kept > 0
            && requests[kept - 1].uav == r.uav
            && requests[kept - 1].subchannel == r.subchannel;
        in_cell = if same { in_cell + 1 } else { 1 };
        if in_cell > caps.max_users_per_subchannel {
            counters.record(Constraint::UsersPerSubchannel);
            in_cell -= 1;
            continue;
        }
        requests[kept] = r;
        kept += 1;
    }
    requests.truncate(kept);
    requests.sort_by(|a, b| a.user.cmp(&b.user).then(a.subchannel.cmp(&b.subchannel)));
}
