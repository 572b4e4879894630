//! The simulation loop: a model, its pending events, the clock and the observers.
//!
//! The kernel owns the clock. A model only sees it through the [`Scheduler`] it is handed
//! with each event, which refuses to schedule into the past; the clock moves forward only when
//! an event is delivered or a `run_until` horizon is reached, so delivered times never
//! decrease.

use serde::Serialize;

use crate::event::Event;
use crate::observer::Observer;
use crate::queue::{EventHandle, EventQueue, QueueError};
use crate::time::{SimDuration, SimTime, TimeError};

/// Why an event could not be scheduled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ScheduleError {
    /// The requested time lies before the current time.
    #[error("cannot schedule at {at} (ns {at_ns}): the clock is already at {now} (ns {now_ns})", at_ns = at.as_nanos(), now_ns = now.as_nanos())]
    InThePast {
        /// The time asked for.
        at: SimTime,
        /// The clock when it was asked.
        now: SimTime,
    },
    /// `now + delay` overflowed the time range.
    #[error("scheduling {delay} after {now} overflows simulated time")]
    Overflow {
        /// The clock.
        now: SimTime,
        /// The delay asked for.
        delay: SimDuration,
    },
    /// The queue itself refused the event.
    #[error(transparent)]
    Queue(#[from] QueueError),
}

/// A discrete-event model: it reacts to each delivered event by changing its state and
/// scheduling or cancelling others.
pub trait Model {
    /// The events this model schedules.
    type Event: Event;
    /// What can go wrong while handling one; scheduling errors must convert into it.
    type Error: From<ScheduleError>;

    /// Handles `event`, delivered at `sched.now()`.
    fn handle(
        &mut self,
        event: Self::Event,
        sched: &mut Scheduler<'_, Self::Event>,
    ) -> Result<(), Self::Error>;
}

/// What a model may do to the pending-event set while it handles an event.
pub struct Scheduler<'a, E> {
    now: SimTime,
    queue: &'a mut EventQueue<E>,
    cancelled: &'a mut u64,
}

impl<E: Event> Scheduler<'_, E> {
    /// The current time.
    pub fn now(&self) -> SimTime {
        self.now
    }

    /// Schedules `event` at `time`, which must not lie before [`Scheduler::now`].
    pub fn at(&mut self, time: SimTime, event: E) -> Result<EventHandle, ScheduleError> {
        if time < self.now {
            return Err(ScheduleError::InThePast {
                at: time,
                now: self.now,
            });
        }
        let rank = event.rank();
        Ok(self.queue.push(time, rank, event)?)
    }

    /// Schedules `event` `delay` after now.
    pub fn after(&mut self, delay: SimDuration, event: E) -> Result<EventHandle, ScheduleError> {
        let time = self
            .now
            .checked_add(delay)
            .map_err(|_: TimeError| ScheduleError::Overflow {
                now: self.now,
                delay,
            })?;
        self.at(time, event)
    }

    /// Cancels a pending event; `false` if it was already delivered or cancelled.
    pub fn cancel(&mut self, handle: EventHandle) -> bool {
        let done = self.queue.cancel(handle);
        *self.cancelled += u64::from(done);
        done
    }

    /// Whether the event `handle` names is still pending.
    pub fn is_pending(&self, handle: EventHandle) -> bool {
        self.queue.is_pending(handle)
    }

    /// Number of pending events.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }
}

/// Counts the kernel keeps about a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct KernelStats {
    /// Events delivered to the model.
    pub delivered: u64,
    /// Events scheduled (delivered, cancelled or still pending).
    pub scheduled: u64,
    /// Events cancelled before delivery.
    pub cancelled: u64,
    /// The largest number of events pending at once.
    pub peak_pending: usize,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// No event is pending.
    Exhausted,
    /// The next event lies after the horizon of `run_until`.
    Horizon,
    /// `run_for` delivered the requested number of events.
    Count,
    /// The predicate of `run_while` returned false.
    Predicate,
}

/// A model, its pending events, its clock and its observers.
///
/// ```
/// use ntnsim_engine::{Event, Model, Rank, ScheduleError, Scheduler, SimDuration, SimTime, Simulation};
/// struct Tick;
/// impl Event for Tick {
///     fn rank(&self) -> Rank { Rank(0) }
///     fn kind(&self) -> &'static str { "tick" }
/// }
/// struct Clock { ticks: u32 }
/// impl Model for Clock {
///     type Event = Tick;
///     type Error = ScheduleError;
///     fn handle(&mut self, _: Tick, s: &mut Scheduler<'_, Tick>) -> Result<(), ScheduleError> {
///         self.ticks += 1;
///         s.after(SimDuration::from_millis(1), Tick)?;
///         Ok(())
///     }
/// }
/// let mut sim = Simulation::new(Clock { ticks: 0 });
/// sim.schedule(SimTime::ZERO, Tick).unwrap();
/// sim.run_until(SimTime::from_nanos(9_999_999)).unwrap();
/// assert_eq!(sim.model().ticks, 10); // at 0, 1, …, 9 ms
/// ```
pub struct Simulation<M: Model, O = ()> {
    model: M,
    queue: EventQueue<M::Event>,
    now: SimTime,
    observer: O,
    stats: KernelStats,
}

impl<M: Model> Simulation<M, ()> {
    /// A simulation of `model` at time zero, with no observer.
    pub fn new(model: M) -> Self {
        Simulation::with_observer(model, ())
    }
}

