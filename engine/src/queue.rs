//! The pending-event set, ordered by `(time, rank, seq)`.
//!
//! `rank` orders kinds of event that fall on one instant (a model gives, for example, task
//! completions a lower rank than the decision epoch), and `seq` is the insertion counter, so
//! two events never compare equal and ties are always broken the same way, in insertion order.
//!
//! The structure is a radix heap (Ahuja, Mehlhorn, Orlin & Tarjan 1990) on the time with
//! 8-bit digits, and a small binary heap for the events at the current instant. A
//! discrete-event simulation never schedules into the past, so every key is at least the last
//! one taken out: a key lives in the bucket of the highest digit in which it differs from that
//! last time and of its value there, a push is O(1), and a pop moves the keys of the lowest
//! non-empty bucket down a level, each key moving at most 8 times in its life (the 1-bit
//! radix heap moved it up to 64 times), sequentially through memory. Ties at one instant come
//! out of the small heap by `(rank, seq)`. A key earlier than the last one (possible through
//! the public API, never through the kernel) is still correct: the buckets are rebuilt around
//! it.
//!
//! Payloads live in a slab; buckets hold only 24-byte keys. Cancellation is O(1): the slab
//! slot is vacated and its key becomes stale, dropped when it is next moved or reached. A
//! handle carries the `seq` of the event it names, so a stale handle can never cancel a later
//! event that reuses the slot. When stale keys outnumber live ones everything is rebuilt, so
//! memory stays bounded by the live events even under heavy rescheduling.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
/// Bits of the time a level of buckets splits on (8 was the fastest of 1–8 in `bench hold`
/// at 10³ and 10⁶ pending): level `l` holds the keys whose time differs
/// from `last` first in digit `l` (bits `l·R .. (l+1)·R`), one bucket per value of that digit.
const RADIX_BITS: u32 = 8;
const LEVELS: usize = 64usize.div_ceil(RADIX_BITS as usize);
const BUCKETS: usize = LEVELS << RADIX_BITS;
const OCCUPANCY_WORDS: usize = BUCKETS.div_ceil(64);
/// Below this many stale keys nothing is rebuilt: a rebuild must pay for itself.
const MIN_STALE_FOR_COMPACTION: usize = 1024;

/// A key: the time, `rank << 48 | seq` (which orders ties), and the payload's slot.
#[derive(Debug, Clone, Copy)]
struct Key {
    time: u64,
    rank_seq: u64,
    slot: u32,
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
    /// Every stored key is at least this time (the last one taken out).
    last: u64,
    /// Keys at time `last`, by `(rank_seq, slot)`.
    ties: BinaryHeap<Reverse<(u64, u32)>>,
    /// Bucket `b`: keys whose time differs from `last` first in bit `b`.
    buckets: Vec<Vec<Key>>,
    /// Which buckets may be non-empty.
    occupied: Occupancy,
    slots: Vec<Slot<E>>,
    free: Vec<u32>,
    next_seq: u64,
    live: usize,
    /// Keys stored, live or stale.
    stored: usize,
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

    /// An empty queue with room for `n` pending events before its slab reallocates.
    pub fn with_capacity(n: usize) -> Self {
        EventQueue {
            last: 0,
            ties: BinaryHeap::new(),
            buckets: (0..BUCKETS).map(|_| Vec::new()).collect(),
            occupied: Occupancy::default(),
            slots: Vec::with_capacity(n),
            free: Vec::new(),
            next_seq: 0,
            live: 0,
            stored: 0,
        }
    }

