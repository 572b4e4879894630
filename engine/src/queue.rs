//! The pending-event set: a min-heap keyed by `(time, rank, seq)`.
//!
//! `rank` orders kinds of event that fall on one instant (a model gives, for example, task
//! completions a lower rank than the decision epoch), and `seq` is the insertion counter, so
//! two events never compare equal and ties are always broken the same way, in insertion order.
//!
//! Payloads live in a slab; the heap holds only 24-byte keys, so sifting never moves a
//! model's event. Cancellation is O(1): the slab slot is vacated and its heap key becomes
//! stale, to be dropped when it reaches the top (lazy deletion). A handle carries the `seq` of
//! the event it names, so a stale handle can never cancel a later event that reuses the slot.
//! When stale keys outnumber live ones the heap is rebuilt, so memory stays bounded by the
//! live events even under heavy rescheduling.
//!
//! The heap is 4-ary: shallower than a binary heap and with a node's children on one cache
//! line, which matters once the set no longer fits in cache (see the hold benchmark).

use crate::time::SimTime;

/// Orders events that fall on the same instant: lower ranks are delivered first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Rank(pub u16);

/// Names one scheduled event so that it can be cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EventHandle {
    slot: u32,
    seq: u64,
}

impl EventHandle {
    /// The insertion number of the event this handle names (unique within a queue).
    pub fn seq(&self) -> u64 {
        self.seq
    }
}

/// Why an event could not be inserted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum QueueError {
    /// More than 2⁴⁸ insertions: the insertion counter would collide with the rank bits.
    #[error("the event queue ran out of sequence numbers after 2^48 insertions")]
    SequenceExhausted,
    /// More than 2³² events pending at once.
    #[error("the event queue holds 2^32 pending events, its limit")]
    Full,
}

const SEQ_BITS: u32 = 48;
const SEQ_MASK: u64 = (1 << SEQ_BITS) - 1;
const ARITY: usize = 4;
/// Below this many stale keys the heap is never rebuilt: a rebuild must pay for itself.
const MIN_STALE_FOR_COMPACTION: usize = 1024;

/// A heap key: `(time, rank << 48 | seq)` compares as `(time, rank, seq)`.
#[derive(Debug, Clone, Copy)]
struct Key {
    time: u64,
    rank_seq: u64,
    slot: u32,
}

impl Key {
    /// The key as one 128-bit number: a single wide comparison instead of two branches.
    #[inline(always)]
    fn ordinal(&self) -> u128 {
        (u128::from(self.time) << 64) | u128::from(self.rank_seq)
    }

    #[inline(always)]
    fn before(&self, other: &Key) -> bool {
        self.ordinal() < other.ordinal()
    }

    #[inline(always)]
    fn seq(&self) -> u64 {
        self.rank_seq & SEQ_MASK
    }
}

#[derive(Debug)]
struct Slot<E> {
    /// The `seq` of the occupant, meaningful only while `event` is `Some`.
    seq: u64,
    event: Option<E>,
}

/// A delivered event with its key.
#[derive(Debug, Clone, PartialEq)]
pub struct Popped<E> {
    /// When the event was scheduled for.
    pub time: SimTime,
    /// Its rank among events of the same instant.
    pub rank: Rank,
    /// Its insertion number.
    pub seq: u64,
    /// The payload.
    pub event: E,
}

/// The pending-event set of a simulation.
///
/// ```
/// use ntnsim_engine::{EventQueue, Rank, SimTime};
/// let mut q = EventQueue::new();
/// let t = SimTime::from_nanos(10);
/// q.push(t, Rank(1), "late rank").unwrap();
/// let h = q.push(t, Rank(0), "cancelled").unwrap();
/// q.push(t, Rank(0), "early rank").unwrap();
/// assert!(q.cancel(h));
/// assert_eq!(q.pop().unwrap().event, "early rank");
/// assert_eq!(q.pop().unwrap().event, "late rank");
/// assert!(q.pop().is_none());
/// ```
#[derive(Debug)]
pub struct EventQueue<E> {
    heap: Vec<Key>,
    slots: Vec<Slot<E>>,
    free: Vec<u32>,
    next_seq: u64,
    live: usize,
}

impl<E> Default for EventQueue<E> {
    fn default() -> Self {
        Self::new()
    }
}

impl<E> EventQueue<E> {
    /// An empty queue.
    pub fn new() -> Self {
        Self::with_capacity(0)
    }

    /// An empty queue with room for `n` pending events before it reallocates.
    pub fn with_capacity(n: usize) -> Self {
        EventQueue {
            heap: Vec::with_capacity(n),
            slots: Vec::with_capacity(n),
            free: Vec::new(),
            next_seq: 0,
            live: 0,
        }
    }

