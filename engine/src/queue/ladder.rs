//! The ordering structure under the event queue: a ladder queue (Tang, Goh & Thng 2005) of
//! 24-byte keys, with the slab of payloads left to [`super::EventQueue`].
//!
//! Three tiers hold the keys, each earlier in time than the next:
//! - the **front** ([`super::front`]), the few keys about to come out, sorted whole by
//!   `(time, rank_seq)` (a binary heap beside it takes the keys added to it once it is long);
//! - the **rungs**, each an array of unsorted buckets of one power-of-two width, the finer
//!   rungs covering one bucket of the coarser: a key falls into its bucket by a subtraction
//!   and a shift. A bucket is a list linked through the keys' slots (a 4-byte head; a push
//!   writes only the slot the last pop freed), or, on a rung whose buckets will be long or
//!   in a queue of more than [`LIST_SLOTS_MAX`] slots, a vector (a list through slots that
//!   do not stay in cache is a chain of cache misses);
//! - the **top**, an unsorted pile of the keys beyond every rung.
//!
//! When the front runs dry the deepest rung's next non-empty bucket becomes the front, or, if
//! it holds more than [`SPAWN_THRESHOLD`] keys over more than one instant, is spread over a
//! finer rung; when the rungs run dry the top is spread over a new one, sized to about
//! [`KEYS_PER_BUCKET`] keys a bucket. So a key is appended once to the top, moved once or
//! twice between rungs and ordered only in a front of a few keys: O(1) amortised a key,
//! against the binary heap's O(log n). A key earlier than every rung (an event at the
//! current instant, or before it through the public API) goes to the front, which orders
//! it with the others; no case is left to rebuild.

use super::front::Front;
use super::key::Key;

/// Keys a new rung aims at per bucket: few enough that a bucket sorts in the front at once,
/// enough that a rung is not spread again soon (the hold model's choice: `CHANGELOG.md`).
const KEYS_PER_BUCKET: usize = 4;
/// A bucket with more keys than this is spread over a finer rung instead of becoming the
/// front (unless its keys share one instant, or the ladder is [`MAX_RUNGS`] deep).
const SPAWN_THRESHOLD: usize = 32;
/// The deepest the ladder grows; a deeper bucket becomes the front whatever its size.
const MAX_RUNGS: usize = 8;
/// The most buckets one rung has, `2¹²` (of 8, 10, 12 and 14 bits, 10 and 12 were the
/// fastest at 10³–10⁶ pending): few enough that the buckets' heads stay in cache; a bucket
/// that collects more than [`SPAWN_THRESHOLD`] keys is spread over a finer rung.
const MAX_BUCKET_BITS: u32 = 12;
/// Beyond this many slots every rung's buckets are vectors: the links (24 bytes a slot) no
/// longer stay in cache, and a list's every key is a miss. In the hold model vectors ran
/// 5–32 % faster than lists at 10⁵–10⁶ pending, about even at 5·10⁴–7·10⁴, and 15 % slower
/// at 2·10⁴–3·10⁴.
const LIST_SLOTS_MAX: usize = 1 << 16;

/// No slot: the end of a bucket's list.
const NIL: u32 = u32::MAX;

/// A key's place in its bucket's list: the key, and the next slot of the same bucket. Indexed
/// by the key's slot, so a push writes the slot the last pop freed (in cache) and a bucket is
/// a 4-byte head, not an allocation of its own.
#[derive(Debug, Clone, Copy)]
struct Link {
    time: u64,
    rank_seq: u64,
    next: u32,
}

/// One rung: buckets `cur..nb` of width `2^shift` from `start` still hold keys.
#[derive(Debug, Default)]
struct Rung {
    start: u64,
    shift: u32,
    /// The last instant this rung covers (inclusive, so the whole `u64` range fits).
    last: u64,
    /// The first bucket not yet taken.
    cur: usize,
    /// Buckets in use; `heads` may hold more, empty, from an earlier use.
    nb: usize,
    /// Whether the buckets are vectors (`vecs`) rather than lists through the slots (`heads`).
    dense: bool,
    /// The first slot of each bucket's list, or [`NIL`].
    heads: Vec<u32>,
    /// Each bucket's keys, for a dense rung.
    vecs: Vec<Vec<Key>>,
}

