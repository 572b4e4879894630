//! Per-entity features read out of a flat observation (or joint observation-action) vector:
//! the bridge between the environment's layouts (`observe.rs`, field after field over every
//! user) and the shared networks of [`super::shared`], which see one row per user, task,
//! subchannel pair or UAV.
//!
//! A [`Gather`] is, for every entity `e` and feature `f`, a short weighted sum of input
//! positions: `x[e, f] = Σ_k w[e, f, k] · input[p[e, f, k]]`. Sums over a user's task slots,
//! means over subchannels or UAVs and positions relative to a UAV are all such sums, and
//! candle differentiates `index_select` and the product, so a critic reads the actions it is
//! differentiated in through the same mechanism. Unused terms point at a padding column
//! of zeros appended to the input.

use candle_core::{D, Device, Result, Tensor};

/// One feature's terms: `(input position, weight)`.
pub type Terms = Vec<(usize, f32)>;

/// A fixed gather of `entities × features` values from inputs of `input_len` values.
#[derive(Debug, Clone)]
pub struct Gather {
    index: Tensor,
    weight: Tensor,
    entities: usize,
    features: usize,
    terms: usize,
    input_len: usize,
}

impl Gather {
    /// The gather whose feature `f` of entity `e` is `feature(e, f)`'s weighted sum.
    pub fn new(
        input_len: usize,
        entities: usize,
        features: usize,
        feature: impl Fn(usize, usize) -> Terms,
    ) -> Result<Gather> {
        let all: Vec<Terms> = (0..entities)
            .flat_map(|e| (0..features).map(move |f| (e, f)))
            .map(|(e, f)| feature(e, f))
            .collect();
        let terms = all.iter().map(Vec::len).max().unwrap_or(0).max(1);
        let mut index = Vec::with_capacity(all.len() * terms);
        let mut weight = Vec::with_capacity(all.len() * terms);
        for t in &all {
            for k in 0..terms {
                let (p, w) = t.get(k).copied().unwrap_or((input_len, 0.0));
                if p > input_len {
                    candle_core::bail!("gather position {p} beyond an input of {input_len}");
                }
                index.push(p as u32);
                weight.push(w);
            }
        }
        let n = index.len();
        Ok(Gather {
            index: Tensor::from_vec(index, n, &Device::Cpu)?,
            weight: Tensor::from_vec(weight, (entities, features, terms), &Device::Cpu)?,
            entities,
            features,
            terms,
            input_len,
        })
    }

    /// The inputs `[batch, input_len]` padded with the zero column every unused term reads.
    pub fn pad(input: &Tensor) -> Result<Tensor> {
        let batch = input.dim(0)?;
        let zero = Tensor::zeros((batch, 1), input.dtype(), input.device())?;
        Tensor::cat(&[input, &zero], 1)
    }

    /// The features `[batch, entities, features]` of padded inputs `[batch, input_len + 1]`.
    pub fn apply(&self, padded: &Tensor) -> Result<Tensor> {
        let batch = padded.dim(0)?;
        if padded.dim(1)? != self.input_len + 1 {
            candle_core::bail!(
                "gather expects {} inputs (plus padding), got {}",
                self.input_len,
                padded.dim(1)? as i64 - 1
            );
        }
        padded
            .index_select(&self.index, 1)?
            .reshape((batch, self.entities, self.features, self.terms))?
            .broadcast_mul(&self.weight)?
            .sum(D::Minus1)
    }
}

/// `count` positions from `start` in steps of `stride`, each weighted `weight`.
pub fn strided(start: usize, stride: usize, count: usize, weight: f32) -> Terms {
    (0..count).map(|k| (start + k * stride, weight)).collect()
}
