//! The bookkeeping of a task's bits (MODEL.md, "Tasks" and "Computing").
//!
//! A task of `α` bits is, at every instant, split between: the user, each UAV's buffer
//! (bits waiting to be forwarded to the HAP, kept apart for the bits that arrived this slot,
//! which may not be forwarded before the next), the HAP's queue, and computed at a UAV or at
//! the HAP. Bits are integers and every move is checked, so
//! `at_user + Σ buffers + at_hap + computed = α` holds exactly, always. The fields are
//! private: bits move only through the checked methods of [`Task`], so the identity is kept
//! by the type, not by its callers.
//!
//! In [`TransmissionMode::Fixed`] a task moves whole (`α(t), β(t) ∈ {0, α}`) and is computed
//! whole at one node.

use ntnsim_engine::SimTime;
use serde::{Deserialize, Serialize};

use crate::compute::TransmissionMode;
use crate::ids::{TaskId, UavId};

/// Why a move of bits was refused (a bug in the caller: the world never asks for one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TaskError {
    /// More bits were asked for than the place holds.
    #[error("{task}: asked to move {asked} bits from {place}, which holds {held}")]
    NotEnoughBits {
        /// The task.
        task: TaskId,
        /// The place the bits were to come from.
        place: &'static str,
        /// Bits asked for.
        asked: u64,
        /// Bits held there.
        held: u64,
    },
    /// Fixed mode: a task may only move or be computed whole.
    #[error("{task}: the Fixed mode moves and computes a task whole ({size} bits), not {asked}")]
    SplitInFixedMode {
        /// The task.
        task: TaskId,
        /// Its size.
        size: u64,
        /// Bits asked for.
        asked: u64,
    },
    /// The UAV index is outside the task's buffers.
    #[error("{task}: no buffer for {uav}")]
    NoSuchUav {
        /// The task.
        task: TaskId,
        /// The UAV.
        uav: UavId,
    },
}

/// Where a task's bits are.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Task {
    /// Which task.
    id: TaskId,
    /// Its size `α`, bits.
    size_bits: u64,
    /// When it appeared.
    generated_at: SimTime,
    /// Its generation slot `F` (a task appearing at the start of slot `t` has `F = t − 1`).
    generated_slot: u64,
    /// Bits still at the user.
    at_user_bits: u64,
    /// Bits in each UAV's buffer that may be forwarded (arrived in earlier slots).
    buffered_bits: Vec<u64>,
    /// Bits in each UAV's buffer that arrived this slot.
    fresh_bits: Vec<u64>,
    /// Bits queued at the HAP.
    at_hap_bits: u64,
    /// Bits computed at the UAVs.
    computed_uav_bits: u64,
    /// Bits computed at the HAP.
    computed_hap_bits: u64,
    /// When the last bit was computed.
    completed_at: Option<SimTime>,
}

impl Task {
    /// A new task of `size_bits`, all at the user, in a world of `uavs` UAVs.
    pub fn new(
        id: TaskId,
        size_bits: u64,
        generated_at: SimTime,
        generated_slot: u64,
        uavs: usize,
    ) -> Self {
        Task {
            id,
            size_bits,
            generated_at,
            generated_slot,
            at_user_bits: size_bits,
            buffered_bits: vec![0; uavs],
            fresh_bits: vec![0; uavs],
            at_hap_bits: 0,
            computed_uav_bits: 0,
            computed_hap_bits: 0,
            completed_at: None,
        }
    }

    /// This task's storage made into a new task, as [`Task::new`] makes it (for a world of
    /// as many UAVs as this one had): a finished task's per-UAV counters are reused, so a
    /// new task costs no allocation.
    pub(crate) fn renew(
        &mut self,
        id: TaskId,
        size_bits: u64,
        generated_at: SimTime,
        generated_slot: u64,
    ) {
        let mut buffered = std::mem::take(&mut self.buffered_bits);
        let mut fresh = std::mem::take(&mut self.fresh_bits);
        buffered.fill(0);
        fresh.fill(0);
        *self = Task {
            buffered_bits: buffered,
            fresh_bits: fresh,
            ..Task::new(id, size_bits, generated_at, generated_slot, 0)
        };
    }

    /// Which task.
    pub fn id(&self) -> TaskId {
        self.id
    }

    /// Its size `α`, bits.
    pub fn size_bits(&self) -> u64 {
        self.size_bits
    }

    /// When it appeared.
    pub fn generated_at(&self) -> SimTime {
        self.generated_at
    }

