//! Multi-layer perceptrons on candle, initialised from a seeded stream.
//!
//! candle's CPU random initialisers cannot be seeded, so every weight is drawn here, from the
//! `"init"` stream, layer after layer in order (weights, then biases): PyTorch's default for a
//! linear layer, uniform in `±1/√fan_in`. The variables are kept in that order (never in a
//! `HashMap`), so every traversal — updates, averaging, saving — is deterministic.
//!
//! That is also why `candle-nn` is not a dependency: its `Linear` layers are built through a
//! `VarBuilder` over a `VarMap`, a `HashMap` of names whose initialisers draw from candle's
//! unseeded generator. A layer here is the same two tensors and one `matmul` + `broadcast_add`.

use candle_core::{DType, Device, Result, Tensor, Var};
use ntnsim_engine::StreamRng;
use rand::RngExt;

use super::repeat_add::repeat_add;
pub use super::worlds::Rows;
use super::worlds::{Activation, activate, layer, product};

/// A fully connected network: ReLU between layers, `tanh` on the output of an actor.
#[derive(Debug, Clone)]
pub struct Mlp {
    /// `(weight [out, in], bias [out])` per layer.
    layers: Vec<(Var, Var)>,
    tanh_output: bool,
}

fn uniform(rng: &mut StreamRng, n: usize, bound: f32) -> Vec<f32> {
    (0..n)
        .map(|_| (rng.random::<f32>() * 2.0 - 1.0) * bound)
        .collect()
}

impl Mlp {
    /// A network with layer sizes `sizes` (input first), weights drawn from `rng`.
    pub fn new(sizes: &[usize], tanh_output: bool, rng: &mut StreamRng) -> Result<Mlp> {
        let mut layers = Vec::with_capacity(sizes.len().saturating_sub(1));
        for w in sizes.windows(2) {
            let (fan_in, fan_out) = (w[0], w[1]);
            let bound = 1.0 / (fan_in.max(1) as f32).sqrt();
            let weight = Tensor::from_vec(
                uniform(rng, fan_in * fan_out, bound),
                (fan_out, fan_in),
                &Device::Cpu,
            )?;
            let bias = Tensor::from_vec(uniform(rng, fan_out, bound), fan_out, &Device::Cpu)?;
            layers.push((Var::from_tensor(&weight)?, Var::from_tensor(&bias)?));
        }
        Ok(Mlp {
            layers,
            tanh_output,
        })
    }

