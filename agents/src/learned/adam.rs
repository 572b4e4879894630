//! Adam with the moments kept as plain `f32` vectors, updated in place in one pass per
//! variable (candle's stock optimiser builds about 14 temporary tensors per variable and step,
//! and dominates a small network's update). The arithmetic runs in a fixed order on one
//! thread, so the result does not depend on the thread count.

use std::cell::RefCell;

use candle_core::{
    CpuStorage, InplaceOp1, InplaceOp2, Layout, Result, Storage, Tensor, Var, backprop::GradStore,
    bail,
};

/// One Adam step's constants: the one home of Adam's arithmetic, which the networks'
/// optimiser ([`Adam`], `f32` storage) and the generalist's search (`f64` storage) both step
/// with, in `f64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AdamStep {
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator guard.
    pub eps: f64,
    /// The bias-corrected step, `lr·√(1 − β2ᵗ) / (1 − β1ᵗ)`.
    pub step_size: f64,
}

impl AdamStep {
    /// Step `t` (from 1) at learning rate `lr` with the usual `β1 = 0.9`, `β2 = 0.999`,
    /// `ε = 1e-8`.
    pub fn new(lr: f64, t: u64) -> AdamStep {
        AdamStep::with(lr, (0.9, 0.999, 1e-8), t)
    }

    /// Step `t` at learning rate `lr` with `(β1, β2, ε)`.
    pub fn with(lr: f64, (beta1, beta2, eps): (f64, f64, f64), t: u64) -> AdamStep {
        let t = i32::try_from(t).unwrap_or(i32::MAX);
        AdamStep {
            beta1,
            beta2,
            eps,
            step_size: lr * (1.0 - beta2.powi(t)).sqrt() / (1.0 - beta1.powi(t)),
        }
    }

    /// One value's step: its weight, gradient and moments in, the new ones out.
    #[inline]
    pub fn update(&self, w: f64, g: f64, m: f64, v: f64) -> (f64, f64, f64) {
        let (b1, b2) = (self.beta1, self.beta2);
        let m = b1 * m + (1.0 - b1) * g;
        let v = b2 * v + (1.0 - b2) * g * g;
        (w - self.step_size * m / (v.sqrt() + self.eps), m, v)
    }
}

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
        let gs: Vec<Option<&Tensor>> = vars.iter().map(|v| grads.get(v.as_tensor())).collect();
        let mut squares = Vec::with_capacity(gs.len());
        if self.max_grad_norm.is_some() {
            for g in gs.iter().flatten() {
                squares.push(with_f32(g, sum_of_squares)?);
            }
        }
        let scale = self.prepare(vars, &squares);
        for (i, (var, g)) in vars.iter().zip(gs).enumerate() {
            let Some(g) = g else { continue };
            var.as_tensor().inplace_op2(g, &self.kernel(i, scale))?;
        }
        Ok(())
    }

    /// One step on `vars` with their gradients as plain values, `grads[i]` for `vars[i]`
    /// (the hand-written passes of [`super::dense`]); the same arithmetic as [`Adam::step`].
    pub(crate) fn step_values(&mut self, vars: &[&Var], grads: &[Vec<f32>]) -> Result<()> {
        if grads.len() != vars.len() {
            bail!(
                "adam: {} gradients for {} variables",
                grads.len(),
                vars.len()
            );
        }
        let squares: Vec<f64> = match self.max_grad_norm {
            Some(_) => grads.iter().map(|g| sum_of_squares(g)).collect(),
            None => Vec::new(),
        };
        let scale = self.prepare(vars, &squares);
        for (i, (var, g)) in vars.iter().zip(grads).enumerate() {
            var.as_tensor().inplace_op1(&SliceAdam {
                kernel: self.kernel(i, scale),
                grad: g,
            })?;
        }
        Ok(())
    }

    /// Sizes the moments on the first step, counts the step and returns the gradients' scale
    /// (the clipping of their global norm, from each gradient's sum of squares in order).
    fn prepare(&mut self, vars: &[&Var], squares: &[f64]) -> f64 {
        if self.m.len() != vars.len() {
            self.m = vars
                .iter()
                .map(|v| vec![0.0; v.as_tensor().elem_count()])
                .collect();
            self.v = self.m.clone();
        }
        self.steps += 1;
        match self.max_grad_norm {
            Some(max) => {
                let norm = squares.iter().sum::<f64>().sqrt();
                if norm > max { max / norm } else { 1.0 }
            }
            None => 1.0,
        }
    }

    /// The kernel of this step for variable `i`.
    fn kernel(&mut self, i: usize, grad_scale: f64) -> AdamKernel<'_> {
        let constants = (self.beta1, self.beta2, self.eps);
        AdamKernel {
            moments: RefCell::new((&mut self.m[i], &mut self.v[i])),
            step: AdamStep::with(self.lr, constants, self.steps),
            grad_scale,
        }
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

