//! Per-entity features read out of a flat observation (or joint observation-action) vector:
//! the bridge between the environment's layouts (`observe.rs`, field after field over every
//! user) and the shared networks of [`super::shared`], which see one row per user, task,
//! subchannel pair or UAV.
//!
//! A [`Gather`] is, for every entity `e` and feature `f`, a short weighted sum of input
//! positions: `x[e, f] = Σ_k w[e, f, k] · input[p[e, f, k]]`. Sums over a user's task slots,
//! means over subchannels or UAVs and positions relative to a UAV are all such sums. It is a
//! sparse matrix applied to every row of the batch, kept in compressed rows, with its
//! transpose beside it: the gradient of a gather is the transposed gather of the output's
//! gradient, so a critic reads the actions it is differentiated in through the same
//! mechanism. Both directions add their terms in a fixed order (the terms' order, and the
//! outputs' order for the transpose), so gradients are bit-reproducible.

use std::sync::Arc;

use candle_core::{CpuStorage, CustomOp1, Layout, Result, Shape, Tensor};

use super::adam::f32_values;

/// One feature's terms: `(input position, weight)`.
pub(crate) type Terms = Vec<(usize, f32)>;

/// A sparse map from `inputs` values to `outputs` values, in compressed rows: output `j` is
/// `Σ weight[k] · input[index[k]]` for `k` in `offsets[j]..offsets[j + 1]`.
#[derive(Debug)]
struct SparseMap {
    inputs: usize,
    outputs: usize,
    offsets: Vec<usize>,
    index: Vec<usize>,
    weight: Vec<f32>,
}

impl SparseMap {
    /// The transposed map, its rows' terms in ascending order of the original outputs.
    fn transposed(&self) -> SparseMap {
        let mut count = vec![0usize; self.inputs + 1];
        for &p in &self.index {
            count[p + 1] += 1;
        }
        for p in 0..self.inputs {
            count[p + 1] += count[p];
        }
        let offsets = count.clone();
        let mut next = count;
        let mut index = vec![0; self.index.len()];
        let mut weight = vec![0.0; self.index.len()];
        for j in 0..self.outputs {
            for k in self.offsets[j]..self.offsets[j + 1] {
                let p = self.index[k];
                index[next[p]] = j;
                weight[next[p]] = self.weight[k];
                next[p] += 1;
            }
        }
        SparseMap {
            inputs: self.outputs,
            outputs: self.inputs,
            offsets,
            index,
            weight,
        }
    }

    /// Applies the map to every row of `x` (`rows × inputs`, row-major).
    fn apply_rows(&self, x: &[f32], rows: usize) -> Vec<f32> {
        let mut out = vec![0.0f32; rows * self.outputs];
        for (xr, or) in x
            .chunks_exact(self.inputs)
            .zip(out.chunks_exact_mut(self.outputs))
        {
            for (j, o) in or.iter_mut().enumerate() {
                let terms = self.offsets[j]..self.offsets[j + 1];
                *o = self.index[terms.clone()]
                    .iter()
                    .zip(&self.weight[terms])
                    .fold(0.0, |acc, (&p, &w)| acc + w * xr[p]);
            }
        }
        out
    }
}

/// The candle operation of a [`SparseMap`] on `[batch, inputs]`, differentiable through its
/// transpose.
struct SparseOp {
    map: Arc<SparseMap>,
    transpose: Arc<SparseMap>,
}

impl CustomOp1 for SparseOp {
    fn name(&self) -> &'static str {
        "gather"
    }

    fn cpu_fwd(&self, storage: &CpuStorage, layout: &Layout) -> Result<(CpuStorage, Shape)> {
        let values = f32_values(self.name(), storage, layout)?;
        let (rows, width) = layout.shape().dims2()?;
        if width != self.map.inputs {
            candle_core::bail!("gather expects {} inputs, got {width}", self.map.inputs);
        }
        let out = self.map.apply_rows(values, rows);
        Ok((CpuStorage::F32(out), Shape::from((rows, self.map.outputs))))
    }

    fn bwd(&self, _arg: &Tensor, _res: &Tensor, grad_res: &Tensor) -> Result<Option<Tensor>> {
        let back = SparseOp {
            map: self.transpose.clone(),
            transpose: self.map.clone(),
        };
        Ok(Some(grad_res.contiguous()?.apply_op1(back)?))
    }
}

/// A fixed gather of `entities × features` values from inputs of `input_len` values.
#[derive(Debug, Clone)]
pub struct Gather {
    map: Arc<SparseMap>,
    transpose: Arc<SparseMap>,
    entities: usize,
    features: usize,
}

impl Gather {
    /// The gather whose feature `f` of entity `e` is `feature(e, f)`'s weighted sum.
    pub fn new(
        input_len: usize,
        entities: usize,
        features: usize,
        feature: impl Fn(usize, usize) -> Terms,
    ) -> Result<Gather> {
        let mut offsets = vec![0];
        let (mut index, mut weight) = (Vec::new(), Vec::new());
        for (e, f) in (0..entities).flat_map(|e| (0..features).map(move |f| (e, f))) {
            for (p, w) in feature(e, f) {
                if p >= input_len {
                    candle_core::bail!("gather position {p} beyond an input of {input_len}");
                }
                index.push(p);
                weight.push(w);
            }
            offsets.push(index.len());
        }
        let map = SparseMap {
            inputs: input_len,
            outputs: entities * features,
            offsets,
            index,
            weight,
        };
        Ok(Gather {
            transpose: Arc::new(map.transposed()),
            map: Arc::new(map),
            entities,
            features,
        })
    }

    /// The features `[batch, entities, features]` of inputs `[batch, input_len]`.
    pub fn apply(&self, input: &Tensor) -> Result<Tensor> {
        let batch = input.dim(0)?;
        let op = SparseOp {
            map: self.map.clone(),
            transpose: self.transpose.clone(),
        };
        input
            .contiguous()?
            .apply_op1(op)?
            .reshape((batch, self.entities, self.features))
    }
}

/// `count` positions from `start` in steps of `stride`, each weighted `weight`.
pub(crate) fn strided(start: usize, stride: usize, count: usize, weight: f32) -> Terms {
    (0..count).map(|k| (start + k * stride, weight)).collect()
}
