//! The learned index's network: one small MLP, `inputs → hidden (tanh) → 4`, the four
//! outputs the task's score at the radio, the UAV's CPU and the HAP's CPU, and its pull on
//! the UAV's motion. Plain `f64`
//! arithmetic in a fixed order (no candle: a forward pass is a few hundred multiply-adds per
//! task, and evolution strategies need no gradient), so its scores are the same bits on every
//! machine and thread count.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::features::INPUTS;
use crate::planner::Stage;

/// Outputs: one score per [`Stage`].
pub(crate) const OUTPUTS: usize = 4;

/// The network: its width and its weights, laid out `W1 [hidden × INPUTS]`, `b1 [hidden]`,
/// `W2 [OUTPUTS × hidden]`, `b2 [OUTPUTS]` (row-major).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexNet {
    /// Hidden units.
    pub hidden: usize,
    /// Every weight, in the layout above.
    pub weights: Vec<f64>,
}

impl IndexNet {
    /// The number of weights of a network `hidden` wide.
    pub fn weight_count(hidden: usize) -> usize {
        hidden * INPUTS + hidden + OUTPUTS * hidden + OUTPUTS
    }

    /// A fresh network: the hidden layer `N(0, 1/INPUTS)`, the output layer `N(0, 0.01/hidden)`
    /// (a fresh network's scores are small, its order near greedy's tie order), biases 0.
    pub fn random(hidden: usize, rng: &mut impl Rng) -> IndexNet {
        let mut weights = vec![0.0; IndexNet::weight_count(hidden)];
        let first = hidden * INPUTS;
        let second = first + hidden;
        let scale_in = (1.0 / INPUTS as f64).sqrt();
        let scale_out = (0.01 / hidden.max(1) as f64).sqrt();
        for w in &mut weights[..first] {
            *w = scale_in * {
                let x: f64 = StandardNormal.sample(rng);
                x
            };
        }
        for w in &mut weights[second..second + OUTPUTS * hidden] {
            *w = scale_out * {
                let x: f64 = StandardNormal.sample(rng);
                x
            };
        }
        IndexNet { hidden, weights }
    }

    /// The widest network a file may hold (the search's own limit).
    pub const MAX_HIDDEN: usize = 256;

    /// Whether the weights fit the width, itself 1 to [`IndexNet::MAX_HIDDEN`] (a file's
    /// network is checked with it: [`IndexNet::score`] reads exactly that many weights).
    pub fn is_consistent(&self) -> bool {
        (1..=IndexNet::MAX_HIDDEN).contains(&self.hidden)
            && self.weights.len() == IndexNet::weight_count(self.hidden)
            && self.weights.iter().all(|w| w.is_finite())
    }

    /// The score of inputs `x` at `stage`.
    pub fn score(&self, x: &[f64; INPUTS], stage: Stage) -> f64 {
        let h = self.hidden;
        let (w1, rest) = self.weights.split_at(h * INPUTS);
        let (b1, rest) = rest.split_at(h);
        let (w2, b2) = rest.split_at(OUTPUTS * h);
        let out = match stage {
            Stage::Radio => 0,
            Stage::UavCpu => 1,
            Stage::HapCpu => 2,
            Stage::Steer => 3,
        };
        let mut y = b2[out];
        for j in 0..h {
            let row = &w1[j * INPUTS..(j + 1) * INPUTS];
            let a: f64 = row.iter().zip(x).map(|(w, v)| w * v).sum::<f64>() + b1[j];
            y += w2[out * h + j] * a.tanh();
        }
        y
    }
}
