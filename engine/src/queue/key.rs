//! The key the pending events are ordered by: `(time, rank, seq)` in 24 bytes, with the
//! payload's slot in the slab.

use std::cmp::Ordering;

/// A key: the time, `rank << 48 | seq` (which orders ties), and the payload's slot.
#[derive(Debug, Clone, Copy)]
pub(super) struct Key {
    pub(super) time: u64,
    pub(super) rank_seq: u64,
    pub(super) slot: u32,
}

impl PartialEq for Key {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    /// Reversed `(time, rank_seq)`, so that `std`'s max-heap yields the earliest key and an
    /// ascending sort puts it last; the sequence number is unique, so no two keys are equal.
    fn cmp(&self, other: &Self) -> Ordering {
        order_of(other).cmp(&order_of(self))
    }
}

/// `(time, rank_seq)` as one number: the order of keys, earliest least.
#[inline]
pub(super) fn order_of(key: &Key) -> u128 {
    (u128::from(key.time) << 64) | u128::from(key.rank_seq)
}