    /// Empties the queue, keeping its allocations: afterwards it is the queue [`EventQueue::new`]
    /// makes (sequence numbers start again at 0), with room already made. A simulation that
    /// restarts on it allocates nothing for the buckets and slots an earlier run warmed.
    pub fn clear(&mut self) {
        self.last = 0;
        self.ties.clear();
        for bucket in &mut self.buckets {
            bucket.clear();
        }
        self.occupied = Occupancy::default();
        self.slots.clear();
        self.free.clear();
        self.next_seq = 0;
        self.live = 0;
        self.stored = 0;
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

    /// Schedules `event` at `time` with `rank`. O(1) (amortised O(n) for a time earlier than
    /// the last one taken out, which a simulation never asks for).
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
        if key.time < self.last {
            self.rebuild(key.time);
        }
        self.place(key);
        self.stored += 1;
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
        let stale = self.stored - self.live;
        if stale >= MIN_STALE_FOR_COMPACTION && stale > self.live {
            self.rebuild(self.last);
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
        if !self.refill() {
            return None;
        }
        let &Reverse((rank_seq, slot)) = self.ties.peek()?;
        let event = self.slots[slot as usize].event.as_ref()?;
        Some((
            SimTime::from_nanos(self.last),
            Rank((rank_seq >> SEQ_BITS) as u16),
            event,
        ))
    }

    /// The time of the earliest pending event.
    pub fn peek_time(&mut self) -> Option<SimTime> {
        self.refill().then_some(SimTime::from_nanos(self.last))
    }

    /// Removes and returns the earliest pending event.
    pub fn pop(&mut self) -> Option<Popped<E>> {
        if !self.refill() {
            return None;
        }
        let Reverse((rank_seq, slot)) = self.ties.pop()?;
        self.stored -= 1;
        let event = self.slots[slot as usize].event.take()?;
        self.free.push(slot);
        self.live -= 1;
        Some(Popped {
            time: SimTime::from_nanos(self.last),
            rank: Rank((rank_seq >> SEQ_BITS) as u16),
            seq: rank_seq & SEQ_MASK,
            event,
        })
    }

    #[inline]
    fn is_stale(&self, rank_seq: u64, slot: u32) -> bool {
        let s = &self.slots[slot as usize];
        s.seq != (rank_seq & SEQ_MASK) || s.event.is_none()
    }

    #[inline]
    fn place(&mut self, key: Key) {
        let diff = key.time ^ self.last;
        if diff == 0 {
            self.ties.push(Reverse((key.rank_seq, key.slot)));
        } else {
            let level = (63 - diff.leading_zeros()) / RADIX_BITS;
            let shift = level * RADIX_BITS;
            let digit = (key.time >> shift) & ((1 << RADIX_BITS) - 1);
            let b = ((level as usize) << RADIX_BITS) | digit as usize;
            self.buckets[b].push(key);
            self.occupied.set(b);
        }
    }

    /// Makes the top of `ties` the earliest live key, moving `last` forward if needed.
    /// Returns whether any live key exists.
    fn refill(&mut self) -> bool {
        loop {
            while let Some(&Reverse((rank_seq, slot))) = self.ties.peek() {
                if !self.is_stale(rank_seq, slot) {
                    return true;
                }
                self.ties.pop();
                self.stored -= 1;
            }
            let Some(b) = self.occupied.take_first() else {
                return false;
            };
            if let [key] = self.buckets[b][..] {
                // The common case when few events are pending: no minimum to look for.
                self.buckets[b].clear();
                self.last = key.time;
                self.ties.push(Reverse((key.rank_seq, key.slot)));
                continue;
            }
            let mut keys = std::mem::take(&mut self.buckets[b]);
            // Stale keys move along (checking each would touch the slab at random); they are
            // dropped when they reach the top, or by a rebuild.
            if let Some(min) = keys.iter().map(|k| k.time).min() {
                // Every key of the lowest bucket now differs from `last` below its digit.
                self.last = min;
                for k in keys.drain(..) {
                    self.place(k);
                }
            }
            self.buckets[b] = keys;
        }
    }

    /// Re-files every live key around `last = min(last, floor)`, dropping stale ones.
    fn rebuild(&mut self, floor: u64) {
        let mut keys: Vec<Key> = Vec::with_capacity(self.live + 1);
        let last = self.last;
        keys.extend(self.ties.drain().map(|Reverse((rank_seq, slot))| Key {
            time: last,
            rank_seq,
            slot,
        }));
        for bucket in &mut self.buckets {
            keys.append(bucket);
        }
        self.occupied = Occupancy::default();
        keys.retain(|k| !self.is_stale(k.rank_seq, k.slot));
        self.stored = keys.len();
        self.last = floor.min(self.last);
        for k in keys {
            self.place(k);
        }
    }
}

/// A bit per bucket, and a bit per word of those, so the lowest occupied bucket is two
/// `trailing_zeros` away.
#[derive(Debug, Default, Clone)]
struct Occupancy {
    words: [u64; OCCUPANCY_WORDS],
    summary: u64,
}

impl Occupancy {
    #[inline]
    fn set(&mut self, b: usize) {
        self.words[b / 64] |= 1 << (b % 64);
        self.summary |= 1 << (b / 64);
    }

    /// The lowest occupied bucket, marked empty.
    #[inline]
    fn take_first(&mut self) -> Option<usize> {
        if self.summary == 0 {
            return None;
        }
        let w = self.summary.trailing_zeros() as usize;
        let bit = self.words[w].trailing_zeros() as usize;
        self.words[w] &= !(1 << bit);
        if self.words[w] == 0 {
            self.summary &= !(1 << w);
        }
        Some(w * 64 + bit)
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
        assert!(q.stored <= 2 * q.len() + MIN_STALE_FOR_COMPACTION);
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