    /// The network applied to a batch `[batch, in]`.
    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        self.forward_rows(x, Rows::Batch)
    }

    /// [`Mlp::forward`] on rows that are what `rows` says.
    pub fn forward_rows(&self, x: &Tensor, rows: Rows) -> Result<Tensor> {
        self.layers_from(0, x.clone(), rows)
    }

    /// Layers `first..` applied to `h`, the input of layer `first`.
    fn layers_from(&self, first: usize, mut h: Tensor, rows: Rows) -> Result<Tensor> {
        for (i, (w, b)) in self.layers.iter().enumerate().skip(first) {
            h = layer(
                &h,
                &w.as_tensor().t()?,
                b.as_tensor(),
                rows,
                self.activation(i),
            )?;
        }
        Ok(h)
    }

    /// The network over an input given as blocks of rows `[rows_i, width_i]`, their widths
    /// side by side making the input: e.g. the context (a row per sample), an entity's row (a
    /// row per sample and entity), a slot's own features (a row per sample, entity and slot).
    /// Each coarser block's rows stand for runs of consecutive rows of the next finer one
    /// (row-major order), and the output has the finest block's rows: it is
    /// [`Mlp::forward`] on the concatenated, repeated rows. The first layer multiplies each
    /// block once and adds the products run by run (`repeat_add`), so an entity's row is
    /// multiplied once, not once for each of its slots (the same sum rounded in another
    /// order; no repeated copy is made, forward or backward).
    pub fn forward_blocks(&self, blocks: &[&Tensor]) -> Result<Tensor> {
        self.forward_blocks_rows(blocks, Rows::Batch)
    }

    /// [`Mlp::forward_blocks`] on blocks whose rows are what `rows` says (every block the same
    /// worlds').
    pub fn forward_blocks_rows(&self, blocks: &[&Tensor], rows: Rows) -> Result<Tensor> {
        let Some((w, b)) = self.layers.first() else {
            candle_core::bail!("a network without layers");
        };
        let w = w.as_tensor();
        let mut start = 0;
        let mut products = Vec::with_capacity(blocks.len());
        for x in blocks {
            let (block_rows, width) = x.dims2()?;
            let columns = w.narrow(1, start, width)?.contiguous()?;
            products.push((block_rows, product(x, &columns.t()?, rows)?));
            start += width;
        }
        if start != w.dim(1)? {
            candle_core::bail!("a network of {} inputs given {start}", w.dim(1)?);
        }
        // Coarsest first: the bias (one row), then ever finer blocks.
        products.sort_by_key(|(block_rows, _)| *block_rows);
        let mut pre = b.as_tensor().unsqueeze(0)?;
        for (_, p) in &products {
            pre = repeat_add(&pre, p)?;
        }
        self.layers_from(1, activate(pre, rows, self.activation(0))?, rows)
    }

    /// Layer `i`'s activation: ReLU between layers, `tanh` (or nothing) after the last.
    fn activation(&self, i: usize) -> Activation {
        if i + 1 < self.layers.len() {
            Activation::Relu
        } else if self.tanh_output {
            Activation::Tanh
        } else {
            Activation::Identity
        }
    }

    /// A network from saved tensors `(weight, bias)` per layer.
    pub fn from_tensors(layers: Vec<(Tensor, Tensor)>, tanh_output: bool) -> Result<Mlp> {
        let layers = layers
            .into_iter()
            .map(|(w, b)| Ok((Var::from_tensor(&w)?, Var::from_tensor(&b)?)))
            .collect::<Result<_>>()?;
        Ok(Mlp {
            layers,
            tanh_output,
        })
    }

    /// The layers, `(weight [out, in], bias [out])` each, input first.
    pub fn layers(&self) -> &[(Var, Var)] {
        &self.layers
    }

    /// Whether the output goes through `tanh`.
    pub fn tanh_output(&self) -> bool {
        self.tanh_output
    }

    /// Every variable, layer by layer, weight before bias.
    pub fn vars(&self) -> Vec<&Var> {
        self.layers.iter().flat_map(|(w, b)| [w, b]).collect()
    }

    /// Sets the last layer's weights and bias to zero (its output is then 0, or tanh 0 = 0).
    pub(crate) fn zero_output_layer(&self) -> Result<()> {
        if let Some((w, b)) = self.layers.last() {
            w.set(&w.as_tensor().zeros_like()?)?;
            b.set(&b.as_tensor().zeros_like()?)?;
        }
        Ok(())
    }

    /// Variables with names `"{prefix}.{layer}.weight"` / `".bias"`, in order.
    pub(crate) fn named_vars(&self, prefix: &str) -> Vec<(String, &Var)> {
        self.layers
            .iter()
            .enumerate()
            .flat_map(|(i, (w, b))| {
                [
                    (format!("{prefix}.{i}.weight"), w),
                    (format!("{prefix}.{i}.bias"), b),
                ]
            })
            .collect()
    }

    /// A deep copy (new variables with the same values), e.g. a target network.
    pub(crate) fn duplicate(&self) -> Result<Mlp> {
        let layers = self
            .layers
            .iter()
            .map(|(w, b)| {
                Ok((
                    Var::from_tensor(&w.as_tensor().copy()?)?,
                    Var::from_tensor(&b.as_tensor().copy()?)?,
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Mlp {
            layers,
            tanh_output: self.tanh_output,
        })
    }

    /// `self ← τ·source + (1 − τ)·self`, variable by variable (the soft target update).
    pub fn soft_update_from(&self, source: &Mlp, tau: f64) -> Result<()> {
        for (t, s) in self.vars().into_iter().zip(source.vars()) {
            t.as_tensor()
                .inplace_op2(s.as_tensor(), &SoftUpdate { tau })?;
        }
        Ok(())
    }

    /// The sizes of the layers' inputs and outputs.
    pub fn sizes(&self) -> Vec<usize> {
        let mut s: Vec<usize> = self
            .layers
            .first()
            .map(|(w, _)| vec![w.as_tensor().dims()[1]])
            .unwrap_or_default();
        s.extend(self.layers.iter().map(|(w, _)| w.as_tensor().dims()[0]));
        s
    }

    /// Every value, in variable order (for tests and fingerprints of weights).
    pub fn flat_values(&self) -> Result<Vec<f32>> {
        let mut out = Vec::new();
        for v in self.vars() {
            out.extend(
                v.as_tensor()
                    .flatten_all()?
                    .to_dtype(DType::F32)?
                    .to_vec1::<f32>()?,
            );
        }
        Ok(out)
    }
}

/// `target ← τ·source + (1 − τ)·target`, in place over the target's storage.
struct SoftUpdate {
    tau: f64,
}

impl candle_core::InplaceOp2 for SoftUpdate {
    fn name(&self) -> &'static str {
        "soft_update"
    }

    fn cpu_fwd(
        &self,
        t: &mut candle_core::CpuStorage,
        lt: &candle_core::Layout,
        s: &candle_core::CpuStorage,
        ls: &candle_core::Layout,
    ) -> Result<()> {
        let (t, s) = super::adam::f32_operands(self.name(), t, lt, s, ls)?;
        // The same arithmetic as candle's `s·τ + t·(1 − τ)` on f32 tensors: each product
        // rounded to f32, then the sum.
        let (a, b) = (self.tau as f32, (1.0 - self.tau) as f32);
        for (t, &s) in t.iter_mut().zip(s) {
            *t = s * a + *t * b;
        }
        Ok(())
    }
}
