//! The replay buffer of joint transitions (every agent's observation, action and next
//! observation, the shared reward), stored flat per agent in a ring, and the mini-batches
//! drawn from it. Under a guide that stores demonstrations, the demonstrator's actions for
//! both observations are kept beside the agents'.

use candle_core::{Device, Result, Tensor};

/// A ring buffer of joint transitions, stored flat per agent.
pub struct Replay {
    capacity: usize,
    len: usize,
    next: usize,
    obs: Vec<Vec<f32>>,
    act: Vec<Vec<f32>>,
    /// The demonstrator's actions (empty without guidance).
    guide: Vec<Vec<f32>>,
    /// The demonstrator's actions for the next observations (empty without guidance).
    next_guide: Vec<Vec<f32>>,
    next_obs: Vec<Vec<f32>>,
    reward: Vec<f32>,
    done: Vec<f32>,
    obs_sizes: Vec<usize>,
    act_sizes: Vec<usize>,
}

impl Replay {
    pub(crate) fn new(
        capacity: usize,
        obs_sizes: &[usize],
        act_sizes: &[usize],
        guided: bool,
    ) -> Replay {
        let demo_storage = || -> Vec<Vec<f32>> {
            let width = |a: usize| if guided { capacity * a } else { 0 };
            act_sizes.iter().map(|&a| vec![0.0; width(a)]).collect()
        };
        Replay {
            capacity,
            len: 0,
            next: 0,
            obs: obs_sizes.iter().map(|&o| vec![0.0; capacity * o]).collect(),
            act: act_sizes.iter().map(|&a| vec![0.0; capacity * a]).collect(),
            guide: demo_storage(),
            next_guide: demo_storage(),
            next_obs: obs_sizes.iter().map(|&o| vec![0.0; capacity * o]).collect(),
            reward: vec![0.0; capacity],
            done: vec![0.0; capacity],
            obs_sizes: obs_sizes.to_vec(),
            act_sizes: act_sizes.to_vec(),
        }
    }

    /// The bytes a buffer of `capacity` transitions of these sizes allocates up front.
    pub fn bytes_for(
        capacity: usize,
        obs_sizes: &[usize],
        act_sizes: &[usize],
        guided: bool,
    ) -> u128 {
        let obs: u128 = obs_sizes.iter().map(|&o| o as u128).sum();
        let act: u128 = act_sizes.iter().map(|&a| a as u128).sum();
        let per = 2 * obs + act * if guided { 3 } else { 1 } + 2;
        capacity as u128 * per * 4
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether none is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub(crate) fn push(&mut self, t: &Transition<'_>) {
        let k = self.next;
        for i in 0..t.obs.len() {
            let (o, a) = (self.obs_sizes[i], self.act_sizes[i]);
            self.obs[i][k * o..(k + 1) * o].copy_from_slice(&t.obs[i]);
            self.next_obs[i][k * o..(k + 1) * o].copy_from_slice(&t.next_obs[i]);
            self.act[i][k * a..(k + 1) * a].copy_from_slice(&t.actions[i]);
            if let (Some(g), Some(ng), false) = (t.guide, t.next_guide, self.guide[i].is_empty()) {
                self.guide[i][k * a..(k + 1) * a].copy_from_slice(&g[i]);
                self.next_guide[i][k * a..(k + 1) * a].copy_from_slice(&ng[i]);
            }
        }
        let (reward, done) = (t.reward, t.done);
        self.reward[k] = reward;
        self.done[k] = f32::from(u8::from(done));
        self.next = (k + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// The transitions at `idx`, as one tensor per agent and quantity.
    pub(crate) fn batch(&self, idx: &[usize]) -> Result<Batch> {
        let r = self;
        let obs = (0..self.obs_sizes.len())
            .map(|i| Replay::gather(&r.obs[i], r.obs_sizes[i], idx))
            .collect::<Result<_>>()?;
        let next_obs = (0..self.obs_sizes.len())
            .map(|i| Replay::gather(&r.next_obs[i], r.obs_sizes[i], idx))
            .collect::<Result<_>>()?;
        let act = (0..self.act_sizes.len())
            .map(|i| Replay::gather(&r.act[i], r.act_sizes[i], idx))
            .collect::<Result<_>>()?;
        let demo = |data: &[Vec<f32>]| -> Result<Option<Vec<Tensor>>> {
            match data.first() {
                Some(g) if !g.is_empty() => Ok(Some(
                    (0..self.act_sizes.len())
                        .map(|i| Replay::gather(&data[i], r.act_sizes[i], idx))
                        .collect::<Result<_>>()?,
                )),
                _ => Ok(None),
            }
        };
        let guide = demo(&r.guide)?;
        let next_guide = demo(&r.next_guide)?;
        let reward = Replay::gather(&r.reward, 1, idx)?;
        let not_done = Replay::gather(&r.done, 1, idx)?.affine(-1.0, 1.0)?;
        Ok(Batch {
            obs,
            act,
            guide,
            next_guide,
            next_obs,
            reward,
            not_done,
        })
    }

    fn gather(data: &[f32], width: usize, idx: &[usize]) -> Result<Tensor> {
        let mut out = Vec::with_capacity(idx.len() * width);
        for &k in idx {
            out.extend_from_slice(&data[k * width..(k + 1) * width]);
        }
        Tensor::from_vec(out, (idx.len(), width), &Device::Cpu)
    }
}

/// One joint transition, as [`Trainer::remember`](super::maddpg::Trainer::remember) takes it.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// Every agent's observation.
    pub obs: &'a [Vec<f32>],
    /// Every agent's action, as played.
    pub actions: &'a [Vec<f32>],
    /// The demonstrator's actions for `obs`, when training is guided.
    pub guide: Option<&'a [Vec<f32>]>,
    /// The demonstrator's actions for `next_obs`, when training is guided.
    pub next_guide: Option<&'a [Vec<f32>]>,
    /// The shared reward (unscaled).
    pub reward: f32,
    /// Every agent's next observation.
    pub next_obs: &'a [Vec<f32>],
    /// Whether the episode ended with this step.
    pub done: bool,
}

/// The batch tensors of one update.
pub(crate) struct Batch {
    pub(crate) obs: Vec<Tensor>,
    pub(crate) act: Vec<Tensor>,
    pub(crate) guide: Option<Vec<Tensor>>,
    pub(crate) next_guide: Option<Vec<Tensor>>,
    pub(crate) next_obs: Vec<Tensor>,
    pub(crate) reward: Tensor,
    pub(crate) not_done: Tensor,
}
