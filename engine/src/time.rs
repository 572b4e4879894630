//! Simulation time as integer nanoseconds.
//!
//! Every instant in ntnsim is a [`SimTime`] and every span a [`SimDuration`]: `u64`
//! nanoseconds, so that the order of events never depends on floating-point rounding
//! (MODEL.md, "Time"). Arithmetic is checked: an overflow is an error, not a wrap. Conversions
//! from seconds (`f64`) name their rounding and reject NaN, negative and out-of-range values.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Nanoseconds in one second.
pub const NANOS_PER_SEC: u64 = 1_000_000_000;

/// Why a time value could not be built or computed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TimeError {
    /// The number of seconds was NaN.
    #[error("time in seconds is NaN")]
    NotANumber,
    /// The number of seconds was negative (or negative infinity).
    #[error("time in seconds must be non-negative, got {0}")]
    Negative(f64),
    /// The number of seconds does not fit in `u64` nanoseconds (about 584 years).
    #[error("time of {0} s does not fit in u64 nanoseconds (at most about 1.8e10 s)")]
    OutOfRange(f64),
    /// A sum or product of times overflowed `u64` nanoseconds.
    #[error("time arithmetic overflowed u64 nanoseconds")]
    Overflow,
    /// A difference of times would be negative.
    #[error("time arithmetic went below zero")]
    Underflow,
}

/// How a number of seconds is rounded to whole nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Rounding {
    /// To the nearest nanosecond, halves away from zero.
    Nearest,
    /// Towards zero: never later than the exact value.
    Down,
    /// Away from zero: never earlier than the exact value (for "not before" deadlines).
    Up,
}

fn nanos_from_secs(secs: f64, rounding: Rounding) -> Result<u64, TimeError> {
    if secs.is_nan() {
        return Err(TimeError::NotANumber);
    }
    if secs < 0.0 {
        return Err(TimeError::Negative(secs));
    }
    let nanos = secs * NANOS_PER_SEC as f64;
    let rounded = match rounding {
        Rounding::Nearest => nanos.round(),
        Rounding::Down => nanos.floor(),
        Rounding::Up => nanos.ceil(),
    };
    // 2^64 is exactly representable; anything at or above it does not fit.
    if rounded >= 18_446_744_073_709_551_616.0 {
        return Err(TimeError::OutOfRange(secs));
    }
    Ok(rounded as u64)
}

fn fmt_nanos(nanos: u64, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    // Exact decimal output from the integer: no float formatting, so equal values print the same.
    let (unit, scale) = match nanos {
        0..1_000 => return write!(f, "{nanos} ns"),
        1_000..1_000_000 => ("µs", 1_000),
        1_000_000..NANOS_PER_SEC => ("ms", 1_000_000),
        _ => ("s", NANOS_PER_SEC),
    };
    let whole = nanos / scale;
    let frac = nanos % scale;
    if frac == 0 {
        return write!(f, "{whole} {unit}");
    }
    let digits = scale.ilog10() as usize;
    let frac = format!("{frac:0digits$}");
    write!(f, "{whole}.{} {unit}", frac.trim_end_matches('0'))
}

/// An instant of simulated time: nanoseconds since the start of the run.
///
/// ```
/// use ntnsim_engine::{Rounding, SimDuration, SimTime};
/// let t = SimTime::from_secs(1.5, Rounding::Nearest).unwrap();
/// assert_eq!(t.as_nanos(), 1_500_000_000);
/// assert_eq!(t.to_string(), "1.5 s");
/// let later = t.checked_add(SimDuration::from_millis(250)).unwrap();
/// assert_eq!(later.to_string(), "1.75 s");
/// assert!(SimTime::from_secs(-1.0, Rounding::Nearest).is_err());
/// ```
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct SimTime(u64);

/// A span of simulated time in nanoseconds.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct SimDuration(u64);

impl SimTime {
    /// The start of every run.
    pub const ZERO: SimTime = SimTime(0);
    /// The latest representable instant.
    pub const MAX: SimTime = SimTime(u64::MAX);

    /// The instant `nanos` nanoseconds after the start.
    pub const fn from_nanos(nanos: u64) -> Self {
        SimTime(nanos)
    }

    /// The instant `secs` seconds after the start, rounded as asked.
    pub fn from_secs(secs: f64, rounding: Rounding) -> Result<Self, TimeError> {
        nanos_from_secs(secs, rounding).map(SimTime)
    }

    /// Nanoseconds since the start.
    pub const fn as_nanos(self) -> u64 {
        self.0
    }

    /// Seconds since the start, as `f64` (for reporting and physics, never for ordering).
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / NANOS_PER_SEC as f64
    }

    /// `self + d`, or [`TimeError::Overflow`].
    pub fn checked_add(self, d: SimDuration) -> Result<Self, TimeError> {
        self.0
            .checked_add(d.0)
            .map(SimTime)
            .ok_or(TimeError::Overflow)
    }

    /// `self - d`, or [`TimeError::Underflow`].
    pub fn checked_sub(self, d: SimDuration) -> Result<Self, TimeError> {
        self.0
            .checked_sub(d.0)
            .map(SimTime)
            .ok_or(TimeError::Underflow)
    }

    /// The span from `earlier` to `self`, or [`TimeError::Underflow`] if `earlier` is later.
    pub fn duration_since(self, earlier: SimTime) -> Result<SimDuration, TimeError> {
        self.0
            .checked_sub(earlier.0)
            .map(SimDuration)
            .ok_or(TimeError::Underflow)
    }
}

