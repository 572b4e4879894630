//! The MADDPG update (see [`super::maddpg`]) of the MLPs on the hand-written passes of
//! [`super::dense`]: the same losses (the paper's, or a clone or priority guide's) and order as
//! the autograd update the shared networks and residual guides take — for every agent the
//! critic's step, then the actor's through the updated critic —
//! with the gradients written into buffers kept between updates. The actor's step asks the
//! critic only for its gradient with respect to the agent's own action columns, not for the
//! critic's weight gradients that autograd computed and dropped.

use candle_core::{Result, Tensor, bail};

use super::adam::with_f32;
use super::architecture::Net;
use super::config::GuideMode;
use super::dense::{DenseScratch, InputColumns};
use super::maddpg::{Losses, Trainer, td_target};
use super::nets::Mlp;
use super::replay::Batch;

/// The MLP of a network, if it is one.
fn mlp(net: &Net) -> Result<&Mlp> {
    match net {
        Net::Mlp(m) => Ok(m),
        Net::Shared(_) => bail!("the dense update takes MLPs only"),
    }
}

/// Copies `src` (`[rows, width]`) into columns `start..start + width` of `dst` (rows
/// `stride` wide).
fn place(dst: &mut [f32], stride: usize, start: usize, src: &[f32], width: usize) {
    for (d, s) in dst.chunks_exact_mut(stride).zip(src.chunks_exact(width)) {
        d[start..start + width].copy_from_slice(s);
    }
}

/// A batch tensor's values into `dst`.
fn values_into(t: &Tensor, dst: &mut Vec<f32>) -> Result<()> {
    with_f32(&t.contiguous()?, |v| {
        dst.clear();
        dst.extend_from_slice(v);
    })
}

/// The anchor of a guided actor's loss (see `maddpg::actor_loss`, its autograd form): the
/// mean squared distance of the actions `mine` to the demonstration `demo` (a clone guide),
/// or of the correction itself (a priority guide, `demo` `None`). Its gradient is added to
/// `d_mine`; returns its value.
fn guided_loss(mine: &[f32], demo: Option<&[f32]>, d_mine: &mut [f32]) -> Result<f64> {
    if demo.is_some_and(|d| d.len() != mine.len()) || d_mine.len() != mine.len() {
        bail!("dense: a guided loss over actions of different sizes");
    }
    let count = mine.len().max(1) as f64;
    let mut sum = 0.0f64;
    for (k, (d, &m)) in d_mine.iter_mut().zip(mine).enumerate() {
        let off = demo.map_or(m, |demo| m - demo[k]);
        sum += f64::from(off) * f64::from(off);
        // ∂/∂m of Σ off² / count.
        *d += (2.0 * f64::from(off) / count) as f32;
    }
    Ok(sum / count)
}

impl Trainer {
    /// Whether an update can take the hand-written passes: every network an MLP, and no
    /// residual guide (whose played action composes the actor's with the demonstrator's, a
    /// composition left to autograd; the clone and priority guides change only the actor's
    /// loss, written out in `guided_loss`), and [`Trainer::use_autograd`] not asked.
    pub fn dense_update_applies(&self) -> bool {
        !self.autograd_only
            && self
                .config
                .guide
                .as_ref()
                .is_none_or(|g| g.mode != GuideMode::Residual)
            && self
                .learners
                .iter()
                .all(|l| matches!((&l.actor, &l.critic), (Net::Mlp(_), Net::Mlp(_))))
    }

    /// The column where agent `i`'s observation (`action: false`) or action starts in the
    /// critics' joint input.
    fn joint_column(&self, i: usize, action: bool) -> usize {
        if action {
            self.obs_sizes.iter().sum::<usize>() + self.act_sizes[..i].iter().sum::<usize>()
        } else {
            self.obs_sizes[..i].iter().sum()
        }
    }

    /// Fills the joint inputs of the batch and of its next states (the target actors' actions).
    fn dense_inputs(&self, batch: &Batch, s: &mut DenseScratch) -> Result<usize> {
        let rows = batch.reward.dims()[0];
        let width = self.obs_sizes.iter().sum::<usize>() + self.act_sizes.iter().sum::<usize>();
        s.joint.resize(rows * width, 0.0);
        s.next_joint.resize(rows * width, 0.0);
        let mut values = Vec::new();
        for i in 0..self.learners.len() {
            let (o, a) = (self.obs_sizes[i], self.act_sizes[i]);
            let (obs_at, act_at) = (self.joint_column(i, false), self.joint_column(i, true));
            values_into(&batch.obs[i], &mut values)?;
            place(&mut s.joint, width, obs_at, &values, o);
            values_into(&batch.act[i], &mut values)?;
            place(&mut s.joint, width, act_at, &values, a);
            values_into(&batch.next_obs[i], &mut values)?;
            place(&mut s.next_joint, width, obs_at, &values, o);
            let target = mlp(&self.learners[i].target_actor)?;
            let next_action = s.actor.forward(target, &values, rows)?;
            place(&mut s.next_joint, width, act_at, next_action, a);
        }
        values_into(&batch.reward, &mut s.reward)?;
        values_into(&batch.not_done, &mut s.not_done)?;
        Ok(rows)
    }

