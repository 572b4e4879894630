//! One CPU's slot (MODEL.md "The slot's allocation problem", computing; C5, C6): the bits
//! each task computes, maximising their worth.
//!
//! ```text
//! maximise  Σ_m v_m x_m   over  0 ≤ x_m ≤ a_m,  Σ_m x_m ≤ C
//! ```
//!
//! with `v_m` the worth of one of task `m`'s bits, `a_m` the bits it has at that CPU this
//! slot and `C` the bits the CPU computes in a slot (its cycles over its cycles per bit, one
//! constant per CPU, so worth per cycle orders as worth per bit). This is a fractional
//! knapsack, a linear program whose optimum is the fill in decreasing worth: a CPU never
//! shares in proportion. In `Fixed` mode a task computes whole (`x_m ∈ {0, a_m}`); every
//! whole task there is one task's size, so the same fill, skipping what does not fit, is the
//! 0/1 optimum too. The optimum never falls when `C` grows (a property test).

/// One task at the CPU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CpuItem {
    /// `v_m`: the worth of one bit.
    pub(crate) worth_per_bit: f64,
    /// `a_m`: the bits it may compute this slot.
    pub(crate) bits: f64,
}

/// Fills `capacity_bits` in decreasing worth (ties to the lower index): `taken[i]` the bits
/// item `i` computes, whole items only if `whole`. `order` is scratch.
pub(crate) fn fill(
    items: &[CpuItem],
    capacity_bits: f64,
    whole: bool,
    order: &mut Vec<usize>,
    taken: &mut Vec<f64>,
) {
    order.clear();
    order.extend(0..items.len());
    order.sort_by(|&a, &b| {
        items[b]
            .worth_per_bit
            .total_cmp(&items[a].worth_per_bit)
            .then(a.cmp(&b))
    });
    taken.clear();
    taken.resize(items.len(), 0.0);
    let mut left = capacity_bits.max(0.0);
    for &i in order.iter() {
        let bits = items[i].bits.max(0.0);
        if bits <= 0.0 || left <= 0.0 {
            continue;
        }
        let x = if whole {
            if bits > left {
                continue;
            }
            bits
        } else {
            bits.min(left)
        };
        taken[i] = x;
        left -= x;
    }
}

/// The worth of an allocation.
#[cfg(test)]
pub(crate) fn worth(items: &[CpuItem], taken: &[f64]) -> f64 {
    items
        .iter()
        .zip(taken)
        .map(|(i, &x)| i.worth_per_bit * x)
        .sum()
}
