//! Observers see every delivered event, just before the model handles it.
//!
//! Built in: [`Fingerprint`], a 64-bit hash folded over time, kind and key fields (in the
//! spirit of OMNeT++'s fingerprints: two runs that deliver the same events at the same
//! instants have the same fingerprint); [`Recorder`], which keeps serializable records for
//! snapshot tests; and [`EventCounters`], the number delivered of each kind. Observers
//! combine as tuples: `(Fingerprint::new(), EventCounters::default())`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::event::{Event, FieldValue, FieldVisitor};
use crate::streams::{FNV_OFFSET, fnv1a, splitmix64};
use crate::time::SimTime;

/// Called on every delivered event, in delivery order.
pub trait Observer<E: Event> {
    /// `event` is about to be handled at `now`; `seq` is its insertion number.
    fn on_event(&mut self, now: SimTime, seq: u64, event: &E);
}

impl<E: Event> Observer<E> for () {
    #[inline(always)]
    fn on_event(&mut self, _: SimTime, _: u64, _: &E) {}
}

macro_rules! tuple_observer {
    ($($name:ident . $idx:tt),+) => {
        impl<E: Event, $($name: Observer<E>),+> Observer<E> for ($($name,)+) {
            #[inline]
            fn on_event(&mut self, now: SimTime, seq: u64, event: &E) {
                $(self.$idx.on_event(now, seq, event);)+
            }
        }
    };
}
tuple_observer!(A.0);
tuple_observer!(A.0, B.1);
tuple_observer!(A.0, B.1, C.2);
tuple_observer!(A.0, B.1, C.2, D.3);

/// An observer that may be switched off.
impl<E: Event, O: Observer<E>> Observer<E> for Option<O> {
    #[inline]
    fn on_event(&mut self, now: SimTime, seq: u64, event: &E) {
        if let Some(o) = self {
            o.on_event(now, seq, event);
        }
    }
}

impl<E: Event, O: Observer<E> + ?Sized> Observer<E> for &mut O {
    fn on_event(&mut self, now: SimTime, seq: u64, event: &E) {
        (**self).on_event(now, seq, event);
    }
}

/// A 64-bit hash of the delivered event sequence.
///
/// For each event, in order, the state absorbs the time in nanoseconds, the FNV-1a 64 hash of
/// the kind's name, and the bits of each key field ([`FieldValue::bits`]); each absorption is
/// `state = splitmix64(state ^ word)`. The insertion number is *not* folded in, so a model
/// that schedules a helper event more or less often than another still matches on what it
/// delivers. This definition is stable: results reported with a fingerprint stay comparable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fingerprint {
    state: u64,
    events: u64,
}

impl Default for Fingerprint {
    fn default() -> Self {
        Self::new()
    }
}

impl Fingerprint {
    /// The fingerprint of no events.
    pub fn new() -> Self {
        Fingerprint {
            state: 0,
            events: 0,
        }
    }

    /// The current value.
    pub fn value(&self) -> u64 {
        self.state
    }

    /// The number of events folded in.
    pub fn events(&self) -> u64 {
        self.events
    }

    /// The value as 16 hexadecimal digits, the form written to result files.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.state)
    }

    fn absorb(&mut self, word: u64) {
        let mut s = self.state ^ word;
        self.state = splitmix64(&mut s);
    }
}

impl FieldVisitor for Fingerprint {
    fn field(&mut self, _name: &'static str, value: FieldValue) {
        self.absorb(value.bits());
    }
}

impl<E: Event> Observer<E> for Fingerprint {
    fn on_event(&mut self, now: SimTime, _seq: u64, event: &E) {
        self.absorb(now.as_nanos());
        self.absorb(fnv1a(FNV_OFFSET, event.kind().as_bytes()));
        event.visit_fields(self);
        self.events += 1;
    }
}

/// One delivered event as a recorder keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Delivery time.
    pub time: SimTime,
    /// Insertion number.
    pub seq: u64,
    /// Kind name.
    pub kind: String,
    /// Key fields, in the event's order.
    pub fields: Vec<(String, FieldValue)>,
}

struct FieldCollector<'a>(&'a mut Vec<(String, FieldValue)>);

impl FieldVisitor for FieldCollector<'_> {
    fn field(&mut self, name: &'static str, value: FieldValue) {
        self.0.push((name.to_owned(), value));
    }
}

/// Keeps the first `limit` delivered events as [`Record`]s (for snapshot tests and traces).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Recorder {
    limit: usize,
    records: Vec<Record>,
    /// Records kept in all, taken out or not.
    #[serde(default)]
    kept: usize,
    /// Events delivered past the limit, counted so that a cut trace says so.
    #[serde(default)]
    dropped: u64,
}

impl Recorder {
    /// A recorder that keeps at most `limit` records.
    pub fn with_limit(limit: usize) -> Self {
        Recorder {
            limit,
            records: Vec::new(),
            kept: 0,
            dropped: 0,
        }
    }

    /// The records kept and not yet taken out.
    pub fn records(&self) -> &[Record] {
        &self.records
    }

    /// Takes out the records kept since the last call: a writer that streams them holds a
    /// few at a time, whatever the limit.
    pub fn take_records(&mut self) -> Vec<Record> {
        std::mem::take(&mut self.records)
    }

    /// Records kept in all (the first `limit` delivered), taken out or not.
    pub fn kept(&self) -> usize {
        self.kept
    }

    /// How many delivered events were not kept (past the limit).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Takes the records out.
    pub fn into_records(self) -> Vec<Record> {
        self.records
    }
}

impl<E: Event> Observer<E> for Recorder {
    fn on_event(&mut self, now: SimTime, seq: u64, event: &E) {
        if self.kept >= self.limit {
            self.dropped += 1;
            return;
        }
        self.kept += 1;
        let mut fields = Vec::new();
        event.visit_fields(&mut FieldCollector(&mut fields));
        self.records.push(Record {
            time: now,
            seq,
            kind: event.kind().to_owned(),
            fields,
        });
    }
}

/// The number of delivered events of each kind, in kind-name order.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct EventCounters {
    by_kind: BTreeMap<&'static str, u64>,
}

impl EventCounters {
    /// How many events of `kind` were delivered.
    pub fn get(&self, kind: &str) -> u64 {
        self.by_kind.get(kind).copied().unwrap_or(0)
    }

    /// Every kind seen with its count, sorted by kind name.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, u64)> + '_ {
        self.by_kind.iter().map(|(k, v)| (*k, *v))
    }

    /// The total over all kinds.
    pub fn total(&self) -> u64 {
        self.by_kind.values().sum()
    }
}

impl<E: Event> Observer<E> for EventCounters {
    fn on_event(&mut self, _now: SimTime, _seq: u64, event: &E) {
        *self.by_kind.entry(event.kind()).or_insert(0) += 1;
    }
}
