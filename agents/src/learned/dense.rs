//! The forward and backward passes of an [`Mlp`] written out by hand, into buffers kept
//! between updates: what the MADDPG update of the paper's networks runs
//! ([`super::dense_update`]) instead of candle's autograd.
//!
//! A layer is `pre = h·Wᵀ + b`, `h' = ReLU(pre)` (`tanh` or nothing after the last). Given
//! `∂L/∂out`, the backward pass walks the layers down with the kept outputs:
//! `δ = ∂L/∂pre` (times `1 − out²` through `tanh`, times `[h' > 0]` through ReLU),
//! `∂L/∂W = δᵀ·h`, `∂L/∂b = Σ_rows δ`, `∂L/∂h = δ·W`. It computes only what is asked — the
//! weights' gradients, or a block of the input's columns (the critic's gradient with respect to
//! one agent's action, which the actor's step follows), or both — where autograd computes every
//! gradient and materialises each in a new tensor. Every sum runs in a fixed order on one
//! thread except the products' (see [`super::product`]), so the result does not depend on the
//! thread count.

use candle_core::{Result, bail};

use super::adam::with_f32;
use super::nets::Mlp;
use super::product::{View, product_into};

/// One network's outputs, gradients and scratch, sized on first use and reused.
#[derive(Debug, Default)]
pub struct DensePass {
    rows: usize,
    /// Each layer's output, `[rows, out_l]`.
    outputs: Vec<Vec<f32>>,
    /// `∂L/∂pre` of each layer.
    deltas: Vec<Vec<f32>>,
    /// `∂L/∂W`, `∂L/∂b` of each layer, weight before bias (the order of [`Mlp::vars`]).
    grads: Vec<Vec<f32>>,
}

/// The buffers of the MADDPG update on these passes ([`super::dense_update`]), kept between
/// updates.
#[derive(Debug, Default)]
pub(crate) struct DenseScratch {
    /// `[batch, joint]`: every agent's observation, then every agent's stored action.
    pub(crate) joint: Vec<f32>,
    /// The same for the next states, with the target actors' actions.
    pub(crate) next_joint: Vec<f32>,
    /// `joint` with one agent's actions replaced by its actor's, and that agent's observations.
    pub(crate) played: Vec<f32>,
    pub(crate) own: Vec<f32>,
    /// The batch's rewards and `1 − done`.
    pub(crate) reward: Vec<f32>,
    pub(crate) not_done: Vec<f32>,
    /// The critic's targets and `∂L/∂Q`.
    pub(crate) y: Vec<f32>,
    pub(crate) d_q: Vec<f32>,
    /// `∂L/∂action` of the agent whose actor steps, and its demonstrated actions (a clone
    /// guide's).
    pub(crate) d_action: Vec<f32>,
    pub(crate) demo: Vec<f32>,
    /// The passes of the actor (and target actor) and of the critic (and target critic).
    pub(crate) actor: DensePass,
    pub(crate) critic: DensePass,
}

/// The gradient with respect to columns `start..start + width` of the input, `[rows, width]`.
pub struct InputColumns<'a> {
    /// The first column.
    pub start: usize,
    /// How many columns.
    pub width: usize,
    /// Where `∂L/∂input` of those columns is written.
    pub out: &'a mut Vec<f32>,
}

impl DensePass {
    /// The network's output `[rows, out]` for `input` `[rows, in]`, keeping every layer's.
    pub fn forward(&mut self, mlp: &Mlp, input: &[f32], rows: usize) -> Result<&[f32]> {
        let sizes = mlp.sizes();
        if sizes.len() < 2 || input.len() != rows * sizes[0] {
            bail!(
                "dense: {} inputs for {rows} rows of {}",
                input.len(),
                sizes[0]
            );
        }
        self.rows = rows;
        let layers = sizes.len() - 1;
        self.outputs.resize_with(layers, Vec::new);
        for (l, (w, b)) in mlp.layers().iter().enumerate() {
            let (fan_in, fan_out) = (sizes[l], sizes[l + 1]);
            let (before, rest) = self.outputs.split_at_mut(l);
            let h = before.last().map_or(input, |h| h.as_slice());
            let out = &mut rest[0];
            out.resize(rows * fan_out, 0.0);
            with_f32(b.as_tensor(), |b| {
                out.chunks_exact_mut(fan_out)
                    .for_each(|r| r.copy_from_slice(b));
            })?;
            with_f32(w.as_tensor(), |w| {
                product_into(
                    out,
                    View::rows(h, rows, fan_in),
                    View::rows(w, fan_out, fan_in).t(),
                    true,
                )
            })??;
            activate(out, l + 1 < layers, mlp.tanh_output());
        }
        Ok(self.forward_output())
    }