    /// Number of pending (not cancelled, not delivered) events.
    pub fn len(&self) -> usize {
        self.live
    }

    /// Whether no event is pending.
    pub fn is_empty(&self) -> bool {
        self.live == 0
    }

    /// Total insertions so far (the next event's `seq`).
    pub fn inserted(&self) -> u64 {
        self.next_seq
    }

    /// Schedules `event` at `time` with `rank`. O(log n).
    pub fn push(&mut self, time: SimTime, rank: Rank, event: E) -> Result<EventHandle, QueueError> {
        let seq = self.next_seq;
        if seq > SEQ_MASK {
            return Err(QueueError::SequenceExhausted);
        }
        let slot = match self.free.pop() {
            Some(slot) => {
                self.slots[slot as usize] = Slot {
                    seq,
                    event: Some(event),
                };
                slot
            }
            None => {
                let slot = u32::try_from(self.slots.len()).map_err(|_| QueueError::Full)?;
                self.slots.push(Slot {
                    seq,
                    event: Some(event),
                });
                slot
            }
        };
        self.next_seq += 1;
        self.live += 1;
        let key = Key {
            time: time.as_nanos(),
            rank_seq: (u64::from(rank.0) << SEQ_BITS) | seq,
            slot,
        };
        self.heap.push(key);
        self.sift_up(self.heap.len() - 1);
        Ok(EventHandle { slot, seq })
    }

    /// Cancels the event `handle` names. Returns `false` (and changes nothing) if that event
    /// was already delivered or cancelled. O(1) amortised.
    pub fn cancel(&mut self, handle: EventHandle) -> bool {
        let Some(slot) = self.slots.get_mut(handle.slot as usize) else {
            return false;
        };
        if slot.seq != handle.seq || slot.event.is_none() {
            return false;
        }
        slot.event = None;
        self.free.push(handle.slot);
        self.live -= 1;
        let stale = self.heap.len() - self.live;
        if stale >= MIN_STALE_FOR_COMPACTION && stale > self.live {
            self.compact();
        }
        true
    }

    /// Whether the event `handle` names is still pending.
    pub fn is_pending(&self, handle: EventHandle) -> bool {
        self.slots
            .get(handle.slot as usize)
            .is_some_and(|s| s.seq == handle.seq && s.event.is_some())
    }

    /// The earliest pending event, without removing it.
    pub fn peek(&mut self) -> Option<(SimTime, Rank, &E)> {
        self.drop_stale_top();
        let key = *self.heap.first()?;
        let event = self.slots[key.slot as usize].event.as_ref()?;
        Some((
            SimTime::from_nanos(key.time),
            Rank((key.rank_seq >> SEQ_BITS) as u16),
            event,
        ))
    }

    /// The time of the earliest pending event.
    pub fn peek_time(&mut self) -> Option<SimTime> {
        self.drop_stale_top();
        self.heap.first().map(|k| SimTime::from_nanos(k.time))
    }

    /// Removes and returns the earliest pending event. O(log n).
    pub fn pop(&mut self) -> Option<Popped<E>> {
        loop {
            let key = self.pop_key()?;
            let slot = &mut self.slots[key.slot as usize];
            if slot.seq != key.seq() {
                continue; // the slot was cancelled and reused: this key is stale
            }
            let Some(event) = slot.event.take() else {
                continue; // cancelled
            };
            self.free.push(key.slot);
            self.live -= 1;
            return Some(Popped {
                time: SimTime::from_nanos(key.time),
                rank: Rank((key.rank_seq >> SEQ_BITS) as u16),
                seq: key.seq(),
                event,
            });
        }
    }

    fn is_stale(&self, key: &Key) -> bool {
        let slot = &self.slots[key.slot as usize];
        slot.seq != key.seq() || slot.event.is_none()
    }

    fn drop_stale_top(&mut self) {
        while let Some(top) = self.heap.first() {
            if !self.is_stale(top) {
                return;
            }
            self.pop_key();
        }
    }

    /// Rebuilds the heap from its live keys only (Floyd's bottom-up heapify, O(n)).
    fn compact(&mut self) {
        let mut heap = std::mem::take(&mut self.heap);
        heap.retain(|k| !self.is_stale(k));
        self.heap = heap;
        for i in (0..self.heap.len() / ARITY + 1).rev() {
            self.sift_down(i);
        }
    }

