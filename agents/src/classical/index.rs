//! The classical AoI scheduling rules, one function each, as the keys a [`super::IndexPolicy`]
//! serves users by (largest first).
//!
//! Notation (MODEL.md "Age of information"): the decision is made at the start of slot `t`;
//! user `m`'s age is `h = A_m(t−1)`; its pending task was generated at slot `F` and has `r`
//! bits left to compute; the CPU being shared computes `C` bits per slot at `c` cycles per
//! bit. If the task completes in slot `t`, `A_m(t) = t − F` instead of `h + 1`, so a
//! completion is worth
//!
//! ```text
//! d = h + 1 − (t − F)        (the age drop, ≥ 0; 0 for a user's first task, F = 0)
//! ```
//!
//! **The first task.** Every user's first task (`F = 0`) is worth `d = 0`: `A_m(t) = t`
//! with or without it. Yet here, unlike the literature's models (generate-at-will, or
//! arrivals that replace the buffered packet), a user gets no new task until its pending one
//! completes, so the first task gates every later drop. Weighed by `d`, first tasks starve
//! behind every other user's (the rules fell far behind greedy that way: `CHANGELOG.md`). The
//! rules that weigh a gain therefore count a first task as fresh, `g = h`, and `g = d` for
//! every later task.
//!
//! Every key below is a triple compared lexicographically: the rule's own index, then the
//! age `h` (MaxAge: the drop `d`), then `−r` (fewer bits left first, which frees a user
//! soonest for its next task).
//!
//! ## MaxAge (Kadota, Sinha, Uysal-Biyikoglu, Singh, Modiano, IEEE/ACM ToN 2018)
//! Serve the largest age first: key `(h, d, −r)` (among users of equal age, the task whose
//! completion lowers the age most; each user has one pending task). Optimal in their symmetric single-channel
//! model (unit packets, reliable channel); here it is the same rule at every decision.
//!
//! ## MaxWeight (same paper: the one-slot drift of `L = Σ_m h_m²`)
//! If `m`'s task completes, its term of `L(t) − L(t−1)` is `(t−F)² − h²` instead of
//! `(h+1)² − h²`: completing it lowers the drift by `w = (h+1)² − (t−F)² = d·(h + 1 + t − F)`
//! (with `g` for `d`: `w = (h+1)² − (h+1−g)²`).
//! Tasks here take many slots, so read progress as linear in the share: giving `x` of the
//! CPU's `C` bits to a task with `r` left completes a fraction `x/r` of it, and the expected
//! drift reduction `Σ_m w_m x_m / r_m` is linear in the allocation. Under `Σ_m x_m ≤ C`,
//! `x_m ≤ r_m` (a fractional knapsack) it is maximised at a corner: fill the CPU with the
//! tasks of largest `w_m / r_m` first, never a proportional split. Key `(w / r, h, −r)`.
//!
//! ## Whittle index (Kadota ToN 2018 for a reliable or unreliable channel; Hsu, Modiano,
//! Duan, arXiv 1712.07419, for stochastic arrivals; Tripathi & Modiano, arXiv 1908.10438)
//! For one user whose transmission succeeds with probability `p` and resets its age, Kadota's
//! index is `W(h) = (p/2)·h·(h + 2/p − 1)`: the charge per activation at which serving and
//! idling at age `h` are equally good in the decoupled (Lagrangian) problem. Two adaptations:
//! - the gain of a completion is the drop `g` (with stochastic arrivals the age falls to the
//!   task's own age `t − F`, not to 1, as in Hsu et al.), so `h` becomes `g`;
//! - a task is served over several slots (Zhao, Tripathi, Kadota, arXiv 2503.23658, index
//!   multi-slot service by its expected duration): a whole CPU completes it this slot with
//!   "probability" `p = min(1, C / r)`, the fraction of it one slot can do.
//!
//! Key `(W, h, −r)` with `W = (p/2)·g·(g + 2/p − 1)`. The two-hop pipeline (user → UAV → HAP)
//! enters through `C` and `r`: each CPU ranks by its own capacity and what is left to compute
//! anywhere.
//!
//! ## Age drop per cycle (beyond the literature)
//! The age drop a completion buys per CPU cycle it still needs: key `(g / (r·c), h, −r)`.
//! Within one CPU `c` is a constant, so this is `d / r`; it is MaxWeight without the
//! `(h + 1 + t − F)` factor that favours old users.