impl Rung {
    /// The earliest instant a key of this rung can have: the start of bucket `cur`.
    #[inline]
    fn pending_start(&self) -> u64 {
        self.start + ((self.cur as u64) << self.shift)
    }

    #[inline]
    fn insert(&mut self, links: &mut [Link], key: Key) {
        let b = ((key.time - self.start) >> self.shift) as usize;
        if self.dense {
            return self.vecs[b].push(key);
        }
        links[key.slot as usize] = Link {
            time: key.time,
            rank_seq: key.rank_seq,
            next: self.heads[b],
        };
        self.heads[b] = key.slot;
    }

    /// Moves bucket `b`'s keys to the end of `out`, leaving it empty.
    fn take(&mut self, links: &[Link], b: usize, out: &mut Vec<Key>) {
        if self.dense {
            return out.append(&mut self.vecs[b]);
        }
        let mut slot = std::mem::replace(&mut self.heads[b], NIL);
        while slot != NIL {
            let link = links[slot as usize];
            out.push(Key {
                time: link.time,
                rank_seq: link.rank_seq,
                slot,
            });
            slot = link.next;
        }
    }

    /// Spreads `keys` (all within `[min, span_last]`) over this rung, sized to
    /// [`KEYS_PER_BUCKET`] keys a bucket, covering `min ..= span_last` and at most up to `cap`.
    fn spread(
        &mut self,
        links: &mut [Link],
        keys: &mut Vec<Key>,
        min: u64,
        span_last: u64,
        cap: u64,
    ) {
        let wanted = (keys.len() / KEYS_PER_BUCKET).max(2);
        let bucket_bits = (usize::BITS - (wanted - 1).leading_zeros()).min(MAX_BUCKET_BITS);
        let span = span_last - min;
        let shift = (u64::BITS - span.leading_zeros()).saturating_sub(bucket_bits);
        self.lay_out(min, shift, span, cap, keys.len(), links.len());
        for key in keys.drain(..) {
            self.insert(links, key);
        }
    }

    /// Buckets of width `2^shift` from `start`, enough to cover `start ..= start + span`
    /// (`shift` must make that at most `2^MAX_BUCKET_BITS` of them), and no further than `cap`,
    /// for `keys` keys of a queue of `slots` slots: as vectors where the buckets will be long
    /// or the slots are too many to stay in cache (walking a list through the slots is then a
    /// chain of cache misses), as lists otherwise (a push then writes only the slot it reuses
    /// and a 4-byte head).
    fn lay_out(&mut self, start: u64, shift: u32, span: u64, cap: u64, keys: usize, slots: usize) {
        self.shift = shift;
        self.start = start;
        self.nb = (span >> shift) as usize + 1;
        debug_assert!(self.nb <= 1 << MAX_BUCKET_BITS);
        let covered = u128::from(start) + ((self.nb as u128) << shift) - 1;
        self.last = covered.min(u128::from(cap)) as u64;
        self.cur = 0;
        self.dense = keys > SPAWN_THRESHOLD * self.nb || slots > LIST_SLOTS_MAX;
        if self.dense && self.vecs.len() < self.nb {
            self.vecs.resize_with(self.nb, Vec::new);
        }
        if !self.dense && self.heads.len() < self.nb {
            self.heads.resize(self.nb, NIL);
        }
    }

    /// Whether bucket `b` holds no key.
    #[inline]
    fn is_empty(&self, b: usize) -> bool {
        if self.dense {
            self.vecs[b].is_empty()
        } else {
            self.heads[b] == NIL
        }
    }

    /// The last instant bucket `b` covers.
    fn bucket_last(&self, b: usize) -> u64 {
        let end = u128::from(self.start) + (((b + 1) as u128) << self.shift) - 1;
        end.min(u128::from(self.last)) as u64
    }
}

