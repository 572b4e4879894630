//! The users' powers on one UAV's links: the slot's weighted delivered bits, maximised over
//! the powers of a fixed set of links (MODEL.md "The slot's allocation problem", radio).
//!
//! Each link `l` (user `m`, subchannel `n`) carries the robust rate of `(userdatarate)`,
//! `R_l = B_n log2(1 + q Ĝ_l p_l / (I_l + J_n + 1))`, where `I_l` sums `Ĝ_j p_j` over the links
//! of the same subchannel decoded after `l` (the world's SIC order on `Ĝ`, ties to the lower
//! user) and `J_n` is the interference other UAVs' users are predicted to cause on `n`. The
//! objective is
//!
//! ```text
//! maximise  Σ_m v_m · min(Δ Σ_{l of m} R_l, a_m)   over  p ≥ 0,  Σ_{l of m} p_l ≤ p_max  (C3)
//! ```
//!
//! with `v_m` the worth of one of user `m`'s bits and `b_m` its bits left to send — or, where
//! less, `a_m`, the bits the slot's CPUs can take of it ([`RadioUser::useful_bits`]). A user's
//! power raises its own rate and lowers the rates of the users decoded before it on its
//! subchannel; bits beyond `a_m` are worth nothing. So the optimum lowers the power of a
//! user who finishes with less (the power that exactly sends `b_m`) and of a strong user
//! whose bits are worth less than the interference it causes.
//!
//! The solver is coordinate ascent from Baseline 1's point (every user at full power split
//! evenly over its links): each link in turn takes the best of a fixed candidate set of
//! powers — zero, the power that sends exactly the user's useful bits, and [`LEVELS`] even
//! steps up to what its other links leave of `p_max` — the others held. Each move raises the
//! objective or keeps the link where it is, so the result is never worse than full power; a
//! pass that moves nothing ends it, and at most [`MAX_SWEEPS`] passes run (a fixed limit,
//! counted when reached). Checked against a brute-force grid on small cells.

use ntnsim_models::noma::SicOrder;
use ntnsim_models::units::shannon_rate_bps;

use super::sic::Structure;
use super::stamps::{Move, Stamps};

mod moves;

/// Even power steps per link in the candidate set (besides zero and the finishing power).
pub(crate) const LEVELS: usize = 16;
/// Steps per link of the joint moves of two users of one cell.
pub(crate) const PAIR_LEVELS: usize = 8;
/// Passes over the links at most.
pub(crate) const MAX_SWEEPS: usize = 8;
/// A user not (yet) among a trial's.
const NOT_IN_TRIAL: usize = usize::MAX;
/// A move must raise the objective by this fraction of it (guards against float noise).
const MIN_GAIN: f64 = 1e-12;

/// The constants of one UAV's radio this slot.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RadioConstants {
    /// `B_n`, Hz.
    pub(crate) bandwidth_hz: f64,
    /// `q`, the robust rate's quantile factor.
    pub(crate) robust_factor: f64,
    /// `Δ`, s.
    pub(crate) slot_s: f64,
    /// `p_max`, W (C3).
    pub(crate) max_power_w: f64,
    /// The world's SIC order.
    pub(crate) order: SicOrder,
}

/// A user of the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RadioUser {
    /// The world's user index (the SIC tie-break).
    pub(crate) id: usize,
    /// `v_m`: the worth of one bit.
    pub(crate) worth_per_bit: f64,
    /// `b_m`: bits left to send.
    pub(crate) bits_left: f64,
    /// `a_m ≤ b_m`: bits the slot has a use for (what the CPUs can take); a bit sent beyond
    /// them is worth nothing.
    pub(crate) useful_bits: f64,
}

impl RadioUser {
    /// The worth of sending `bits`: `v_m min(bits, a_m)`.
    fn value(&self, bits: f64) -> f64 {
        self.worth_per_bit * bits.min(self.useful_bits).min(self.bits_left)
    }
}