    /// Its generation slot `F` (a task appearing at the start of slot `t` has `F = t − 1`).
    pub fn generated_slot(&self) -> u64 {
        self.generated_slot
    }

    /// Bits still at the user.
    pub fn at_user_bits(&self) -> u64 {
        self.at_user_bits
    }

    /// Bits in each UAV's buffer that may be forwarded (arrived in earlier slots).
    pub fn buffered_bits(&self) -> &[u64] {
        &self.buffered_bits
    }

    /// Bits in each UAV's buffer that arrived this slot.
    pub fn fresh_bits(&self) -> &[u64] {
        &self.fresh_bits
    }

    /// Bits queued at the HAP.
    pub fn at_hap_bits(&self) -> u64 {
        self.at_hap_bits
    }

    /// Bits computed at the UAVs.
    pub fn computed_uav_bits(&self) -> u64 {
        self.computed_uav_bits
    }

    /// Bits computed at the HAP.
    pub fn computed_hap_bits(&self) -> u64 {
        self.computed_hap_bits
    }

    /// When the last bit was computed.
    pub(crate) fn completed_at(&self) -> Option<SimTime> {
        self.completed_at
    }

    /// The sum over every place: equals `size_bits`, always.
    pub fn accounted_bits(&self) -> u64 {
        self.at_user_bits
            + self.buffered_bits.iter().sum::<u64>()
            + self.fresh_bits.iter().sum::<u64>()
            + self.at_hap_bits
            + self.computed_uav_bits
            + self.computed_hap_bits
    }

    /// Bits computed so far, anywhere.
    pub fn computed_bits(&self) -> u64 {
        self.computed_uav_bits + self.computed_hap_bits
    }

    /// Whether every bit is computed.
    pub(crate) fn is_complete(&self) -> bool {
        self.computed_bits() == self.size_bits
    }

    /// Bits in UAV buffers (fresh or not).
    pub fn buffered_total_bits(&self) -> u64 {
        self.buffered_bits.iter().sum::<u64>() + self.fresh_bits.iter().sum::<u64>()
    }

    fn check_whole(&self, mode: TransmissionMode, asked: u64) -> Result<(), TaskError> {
        self.all_or_nothing(mode, asked, self.size_bits)
    }

    /// Fixed mode: `asked` must be none or all of `whole`.
    fn all_or_nothing(
        &self,
        mode: TransmissionMode,
        asked: u64,
        whole: u64,
    ) -> Result<(), TaskError> {
        if mode == TransmissionMode::Fixed && asked != 0 && asked != whole {
            return Err(TaskError::SplitInFixedMode {
                task: self.id,
                size: self.size_bits,
                asked,
            });
        }
        Ok(())
    }

    /// `Err(NotEnoughBits)` unless `asked ≤ held`.
    fn ensure(&self, asked: u64, held: u64, place: &'static str) -> Result<(), TaskError> {
        if asked > held {
            return Err(TaskError::NotEnoughBits {
                task: self.id,
                place,
                asked,
                held,
            });
        }
        Ok(())
    }

    fn uav_index(&self, uav: UavId) -> Result<usize, TaskError> {
        let u = uav.index();
        if u < self.buffered_bits.len() {
            Ok(u)
        } else {
            Err(TaskError::NoSuchUav { task: self.id, uav })
        }
    }

    /// `bits` arrive at `uav` over the uplink; `computed` of them are computed there at once
    /// and the rest join its buffer as fresh bits.
    pub fn upload(
        &mut self,
        mode: TransmissionMode,
        uav: UavId,
        bits: u64,
        computed: u64,
    ) -> Result<(), TaskError> {
        let u = self.uav_index(uav)?;
        self.check_whole(mode, bits)?;
        self.ensure(bits, self.at_user_bits, "the user")?;
        self.ensure(computed, bits, "the arrived bits")?;
        self.all_or_nothing(mode, computed, bits)?;
        self.at_user_bits -= bits;
        self.computed_uav_bits += computed;
        self.fresh_bits[u] += bits - computed;
        Ok(())
    }

    /// `uav` computes `bits` of what arrived from this task this slot (its fresh bits).
    pub(crate) fn compute_fresh_at_uav(
        &mut self,
        mode: TransmissionMode,
        uav: UavId,
        bits: u64,
    ) -> Result<(), TaskError> {
        let u = self.uav_index(uav)?;
        self.all_or_nothing(mode, bits, self.fresh_bits[u])?;
        self.ensure(bits, self.fresh_bits[u], "the UAV's fresh bits")?;
        self.fresh_bits[u] -= bits;
        self.computed_uav_bits += bits;
        Ok(())
    }