/// The keys of an event queue, earliest first; see the module's documentation.
///
/// Every buffer keeps one role for the queue's life (rung `d` is always `rungs[d]`, a bucket
/// is never moved, keys are copied between tiers), so once a simulation has run, playing it
/// again allocates nothing.
#[derive(Debug, Default)]
pub(super) struct Ladder {
    front: Front,
    /// Coarsest first; each covers the bucket its parent took last. Only `rungs[..depth]`
    /// are in use: the rest are kept for their buckets' allocations.
    rungs: Vec<Rung>,
    depth: usize,
    top: Vec<Key>,
    /// Every key of the top is later than this; `None` while nothing was ever spread.
    top_after: Option<u64>,
    /// A bucket's keys on their way to the front or a finer rung.
    moving: Vec<Key>,
    /// Every key held by a rung, by its slot.
    links: Vec<Link>,
}

impl Ladder {
    /// Empties the ladder, keeping its allocations.
    pub(super) fn clear(&mut self) {
        self.front.clear();
        for rung in &mut self.rungs[..self.depth] {
            let (cur, nb) = (rung.cur, rung.nb);
            if rung.dense {
                rung.vecs[cur..nb].iter_mut().for_each(Vec::clear);
            } else {
                rung.heads[cur..nb].fill(NIL);
            }
        }
        self.depth = 0;
        self.top.clear();
        self.top_after = None;
    }

    /// Files `key` in the tier its time belongs to.
    #[inline]
    pub(super) fn push(&mut self, key: Key) {
        match self.top_after {
            Some(after) if key.time <= after => {}
            _ => return self.top.push(key),
        }
        for rung in &mut self.rungs[..self.depth] {
            if key.time >= rung.pending_start() {
                let slot = key.slot as usize;
                if slot >= self.links.len() {
                    let blank = Link {
                        time: 0,
                        rank_seq: 0,
                        next: NIL,
                    };
                    self.links.resize(slot + 1, blank);
                }
                return rung.insert(&mut self.links, key);
            }
        }
        self.front.insert(key);
    }

    /// The earliest key, left in place.
    #[inline]
    pub(super) fn first(&mut self) -> Option<Key> {
        loop {
            if let Some(key) = self.front.first() {
                return Some(key);
            }
            if !self.advance() {
                return None;
            }
        }
    }

    /// Removes the key [`Ladder::first`] returned.
    #[inline]
    pub(super) fn pop_first(&mut self) {
        self.front.pop_first();
    }

    /// Every key, in no particular order; the ladder is left empty.
    pub(super) fn drain(&mut self) -> Vec<Key> {
        let mut keys = self.front.drain();
        for rung in &mut self.rungs[..self.depth] {
            for b in rung.cur..rung.nb {
                rung.take(&self.links, b, &mut keys);
            }
        }
        keys.append(&mut self.top);
        self.clear();
        keys
    }

    /// Refills the empty front from the deepest rung or, with none left, from the top.
    /// Returns `false` if no key is left anywhere.
    ///
    /// Every rung in use has a bucket left (`cur < nb`), and rung `i` ends where rung
    /// `i − 1`'s untaken buckets begin (rung 0 at `top_after`), so a key's tier is the first
    /// rung whose untaken buckets start at or before it.
    fn advance(&mut self) -> bool {
        loop {
            if self.depth == 0 {
                return self.spread_top();
            }
            let rung = &mut self.rungs[self.depth - 1];
            while rung.cur < rung.nb && rung.is_empty(rung.cur) {
                rung.cur += 1;
            }
            if rung.cur == rung.nb {
                self.depth -= 1;
                continue;
            }
            let b = rung.cur;
            rung.cur += 1;
            let bucket_last = rung.bucket_last(b);
            let level = self.depth - 1;
            if rung.cur == rung.nb {
                // Spent: a finer rung for its last bucket takes its place.
                self.depth -= 1;
            }
            let Some(min) = self.take_bucket(level, b) else {
                return true;
            };
            if self.depth == self.rungs.len() {
                self.rungs.push(Rung::default());
            }
            let child = &mut self.rungs[self.depth];
            child.spread(
                &mut self.links,
                &mut self.moving,
                min,
                bucket_last,
                bucket_last,
            );
            self.depth += 1;
        }
    }

