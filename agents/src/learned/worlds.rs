//! Batched evaluation's arithmetic: a layer over many independent worlds' stacked rows that
//! gives each world, bit for bit, what the layer gives its rows alone ([`Rows::Worlds`]), and
//! the one-batch path candle computes otherwise ([`Rows::Batch`], training's).
//!
//! gemm picks its kernel by the product's shape and each kernel sums in its own order, so a
//! product stacks only as many worlds as keep the kernel one world's rows get
//! ([`worlds_per_product`]). The products run on the calling thread and the bias and the
//! activation in plain loops with candle's arithmetic (`v + b`, `max(v, 0)`, `v.tanh()`):
//! candle runs the element-wise ops of large tensors on its own spinning thread pool, which
//! only fights a study's workers for the cores.

use candle_core::{Result, Tensor};

use super::adam::with_f32;
use super::product::{View, product_into_here};

/// Above this inner size gemm blocks the inner sum by the shape (its small-size path against
/// its `kernel_params`), so the vertical kernel may round a taller product otherwise.
const GEMM_ONE_PASS_INNER: usize = 512;
/// At most this many outputs (rows × columns), gemm multiplies our layout (a row-major input
/// by a transposed weight) by dot products, its horizontal kernel.
const GEMM_HORIZONTAL_OUTPUTS: usize = 16 * 16;

/// What the rows of a network's input are, which decides how its products are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rows {
    /// One batch (a training minibatch): one product over every row.
    Batch,
    /// The inputs of this many independent worlds, the same number of rows each, stacked in
    /// world order: each world's output is, bit for bit, what the network gives that world's
    /// rows alone.
    Worlds(usize),
}

/// The kernel gemm multiplies a row-major `[rows, inner]` by a transposed weight with, as
/// `gemm_common::gemm::gemm_basic_generic` picks it, in its order. Each sums in its own
/// order, and each sums an output alike whatever the other rows (the vertical one while the
/// inner sum is one block); `tests` checks every kind bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum GemmKernel {
    /// Few outputs: a dot product each.
    Horizontal,
    /// `inner ≤ 2`: output by output.
    Elementwise,
    /// One output column: a matrix–vector product.
    Column,
    /// One row: a vector–matrix product.
    Row,
    /// The blocked matrix kernel.
    Vertical,
}

pub(crate) fn gemm_kernel(rows: usize, inner: usize, outputs: usize) -> GemmKernel {
    if rows * outputs <= GEMM_HORIZONTAL_OUTPUTS {
        GemmKernel::Horizontal
    } else if inner <= 2 {
        GemmKernel::Elementwise
    } else if outputs <= 1 {
        GemmKernel::Column
    } else if rows <= 1 {
        GemmKernel::Row
    } else {
        GemmKernel::Vertical
    }
}

/// How many worlds of `rows` rows each one product may stack so that gemm rounds every world's
/// outputs as it does for that world alone: as many as keep its kernel (and, for the vertical
/// one, one inner block).
fn worlds_per_product(rows: usize, inner: usize, outputs: usize, worlds: usize) -> usize {
    match gemm_kernel(rows, inner, outputs) {
        GemmKernel::Horizontal => (GEMM_HORIZONTAL_OUTPUTS / (rows * outputs).max(1)).max(1),
        GemmKernel::Row => 1,
        GemmKernel::Vertical if inner > GEMM_ONE_PASS_INNER => 1,
        GemmKernel::Elementwise | GemmKernel::Column | GemmKernel::Vertical => worlds,
    }
}

/// `x · wt` for `x` `[rows, inner]`: candle's under [`Rows::Batch`]; under [`Rows::Worlds`]
/// as few calls over consecutive worlds as round each world as alone
/// ([`worlds_per_product`]), on this thread (the worlds' callers keep the cores busy).
pub(crate) fn product(x: &Tensor, wt: &Tensor, rows: Rows) -> Result<Tensor> {
    let Rows::Worlds(worlds) = rows else {
        return x.matmul(wt);
    };
    let values = worlds_product(x, wt, worlds)?;
    Tensor::from_vec(values, (x.dim(0)?, wt.dim(1)?), x.device())
}

/// [`product`] over `worlds` worlds' rows, its values row-major.
fn worlds_product(x: &Tensor, wt: &Tensor, worlds: usize) -> Result<Vec<f32>> {
    let (total, inner) = x.dims2()?;
    if worlds == 0 || total % worlds != 0 {
        candle_core::bail!("{total} rows are not {worlds} worlds' rows");
    }
    let per_world = total / worlds;
    let outputs = wt.dim(1)?;
    if per_world == 0 || inner == 0 || outputs == 0 {
        return x.matmul(wt)?.flatten_all()?.to_vec1::<f32>();
    }
    let stack = worlds_per_product(per_world, inner, outputs, worlds);
    let (x, w) = (x.contiguous()?, wt.t()?.contiguous()?);
    let mut out = vec![0.0f32; total * outputs];
    with_f32(&x, |x| {
        with_f32(&w, |w| {
            let weights = View::rows(w, outputs, inner).t();
            (out.chunks_mut(stack * per_world * outputs))
                .zip(x.chunks(stack * per_world * inner))
                .try_for_each(|(dst, x)| {
                    let rows = x.len() / inner.max(1);
                    product_into_here(dst, View::rows(x, rows, inner), weights)
                })
        })
    })???;
    Ok(out)
}

/// A layer's activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Activation {
    /// `max(v, 0)`, between layers.
    Relu,
    /// `tanh`, after an actor's last layer.
    Tanh,
    /// None, after another network's last layer.
    Identity,
}

impl Activation {
    /// On a candle tensor, by candle.
    fn on_tensor(self, t: Tensor) -> Result<Tensor> {
        match self {
            Activation::Relu => t.relu(),
            Activation::Tanh => t.tanh(),
            Activation::Identity => Ok(t),
        }
    }

    /// On values in place, as candle computes it.
    fn in_place(self, values: &mut [f32]) {
        match self {
            Activation::Relu => values.iter_mut().for_each(|v| *v = v.max(0.0)),
            Activation::Tanh => values.iter_mut().for_each(|v| *v = v.tanh()),
            Activation::Identity => {}
        }
    }
}

/// `act(h · wt + b)`, `b` added to every row.
pub(crate) fn layer(
    h: &Tensor,
    wt: &Tensor,
    b: &Tensor,
    rows: Rows,
    act: Activation,
) -> Result<Tensor> {
    let Rows::Worlds(worlds) = rows else {
        return act.on_tensor(h.matmul(wt)?.broadcast_add(b)?);
    };
    let outputs = wt.dim(1)?;
    let mut values = worlds_product(h, wt, worlds)?;
    with_f32(&b.contiguous()?, |b| {
        for row in values.chunks_exact_mut(outputs.max(1)) {
            row.iter_mut().zip(b).for_each(|(v, &b)| *v += b);
        }
    })?;
    act.in_place(&mut values);
    Tensor::from_vec(values, (h.dim(0)?, outputs), h.device())
}

/// `act(t)`, by candle under [`Rows::Batch`], in a plain loop under [`Rows::Worlds`].
pub(crate) fn activate(t: Tensor, rows: Rows, act: Activation) -> Result<Tensor> {
    if rows == Rows::Batch || act == Activation::Identity {
        return act.on_tensor(t);
    }
    let mut values = t.flatten_all()?.to_vec1::<f32>()?;
    act.in_place(&mut values);
    Tensor::from_vec(values, t.shape(), t.device())
}
