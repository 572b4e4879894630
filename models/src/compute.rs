//! Computing at the UAVs and at the HAP (MODEL.md, "Computing"; the paper's C5, C6).
//!
//! Actions are decoded from `[-1, 1]`: a share is `(a + 1)/2`, a binary choice is `a ≥ 0`.
//! - UAV (C5): of the bits `α_k` that arrived from task `k` this slot, the share `θ_k` is
//!   computed at once, costing `θ_k c_u α_k` cycles; if `Σ θ_k c_u α_k` exceeds `C_u^max` the
//!   shares are scaled down in proportion. The rest is buffered for the HAP.
//! - HAP (C6): the shares `η_k` over the tasks in its queue sum to at most 1 (scaled down in
//!   proportion otherwise); task `k` gets `η_k C_HAP` cycles, i.e. `η_k C_HAP / c_HAP` bits,
//!   at most what it has queued. **Decision**: the queue includes earlier slots' bits.
//! - Fixed mode (the paper's Baseline 2): shares are binary and a task is computed whole at
//!   one node: a UAV computes a task only if all of it fits its remaining cycles, the HAP
//!   gives its whole CPU to one task.
//!
//! Bits are integers: a share of bits is rounded down, so cycles are never over-spent and
//! bits are conserved exactly.

use serde::{Deserialize, Serialize};

use crate::counters::{Constraint, ConstraintCounters};

/// A processor's capacity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cpu {
    /// Cycles available per slot (`C^max`).
    pub cycles_per_slot: f64,
    /// Cycles needed per bit of task (`c`).
    pub cycles_per_bit: f64,
}

impl Cpu {
    /// The paper's UAV: 1e9 cycles per slot, 200 cycles per bit.
    pub(crate) const PAPER_UAV: Cpu = Cpu {
        cycles_per_slot: 1e9,
        cycles_per_bit: 200.0,
    };
    /// The paper's HAP: 5e9 cycles per slot, 500 cycles per bit.
    pub(crate) const PAPER_HAP: Cpu = Cpu {
        cycles_per_slot: 5e9,
        cycles_per_bit: 500.0,
    };

    /// Bits it can compute in one slot.
    pub fn bits_per_slot(&self) -> f64 {
        self.cycles_per_slot / self.cycles_per_bit
    }

    /// Reads a CPU whose missing fields take `default`'s values: the UAV's and the HAP's
    /// defaults differ, so the field that holds the CPU says which (`deserialize_with`).
    fn deserialize_or<'de, D: serde::Deserializer<'de>>(
        d: D,
        default: Cpu,
    ) -> Result<Cpu, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Partial {
            cycles_per_slot: Option<f64>,
            cycles_per_bit: Option<f64>,
        }
        let p = Partial::deserialize(d)?;
        Ok(Cpu {
            cycles_per_slot: p.cycles_per_slot.unwrap_or(default.cycles_per_slot),
            cycles_per_bit: p.cycles_per_bit.unwrap_or(default.cycles_per_bit),
        })
    }

    /// A UAV's CPU, missing fields from [`Cpu::PAPER_UAV`].
    pub(crate) fn deserialize_uav<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Cpu, D::Error> {
        Cpu::deserialize_or(d, Cpu::PAPER_UAV)
    }

    /// The HAP's CPU, missing fields from [`Cpu::PAPER_HAP`].
    pub(crate) fn deserialize_hap<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Cpu, D::Error> {
        Cpu::deserialize_or(d, Cpu::PAPER_HAP)
    }
}

/// Decodes a share from an action value in `[-1, 1]`.
///
/// ```
/// use ntnsim_models::compute::decode_share;
/// assert_eq!(decode_share(-1.0), 0.0);
/// assert_eq!(decode_share(0.0), 0.5);
/// assert_eq!(decode_share(3.0), 1.0); // out of range is clipped (and the env counts it)
/// ```
#[inline]
pub fn decode_share(action: f64) -> f64 {
    ((action + 1.0) / 2.0).clamp(0.0, 1.0)
}

/// The action value that decodes to `share` (clipped into `[0, 1]`): the inverse of
/// [`decode_share`].
///
/// ```
/// use ntnsim_models::compute::{decode_share, encode_share};
/// assert_eq!(encode_share(0.0), -1.0);
/// assert_eq!(encode_share(0.75), 0.5);
/// assert_eq!(decode_share(f64::from(encode_share(0.25))), 0.25);
/// ```
#[inline]
pub fn encode_share(share: f64) -> f32 {
    (2.0 * share.clamp(0.0, 1.0) - 1.0) as f32
}

