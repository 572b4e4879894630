//! The pending-event set, ordered by `(time, rank, seq)`.
//!
//! `rank` orders kinds of event that fall on one instant (a model gives, for example, task
//! completions a lower rank than the decision epoch), and `seq` is the insertion counter, so
//! two events never compare equal and ties are always broken the same way, in insertion order.
//!
//! The keys (`key`) are kept in a ladder queue (`ladder`, its front in `front`): O(1)
//! amortised a push and a pop, where a binary heap pays O(log n). Payloads live in a slab; the ladder holds only 24-byte keys,
//! most of them linked through their slots. Cancellation is O(1): the slab slot is vacated and
//! its key becomes stale, dropped (and only then the slot reused) when it reaches the front.
//! A handle carries the `seq` of the event it names, so a stale handle can
//! never cancel a later event that reuses the slot. When stale keys outnumber live ones every
//! key is re-filed, so memory stays bounded by the live events even under heavy rescheduling.

mod front;
mod key;
mod ladder;

use crate::time::SimTime;
use key::Key;
use ladder::Ladder;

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
/// Below this many stale keys nothing is rebuilt: a rebuild must pay for itself.
const MIN_STALE_FOR_COMPACTION: usize = 1024;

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
    keys: Ladder,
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
            keys: Ladder::default(),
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
        self.keys.clear();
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

    /// Schedules `event` at `time` with `rank`. O(1) amortised (O(log n) for a time at or
    /// before the events about to come out).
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
        self.keys.push(key);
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
        // The slot stays taken until its key leaves the ladder: the ladder links keys
        // through their slots, so a slot is reused only once nothing points at it.
        slot.event = None;
        self.live -= 1;
        let stale = self.stored - self.live;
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
        let key = self.first_live()?;
        let event = self.slots[key.slot as usize].event.as_ref()?;
        Some((
            SimTime::from_nanos(key.time),
            Rank((key.rank_seq >> SEQ_BITS) as u16),
            event,
        ))
    }

    /// The time of the earliest pending event.
    pub(crate) fn peek_time(&mut self) -> Option<SimTime> {
        self.first_live().map(|key| SimTime::from_nanos(key.time))
    }

    /// Removes and returns the earliest pending event.
    #[inline]
    pub fn pop(&mut self) -> Option<Popped<E>> {
        let key = self.first_live()?;
        self.keys.pop_first();
        self.stored -= 1;
        let event = self.slots[key.slot as usize].event.take()?;
        self.free.push(key.slot);
        self.live -= 1;
        Some(Popped {
            time: SimTime::from_nanos(key.time),
            rank: Rank((key.rank_seq >> SEQ_BITS) as u16),
            seq: key.rank_seq & SEQ_MASK,
            event,
        })
    }

    #[inline]
    fn is_stale(&self, key: &Key) -> bool {
        is_stale(&self.slots, key)
    }

    /// The earliest live key, the stale ones before it dropped.
    #[inline]
    fn first_live(&mut self) -> Option<Key> {
        loop {
            let key = self.keys.first()?;
            if !self.is_stale(&key) {
                return Some(key);
            }
            self.keys.pop_first();
            self.stored -= 1;
            self.free.push(key.slot);
        }
    }

    /// Re-files every live key, dropping the stale ones.
    fn compact(&mut self) {
        let mut keys = self.keys.drain();
        let (slots, free) = (&self.slots, &mut self.free);
        keys.retain(|k| {
            let stale = is_stale(slots, k);
            if stale {
                free.push(k.slot);
            }
            !stale
        });
        self.stored = keys.len();
        for key in keys {
            self.keys.push(key);
        }
    }
}

/// Whether `key`'s event was cancelled. A slot is reused only once its key has left the
/// ladder, so a stored key's slot still holds its own event's `seq`.
#[inline]
fn is_stale<E>(slots: &[Slot<E>], key: &Key) -> bool {
    let s = &slots[key.slot as usize];
    debug_assert_eq!(
        s.seq,
        key.rank_seq & SEQ_MASK,
        "a stored key's slot was reused"
    );
    s.event.is_none()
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