    /// Takes bucket `b` of rung `level` into the empty front, sorted, and returns `None`; or,
    /// if the bucket is to be spread over a finer rung, into `moving`, and returns its
    /// earliest time. A list bucket goes straight into the front (most are a few keys and
    /// stay there); a long vector bucket, known to be spread, goes to `moving` at once.
    fn take_bucket(&mut self, level: usize, b: usize) -> Option<u64> {
        let rung = &mut self.rungs[level];
        let can_spread = self.depth < MAX_RUNGS;
        if !(rung.dense && rung.vecs[b].len() > SPAWN_THRESHOLD) {
            let front = &mut self.front.sorted;
            rung.take(&self.links, b, front);
            let (min, max) = bounds(front);
            if front.len() <= SPAWN_THRESHOLD || min == max || !can_spread {
                self.front.sort();
                return None;
            }
            self.moving.extend_from_slice(front);
            front.clear();
            return Some(min);
        }
        rung.take(&self.links, b, &mut self.moving);
        let (min, max) = bounds(&self.moving);
        if min == max || !can_spread {
            self.front.fill(&mut self.moving);
            return None;
        }
        Some(min)
    }

    /// Spreads the top over a new coarsest rung (or, if it is small or one instant, makes it
    /// the front). Returns `false` if the top is empty.
    fn spread_top(&mut self) -> bool {
        if self.top.is_empty() {
            return false;
        }
        let (min, max) = bounds(&self.top);
        self.top_after = Some(max);
        if self.top.len() <= SPAWN_THRESHOLD || min == max {
            self.front.fill(&mut self.top);
            return true;
        }
        if self.rungs.is_empty() {
            self.rungs.push(Rung::default());
        }
        let rung = &mut self.rungs[0];
        // Fine enough for the density at the front, coarse enough to cover the whole top.
        let span = max - min;
        let covering = (u64::BITS - span.leading_zeros()).saturating_sub(MAX_BUCKET_BITS);
        let shift = top_shift(&mut self.top, min).max(covering);
        rung.lay_out(min, shift, span, u64::MAX, self.top.len(), self.links.len());
        self.top_after = Some(rung.last);
        if let Some(most) = self.top.iter().map(|k| k.slot as usize + 1).max()
            && most > self.links.len()
        {
            self.links.resize(
                most,
                Link {
                    time: 0,
                    rank_seq: 0,
                    next: NIL,
                },
            );
        }
        for key in self.top.drain(..) {
            rung.insert(&mut self.links, key);
        }
        self.depth = 1;
        true
    }
}

/// The bucket width (as a power of two) for rung 0 over `top`, whose earliest time is `min`:
/// [`KEYS_PER_BUCKET`] times the spacing of the earliest quarter of its keys. Not the spacing
/// over the whole span: the keys a simulation adds while the rung is taken land near the
/// front, where the pending events are densest (in the hold model, as dense as the first
/// quarter), and a bucket sized for the mean spacing collects several times as many.
fn top_shift(top: &mut [Key], min: u64) -> u32 {
    let quarter = top.len() / 4;
    let (_, &mut Key { time, .. }, _) = top.select_nth_unstable_by_key(quarter, |k| k.time);
    let spacing = (time - min) / quarter.max(1) as u64;
    let width = spacing.saturating_mul(KEYS_PER_BUCKET as u64).max(1);
    u64::BITS - 1 - width.leading_zeros()
}

/// The earliest and latest time of a non-empty set of keys.
fn bounds(keys: &[Key]) -> (u64, u64) {
    keys.iter().fold((u64::MAX, 0), |(lo, hi), k| {
        (lo.min(k.time), hi.max(k.time))
    })
}
