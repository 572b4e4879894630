//! Adam with the moments kept as plain `f32` vectors, updated in place in one pass per
//! variable (candle's stock optimiser builds about 14 temporary tensors per variable and step,
//! and dominates a small network's update). The arithmetic runs in a fixed order on one
//! thread, so the result does not depend on the thread count.

use candle_core::{Result, Tensor, Var, backprop::GradStore};

/// Adam's settings and state for one set of variables.
#[derive(Debug, Clone)]
pub struct Adam {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator guard.
    pub eps: f64,
    /// Clip the gradient's global norm to this, if set.
    pub max_grad_norm: Option<f64>,
    steps: u64,
    m: Vec<Vec<f32>>,
    v: Vec<Vec<f32>>,
}

impl Adam {
    /// Adam with learning rate `lr` and the usual `β1 = 0.9`, `β2 = 0.999`, `ε = 1e-8`.
    pub fn new(lr: f64) -> Adam {
        Adam {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            max_grad_norm: None,
            steps: 0,
            m: Vec::new(),
            v: Vec::new(),
        }
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One step on `vars` with the gradients in `grads` (a variable without a gradient is
    /// left alone).
    pub fn step(&mut self, vars: &[&Var], grads: &GradStore) -> Result<()> {
        if self.m.len() != vars.len() {
            self.m = vars
                .iter()
                .map(|v| vec![0.0; v.as_tensor().elem_count()])
                .collect();
            self.v = self.m.clone();
        }
        let gs: Vec<Option<Vec<f32>>> = vars
            .iter()
            .map(|v| {
                grads
                    .get(v.as_tensor())
                    .map(|g| g.flatten_all().and_then(|g| g.to_vec1::<f32>()))
                    .transpose()
            })
            .collect::<Result<_>>()?;
        let scale = match self.max_grad_norm {
            Some(max) => {
                let norm = gs
                    .iter()
                    .flatten()
                    .flat_map(|g| g.iter())
                    .map(|x| f64::from(*x) * f64::from(*x))
                    .sum::<f64>()
                    .sqrt();
                if norm > max { max / norm } else { 1.0 }
            }
            None => 1.0,
        };
        self.steps += 1;
        let t = self.steps as i32;
        let (b1, b2) = (self.beta1, self.beta2);
        let step_size = self.lr * (1.0 - b2.powi(t)).sqrt() / (1.0 - b1.powi(t));
        for (i, (var, g)) in vars.iter().zip(gs).enumerate() {
            let Some(g) = g else { continue };
            let mut w = var.as_tensor().flatten_all()?.to_vec1::<f32>()?;
            let (m, v) = (&mut self.m[i], &mut self.v[i]);
            for j in 0..w.len() {
                let gj = f64::from(g[j]) * scale;
                let mj = b1 * f64::from(m[j]) + (1.0 - b1) * gj;
                let vj = b2 * f64::from(v[j]) + (1.0 - b2) * gj * gj;
                m[j] = mj as f32;
                v[j] = vj as f32;
                w[j] = (f64::from(w[j]) - step_size * mj / (vj.sqrt() + self.eps)) as f32;
            }
            var.set(&Tensor::from_vec(
                w,
                var.as_tensor().shape(),
                var.as_tensor().device(),
            )?)?;
        }
        Ok(())
    }

    /// The state, for checkpoints: steps and `(m, v)` per variable.
    pub fn state(&self) -> (u64, &[Vec<f32>], &[Vec<f32>]) {
        (self.steps, &self.m, &self.v)
    }

    /// Restores a state saved by [`Adam::state`].
    pub fn restore(&mut self, steps: u64, m: Vec<Vec<f32>>, v: Vec<Vec<f32>>) {
        self.steps = steps;
        self.m = m;
        self.v = v;
    }
}
