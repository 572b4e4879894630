//! An M/M/1 queue on the ntnsim kernel: Poisson arrivals at rate λ, one server with
//! exponential service at rate μ, first come first served.
//!
//! Shared by the `mm1` example and the kernel's tests (which include this file by path).

use std::collections::VecDeque;

use ntnsim_engine::{
    Event, FieldValue, FieldVisitor, Model, RandomStreams, Rank, Rounding, ScheduleError,
    Scheduler, SimDuration, SimTime, StreamRng,
};
use rand_distr::{Distribution, Exp};

/// Events of the M/M/1 queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mm1Event {
    /// Customer `customer` arrives.
    Arrival { customer: u64 },
    /// The customer in service leaves.
    Departure { customer: u64 },
}

impl Event for Mm1Event {
    fn rank(&self) -> Rank {
        // A departure at the same instant as an arrival frees the server first.
        match self {
            Mm1Event::Departure { .. } => Rank(0),
            Mm1Event::Arrival { .. } => Rank(1),
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Mm1Event::Arrival { .. } => "arrival",
            Mm1Event::Departure { .. } => "departure",
        }
    }

    fn visit_fields(&self, v: &mut dyn FieldVisitor) {
        let (Mm1Event::Arrival { customer } | Mm1Event::Departure { customer }) = *self;
        v.field("customer", FieldValue::U64(customer));
    }
}

/// The queue's state and statistics.
pub struct Mm1 {
    arrivals: StreamRng,
    services: StreamRng,
    interarrival: Exp<f64>,
    service: Exp<f64>,
    waiting: VecDeque<u64>,
    in_service: Option<u64>,
    next_customer: u64,
    /// Customers served so far.
    pub served: u64,
    /// ∫ (customers in system) dt, in customer-seconds.
    pub area_in_system: f64,
    last_change: SimTime,
}

impl Mm1 {
    /// A queue with arrival rate `lambda` and service rate `mu` (per second), with its
    /// arrival and service times drawn from the streams `"arrivals"` and `"services"`.
    pub fn new(lambda: f64, mu: f64, seed: u64) -> Self {
        let streams = RandomStreams::new(seed);
        Mm1 {
            arrivals: streams.stream("arrivals"),
            services: streams.stream("services"),
            interarrival: Exp::new(lambda).expect("lambda must be positive and finite"),
            service: Exp::new(mu).expect("mu must be positive and finite"),
            waiting: VecDeque::new(),
            in_service: None,
            next_customer: 0,
            served: 0,
            area_in_system: 0.0,
            last_change: SimTime::ZERO,
        }
    }

    /// Customers in the system now.
    pub fn in_system(&self) -> usize {
        self.waiting.len() + usize::from(self.in_service.is_some())
    }

    fn draw(dist: &Exp<f64>, rng: &mut StreamRng) -> SimDuration {
        SimDuration::from_secs(dist.sample(rng), Rounding::Nearest)
            .expect("an exponential draw is finite and non-negative")
    }

    /// Closes the time integral at `now` (call once at the horizon before reading it).
    pub fn account(&mut self, now: SimTime) {
        let dt = now.as_secs_f64() - self.last_change.as_secs_f64();
        self.area_in_system += dt * self.in_system() as f64;
        self.last_change = now;
    }

    /// The first arrival, to schedule at time zero.
    pub fn first_arrival(&mut self) -> Mm1Event {
        let customer = self.next_customer;
        self.next_customer += 1;
        Mm1Event::Arrival { customer }
    }

    fn start_service(
        &mut self,
        customer: u64,
        sched: &mut Scheduler<'_, Mm1Event>,
    ) -> Result<(), ScheduleError> {
        self.in_service = Some(customer);
        let d = Self::draw(&self.service, &mut self.services);
        sched.after(d, Mm1Event::Departure { customer })?;
        Ok(())
    }
}

impl Model for Mm1 {
    type Event = Mm1Event;
    type Error = ScheduleError;

    fn handle(
        &mut self,
        event: Mm1Event,
        sched: &mut Scheduler<'_, Mm1Event>,
    ) -> Result<(), ScheduleError> {
        self.account(sched.now());
        match event {
            Mm1Event::Arrival { customer } => {
                if self.in_service.is_none() {
                    self.start_service(customer, sched)?;
                } else {
                    self.waiting.push_back(customer);
                }
                let next = self.first_arrival();
                let d = Self::draw(&self.interarrival, &mut self.arrivals);
                sched.after(d, next)?;
            }
            Mm1Event::Departure { .. } => {
                self.served += 1;
                self.in_service = None;
                if let Some(next) = self.waiting.pop_front() {
                    self.start_service(next, sched)?;
                }
            }
        }
        Ok(())
    }
}