    /// `uav` forwards `bits` of its (not fresh) buffer to the HAP.
    pub fn forward(
        &mut self,
        mode: TransmissionMode,
        uav: UavId,
        bits: u64,
    ) -> Result<(), TaskError> {
        let u = self.uav_index(uav)?;
        self.check_whole(mode, bits)?;
        self.ensure(bits, self.buffered_bits[u], "the UAV buffer")?;
        self.buffered_bits[u] -= bits;
        self.at_hap_bits += bits;
        Ok(())
    }

    /// `uav` computes `bits` of its buffer itself (an option; the paper never does).
    pub(crate) fn compute_buffered_at_uav(
        &mut self,
        uav: UavId,
        bits: u64,
    ) -> Result<(), TaskError> {
        let u = self.uav_index(uav)?;
        self.ensure(bits, self.buffered_bits[u], "the UAV buffer")?;
        self.buffered_bits[u] -= bits;
        self.computed_uav_bits += bits;
        Ok(())
    }

    /// The HAP computes `bits` of its queue.
    pub(crate) fn compute_at_hap(&mut self, bits: u64) -> Result<(), TaskError> {
        self.ensure(bits, self.at_hap_bits, "the HAP queue")?;
        self.at_hap_bits -= bits;
        self.computed_hap_bits += bits;
        Ok(())
    }

    /// The slot ends: this slot's fresh bits may be forwarded from the next one.
    pub(crate) fn settle(&mut self) {
        for (b, f) in self
            .buffered_bits
            .iter_mut()
            .zip(self.fresh_bits.iter_mut())
        {
            *b += std::mem::take(f);
        }
    }

    /// Marks the task complete at `now` if every bit is computed; returns whether it just
    /// became complete.
    pub(crate) fn mark_if_complete(&mut self, now: SimTime) -> bool {
        if self.completed_at.is_none() && self.is_complete() {
            self.completed_at = Some(now);
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::UserId;

    fn task(mode_uavs: usize) -> Task {
        Task::new(
            TaskId {
                user: UserId(0),
                index: 0,
            },
            10_000_000,
            SimTime::ZERO,
            0,
            mode_uavs,
        )
    }

    #[test]
    fn bits_move_through_every_place_and_are_conserved() {
        use TransmissionMode::Elastic;
        let mut t = task(2);
        t.upload(Elastic, UavId(0), 6_000_000, 1_000_000).unwrap();
        t.upload(Elastic, UavId(1), 4_000_000, 0).unwrap();
        assert_eq!(t.accounted_bits(), t.size_bits);
        // Fresh bits cannot be forwarded in the slot they arrived.
        assert!(t.forward(Elastic, UavId(0), 1).is_err());
        t.settle();
        t.forward(Elastic, UavId(0), 5_000_000).unwrap();
        t.forward(Elastic, UavId(1), 4_000_000).unwrap();
        t.compute_at_hap(9_000_000).unwrap();
        assert!(t.mark_if_complete(SimTime::from_nanos(7)));
        assert!(!t.mark_if_complete(SimTime::from_nanos(8)));
        assert_eq!(
            (t.computed_uav_bits, t.computed_hap_bits),
            (1_000_000, 9_000_000)
        );
        assert_eq!(t.accounted_bits(), t.size_bits);
    }

    #[test]
    fn fixed_mode_refuses_to_split() {
        use TransmissionMode::Fixed;
        let mut t = task(1);
        assert!(matches!(
            t.upload(Fixed, UavId(0), 5, 0),
            Err(TaskError::SplitInFixedMode { .. })
        ));
        assert!(matches!(
            t.upload(Fixed, UavId(0), 10_000_000, 3),
            Err(TaskError::SplitInFixedMode { .. })
        ));
        t.upload(Fixed, UavId(0), 10_000_000, 0).unwrap();
        t.settle();
        assert!(t.forward(Fixed, UavId(0), 1).is_err());
        t.forward(Fixed, UavId(0), 10_000_000).unwrap();
        assert_eq!(t.at_hap_bits, 10_000_000);
    }

    #[test]
    fn over_drawing_is_refused_and_changes_nothing() {
        let mut t = task(1);
        let before = t.clone();
        assert!(
            t.upload(TransmissionMode::Elastic, UavId(0), 10_000_001, 0)
                .is_err()
        );
        assert!(t.upload(TransmissionMode::Elastic, UavId(3), 1, 0).is_err());
        assert!(t.compute_at_hap(1).is_err());
        assert_eq!(t, before);
    }
}