use serde::{Deserialize, Serialize};

/// A classical scheduling rule (see the module doc for each formula).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum IndexRule {
    /// Max-Age-First.
    MaxAge,
    /// Max-Weight on the drift of `Σ h²`, per remaining bit.
    MaxWeight,
    /// The Whittle index, adapted to multi-slot tasks.
    Whittle,
    /// The age drop per remaining CPU cycle.
    AgeDropPerCycle,
}

/// What every rule reads of one user's pending task, at one CPU, at the current slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexInputs {
    /// `h = A_m(t−1)`, slots.
    pub age_slots: u64,
    /// `t`, the slot being decided (1-based).
    pub slot: u64,
    /// `F`, the task's generation slot.
    pub generated_slot: u64,
    /// `r`, bits not yet computed anywhere.
    pub remaining_bits: u64,
    /// `C`, bits the CPU computes per slot.
    pub capacity_bits_per_slot: f64,
    /// `c`, the CPU's cycles per bit.
    pub cycles_per_bit: f64,
}

impl IndexInputs {
    /// `d = h + 1 − (t − F)`: how much the user's age falls if the task completes this slot.
    pub fn age_drop_slots(&self) -> f64 {
        let age_if_done = self.slot.saturating_sub(self.generated_slot) as f64;
        (self.age_slots as f64 + 1.0 - age_if_done).max(0.0)
    }

    /// The gain the rules weigh a completion by: the drop `d`, except for a user's first task
    /// (`F = 0`), whose drop is 0 but which gates every later drop; it counts as fresh (`h`).
    pub fn gain_slots(&self) -> f64 {
        if self.generated_slot == 0 {
            self.age_slots as f64
        } else {
            self.age_drop_slots()
        }
    }

    /// `r`, at least one bit (a task with nothing left is not pending).
    fn remaining(&self) -> f64 {
        self.remaining_bits.max(1) as f64
    }
}

/// Max-Weight's drift reduction of a completion, `w = (h+1)² − (t−F)²`.
pub fn drift_reduction(i: &IndexInputs) -> f64 {
    let h1 = i.age_slots as f64 + 1.0;
    let done = h1 - i.gain_slots();
    (h1 * h1 - done * done).max(0.0)
}

/// Kadota's Whittle index with gain `d` and success probability `p ∈ (0, 1]`:
/// `W = (p/2)·d·(d + 2/p − 1)`.
pub fn whittle_index(d: f64, p: f64) -> f64 {
    let p = p.clamp(f64::MIN_POSITIVE, 1.0);
    0.5 * p * d * (d + 2.0 / p - 1.0)
}

impl IndexRule {
    /// Every rule's name as scenarios and `--policy` spell it.
    pub const ALL: [(IndexRule, &'static str); 4] = [
        (IndexRule::MaxAge, "max_age"),
        (IndexRule::MaxWeight, "max_weight"),
        (IndexRule::Whittle, "whittle"),
        (IndexRule::AgeDropPerCycle, "age_drop"),
    ];

    /// The rule's name in reports.
    pub const fn name(self) -> &'static str {
        match self {
            IndexRule::MaxAge => "max_age",
            IndexRule::MaxWeight => "max_weight",
            IndexRule::Whittle => "whittle",
            IndexRule::AgeDropPerCycle => "age_drop",
        }
    }

    /// The rule's own index of a task (larger is served first).
    pub fn index(self, i: &IndexInputs) -> f64 {
        let d = i.gain_slots();
        match self {
            IndexRule::MaxAge => i.age_slots as f64,
            IndexRule::MaxWeight => drift_reduction(i) / i.remaining(),
            IndexRule::Whittle => {
                let p = (i.capacity_bits_per_slot / i.remaining()).min(1.0);
                whittle_index(d, p)
            }
            IndexRule::AgeDropPerCycle => {
                d / (i.remaining() * i.cycles_per_bit.max(f64::MIN_POSITIVE))
            }
        }
    }

    /// The full key, compared lexicographically, larger first: the index, then (MaxAge: the
    /// drop `d`, others: the age `h`), then fewer bits left.
    pub fn key(self, i: &IndexInputs) -> [f64; 3] {
        let second = match self {
            IndexRule::MaxAge => i.age_drop_slots(),
            _ => i.age_slots as f64,
        };
        [self.index(i), second, -(i.remaining_bits as f64)]
    }
}
