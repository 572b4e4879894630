//! `ntnsim bench hold`: the hold model (Jones 1986), the classic benchmark of pending-event
//! sets, on the kernel's event set and, in the same runs, on `std`'s binary heap.
//!
//! `n` events are pending; delivering one schedules its replacement `Exp(1)` seconds later,
//! so the set keeps its size and every step is one pop and one push.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use ntnsim_engine::{
    Event, FieldValue, FieldVisitor, Model, RandomStreams, Rank, ScheduleError, Scheduler,
    SeedPlan, SimDuration, SimTime, Simulation, StreamRng,
};
use rand_distr::{Distribution, Exp1};
use serde::{Deserialize, Serialize};

use super::{MachineInfo, median};

/// What one `bench hold` invocation measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HoldReport {
    /// Events pending throughout.
    pub pending: u32,
    /// Events delivered in each timed run.
    pub events: u64,
    /// Timed runs.
    pub runs: usize,
    /// Median seconds of one run.
    pub seconds: f64,
    /// `events / seconds` of the median run.
    pub events_per_sec: f64,
    /// Every run's seconds, in order.
    pub run_seconds: Vec<f64>,
    /// The reference measured in the same invocation, each of its runs right after the
    /// kernel's: the same hold model on `std::collections::BinaryHeap` (the textbook binary
    /// heap, what `heapq` is in Python), median events/s.
    pub binary_heap_events_per_sec: f64,
    /// The kernel's speed over the reference's (median of the per-run ratios).
    pub speedup_over_binary_heap: f64,
    /// The machine.
    pub machine: MachineInfo,
}

/// Errors of the hold benchmark.
#[derive(Debug, thiserror::Error)]
pub enum HoldError {
    /// The arguments are out of range.
    #[error("{0}")]
    Argument(String),
    /// The kernel refused an event (cannot happen below 2^48 events).
    #[error(transparent)]
    Schedule(#[from] ScheduleError),
}

/// Runs the hold model `runs` times with `pending` events and `events` deliveries each.
/// Filling the set is not timed; one untimed warm-up run of `min(events, 10⁶)` precedes.
pub fn run(pending: u32, events: u64, runs: usize, seed: u64) -> Result<HoldReport, HoldError> {
    if pending == 0 {
        return Err(HoldError::Argument(
            "--pending must be at least 1, got 0".into(),
        ));
    }
    if events == 0 || runs == 0 {
        return Err(HoldError::Argument(
            "--events and --runs must be at least 1".into(),
        ));
    }
    let plan = SeedPlan::new(seed);
    let mut warm = hold_simulation(pending, plan.benchmark(0, 0))?;
    warm.run_for(events.min(1_000_000))?;
    let mut run_seconds = Vec::with_capacity(runs);
    let mut reference_seconds = Vec::with_capacity(runs);
    for run in 0..runs {
        let run_seed = plan.benchmark(run as u64, 0);
        let mut sim = hold_simulation(pending, run_seed)?;
        let start = Instant::now();
        sim.run_for(events)?;
        run_seconds.push(start.elapsed().as_secs_f64());
        debug_assert_eq!(sim.pending(), pending as usize);
        drop(sim);
        reference_seconds.push(binary_heap_hold(pending, events, run_seed));
    }
    let seconds = median(&run_seconds).unwrap_or(f64::NAN);
    let ratios: Vec<f64> = run_seconds
        .iter()
        .zip(&reference_seconds)
        .map(|(k, r)| r / k)
        .collect();
    Ok(HoldReport {
        pending,
        events,
        runs,
        seconds,
        events_per_sec: events as f64 / seconds,
        run_seconds,
        binary_heap_events_per_sec: events as f64 / median(&reference_seconds).unwrap_or(f64::NAN),
        speedup_over_binary_heap: median(&ratios).unwrap_or(f64::NAN),
        machine: MachineInfo::current(),
    })
}

/// Seconds of `events` hold steps with `pending` events on a `BinaryHeap` of `(time, seq)`,
/// with the kernel's delays (`Exp(1)` s in whole nanoseconds, from the same stream); filling
/// it is not timed.
fn binary_heap_hold(pending: u32, events: u64, seed: u64) -> f64 {
    let mut rng = RandomStreams::new(seed).stream("hold");
    let mut delay = move || {
        let secs: f64 = Exp1.sample(&mut rng);
        (secs * 1e9) as u64
    };
    let mut heap: BinaryHeap<Reverse<(u64, u64)>> = (0..u64::from(pending))
        .map(|seq| Reverse((delay(), seq)))
        .collect();
    let start = Instant::now();
    for seq in u64::from(pending)..u64::from(pending) + events {
        let Some(Reverse((now, _))) = heap.pop() else {
            break;
        };
        heap.push(Reverse((now.saturating_add(delay()), seq)));
    }
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(heap.len());
    seconds
}

/// The one event of the hold model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hold {
    /// Which of the `n` perpetual events this is.
    pub id: u32,
}

impl Event for Hold {
    fn rank(&self) -> Rank {
        Rank(0)
    }

    fn kind(&self) -> &'static str {
        "hold"
    }

    fn visit_fields(&self, v: &mut dyn FieldVisitor) {
        v.field("id", FieldValue::U64(u64::from(self.id)));
    }
}

/// Reschedules every delivered event `Exp(1)` seconds later.
#[derive(Debug, Clone)]
pub struct HoldModel {
    rng: StreamRng,
}

impl HoldModel {
    fn delay(&mut self) -> SimDuration {
        let secs: f64 = Exp1.sample(&mut self.rng);
        // Exp(1) is finite and non-negative; truncation to whole nanoseconds is the model.
        SimDuration::from_nanos((secs * 1e9) as u64)
    }
}

impl Model for HoldModel {
    type Event = Hold;
    type Error = ScheduleError;

    #[inline]
    fn handle(
        &mut self,
        event: Hold,
        sched: &mut Scheduler<'_, Hold>,
    ) -> Result<(), ScheduleError> {
        let delay = self.delay();
        sched.after(delay, event)?;
        Ok(())
    }
}

/// A hold simulation with `pending` events already scheduled, drawn from stream `"hold"`.
pub fn hold_simulation(pending: u32, seed: u64) -> Result<Simulation<HoldModel>, ScheduleError> {
    let mut model = HoldModel {
        rng: RandomStreams::new(seed).stream("hold"),
    };
    let initial: Vec<SimDuration> = (0..pending).map(|_| model.delay()).collect();
    let mut sim = Simulation::new(model).with_capacity(pending as usize);
    for (id, delay) in (0..pending).zip(initial) {
        sim.schedule(
            SimTime::ZERO
                .checked_add(delay)
                .map_err(|_| ScheduleError::Overflow {
                    now: SimTime::ZERO,
                    delay,
                })?,
            Hold { id },
        )?;
    }
    Ok(sim)
}
