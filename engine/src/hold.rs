//! The hold model (Jones 1986), the classic benchmark of pending-event sets.
//!
//! `n` events are pending; delivering one schedules its replacement `Exp(1)` seconds later,
//! so the set keeps its size and every step is one pop and one push. `ntnsim bench hold`
//! times it; the tests use it as a long, random workload.

use rand_distr::{Distribution, Exp1};

use crate::event::{Event, FieldValue, FieldVisitor};
use crate::queue::Rank;
use crate::simulation::{Model, ScheduleError, Scheduler, Simulation};
use crate::streams::{RandomStreams, StreamRng};
use crate::time::{SimDuration, SimTime};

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
