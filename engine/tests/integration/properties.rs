//! Property tests of the kernel's contract: order, ties, cancellation, determinism, streams.

#[path = "../../examples/mm1/model.rs"]
mod mm1;

use std::collections::{BTreeMap, BTreeSet};

use mm1::Mm1;
use ntnsim_engine::{
    Event, EventHandle, EventQueue, FieldValue, FieldVisitor, Fingerprint, Model, RandomStreams,
    Rank, Recorder, ScheduleError, Scheduler, SimDuration, SimTime, Simulation,
};
use proptest::prelude::*;
use rand::Rng;

#[derive(Debug, Clone)]
enum Op {
    Push { time: u64, rank: u16 },
    Cancel { which: usize },
    Pop,
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        // Few distinct times and ranks, so that ties are frequent.
        4 => (0u64..20, 0u16..3).prop_map(|(time, rank)| Op::Push { time, rank }),
        2 => any::<usize>().prop_map(|which| Op::Cancel { which }),
        3 => Just(Op::Pop),
    ]
}

/// Plays `ops` on `q`; what each op returned, in order (pops' events, cancels' outcomes).
fn play(q: &mut EventQueue<u64>, ops: &[Op]) -> Vec<(u64, u64, bool)> {
    let mut handles = Vec::new();
    let mut out = Vec::new();
    for op in ops {
        match *op {
            Op::Push { time, rank } => {
                let seq = q.inserted();
                handles.push(q.push(SimTime::from_nanos(time), Rank(rank), seq).unwrap());
            }
            Op::Cancel { which } if !handles.is_empty() => {
                out.push((0, 0, q.cancel(handles[which % handles.len()])));
            }
            Op::Cancel { .. } => {}
            Op::Pop => {
                if let Some(p) = q.pop() {
                    out.push((p.time.as_nanos(), p.event, true));
                }
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The queue behaves exactly like a sorted set of `(time, rank, seq)`: every pop is the
    /// set's minimum, a cancelled event never comes out, every other one comes out once.
    /// A cleared queue is a new one: after any history, [`EventQueue::clear`] leaves a queue
    /// that answers every sequence of operations as a new queue does (the same pops, the
    /// same handles' fates), only with its buffers already made.
    #[test]
    fn a_cleared_queue_behaves_as_a_new_one(
        before in prop::collection::vec(op(), 0..300),
        after in prop::collection::vec(op(), 1..300),
    ) {
        let mut used = EventQueue::new();
        play(&mut used, &before);
        used.clear();
        prop_assert_eq!(used.len(), 0);
        prop_assert_eq!(used.inserted(), 0);
        let mut fresh = EventQueue::new();
        prop_assert_eq!(play(&mut used, &after), play(&mut fresh, &after));
    }

    #[test]
    fn queue_matches_a_sorted_reference(ops in prop::collection::vec(op(), 1..400)) {
        let mut q = EventQueue::new();
        let mut reference: BTreeSet<(u64, u16, u64)> = BTreeSet::new();
        let mut handles: Vec<(EventHandle, (u64, u16, u64))> = Vec::new();
        let mut delivered = BTreeSet::new();
        for op in ops {
            match op {
                Op::Push { time, rank } => {
                    let seq = q.inserted();
                    let h = q.push(SimTime::from_nanos(time), Rank(rank), seq).unwrap();
                    prop_assert_eq!(h.seq(), seq);
                    reference.insert((time, rank, seq));
                    handles.push((h, (time, rank, seq)));
                }
                Op::Cancel { which } => {
                    if handles.is_empty() { continue; }
                    let (h, key) = handles[which % handles.len()];
                    let was_pending = reference.remove(&key);
                    prop_assert_eq!(q.cancel(h), was_pending);
                    prop_assert!(!q.is_pending(h));
                }
                Op::Pop => {
                    let expected = reference.pop_first();
                    let got = q.pop().map(|p| (p.time.as_nanos(), p.rank.0, p.event));
                    prop_assert_eq!(got.map(|g| (g.0, g.1, g.2)), expected);
                    if let Some(g) = got {
                        prop_assert!(delivered.insert(g.2), "event {} delivered twice", g.2);
                    }
                }
            }
            prop_assert_eq!(q.len(), reference.len());
        }
        // Drain: what is left comes out in order, and nothing else.
        while let Some(expected) = reference.pop_first() {
            let p = q.pop().unwrap();
            prop_assert_eq!((p.time.as_nanos(), p.rank.0, p.event), expected);
        }
        prop_assert!(q.pop().is_none());
    }
}

/// A step of a long workload: schedule after the last delivered time (as a simulation does,
/// with delays over many magnitudes, so buckets grow past `FRONT_TAKE` and are redistributed),
/// cancel, or deliver.
#[derive(Debug, Clone)]
enum FarOp {
    PushAfter {
        delay_bits: u32,
        delay: u64,
        rank: u16,
    },
    Cancel {
        which: usize,
    },
    Pop,
}

fn far_op() -> impl Strategy<Value = FarOp> {
    prop_oneof![
        5 => (0u32..48, any::<u64>(), 0u16..2).prop_map(|(delay_bits, delay, rank)| {
            FarOp::PushAfter { delay_bits, delay, rank }
        }),
        1 => any::<usize>().prop_map(|which| FarOp::Cancel { which }),
        3 => Just(FarOp::Pop),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Thousands of pending keys spread over 48 bits of time: the front is refilled both by
    /// taking a bucket whole and by redistributing one, and the order is still the sorted set's.
    #[test]
    fn queue_matches_a_sorted_reference_over_wide_times(
        fill in prop::collection::vec((0u64..1 << 40, 0u16..2), 0..3000),
        ops in prop::collection::vec(far_op(), 1..3000),
    ) {
        let mut q = EventQueue::new();
        let mut reference: BTreeSet<(u64, u16, u64)> = BTreeSet::new();
        let mut handles: Vec<(EventHandle, (u64, u16, u64))> = Vec::new();
        let mut now = 0u64;
        let push = |q: &mut EventQueue<u64>, reference: &mut BTreeSet<_>, handles: &mut Vec<_>, time: u64, rank: u16| {
            let seq = q.inserted();
            let h = q.push(SimTime::from_nanos(time), Rank(rank), seq).unwrap();
            reference.insert((time, rank, seq));
            handles.push((h, (time, rank, seq)));
        };
        for (time, rank) in fill {
            push(&mut q, &mut reference, &mut handles, time, rank);
        }
        for op in ops {
            match op {
                FarOp::PushAfter { delay_bits, delay, rank } => {
                    let time = now + (delay & ((1u64 << delay_bits) - 1));
                    push(&mut q, &mut reference, &mut handles, time, rank);
                }
                FarOp::Cancel { which } => {
                    if let Some(&(h, key)) = handles.get(which % handles.len().max(1)) {
                        prop_assert_eq!(q.cancel(h), reference.remove(&key));
                    }
                }
                FarOp::Pop => {
                    let expected = reference.pop_first();
                    let got = q.pop().map(|p| (p.time.as_nanos(), p.rank.0, p.event));
                    prop_assert_eq!(got, expected);
                    if let Some((time, _, _)) = got {
                        now = time;
                    }
                }
            }
            prop_assert_eq!(q.len(), reference.len());
        }
        while let Some(expected) = reference.pop_first() {
            let p = q.pop().unwrap();
            prop_assert_eq!((p.time.as_nanos(), p.rank.0, p.event), expected);
        }
        prop_assert!(q.pop().is_none());
    }
}

/// A model that, for each delivered event, schedules the children its script names and
/// cancels events it scheduled earlier; it logs what it is delivered.
#[derive(Debug, Clone, Copy)]
struct Node {
    id: u64,
    rank: u16,
}

impl Event for Node {
    fn rank(&self) -> Rank {
        Rank(self.rank)
    }
    fn kind(&self) -> &'static str {
        "node"
    }
    fn visit_fields(&self, v: &mut dyn FieldVisitor) {
        v.field("id", FieldValue::U64(self.id));
    }
}

/// What the model does on its n-th delivery: children as (delay, rank), and maybe a cancel.
type ScriptStep = (Vec<(u64, u16)>, Option<usize>);

struct Script {
    steps: Vec<ScriptStep>,
    next_id: u64,
    handles: Vec<(u64, EventHandle)>,
    cancelled: BTreeSet<u64>,
    /// (time, rank, id, events scheduled before this delivery).
    log: Vec<(SimTime, u16, u64, u64)>,
}

impl Model for Script {
    type Event = Node;
    type Error = ScheduleError;
    fn handle(&mut self, ev: Node, s: &mut Scheduler<'_, Node>) -> Result<(), ScheduleError> {
        self.log.push((s.now(), ev.rank, ev.id, self.next_id));
        let step = self.log.len() - 1;
        if let Some((children, cancel)) = self.steps.get(step).cloned() {
            for (delay, rank) in children {
                let id = self.next_id;
                self.next_id += 1;
                let h = s.after(SimDuration::from_nanos(delay), Node { id, rank })?;
                self.handles.push((id, h));
            }
            if let Some(c) = cancel
                && !self.handles.is_empty()
            {
                let (id, h) = self.handles[c % self.handles.len()];
                if s.cancel(h) {
                    self.cancelled.insert(id);
                }
            }
        }
        // Scheduling into the past is refused, and the refusal changes nothing.
        if s.now() > SimTime::ZERO {
            let before = s.pending();
            let past = SimTime::from_nanos(s.now().as_nanos() - 1);
            assert!(matches!(
                s.at(
                    past,
                    Node {
                        id: u64::MAX,
                        rank: 0
                    }
                ),
                Err(ScheduleError::InThePast { .. })
            ));
            assert_eq!(s.pending(), before);
        }
        Ok(())
    }
}

fn script() -> impl Strategy<Value = Vec<ScriptStep>> {
    prop::collection::vec(
        (
            prop::collection::vec((0u64..5, 0u16..3), 0..4),
            prop::option::of(any::<usize>()),
        ),
        1..120,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Through the simulation loop: delivered times never decrease, events of one instant come
    /// out in `(rank, seq)` order, and every event is delivered exactly once unless cancelled.
    #[test]
    fn simulation_delivers_in_order_exactly_once(steps in script(), roots in 1usize..4) {
        let mut model = Script { steps, next_id: 0, handles: vec![], cancelled: BTreeSet::new(), log: vec![] };
        let mut initial = Vec::new();
        for _ in 0..roots {
            initial.push(Node { id: model.next_id, rank: 1 });
            model.next_id += 1;
        }
        let mut sim = Simulation::new(model);
        let mut seq_of: BTreeMap<u64, u64> = BTreeMap::new();
        for n in initial {
            let h = sim.schedule(SimTime::ZERO, n).unwrap();
            seq_of.insert(n.id, h.seq());
        }
        sim.run_for(10_000).unwrap();
        let stats = sim.stats();
        let (model, ()) = sim.into_parts();
        for (id, h) in &model.handles {
            seq_of.insert(*id, h.seq());
        }
        let log = &model.log;
        for w in log.windows(2) {
            let (t0, r0, id0, scheduled_before0) = w[0];
            let (t1, r1, id1, _) = w[1];
            prop_assert!(t1 >= t0, "time went back");
            // Ids are handed out in scheduling order, so an id below the count scheduled
            // before the first delivery means both events were pending together: then the
            // earlier delivery must be the smaller (rank, seq). (An event scheduled at the
            // current instant with a low rank after a higher rank was delivered comes next.)
            if t1 == t0 && id1 < scheduled_before0 {
                prop_assert!((r0, seq_of[&id0]) < (r1, seq_of[&id1]), "tie out of (rank, seq) order");
            }
        }
        for (id, seq) in &seq_of {
            prop_assert_eq!(id, seq, "ids are given in scheduling order");
        }
        let delivered: Vec<u64> = log.iter().map(|e| e.2).collect();
        let unique: BTreeSet<u64> = delivered.iter().copied().collect();
        prop_assert_eq!(unique.len(), delivered.len(), "an event was delivered twice");
        prop_assert!(model.cancelled.is_disjoint(&unique), "a cancelled event was delivered");
        // The run was not cut short, so every event scheduled and not cancelled was delivered.
        prop_assert_eq!(unique.len() + model.cancelled.len(), model.next_id as usize);
        prop_assert_eq!(stats.delivered as usize, unique.len());
        prop_assert_eq!(stats.cancelled as usize, model.cancelled.len());
        prop_assert_eq!(stats.scheduled, model.next_id);
    }
}

fn mm1_run(seed: u64, horizon_s: u64) -> (Fingerprint, Recorder) {
    let mut q = Mm1::new(0.8, 1.0, seed);
    let first = q.first_arrival();
    let mut sim = Simulation::with_observer(q, (Fingerprint::new(), Recorder::with_limit(50)));
    sim.schedule(SimTime::ZERO, first).unwrap();
    sim.run_until(SimTime::from_nanos(horizon_s * 1_000_000_000))
        .unwrap();
    let (_, obs) = sim.into_parts();
    obs
}

#[test]
fn same_seed_same_trace_other_seed_other_trace() {
    let (fa, ra) = mm1_run(11, 2_000);
    let (fb, rb) = mm1_run(11, 2_000);
    let (fc, rc) = mm1_run(12, 2_000);
    assert!(
        fa.events() > 2_000,
        "the run delivered {} events",
        fa.events()
    );
    assert_eq!(fa, fb);
    assert_eq!(ra, rb);
    assert_ne!(fa.value(), fc.value());
    assert_ne!(ra, rc);
}

#[test]
fn scheduling_into_the_past_is_an_error() {
    let mut q = Mm1::new(0.8, 1.0, 1);
    let first = q.first_arrival();
    let mut sim = Simulation::new(q);
    sim.schedule(SimTime::from_nanos(10), first).unwrap();
    sim.run_until(SimTime::from_nanos(100)).unwrap();
    assert_eq!(sim.now(), SimTime::from_nanos(100));
    let err = sim.schedule(SimTime::from_nanos(99), first).unwrap_err();
    assert_eq!(
        err,
        ScheduleError::InThePast {
            at: SimTime::from_nanos(99),
            now: SimTime::from_nanos(100)
        }
    );
    assert!(
        err.to_string().contains("cannot schedule at 99 ns"),
        "{err}"
    );
}

proptest! {
    /// Drawing from one stream, however much, never changes another stream's numbers.
    #[test]
    fn streams_are_independent(seed in any::<u64>(), burn in 0usize..500) {
        let streams = RandomStreams::new(seed);
        let reference: Vec<u64> = {
            let mut tasks = streams.stream("tasks");
            (0..8).map(|_| tasks.next_u64()).collect()
        };
        let mut fading = streams.stream("fading");
        for _ in 0..burn { fading.next_u64(); }
        let mut tasks = streams.stream("tasks");
        let again: Vec<u64> = (0..8).map(|_| tasks.next_u64()).collect();
        prop_assert_eq!(reference, again);
        let mut other = streams.substream("tasks", 0);
        prop_assert_ne!(other.next_u64(), streams.stream("tasks").next_u64());
    }
}

/// Pins the first outputs for a literal seed and name: a dependency upgrade or a change of the
/// derivation (MODEL.md results depend on it) fails here loudly.
#[test]
fn stream_outputs_are_pinned() {
    let streams = RandomStreams::new(20_261_212);
    let mut fading = streams.stream("fading");
    let fading: Vec<u64> = (0..3).map(|_| fading.next_u64()).collect();
    let mut user7 = streams.substream("mobility", 7);
    let user7: Vec<u64> = (0..2).map(|_| user7.next_u64()).collect();
    insta::with_settings!({prepend_module_to_snapshot => false, snapshot_path => "../../../snapshots/engine"}, {
        insta::assert_debug_snapshot!("stream_outputs", (fading, user7));
    });
}

#[test]
fn mm1_first_50_events_snapshot() {
    let (fingerprint, recorder) = mm1_run(1, 60);
    insta::with_settings!({prepend_module_to_snapshot => false, snapshot_path => "../../../snapshots/engine"}, {
        insta::assert_ron_snapshot!("mm1_first_50_events", recorder.records());
        insta::assert_snapshot!("mm1_fingerprint_60s", fingerprint.hex());
    });
}
