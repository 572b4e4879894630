//! Age of information (MODEL.md, "Age of information"; the paper's `(aooi)`).
//!
//! Three measures, all reported:
//! - [`SlotAge`], the paper's: `A(0) = 0`; at the end of slot `t`, if a task completed during
//!   the slot, `A(t) = t − F` with `F` the newest completed task's generation slot, else
//!   `A(t) = A(t−1) + 1`.
//! - [`ContinuousAge`]: `Δ(t) = t − u(t)` with `u(t)` the generation time of the newest
//!   completed task (`u = 0` at the start). Its time average is the exact area under the
//!   sawtooth, kept as an integer in ns² (twice the area, so no half-units), divided by time.
//! - Peak AoI: the value of `Δ` just before each drop.

use ntnsim_engine::{SimDuration, SimTime};
use serde::{Deserialize, Serialize};

/// The paper's slotted age of one user.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SlotAge {
    age_slots: u64,
}

impl SlotAge {
    /// The age now, in slots.
    pub fn get(&self) -> u64 {
        self.age_slots
    }

    /// Ends slot `t` (≥ 1). `newest_completed` is the generation slot `F` of the newest task
    /// completed during the slot, if any.
    ///
    /// ```
    /// use ntnsim_models::aoi::SlotAge;
    /// let mut a = SlotAge::default();
    /// a.end_slot(1, None);     // nothing completed: 0 + 1
    /// a.end_slot(2, Some(0));  // a task generated at F = 0 completed in slot 2: 2 − 0
    /// assert_eq!(a.get(), 2);
    /// a.end_slot(3, Some(2));  // generated at the start of slot 3 (F = 2), done within it
    /// assert_eq!(a.get(), 1);
    /// ```
    pub fn end_slot(&mut self, t: u64, newest_completed: Option<u64>) {
        self.age_slots = match newest_completed {
            Some(f) => t.saturating_sub(f),
            None => self.age_slots + 1,
        };
    }
}

/// The continuous age of one user, with its exact time integral and its peaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContinuousAge {
    /// Generation time of the newest completed task.
    newest_generated: SimTime,
    /// Up to where the integral has been accumulated.
    accounted_to: SimTime,
    /// Twice the area under `Δ` from 0 to `accounted_to`, ns².
    twice_area_ns2: u128,
    /// Sum of peak values, ns, and their number.
    peak_sum_ns: u128,
    peaks: u64,
}

impl Default for ContinuousAge {
    fn default() -> Self {
        ContinuousAge {
            newest_generated: SimTime::ZERO,
            accounted_to: SimTime::ZERO,
            twice_area_ns2: 0,
            peak_sum_ns: 0,
            peaks: 0,
        }
    }
}

impl ContinuousAge {
    /// `Δ(now)`; `now` must not lie before the last update.
    pub fn at(&self, now: SimTime) -> SimDuration {
        now.duration_since(self.newest_generated)
            .unwrap_or(SimDuration::ZERO)
    }

    /// Accumulates the area up to `now` (times before the last update are ignored).
    pub fn advance(&mut self, now: SimTime) {
        if now <= self.accounted_to {
            return;
        }
        let u = self.newest_generated.as_nanos();
        let a = u128::from(self.accounted_to.as_nanos() - u);
        let b = u128::from(now.as_nanos() - u);
        // ∫_a^b x dx = (b² − a²)/2; both squares < 2^128 since b < 2^64.
        self.twice_area_ns2 += b * b - a * a;
        self.accounted_to = now;
    }

    /// A task generated at `generated` completes at `now`. An older task than the newest
    /// completed one changes nothing (its information is stale).
    pub fn complete(&mut self, now: SimTime, generated: SimTime) {
        self.advance(now);
        // At the start `u = 0` stands for "nothing known yet", so a first task generated at 0
        // still refreshes it; afterwards only strictly newer information does.
        let stale = if self.peaks == 0 {
            generated < self.newest_generated
        } else {
            generated <= self.newest_generated
        };
        if stale {
            return;
        }
        self.peak_sum_ns += u128::from(now.as_nanos() - self.newest_generated.as_nanos());
        self.peaks += 1;
        self.newest_generated = generated;
    }

    /// The time-average age over `[0, accounted_to]`, seconds (0 before any time passes).
    pub fn mean_s(&self) -> f64 {
        let t = self.accounted_to.as_nanos();
        if t == 0 {
            return 0.0;
        }
        self.twice_area_ns2 as f64 / 2.0 / t as f64 / 1e9
    }

    /// Twice the exact area under the sawtooth so far, ns².
    pub fn twice_area_ns2(&self) -> u128 {
        self.twice_area_ns2
    }

    /// The mean peak age, seconds; `None` before the first completion.
    pub fn mean_peak_s(&self) -> Option<f64> {
        (self.peaks > 0).then(|| self.peak_sum_ns as f64 / self.peaks as f64 / 1e9)
    }

    /// Number of peaks (completions that refreshed the information).
    pub fn peaks(&self) -> u64 {
        self.peaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(x: u64) -> SimTime {
        SimTime::from_nanos(x * 1_000_000_000)
    }

    #[test]
    fn slot_age_of_a_hand_made_completion_sequence() {
        // Completions: slot 3 (F = 0), slot 5 (F = 3), none after. Ages at the end of slots
        // 1..=7: 1, 2, 3−0 = 3, 4, 5−3 = 2, 3, 4.
        let mut a = SlotAge::default();
        let completions = [None, None, Some(0), None, Some(3), None, None];
        let ages: Vec<u64> = (1..=7)
            .zip(completions)
            .map(|(t, c)| {
                a.end_slot(t, c);
                a.get()
            })
            .collect();
        assert_eq!(ages, [1, 2, 3, 4, 2, 3, 4]);
    }

    #[test]
    fn sawtooth_area_by_hand() {
        // u = 0 until a task generated at 1 s completes at 3 s; then u = 1 until 5 s.
        // Area: ∫0^3 t dt = 4.5; ∫3^5 (t − 1) dt = (4² − 2²)/2 = 6. Total 10.5 s² over 5 s:
        // mean 2.1 s. Peak just before the drop at 3 s: 3 s.
        let mut a = ContinuousAge::default();
        a.complete(s(3), s(1));
        a.advance(s(5));
        assert_eq!(a.twice_area_ns2(), 21 * 1_000_000_000u128 * 1_000_000_000);
        assert!((a.mean_s() - 2.1).abs() < 1e-12);
        assert_eq!(a.mean_peak_s(), Some(3.0));
        assert_eq!(a.at(s(5)), SimDuration::from_whole_secs(4));
    }

    #[test]
    fn a_stale_completion_changes_nothing() {
        let mut a = ContinuousAge::default();
        a.complete(s(4), s(2));
        a.complete(s(6), s(1));
        assert_eq!(a.peaks(), 1);
        assert_eq!(a.at(s(6)), SimDuration::from_whole_secs(4));
    }
}
