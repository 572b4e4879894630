//! Statistics of a run: how often each constraint had to project an action.
//!
//! A policy's raw actions are decoded and projected onto the paper's constraints C1–C7 (and
//! the physical limits beside them); every projection is counted here, per constraint, so
//! that a policy's violations can be reported next to its AoI.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer, ser::SerializeMap};

/// A constraint that a projection can enforce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Constraint {
    /// C1: minimum separation `d_min` between UAVs.
    Separation,
    /// C2: UAV positions within the users' bounding box.
    Area,
    /// UAV speed at most `v_max`.
    Speed,
    /// UAV altitude within `[h_min, h_max]`.
    Altitude,
    /// C3: a user's power over its subchannels at most `p_max`.
    UserPower,
    /// C4: a UAV's backhaul power at most its maximum.
    UavPower,
    /// C5: a UAV's cycles per slot at most its CPU capacity.
    UavCpu,
    /// C6: the HAP's shares sum to at most one (its CPU capacity).
    HapCpu,
    /// C7: a user-slot whose robust rate is below `R_min` is not scheduled.
    MinRate,
    /// A user on more subchannels than allowed, or on subchannels of two UAVs.
    SubchannelsPerUser,
    /// More users on one subchannel of one UAV than allowed.
    UsersPerSubchannel,
    /// More users associated with one UAV than allowed.
    UsersPerUav,
    /// The Fixed mode's all-or-nothing rule rounded a share or refused a partial transfer.
    FixedMode,
    /// A finite action value outside `[-1, 1]` was clipped into it.
    ActionRange,
}

impl Constraint {
    /// Every constraint, in report order.
    pub const ALL: [Constraint; 14] = [
        Constraint::Separation,
        Constraint::Area,
        Constraint::Speed,
        Constraint::Altitude,
        Constraint::UserPower,
        Constraint::UavPower,
        Constraint::UavCpu,
        Constraint::HapCpu,
        Constraint::MinRate,
        Constraint::SubchannelsPerUser,
        Constraint::UsersPerSubchannel,
        Constraint::UsersPerUav,
        Constraint::FixedMode,
        Constraint::ActionRange,
    ];

    /// The name used in reports and result files.
    pub fn name(self) -> &'static str {
        match self {
            Constraint::Separation => "c1_separation",
            Constraint::Area => "c2_area",
            Constraint::Speed => "speed",
            Constraint::Altitude => "altitude",
            Constraint::UserPower => "c3_user_power",
            Constraint::UavPower => "c4_uav_power",
            Constraint::UavCpu => "c5_uav_cpu",
            Constraint::HapCpu => "c6_hap_cpu",
            Constraint::MinRate => "c7_min_rate",
            Constraint::SubchannelsPerUser => "subchannels_per_user",
            Constraint::UsersPerSubchannel => "users_per_subchannel",
            Constraint::UsersPerUav => "users_per_uav",
            Constraint::FixedMode => "fixed_mode",
            Constraint::ActionRange => "action_range",
        }
    }
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How many times each constraint projected an action.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ConstraintCounters {
    counts: [u64; Constraint::ALL.len()],
}

impl ConstraintCounters {
    /// Counts one projection by `c`.
    #[inline]
    pub fn record(&mut self, c: Constraint) {
        self.counts[c as usize] += 1;
    }

    /// The counts of `self` minus those of `earlier` (for the projections of one step).
    pub fn since(&self, earlier: &ConstraintCounters) -> ConstraintCounters {
        let mut d = *self;
        for (a, b) in d.counts.iter_mut().zip(earlier.counts) {
            *a = a.saturating_sub(b);
        }
        d
    }

    /// The count of `c`.
    pub fn get(&self, c: Constraint) -> u64 {
        self.counts[c as usize]
    }

    /// The sum over all constraints.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Adds `other`'s counts to these.
    pub fn merge(&mut self, other: &ConstraintCounters) {
        for (a, b) in self.counts.iter_mut().zip(other.counts) {
            *a += b;
        }
    }

    /// Every constraint with its count, in report order.
    pub fn iter(&self) -> impl Iterator<Item = (Constraint, u64)> + '_ {
        Constraint::ALL.iter().map(|&c| (c, self.get(c)))
    }
}

impl Serialize for ConstraintCounters {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(Constraint::ALL.len()))?;
        for (c, n) in self.iter() {
            map.serialize_entry(c.name(), &n)?;
        }
        map.end()
    }
}

/// The map [`Serialize`] writes, every constraint once by name: what a typed run record reads
/// back.
impl<'de> Deserialize<'de> for ConstraintCounters {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let named = BTreeMap::<String, u64>::deserialize(d)?;
        let mut counters = ConstraintCounters::default();
        for (name, count) in &named {
            let c = Constraint::ALL
                .iter()
                .find(|c| c.name() == name)
                .ok_or_else(|| D::Error::custom(format!("unknown constraint {name:?}")))?;
            counters.counts[*c as usize] = *count;
        }
        if let Some(missing) = Constraint::ALL
            .iter()
            .find(|c| !named.contains_key(c.name()))
        {
            return Err(D::Error::custom(format!(
                "missing constraint {:?}",
                missing.name()
            )));
        }
        Ok(counters)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_constraint_has_its_own_slot() {
        let mut c = ConstraintCounters::default();
        for (i, k) in Constraint::ALL.iter().enumerate() {
            assert_eq!(*k as usize, i);
            for _ in 0..=i {
                c.record(*k);
            }
        }
        assert_eq!(c.get(Constraint::Separation), 1);
        assert_eq!(c.get(Constraint::ActionRange), 14);
        assert_eq!(c.total(), (1..=14).sum::<u64>());
    }
}