impl SimDuration {
    /// No time at all.
    pub const ZERO: SimDuration = SimDuration(0);

    /// A span of `nanos` nanoseconds.
    pub const fn from_nanos(nanos: u64) -> Self {
        SimDuration(nanos)
    }

    /// A span of `micros` microseconds. Panics only in const evaluation of an overflow; use
    /// [`SimDuration::from_secs`] for values from input.
    pub const fn from_micros(micros: u64) -> Self {
        SimDuration(micros * 1_000)
    }

    /// A span of `millis` milliseconds (see [`SimDuration::from_micros`] on overflow).
    pub const fn from_millis(millis: u64) -> Self {
        SimDuration(millis * 1_000_000)
    }

    /// A span of whole seconds (see [`SimDuration::from_micros`] on overflow).
    pub const fn from_whole_secs(secs: u64) -> Self {
        SimDuration(secs * NANOS_PER_SEC)
    }

    /// A span of `secs` seconds, rounded as asked.
    pub fn from_secs(secs: f64, rounding: Rounding) -> Result<Self, TimeError> {
        nanos_from_secs(secs, rounding).map(SimDuration)
    }

    /// The span in nanoseconds.
    pub const fn as_nanos(self) -> u64 {
        self.0
    }

    /// The span in seconds, as `f64`.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 / NANOS_PER_SEC as f64
    }

    /// `self + other`, or [`TimeError::Overflow`].
    pub fn checked_add(self, other: SimDuration) -> Result<Self, TimeError> {
        self.0
            .checked_add(other.0)
            .map(SimDuration)
            .ok_or(TimeError::Overflow)
    }

    /// `self - other`, or [`TimeError::Underflow`].
    pub fn checked_sub(self, other: SimDuration) -> Result<Self, TimeError> {
        self.0
            .checked_sub(other.0)
            .map(SimDuration)
            .ok_or(TimeError::Underflow)
    }

    /// `self * n`, or [`TimeError::Overflow`].
    pub fn checked_mul(self, n: u64) -> Result<Self, TimeError> {
        self.0
            .checked_mul(n)
            .map(SimDuration)
            .ok_or(TimeError::Overflow)
    }
}

impl fmt::Display for SimTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt_nanos(self.0, f)
    }
}

impl fmt::Display for SimDuration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt_nanos(self.0, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_round_as_asked() {
        // 1e-9 * 2.5 = 2.5 ns: nearest rounds half away from zero to 3, down to 2, up to 3.
        assert_eq!(
            SimDuration::from_secs(2.5e-9, Rounding::Nearest)
                .unwrap()
                .as_nanos(),
            3
        );
        assert_eq!(
            SimDuration::from_secs(2.5e-9, Rounding::Down)
                .unwrap()
                .as_nanos(),
            2
        );
        assert_eq!(
            SimDuration::from_secs(2.2e-9, Rounding::Up)
                .unwrap()
                .as_nanos(),
            3
        );
        assert_eq!(
            SimTime::from_secs(0.0, Rounding::Up).unwrap(),
            SimTime::ZERO
        );
    }

    #[test]
    fn bad_seconds_are_rejected() {
        assert_eq!(
            SimTime::from_secs(f64::NAN, Rounding::Nearest),
            Err(TimeError::NotANumber)
        );
        assert_eq!(
            SimTime::from_secs(-0.5, Rounding::Nearest),
            Err(TimeError::Negative(-0.5))
        );
        assert!(matches!(
            SimTime::from_secs(f64::INFINITY, Rounding::Nearest),
            Err(TimeError::OutOfRange(_))
        ));
        assert!(matches!(
            SimTime::from_secs(f64::NEG_INFINITY, Rounding::Nearest),
            Err(TimeError::Negative(_))
        ));
        // 1.9e10 s = 1.9e19 ns > u64::MAX ≈ 1.845e19 ns.
        assert!(matches!(
            SimTime::from_secs(1.9e10, Rounding::Down),
            Err(TimeError::OutOfRange(_))
        ));
        // 1.8e10 s = 1.8e19 ns still fits.
        assert!(SimTime::from_secs(1.8e10, Rounding::Down).is_ok());
    }

    #[test]
    fn arithmetic_is_checked() {
        assert_eq!(
            SimTime::MAX.checked_add(SimDuration::from_nanos(1)),
            Err(TimeError::Overflow)
        );
        assert_eq!(
            SimTime::ZERO.checked_sub(SimDuration::from_nanos(1)),
            Err(TimeError::Underflow)
        );
        assert_eq!(
            SimTime::from_nanos(5).duration_since(SimTime::from_nanos(7)),
            Err(TimeError::Underflow)
        );
        assert_eq!(
            SimTime::from_nanos(7).duration_since(SimTime::from_nanos(5)),
            Ok(SimDuration::from_nanos(2))
        );
        assert_eq!(
            SimDuration::from_nanos(u64::MAX).checked_mul(2),
            Err(TimeError::Overflow)
        );
    }

    #[test]
    fn display_is_human_and_exact() {
        assert_eq!(SimTime::ZERO.to_string(), "0 ns");
        assert_eq!(SimTime::from_nanos(999).to_string(), "999 ns");
        assert_eq!(SimTime::from_nanos(1_500).to_string(), "1.5 µs");
        assert_eq!(SimDuration::from_millis(250).to_string(), "250 ms");
        assert_eq!(
            SimDuration::from_nanos(1_000_000_001).to_string(),
            "1.000000001 s"
        );
        assert_eq!(SimDuration::from_whole_secs(3600).to_string(), "3600 s");
    }
}