    /// Removes the top key. The hole left at the root walks down to a leaf along the smallest
    /// children, and the last key fills it from there (Wegener's bottom-up heapsort trick, as
    /// in std's `BinaryHeap`): the last key nearly always belongs near the bottom, so this
    /// saves the comparison against it at every level.
    fn pop_key(&mut self) -> Option<Key> {
        let last = self.heap.pop()?;
        if self.heap.is_empty() {
            return Some(last);
        }
        let top = self.heap[0];
        let n = self.heap.len();
        let mut hole = 0;
        loop {
            let first = hole * ARITY + 1;
            if first >= n {
                break;
            }
            let best = if first + ARITY <= n {
                self.min_of_full_family(first)
            } else {
                let mut best = first;
                for c in first + 1..n {
                    if self.heap[c].before(&self.heap[best]) {
                        best = c;
                    }
                }
                best
            };
            self.heap[hole] = self.heap[best];
            hole = best;
        }
        self.heap[hole] = last;
        self.sift_up(hole);
        Some(top)
    }

    /// The index of the smallest of the `ARITY` children starting at `first`. The loop is
    /// unrolled at compile time and its selects compile to conditional moves.
    #[inline(always)]
    fn min_of_full_family(&self, first: usize) -> usize {
        let family: &[Key; ARITY] = self.heap[first..first + ARITY]
            .try_into()
            .expect("a full family has ARITY children");
        let mut best = 0;
        let mut best_ordinal = family[0].ordinal();
        for (i, key) in family.iter().enumerate().skip(1) {
            let o = key.ordinal();
            let smaller = o < best_ordinal;
            best = if smaller { i } else { best };
            best_ordinal = if smaller { o } else { best_ordinal };
        }
        first + best
    }

    #[inline]
    fn sift_up(&mut self, mut i: usize) {
        let key = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / ARITY;
            if !key.before(&self.heap[parent]) {
                break;
            }
            self.heap[i] = self.heap[parent];
            i = parent;
        }
        self.heap[i] = key;
    }

    #[inline]
    fn sift_down(&mut self, mut i: usize) {
        let n = self.heap.len();
        let key = self.heap[i];
        loop {
            let first = i * ARITY + 1;
            if first >= n {
                break;
            }
            let last = (first + ARITY).min(n);
            let mut best = first;
            for c in first + 1..last {
                if self.heap[c].before(&self.heap[best]) {
                    best = c;
                }
            }
            if !self.heap[best].before(&key) {
                break;
            }
            self.heap[i] = self.heap[best];
            i = best;
        }
        self.heap[i] = key;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(n: u64) -> SimTime {
        SimTime::from_nanos(n)
    }

    #[test]
    fn orders_by_time_then_rank_then_insertion() {
        let mut q = EventQueue::new();
        q.push(t(5), Rank(0), 'c').unwrap();
        q.push(t(1), Rank(2), 'b').unwrap();
        q.push(t(1), Rank(1), 'a').unwrap();
        q.push(t(5), Rank(0), 'd').unwrap();
        let order: String = std::iter::from_fn(|| q.pop().map(|p| p.event)).collect();
        assert_eq!(order, "abcd");
    }

    #[test]
    fn stale_handle_cannot_cancel_a_newer_event() {
        let mut q = EventQueue::new();
        let old = q.push(t(1), Rank(0), 1).unwrap();
        assert_eq!(q.pop().unwrap().event, 1);
        // The freed slot is reused by the next push.
        let new = q.push(t(2), Rank(0), 2).unwrap();
        assert!(!q.cancel(old));
        assert!(q.is_pending(new));
        assert!(q.cancel(new));
        assert!(!q.cancel(new), "a second cancel is a no-op");
        assert!(q.pop().is_none());
        assert_eq!(q.len(), 0);
    }

    #[test]
    fn compaction_keeps_live_events_in_order() {
        let mut q = EventQueue::new();
        let mut handles = Vec::new();
        for i in 0..10_000u64 {
            handles.push(q.push(t(10_000 - i), Rank(0), i).unwrap());
        }
        // Cancel all the odd ones: the heap compacts along the way.
        for h in handles.iter().skip(1).step_by(2) {
            assert!(q.cancel(*h));
        }
        assert!(q.heap.len() <= 2 * q.len() + MIN_STALE_FOR_COMPACTION);
        assert_eq!(q.len(), 5_000);
        let mut last = 0;
        let mut count = 0;
        while let Some(p) = q.pop() {
            assert!(p.time.as_nanos() >= last);
            assert_eq!(p.event % 2, 0);
            last = p.time.as_nanos();
            count += 1;
        }
        assert_eq!(count, 5_000);
    }

    #[test]
    fn peek_skips_cancelled_events() {
        let mut q = EventQueue::new();
        let h = q.push(t(1), Rank(0), "x").unwrap();
        q.push(t(2), Rank(0), "y").unwrap();
        q.cancel(h);
        assert_eq!(q.peek_time(), Some(t(2)));
        assert_eq!(q.peek().map(|(_, _, e)| *e), Some("y"));
    }
}
