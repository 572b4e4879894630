//! `small ⊕ big`: each row of `small` added to a run of consecutive rows of `big` — the sum the
//! shared networks' heads form when an entity's row (or the pooled context, or a bias) meets
//! every slot it is broadcast over, without materialising the broadcast copy.
//!
//! candle's `broadcast_add` does the same forward, but its backward reduces the gradient over
//! the broadcast dimensions with a generic strided fold, which was the largest single cost of
//! a shared-network MADDPG update; here the reduction is one pass over contiguous rows, the
//! rows of a run added in order (so the gradient is bit-reproducible).

use candle_core::{CpuStorage, CustomOp1, CustomOp2, Layout, Result, Shape, Tensor};

use super::adam::f32_values;

/// `out[g·r + k] = small[g] + big[g·r + k]` for `small [G, w]`, `big [G·r, w]`, `k < r`;
/// differentiable in both.
pub fn repeat_add(small: &Tensor, big: &Tensor) -> Result<Tensor> {
    let (groups, width) = small.dims2()?;
    let (rows, big_width) = big.dims2()?;
    if width != big_width || groups == 0 || !rows.is_multiple_of(groups) {
        candle_core::bail!(
            "repeat_add: [{groups}, {width}] cannot repeat over [{rows}, {big_width}]"
        );
    }
    small.contiguous()?.apply_op2(
        &big.contiguous()?,
        RepeatAdd {
            repeat: rows / groups,
        },
    )
}

/// The sums of every run of `repeat` consecutive rows of `x` (`[G·r, w]` → `[G, w]`), in order.
fn sum_runs(x: &[f32], width: usize, repeat: usize) -> Vec<f32> {
    let groups = x.len() / (width * repeat).max(1);
    let mut out = vec![0.0f32; groups * width];
    for (run, o) in x
        .chunks_exact(width * repeat)
        .zip(out.chunks_exact_mut(width))
    {
        for row in run.chunks_exact(width) {
            for (o, &v) in o.iter_mut().zip(row) {
                *o += v;
            }
        }
    }
    out
}

/// The forward operation, on contiguous `f32` operands.
struct RepeatAdd {
    repeat: usize,
}

impl CustomOp2 for RepeatAdd {
    fn name(&self) -> &'static str {
        "repeat_add"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (small, big) = (
            f32_values(self.name(), s1, l1)?,
            f32_values(self.name(), s2, l2)?,
        );
        let (_, width) = l1.shape().dims2()?;
        let mut out = big.to_vec();
        for (run, s) in out
            .chunks_exact_mut(width * self.repeat)
            .zip(small.chunks_exact(width))
        {
            for row in run.chunks_exact_mut(width) {
                for (o, &v) in row.iter_mut().zip(s) {
                    *o += v;
                }
            }
        }
        Ok((CpuStorage::F32(out), l2.shape().clone()))
    }

    fn bwd(
        &self,
        _small: &Tensor,
        _big: &Tensor,
        _res: &Tensor,
        grad_res: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let runs = SumRuns {
            repeat: self.repeat,
        };
        let grad_small = grad_res.contiguous()?.apply_op1_no_bwd(&runs)?;
        Ok((Some(grad_small), Some(grad_res.clone())))
    }
}

/// The backward's reduction: every run of `repeat` rows summed (`[G·r, w]` → `[G, w]`).
struct SumRuns {
    repeat: usize,
}

impl CustomOp1 for SumRuns {
    fn name(&self) -> &'static str {
        "sum_runs"
    }

    fn cpu_fwd(&self, s: &CpuStorage, l: &Layout) -> Result<(CpuStorage, Shape)> {
        let (rows, width) = l.shape().dims2()?;
        let sums = sum_runs(f32_values(self.name(), s, l)?, width, self.repeat);
        Ok((
            CpuStorage::F32(sums),
            Shape::from((rows / self.repeat, width)),
        ))
    }
}