/// A link of the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RadioLink {
    /// Index into the problem's users.
    pub(crate) user: usize,
    /// The subchannel.
    pub(crate) subchannel: usize,
    /// `Ĝ` on it.
    pub(crate) gain_est: f64,
    /// The power, W: the start on input, the solution on output.
    pub(crate) power_w: f64,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SolveEnd {
    /// A pass moved nothing: no single link's candidate improves the objective.
    Converged,
    /// [`MAX_SWEEPS`] passes ran and the last still moved a link.
    SweepLimit,
}

/// One UAV's power problem and the solver's scratch.
#[derive(Debug, Clone, Default)]
pub(crate) struct PowerProblem {
    /// The users.
    pub(crate) users: Vec<RadioUser>,
    /// The links (the powers are the solution after [`PowerProblem::solve`]).
    pub(crate) links: Vec<RadioLink>,
    /// `J_n` per subchannel, normalized like `Ĝ`.
    pub(crate) interference: Vec<f64>,
    /// Per link, its rate, bit/s.
    rates: Vec<f64>,
    /// Per user, `Σ R_l` of its links, bit/s.
    user_rates: Vec<f64>,
    /// Per user, the power its links use, W.
    user_powers: Vec<f64>,
    /// The links of the cell being moved.
    cell: Vec<usize>,
    /// A trial's users and their rates.
    trial_rates: Vec<(usize, f64)>,
    /// Per user, its index in `trial_rates`, or [`NOT_IN_TRIAL`].
    trial_slot: Vec<usize>,
    cell_rates: Vec<f64>,
    /// Per user, its rate sum recomputed (a refresh's scratch).
    sums: Vec<f64>,
    /// A joint move's one-power rates per grid step (`moves::fill_line_rates`).
    line_rates: Vec<f64>,
    /// The links' interference structure, fixed for a solve.
    structure: Structure,
    /// When the state last changed, and when each move last found nothing.
    pub(crate) stamps: Stamps,
}

impl PowerProblem {
    /// Forgets the users and links, keeping the buffers; `subchannels` zero interferences.
    pub(crate) fn clear(&mut self, subchannels: usize) {
        self.users.clear();
        self.links.clear();
        self.interference.clear();
        self.interference.resize(subchannels, 0.0);
    }

    /// The rate of link `l` with the powers now set, bit/s.
    pub(crate) fn link_rate_bps(&self, k: &RadioConstants, l: usize) -> f64 {
        let n = self.links[l].subchannel;
        let same = (0..self.links.len()).filter(|&j| self.links[j].subchannel == n);
        self.rate_among(k, l, same)
    }

    /// The rate of link `l` interfered with by those of `cell` (its subchannel's links, `l`
    /// among them or not) decoded after it, bit/s.
    fn rate_among(&self, k: &RadioConstants, l: usize, cell: impl Iterator<Item = usize>) -> f64 {
        let later = cell.filter(|&j| j != l && decoded_before(&self.links, &self.users, k, l, j));
        self.rate_under(k, l, later)
    }

    /// The rate of link `l` with the powers now set, from the solve's [`Structure`], bit/s.
    fn rate_of(&self, k: &RadioConstants, l: usize) -> f64 {
        self.rate_under(k, l, self.structure.interferers[l].iter().copied())
    }

    /// `(userdatarate)` for link `l` under the links `later` (those decoded after it, in link
    /// order) and the other UAVs' interference on its subchannel, bit/s.
    fn rate_under(&self, k: &RadioConstants, l: usize, later: impl Iterator<Item = usize>) -> f64 {
        let link = &self.links[l];
        let later: f64 = later
            .map(|j| self.links[j].gain_est * self.links[j].power_w)
            .sum();
        let sinr = k.robust_factor * link.gain_est * link.power_w
            / (later + self.interference[link.subchannel] + 1.0);
        shannon_rate_bps(k.bandwidth_hz, sinr)
    }