/// Calls `f` on a contiguous `f32` CPU tensor's values, without copying them.
pub(crate) fn with_f32<T>(t: &Tensor, f: impl FnOnce(&[f32]) -> T) -> Result<T> {
    let (storage, layout) = t.storage_and_layout();
    match (&*storage, layout.contiguous_offsets()) {
        (Storage::Cpu(CpuStorage::F32(v)), Some((a, b))) => Ok(f(&v[a..b])),
        _ => bail!("expected a contiguous f32 CPU tensor"),
    }
}

/// A custom operation's contiguous `f32` operand's values, checked.
pub(crate) fn f32_values<'a>(name: &str, s: &'a CpuStorage, l: &Layout) -> Result<&'a [f32]> {
    match (s, l.contiguous_offsets()) {
        (CpuStorage::F32(v), Some((start, end))) => Ok(&v[start..end]),
        _ => bail!("{name}: expected a contiguous f32 tensor"),
    }
}

/// The values of an in-place `f32` kernel's two operands, checked.
pub(crate) fn f32_operands<'a>(
    name: &str,
    dst: &'a mut CpuStorage,
    dst_layout: &Layout,
    src: &'a CpuStorage,
    src_layout: &Layout,
) -> Result<(&'a mut [f32], &'a [f32])> {
    match (
        dst,
        dst_layout.contiguous_offsets(),
        src,
        src_layout.contiguous_offsets(),
    ) {
        (CpuStorage::F32(d), Some((a, b)), CpuStorage::F32(s), Some((c, e))) if b - a == e - c => {
            Ok((&mut d[a..b], &s[c..e]))
        }
        _ => bail!("{name}: expected two contiguous f32 tensors of one size"),
    }
}

/// One Adam step over a variable's storage, in place, in one pass (f64 arithmetic).
struct AdamKernel<'a> {
    moments: RefCell<(&'a mut Vec<f32>, &'a mut Vec<f32>)>,
    step: AdamStep,
    grad_scale: f64,
}

impl AdamKernel<'_> {
    /// The step over a variable's values `w` with gradient `g`.
    fn apply(&self, w: &mut [f32], g: &[f32]) -> Result<()> {
        let mut moments = self.moments.borrow_mut();
        let (m, v) = &mut *moments;
        if m.len() != w.len() || v.len() != w.len() || g.len() != w.len() {
            bail!(
                "adam: moments of {} values and a gradient of {} for a variable of {}",
                m.len(),
                g.len(),
                w.len()
            );
        }
        for (((w, &g), m), v) in w.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            let gj = f64::from(g) * self.grad_scale;
            let (wj, mj, vj) = self
                .step
                .update(f64::from(*w), gj, f64::from(*m), f64::from(*v));
            *m = mj as f32;
            *v = vj as f32;
            *w = wj as f32;
        }
        Ok(())
    }
}

impl InplaceOp2 for AdamKernel<'_> {
    fn name(&self) -> &'static str {
        "adam"
    }

    fn cpu_fwd(&self, w: &mut CpuStorage, lw: &Layout, g: &CpuStorage, lg: &Layout) -> Result<()> {
        let (w, g) = f32_operands(self.name(), w, lw, g, lg)?;
        self.apply(w, g)
    }
}

/// The step with the gradient as plain values.
struct SliceAdam<'a, 'g> {
    kernel: AdamKernel<'a>,
    grad: &'g [f32],
}

impl InplaceOp1 for SliceAdam<'_, '_> {
    fn name(&self) -> &'static str {
        "adam"
    }

    fn cpu_fwd(&self, w: &mut CpuStorage, lw: &Layout) -> Result<()> {
        match (w, lw.contiguous_offsets()) {
            (CpuStorage::F32(w), Some((a, b))) => self.kernel.apply(&mut w[a..b], self.grad),
            _ => bail!("adam: expected a contiguous f32 variable"),
        }
    }
}

/// `Σ x²` in order, in `f64`.
fn sum_of_squares(x: &[f32]) -> f64 {
    x.iter().map(|&x| f64::from(x) * f64::from(x)).sum::<f64>()
}