/// Decodes a binary choice: 1 where the value is `≥ 0`.
#[inline]
pub fn decode_binary(action: f64) -> bool {
    action >= 0.0
}

/// Decodes a task's CPU share in `mode`: the share itself when tasks may be split, all or
/// nothing (a binary choice) in `Fixed` mode.
#[inline]
pub fn decode_task_share(mode: TransmissionMode, action: f64) -> f64 {
    match mode {
        TransmissionMode::Elastic => decode_share(action),
        TransmissionMode::Fixed => f64::from(u8::from(decode_binary(action))),
    }
}

/// Whether tasks may be split (the paper's proposal) or move and compute whole (Baseline 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TransmissionMode {
    /// Any part of a task in any slot, at any node.
    #[default]
    Elastic,
    /// A task is sent whole within one slot and computed whole at one node.
    Fixed,
}

/// C5 at one UAV: given the bits `arrived[k]` of each task this slot and the shares
/// `shares[k]` (already decoded), writes the bits computed at once into `computed[k]`.
/// In Fixed mode a share is 0 or 1 and a task is taken whole only while it fits, in the
/// given order (the caller's priority).
pub(crate) fn uav_compute(
    cpu: &Cpu,
    mode: TransmissionMode,
    arrived: &[u64],
    shares: &[f64],
    computed: &mut [u64],
    counters: &mut ConstraintCounters,
) {
    debug_assert!(arrived.len() == shares.len() && shares.len() == computed.len());
    match mode {
        TransmissionMode::Elastic => {
            let wanted: f64 = arrived
                .iter()
                .zip(shares)
                .map(|(&a, &s)| s * a as f64)
                .sum();
            let capacity = cpu.bits_per_slot();
            let scale = if wanted * cpu.cycles_per_bit > cpu.cycles_per_slot {
                counters.record(Constraint::UavCpu);
                capacity / wanted
            } else {
                1.0
            };
            for ((c, &a), &s) in computed.iter_mut().zip(arrived).zip(shares) {
                *c = ((s * scale * a as f64).floor() as u64).min(a);
            }
            // Rounding each share down can leave whole bits of capacity unused; never more
            // than the capacity (over-subscribed) or than was asked (not) is spent, but for
            // the rounding of the sums themselves.
            let spent = computed.iter().sum::<u64>() as f64;
            debug_assert!(
                spent <= capacity.min(wanted) * (1.0 + 1e-9) + 1e-9,
                "{spent} bits computed, capacity {capacity}, asked {wanted}"
            );
        }
        TransmissionMode::Fixed => {
            let mut left = cpu.cycles_per_slot;
            for ((c, &a), &s) in computed.iter_mut().zip(arrived).zip(shares) {
                *c = 0;
                if s >= 0.5 && a > 0 {
                    let need = a as f64 * cpu.cycles_per_bit;
                    if need <= left {
                        left -= need;
                        *c = a;
                    } else {
                        counters.record(Constraint::UavCpu);
                    }
                }
            }
        }
    }
}

/// C6's projection of the HAP's shares in the Elastic mode, given their sum `total`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HapShareScale {
    /// The factor every share is multiplied by: `1/total` when the shares sum to more than
    /// one (counted as a [`Constraint::HapCpu`] clip), else 1.
    pub factor: f64,
    /// The fraction of the HAP's CPU the scaled shares use, `min(total, 1)`.
    pub used: f64,
}

/// C6: shares whose sum `total` exceeds one are scaled down in proportion (and the clip is
/// counted); the one home of the rule, for the slotted HAP and its fluid in event timing.
///
/// ```
/// use ntnsim_models::compute::scale_hap_shares;
/// use ntnsim_models::counters::ConstraintCounters;
/// let mut c = ConstraintCounters::default();
/// // η = 0.8 + 0.8 = 1.6: each scaled by 1/1.6 = 0.625, the whole CPU used.
/// let s = scale_hap_shares(1.6, &mut c);
/// assert_eq!((s.factor, s.used), (0.625, 1.0));
/// assert_eq!(scale_hap_shares(0.5, &mut c).used, 0.5);
/// ```
pub fn scale_hap_shares(total: f64, counters: &mut ConstraintCounters) -> HapShareScale {
    if total > 1.0 {
        counters.record(Constraint::HapCpu);
        HapShareScale {
            factor: 1.0 / total,
            used: 1.0,
        }
    } else {
        HapShareScale {
            factor: 1.0,
            used: total,
        }
    }
}

