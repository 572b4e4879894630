//! The event queue at the edges of its ladder: bursts at one instant, the ends of the time
//! range, keys before the front, a heavy-tailed workload and one past the slots that lists
//! serve, each against a sorted set.

use std::collections::BTreeSet;

use ntnsim_engine::{EventHandle, EventQueue, Rank, SimTime};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

type Reference = BTreeSet<(u64, u16, u64)>;

/// Pushes an event (its payload its `seq`) and its key into the reference; returns both.
fn push(
    q: &mut EventQueue<u64>,
    reference: &mut Reference,
    time: u64,
    rank: u16,
) -> (EventHandle, (u64, u16, u64)) {
    let seq = q.inserted();
    let handle = q.push(SimTime::from_nanos(time), Rank(rank), seq).unwrap();
    reference.insert((time, rank, seq));
    (handle, (time, rank, seq))
}

fn pop_matches(q: &mut EventQueue<u64>, reference: &mut Reference) -> Option<u64> {
    let expected = reference.pop_first();
    let got = q.pop().map(|p| (p.time.as_nanos(), p.rank.0, p.event));
    assert_eq!(got, expected);
    got.map(|g| g.0)
}

fn drain_matches(q: &mut EventQueue<u64>, reference: &mut Reference) {
    while pop_matches(q, reference).is_some() {}
    assert!(q.is_empty());
}

/// 10 000 events at one instant, half pushed while earlier ones of that instant are already
/// at the front (past the sorted run's 64 insertions, into its heap), in three ranks: they
/// come out by rank, then in insertion order.
#[test]
fn a_burst_at_one_instant_comes_out_by_rank_then_insertion() {
    let mut q = EventQueue::new();
    let mut reference = Reference::new();
    for i in 0..5_000u64 {
        push(&mut q, &mut reference, 1_000, (i % 3) as u16);
        push(&mut q, &mut reference, 2_000 + i, 0);
    }
    assert_eq!(pop_matches(&mut q, &mut reference), Some(1_000));
    for i in 0..5_000u64 {
        push(&mut q, &mut reference, 1_000, (i % 3) as u16);
    }
    drain_matches(&mut q, &mut reference);
}

/// Times at the ends of the range: 0 and `u64::MAX` ns in one rung, and an event at
/// `u64::MAX` with a lower rank pushed after others of that instant reached the front.
#[test]
fn the_ends_of_the_time_range_keep_their_order() {
    let mut q = EventQueue::new();
    let mut reference = Reference::new();
    for i in 0..100u64 {
        push(&mut q, &mut reference, u64::MAX - i % 4, 1);
        push(&mut q, &mut reference, i, 1);
    }
    for _ in 0..150 {
        pop_matches(&mut q, &mut reference);
    }
    push(&mut q, &mut reference, u64::MAX, 0);
    push(&mut q, &mut reference, u64::MAX - 2, 0);
    drain_matches(&mut q, &mut reference);
}

/// Keys earlier than the last one taken out (the public API allows it; a simulation never
/// asks): they go to the front and come out first, in order.
#[test]
fn keys_before_the_front_come_out_first() {
    let mut q = EventQueue::new();
    let mut reference = Reference::new();
    for i in 0..1_000u64 {
        push(&mut q, &mut reference, 1_000_000 + i * 997 % 10_000, 0);
    }
    for _ in 0..10 {
        pop_matches(&mut q, &mut reference);
    }
    for i in 0..200u64 {
        push(&mut q, &mut reference, i * 31 % 1_000, (i % 2) as u16);
    }
    drain_matches(&mut q, &mut reference);
}

type Handles = Vec<(EventHandle, (u64, u16, u64))>;

/// Pushes like [`push`], keeping the handle and key for a later cancellation.
fn push_held(
    q: &mut EventQueue<u64>,
    reference: &mut Reference,
    handles: &mut Handles,
    time: u64,
    rank: u16,
) {
    handles.push(push(q, reference, time, rank));
}

/// A hold workload against the sorted set: `pending` events (ranks cycling 0, 1, 2 when
/// `ranked`, else 0), then `steps` steps of a pop and a push `delay` later, and every
/// `cancel_every`-th step a random earlier event cancelled and a live replacement (rank 2, or
/// 1 unranked) pushed, so that the set keeps its size; finally drained.
fn hold_matches(
    rng: &mut ChaCha8Rng,
    delay: impl Fn(&mut ChaCha8Rng) -> u64,
    (pending, steps, cancel_every): (u64, u64, u64),
    ranked: bool,
) {
    let mut q = EventQueue::new();
    let mut reference = Reference::new();
    let mut handles = Handles::new();
    let rank = |i: u64| if ranked { (i % 3) as u16 } else { 0 };
    for i in 0..pending {
        let t = delay(rng);
        push_held(&mut q, &mut reference, &mut handles, t, rank(i));
    }
    for step in 0..steps {
        let now = pop_matches(&mut q, &mut reference).expect("the set never empties");
        let t = now + delay(rng);
        push_held(&mut q, &mut reference, &mut handles, t, rank(step));
        if step % cancel_every == 0 {
            let (h, key) = handles[rng.random_range(0..handles.len())];
            assert_eq!(q.cancel(h), reference.remove(&key));
            let t = now + delay(rng);
            push_held(
                &mut q,
                &mut reference,
                &mut handles,
                t,
                1 + u16::from(ranked),
            );
        }
        assert_eq!(q.len(), reference.len());
    }
    drain_matches(&mut q, &mut reference);
}

/// A hold workload with Pareto delays (tail index 1.1: a few events are scheduled ~10⁶ times
/// further out than the median), 5000 pending, 200 000 steps, with a cancellation every 7th:
/// buckets of every size, rungs spawned and retired, the top re-spread many times.
#[test]
fn a_heavy_tailed_hold_workload_matches_the_sorted_set() {
    let delay = |rng: &mut ChaCha8Rng| {
        let u: f64 = rng.random::<f64>().max(1e-12);
        (1e3 * u.powf(-1.0 / 1.1)) as u64
    };
    hold_matches(
        &mut ChaCha8Rng::seed_from_u64(7),
        delay,
        (5_000, 200_000, 7),
        false,
    );
}

/// A hold workload past 2¹⁶ slots, where every rung's buckets are vectors (the links no
/// longer stay in cache): 80 000 pending, exponential delays rounded to 64 ns so that keys
/// tie in time and are ordered by rank and insertion, 300 000 steps, a cancellation every
/// 5th. Coarse rungs, vector buckets spread over finer vector rungs, and the front in turn.
#[test]
fn a_queue_past_the_list_limit_matches_the_sorted_set() {
    let delay = |rng: &mut ChaCha8Rng| {
        let u: f64 = rng.random::<f64>().max(1e-12);
        ((-u.ln() * 1e6) as u64) & !63
    };
    hold_matches(
        &mut ChaCha8Rng::seed_from_u64(11),
        delay,
        (80_000, 300_000, 5),
        true,
    );
}