    /// The solve's SIC structure, from the links and the world's order.
    fn build_structure(&mut self, k: &RadioConstants) {
        let st = &mut self.structure;
        st.reset(self.links.len(), self.interference.len());
        for (l, link) in self.links.iter().enumerate() {
            st.add_link(l, link.subchannel);
        }
        for l in 0..self.links.len() {
            for i in 0..st.cells[self.links[l].subchannel].len() {
                let j = st.cells[self.links[l].subchannel][i];
                if j != l && decoded_before(&self.links, &self.users, k, l, j) {
                    st.add_interferer(l, j);
                }
            }
        }
    }

    /// The objective at the powers now set.
    #[cfg(test)]
    pub(crate) fn objective(&self, k: &RadioConstants) -> f64 {
        let mut rates = vec![0.0; self.users.len()];
        for l in 0..self.links.len() {
            rates[self.links[l].user] += self.link_rate_bps(k, l);
        }
        self.users
            .iter()
            .zip(&rates)
            .map(|(u, &r)| u.value(r * k.slot_s))
            .sum()
    }

    /// Solves from Baseline 1's point (see the module doc); the powers are left in `links`.
    pub(crate) fn solve(&mut self, k: &RadioConstants) -> SolveEnd {
        self.start_at_full_power(k);
        for _ in 0..MAX_SWEEPS {
            let mut moved = false;
            for l in 0..self.links.len() {
                moved |= self.try_move(k, l, Move::Link);
            }
            for l in 0..self.links.len() {
                moved |= self.try_move(k, l, Move::Split);
                moved |= self.try_move(k, l, Move::Pairs);
            }
            if !moved {
                return SolveEnd::Converged;
            }
        }
        SolveEnd::SweepLimit
    }

    /// The per-link rates the solver keeps, bit/s.
    #[cfg(test)]
    pub(crate) fn kept_rates(&self) -> &[f64] {
        &self.rates
    }

    /// Baseline 1's point: every user at `p_max` split evenly over its links.
    #[cfg(test)]
    pub(crate) fn solve_at_full_power(&mut self, k: &RadioConstants) {
        self.start_at_full_power(k);
    }

    /// Every user at `p_max` split evenly over its links; the rates to match.
    fn start_at_full_power(&mut self, k: &RadioConstants) {
        self.build_structure(k);
        (self.stamps).reset(self.links.len(), self.users.len(), self.interference.len());
        let mut counts = vec![0usize; self.users.len()];
        for l in &self.links {
            counts[l.user] += 1;
        }
        for l in &mut self.links {
            l.power_w = k.max_power_w / counts[l.user] as f64;
        }
        self.user_powers.clear();
        self.user_powers.resize(self.users.len(), 0.0);
        self.trial_slot.clear();
        self.trial_slot.resize(self.users.len(), NOT_IN_TRIAL);
        for l in &self.links {
            self.user_powers[l.user] += l.power_w;
        }
        self.rates.clear();
        self.user_rates.clear();
        self.user_rates.resize(self.users.len(), 0.0);
        for l in 0..self.links.len() {
            let r = self.rate_of(k, l);
            self.rates.push(r);
            self.user_rates[self.links[l].user] += r;
        }
    }
}

/// Whether link `l` is decoded before link `j` (on one subchannel), so `j` interferes with
/// `l`: the world's rule ([`ntnsim_models::noma`]), on `Ĝ` with ties to the lower user.
pub(crate) fn decoded_before(
    links: &[RadioLink],
    users: &[RadioUser],
    k: &RadioConstants,
    l: usize,
    j: usize,
) -> bool {
    let (a, b) = (&links[l], &links[j]);
    let (ua, ub) = (users[a.user].id, users[b.user].id);
    match k.order {
        SicOrder::AscendingGain => (a.gain_est, ua) < (b.gain_est, ub),
        SicOrder::DescendingGain => {
            a.gain_est > b.gain_est || (a.gain_est == b.gain_est && ua < ub)
        }
    }
}