    /// One update of every agent's critic (and actor, if `actors`) on the dense passes.
    pub(crate) fn update_dense(&mut self, batch: &Batch, actors: bool) -> Result<Losses> {
        let mut s = std::mem::take(&mut self.dense);
        let result = self.update_dense_with(batch, actors, &mut s);
        self.dense = s;
        result
    }

    fn update_dense_with(
        &mut self,
        batch: &Batch,
        actors: bool,
        s: &mut DenseScratch,
    ) -> Result<Losses> {
        let rows = self.dense_inputs(batch, s)?;
        let n = self.learners.len();
        let gamma = self.config.gamma;
        let mut losses = Losses::default();
        for i in 0..n {
            let l = &mut self.learners[i];
            let q_next = s
                .critic
                .forward(mlp(&l.target_critic)?, &s.next_joint, rows)?;
            s.y.clear();
            s.y.extend((0..rows).map(|b| td_target(s.reward[b], q_next[b], s.not_done[b], gamma)));
            let critic = mlp(&l.critic)?;
            let q = s.critic.forward(critic, &s.joint, rows)?;
            // L = mean (q − y)²: ∂L/∂q = 2 (q − y) / batch.
            let mut loss = 0.0f64;
            s.d_q.clear();
            for (q, y) in q.iter().zip(&s.y) {
                loss += f64::from(q - y) * f64::from(q - y);
                s.d_q.push(2.0 * (q - y) / rows as f32);
            }
            losses.critic += loss / rows as f64 / n as f64;
            s.critic.backward(critic, &s.joint, &s.d_q, true, None)?;
            l.critic_opt.step_values(&critic.vars(), s.critic.grads())?;
            if actors {
                match batch.guide.as_ref() {
                    Some(demo) => values_into(&demo[i], &mut s.demo)?,
                    None => s.demo.clear(),
                }
                losses.actor += self.dense_actor_step(i, rows, s)? / n as f64;
            }
        }
        Ok(losses)
    }

    /// Agent `i`'s actor step through its (updated) critic; returns the loss (`−mean Q`, or a
    /// guide's, [`guided_loss`]).
    fn dense_actor_step(&mut self, i: usize, rows: usize, s: &mut DenseScratch) -> Result<f64> {
        let width = s.joint.len() / rows.max(1);
        let (act, start) = (self.act_sizes[i], self.joint_column(i, true));
        let obs_at = self.joint_column(i, false);
        let l = &mut self.learners[i];
        let (actor, critic) = (mlp(&l.actor)?, mlp(&l.critic)?);
        s.own.clear();
        for row in s.joint.chunks_exact(width) {
            s.own
                .extend_from_slice(&row[obs_at..obs_at + self.obs_sizes[i]]);
        }
        let mine = s.actor.forward(actor, &s.own, rows)?;
        s.played.clone_from(&s.joint);
        place(&mut s.played, width, start, mine, act);
        let q = s.critic.forward(critic, &s.played, rows)?;
        let mean_q = q.iter().map(|&q| f64::from(q)).sum::<f64>() / rows as f64;
        // L = −w·mean Q (w = 1 without a guide): ∂L/∂Q = −w / batch, followed back to this
        // agent's action columns.
        let q_weight = match self.config.guide.as_ref() {
            Some(g) => {
                let mean_abs = q.iter().map(|&q| f64::from(q.abs())).sum::<f64>() / rows as f64;
                g.q_weight / mean_abs.max(1e-6)
            }
            None => 1.0,
        };
        let mut loss = -q_weight * mean_q;
        s.d_q.clear();
        s.d_q.resize(rows, (-q_weight / rows as f64) as f32);
        let columns = InputColumns {
            start,
            width: act,
            out: &mut s.d_action,
        };
        s.critic
            .backward(critic, &s.played, &s.d_q, false, Some(columns))?;
        if let Some(g) = self.config.guide.as_ref() {
            let mine = s.actor.forward_output();
            let demo = (g.mode == GuideMode::Clone).then_some(s.demo.as_slice());
            loss += guided_loss(mine, demo, &mut s.d_action)?;
        }
        s.actor.backward(actor, &s.own, &s.d_action, true, None)?;
        l.actor_opt.step_values(&actor.vars(), s.actor.grads())?;
        Ok(loss)
    }
}