impl<M: Model, O: Observer<M::Event>> Simulation<M, O> {
    /// A simulation of `model` at time zero, watched by `observer`.
    pub fn with_observer(model: M, observer: O) -> Self {
        Simulation {
            model,
            queue: EventQueue::new(),
            now: SimTime::ZERO,
            observer,
            stats: KernelStats::default(),
        }
    }

    /// A simulation of `model` at time zero, watched by `observer`, on the buffers of a
    /// finished one's queue ([`Simulation::into_queue`]): the queue is emptied first
    /// ([`EventQueue::clear`]), so it runs as [`Simulation::with_observer`]'s would.
    pub fn reusing(model: M, observer: O, mut queue: EventQueue<M::Event>) -> Self {
        queue.clear();
        Simulation {
            model,
            queue,
            now: SimTime::ZERO,
            observer,
            stats: KernelStats::default(),
        }
    }

    /// Reserves room for `n` pending events.
    pub fn with_capacity(mut self, n: usize) -> Self {
        self.queue = EventQueue::with_capacity(n);
        self
    }

    /// The current time.
    pub fn now(&self) -> SimTime {
        self.now
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The model, mutably (for a driver that steers it between events).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }

    /// The observer.
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// The observer, mutably.
    pub fn observer_mut(&mut self) -> &mut O {
        &mut self.observer
    }

    /// Counts kept by the kernel.
    pub fn stats(&self) -> KernelStats {
        self.stats
    }

    /// Number of pending events.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    /// The time of the next pending event.
    pub fn next_time(&mut self) -> Option<SimTime> {
        self.queue.peek_time()
    }

    /// Takes the simulation apart into its model and observer.
    pub fn into_parts(self) -> (M, O) {
        (self.model, self.observer)
    }

    /// Takes the simulation apart into its model and its queue, whose buffers the next
    /// simulation can reuse ([`Simulation::reusing`]).
    pub fn into_queue(self) -> (M, EventQueue<M::Event>) {
        (self.model, self.queue)
    }

    /// Schedules `event` from outside the model (initial events, a driver's input).
    pub fn schedule(
        &mut self,
        time: SimTime,
        event: M::Event,
    ) -> Result<EventHandle, ScheduleError> {
        let handle = self.scheduler_parts(|s| s.at(time, event))?;
        Ok(handle)
    }

    /// Cancels a pending event from outside the model.
    pub fn cancel(&mut self, handle: EventHandle) -> bool {
        self.scheduler_parts(|s| s.cancel(handle))
    }

    fn scheduler_parts<R>(&mut self, f: impl FnOnce(&mut Scheduler<'_, M::Event>) -> R) -> R {
        let before = self.queue.inserted();
        let mut sched = Scheduler {
            now: self.now,
            queue: &mut self.queue,
            cancelled: &mut self.stats.cancelled,
        };
        let r = f(&mut sched);
        self.stats.scheduled += self.queue.inserted() - before;
        self.stats.peak_pending = self.stats.peak_pending.max(self.queue.len());
        r
    }

    /// Delivers the next event. Returns its time, or `None` if nothing is pending.
    #[inline]
    pub fn step(&mut self) -> Result<Option<SimTime>, M::Error> {
        let Some(popped) = self.queue.pop() else {
            return Ok(None);
        };
        debug_assert!(
            popped.time >= self.now,
            "the queue delivered an event from the past"
        );
        self.now = popped.time;
        self.stats.delivered += 1;
        self.observer
            .on_event(popped.time, popped.seq, &popped.event);
        let model = &mut self.model;
        let before = self.queue.inserted();
        let mut sched = Scheduler {
            now: self.now,
            queue: &mut self.queue,
            cancelled: &mut self.stats.cancelled,
        };
        model.handle(popped.event, &mut sched)?;
        self.stats.scheduled += self.queue.inserted() - before;
        // The event just delivered has left the queue, so the peak is seen after handling.
        self.stats.peak_pending = self.stats.peak_pending.max(self.queue.len());
        Ok(Some(popped.time))
    }

    /// Delivers every event at or before `horizon`, then moves the clock to `horizon`.
    pub fn run_until(&mut self, horizon: SimTime) -> Result<StopReason, M::Error> {
        loop {
            match self.queue.peek_time() {
                None => {
                    self.now = self.now.max(horizon);
                    return Ok(StopReason::Exhausted);
                }
                Some(t) if t > horizon => {
                    self.now = self.now.max(horizon);
                    return Ok(StopReason::Horizon);
                }
                Some(_) => {
                    self.step()?;
                }
            }
        }
    }

    /// Delivers at most `n` events.
    pub fn run_for(&mut self, n: u64) -> Result<StopReason, M::Error> {
        for _ in 0..n {
            if self.step()?.is_none() {
                return Ok(StopReason::Exhausted);
            }
        }
        Ok(StopReason::Count)
    }

    /// Delivers events while `keep_going(model, time of the next event)` holds.
    pub fn run_while(
        &mut self,
        mut keep_going: impl FnMut(&M, SimTime) -> bool,
    ) -> Result<StopReason, M::Error> {
        loop {
            let Some(next) = self.queue.peek_time() else {
                return Ok(StopReason::Exhausted);
            };
            if !keep_going(&self.model, next) {
                return Ok(StopReason::Predicate);
            }
            self.step()?;
        }
    }
}
