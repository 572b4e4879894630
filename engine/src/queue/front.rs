//! The front of the ladder queue: the few keys about to come out, kept sorted, latest first.

use std::collections::BinaryHeap;

use super::key::{Key, order_of};

/// The keys about to come out: a sorted run, latest first, and a heap for the keys added to
/// it once it is long (so that many events at one instant cost O(log n) each, not a shift of
/// the run).
#[derive(Debug, Default)]
pub(super) struct Front {
    /// The sorted run; the ladder fills it directly from a bucket, then calls
    /// [`Front::sort`].
    pub(super) sorted: Vec<Key>,
    extra: BinaryHeap<Key>,
}

/// Keys the sorted run takes by insertion; later ones go to the heap.
const FRONT_INSERTS: usize = 64;

impl Front {
    pub(super) fn clear(&mut self) {
        self.sorted.clear();
        self.extra.clear();
    }

    /// Makes the (empty) front hold `keys`, leaving `keys` empty. The keys are copied, not
    /// the vectors swapped: each buffer keeps the capacity its own use needs, so a warm
    /// simulation allocates nothing.
    pub(super) fn fill(&mut self, keys: &mut Vec<Key>) {
        debug_assert!(self.sorted.is_empty() && self.extra.is_empty());
        self.sorted.extend_from_slice(keys);
        keys.clear();
        self.sort();
    }

    /// Sorts the run, latest first: a bucket's few keys by [`rank_sort`], longer runs (a
    /// bucket of one instant, or one past the deepest rung) by the general sort.
    #[inline]
    pub(super) fn sort(&mut self) {
        if self.sorted.len() <= RANK_SORT_MAX {
            rank_sort(&mut self.sorted);
        } else {
            self.sorted.sort_unstable();
        }
    }

    #[inline]
    pub(super) fn insert(&mut self, key: Key) {
        if self.sorted.len() < FRONT_INSERTS {
            let at = self.sorted.partition_point(|k| *k < key);
            self.sorted.insert(at, key);
        } else {
            self.extra.push(key);
        }
    }

    /// Whether the earliest key is the sorted run's (else the heap's); `None` if empty.
    #[inline]
    fn earliest_in_sorted(&self) -> Option<bool> {
        // The heap is almost always empty; testing that first, apart from the match below,
        // ran the hold model about 4 % faster than one `let … else` over the heap's peek.
        if self.extra.is_empty() {
            return (!self.sorted.is_empty()).then_some(true);
        }
        match (self.sorted.last(), self.extra.peek()) {
            (Some(_), None) => Some(true),
            (None, Some(_)) => Some(false),
            (Some(a), Some(b)) => Some(a > b),
            (None, None) => None,
        }
    }

    #[inline]
    pub(super) fn first(&self) -> Option<Key> {
        match self.earliest_in_sorted()? {
            true => self.sorted.last().copied(),
            false => self.extra.peek().copied(),
        }
    }

    #[inline]
    pub(super) fn pop_first(&mut self) {
        match self.earliest_in_sorted() {
            Some(true) => drop(self.sorted.pop()),
            Some(false) => drop(self.extra.pop()),
            None => {}
        }
    }

    pub(super) fn drain(&mut self) -> Vec<Key> {
        let mut keys: Vec<Key> = self.sorted.drain(..).collect();
        keys.extend(self.extra.drain());
        keys
    }
}

/// Runs up to this long are sorted by [`rank_sort`]; a bucket holds about four keys.
const RANK_SORT_MAX: usize = 8;

/// Sorts a run of at most [`RANK_SORT_MAX`] keys, latest first: each key's place is the
/// number of keys later than it (keys are distinct: their `seq` is), so the `n²` comparisons
/// are added up, not branched on. On a bucket's few keys, in random order, the whole hold
/// model ran about 3 % faster with it than with an insertion sort, whose branches are
/// mispredicted.
#[inline]
fn rank_sort(keys: &mut [Key]) {
    let n = keys.len();
    let blank = Key {
        time: 0,
        rank_seq: 0,
        slot: 0,
    };
    let mut copy = [blank; RANK_SORT_MAX];
    let mut order = [0u128; RANK_SORT_MAX];
    copy[..n].copy_from_slice(keys);
    for (o, k) in order.iter_mut().zip(&copy[..n]) {
        *o = order_of(k);
    }
    for i in 0..n {
        let mine = order[i];
        let place = order[..n].iter().filter(|&&o| o > mine).count();
        keys[place] = copy[i];
    }
}