/// C6 at the HAP: given each queued task's bits `queued[k]` and its share `shares[k]`
/// (already decoded), writes the bits computed this slot into `computed[k]`. In Fixed mode
/// the whole CPU goes to the first task whose share is 1.
pub(crate) fn hap_compute(
    cpu: &Cpu,
    mode: TransmissionMode,
    queued: &[u64],
    shares: &[f64],
    computed: &mut [u64],
    counters: &mut ConstraintCounters,
) {
    debug_assert!(queued.len() == shares.len() && shares.len() == computed.len());
    let capacity = cpu.bits_per_slot();
    match mode {
        TransmissionMode::Elastic => {
            let scale = scale_hap_shares(shares.iter().sum(), counters).factor;
            for ((c, &q), &s) in computed.iter_mut().zip(queued).zip(shares) {
                *c = ((s * scale * capacity).floor() as u64).min(q);
            }
        }
        TransmissionMode::Fixed => {
            let mut taken = false;
            for ((c, &q), &s) in computed.iter_mut().zip(queued).zip(shares) {
                *c = 0;
                if s >= 0.5 && q > 0 {
                    if taken {
                        counters.record(Constraint::HapCpu);
                    } else {
                        taken = true;
                        *c = (capacity.floor() as u64).min(q);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uav_shares_are_scaled_to_its_capacity() {
        // Two tasks delivered 4 Mbit each, θ = 1 and 0.5: wanted 6 Mbit × 200 = 1.2e9 cycles
        // > 1e9, so the shares scale by (5e6 bits capacity) / 6e6 = 5/6: computed 3 333 333
        // and 1 666 666 bits (rounded down); 9.99999e8 cycles used.
        let mut counters = ConstraintCounters::default();
        let mut computed = [0; 2];
        uav_compute(
            &Cpu::PAPER_UAV,
            TransmissionMode::Elastic,
            &[4_000_000, 4_000_000],
            &[1.0, 0.5],
            &mut computed,
            &mut counters,
        );
        assert_eq!(computed, [3_333_333, 1_666_666]);
        assert_eq!(counters.get(Constraint::UavCpu), 1);
    }

    #[test]
    fn hap_shares_over_one_are_normalised() {
        // η = 0.8 and 0.8 sum to 1.6: scaled to 0.5 each of 1e7 bits per slot (5e9 / 500):
        // 5e6 bits each, but task 0 has only 2e6 queued.
        let mut counters = ConstraintCounters::default();
        let mut computed = [0; 2];
        hap_compute(
            &Cpu::PAPER_HAP,
            TransmissionMode::Elastic,
            &[2_000_000, 9_000_000],
            &[0.8, 0.8],
            &mut computed,
            &mut counters,
        );
        assert_eq!(computed, [2_000_000, 5_000_000]);
        assert_eq!(counters.get(Constraint::HapCpu), 1);
    }

    #[test]
    fn fixed_mode_is_all_or_nothing() {
        let mut counters = ConstraintCounters::default();
        let mut computed = [0; 3];
        // UAV: 5e6 bits per slot. Task 0 (3e6) fits, task 1 (3e6) no longer does, task 2 has θ = 0.
        uav_compute(
            &Cpu::PAPER_UAV,
            TransmissionMode::Fixed,
            &[3_000_000, 3_000_000, 1_000],
            &[1.0, 1.0, 0.0],
            &mut computed,
            &mut counters,
        );
        assert_eq!(computed, [3_000_000, 0, 0]);
        // HAP: only the first task with η = 1 is served, with the whole CPU (1e7 bits).
        hap_compute(
            &Cpu::PAPER_HAP,
            TransmissionMode::Fixed,
            &[10_000_000, 10_000_000],
            &[1.0, 1.0],
            &mut computed[..2],
            &mut counters,
        );
        assert_eq!(&computed[..2], &[10_000_000, 0]);
        assert_eq!(counters.get(Constraint::UavCpu), 1);
        assert_eq!(counters.get(Constraint::HapCpu), 1);
    }
}