    /// The backward pass from `∂L/∂out` (`d_out`, `[rows, out]`) of the last
    /// [`DensePass::forward`] on `input`: the weights' gradients if `weights` (then in
    /// [`DensePass::grads`]), and the gradient of a block of the input's columns if asked.
    pub fn backward(
        &mut self,
        mlp: &Mlp,
        input: &[f32],
        d_out: &[f32],
        weights: bool,
        mut columns: Option<InputColumns<'_>>,
    ) -> Result<()> {
        let sizes = mlp.sizes();
        let layers = sizes.len() - 1;
        let rows = self.rows;
        if self.outputs.len() != layers || d_out.len() != rows * sizes[layers] {
            bail!("dense: a backward pass without its forward pass");
        }
        self.deltas.resize_with(layers, Vec::new);
        self.grads.resize_with(2 * layers, Vec::new);
        let last = &mut self.deltas[layers - 1];
        last.clear();
        last.extend_from_slice(d_out);
        if mlp.tanh_output() {
            for (d, y) in last.iter_mut().zip(&self.outputs[layers - 1]) {
                *d *= 1.0 - y * y;
            }
        }
        for (l, (w, _)) in mlp.layers().iter().enumerate().rev() {
            let (fan_in, fan_out) = (sizes[l], sizes[l + 1]);
            let h = if l == 0 { input } else { &self.outputs[l - 1] };
            if weights {
                let (dw, db) = pair(&mut self.grads, 2 * l);
                dw.resize(fan_out * fan_in, 0.0);
                let delta = View::rows(&self.deltas[l], rows, fan_out);
                product_into(dw, delta.t(), View::rows(h, rows, fan_in), false)?;
                column_sums(&self.deltas[l], fan_out, db);
            }
            with_f32(w.as_tensor(), |w| -> Result<()> {
                if l > 0 {
                    let (below, here) = self.deltas.split_at_mut(l);
                    let d_h = &mut below[l - 1];
                    d_h.resize(rows * fan_in, 0.0);
                    let delta = View::rows(&here[0], rows, fan_out);
                    product_into(d_h, delta, View::rows(w, fan_out, fan_in), false)?;
                    // Through the ReLU below: its output is positive where its input was.
                    for (d, h) in d_h.iter_mut().zip(&self.outputs[l - 1]) {
                        if *h <= 0.0 {
                            *d = 0.0;
                        }
                    }
                } else if let Some(c) = columns.as_mut() {
                    if c.start + c.width > fan_in {
                        bail!("dense: input columns beyond the network's {fan_in}");
                    }
                    c.out.resize(rows * c.width, 0.0);
                    let w_cols = View::columns(w, fan_out, fan_in, c.start, c.width);
                    let delta = View::rows(&self.deltas[0], rows, fan_out);
                    product_into(c.out, delta, w_cols, false)?;
                }
                Ok(())
            })??;
        }
        Ok(())
    }

    /// The output of the last [`DensePass::forward`].
    pub(crate) fn forward_output(&self) -> &[f32] {
        self.outputs.last().map_or(&[][..], |o| o.as_slice())
    }

    /// The weights' gradients of the last backward pass, in [`Mlp::vars`] order.
    pub fn grads(&self) -> &[Vec<f32>] {
        &self.grads
    }
}

/// Two consecutive buffers, mutably.
fn pair(v: &mut [Vec<f32>], i: usize) -> (&mut Vec<f32>, &mut Vec<f32>) {
    let (a, b) = v.split_at_mut(i + 1);
    (&mut a[i], &mut b[0])
}

/// `out[c] = Σ_r m[r, c]`, the rows added in order.
fn column_sums(m: &[f32], cols: usize, out: &mut Vec<f32>) {
    out.clear();
    out.resize(cols, 0.0);
    for row in m.chunks_exact(cols) {
        for (o, v) in out.iter_mut().zip(row) {
            *o += v;
        }
    }
}

/// ReLU between layers; `tanh` (or nothing) after the last.
fn activate(out: &mut [f32], hidden: bool, tanh_output: bool) {
    if hidden {
        out.iter_mut().for_each(|v| *v = v.max(0.0));
    } else if tanh_output {
        out.iter_mut().for_each(|v| *v = v.tanh());
    }
}
