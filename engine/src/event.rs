//! What the kernel needs to know about a model's events.
//!
//! The kernel never looks inside an event to decide anything except its [`Rank`]; the kind
//! and the key fields exist for observers (fingerprints, recorders, counters), so that a
//! trace can be compared across runs without the kernel knowing what a radio is.

use serde::{Deserialize, Serialize};

use crate::queue::Rank;

/// One value of an event's key fields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FieldValue {
    /// An unsigned integer (an id, a count, a number of bits).
    U64(u64),
    /// A signed integer.
    I64(i64),
    /// A real number; folded into fingerprints by its exact bit pattern.
    F64(f64),
    /// A flag.
    Bool(bool),
}

impl FieldValue {
    /// The 64 bits that represent this value in a fingerprint.
    pub fn bits(&self) -> u64 {
        match *self {
            FieldValue::U64(v) => v,
            FieldValue::I64(v) => v as u64,
            FieldValue::F64(v) => v.to_bits(),
            FieldValue::Bool(v) => u64::from(v),
        }
    }
}

/// Receives an event's key fields, in the order the event gives them.
pub trait FieldVisitor {
    /// One named field.
    fn field(&mut self, name: &'static str, value: FieldValue);
}

/// An event a model schedules.
///
/// ```
/// use ntnsim_engine::{Event, FieldValue, FieldVisitor, Rank};
/// enum QueueEvent { Arrival { customer: u64 }, Departure }
/// impl Event for QueueEvent {
///     fn rank(&self) -> Rank {
///         // At one instant a departure frees the server before the next arrival is seen.
///         match self { QueueEvent::Departure => Rank(0), QueueEvent::Arrival { .. } => Rank(1) }
///     }
///     fn kind(&self) -> &'static str {
///         match self { QueueEvent::Arrival { .. } => "arrival", QueueEvent::Departure => "departure" }
///     }
///     fn visit_fields(&self, v: &mut dyn FieldVisitor) {
///         if let QueueEvent::Arrival { customer } = self {
///             v.field("customer", FieldValue::U64(*customer));
///         }
///     }
/// }
/// ```
pub trait Event {
    /// Order among events at the same instant: lower first.
    fn rank(&self) -> Rank;
    /// A short, stable name of the event's kind (`"arrival"`, `"slot_start"`).
    fn kind(&self) -> &'static str;
    /// Hands the event's key fields to `visitor`; the default exposes none.
    fn visit_fields(&self, visitor: &mut dyn FieldVisitor) {
        let _ = visitor;
    }
}
