//! Shared (permutation-equivariant) actors and critics: one small encoder applied to every
//! user and every UAV (weights shared across entities), a pooled context (mean and max over
//! entities, reduced in index order, so training stays bit-reproducible), and per-entity heads
//! that write today's action layout (`observe.rs`): per task a share (or, under
//! [`super::config::Decoding::Ranked`], a priority), per (user, subchannel) a choice and a
//! power, per UAV a velocity, per UAV link a backhaul power. Nothing in the weights depends on
//! the number of users, UAVs or subchannels, so one network runs at any size: only the
//! `Gather`s, which read the features out of the flat vectors, are rebuilt for a size.
//!
//! Permuting the users permutes every per-user output the same way and leaves the pooled
//! context unchanged (sums and maxima do not see order), which is the structure the paper's
//! flat MLP lacks: it must learn the same rule separately for every user position.

use candle_core::{D, Result, Tensor};
use ntnsim_engine::StreamRng;
use ntnsim_env::{
    ActionLayout, AgentSizes, HapTaskField, NetworkSize, ObservationLayout, UavTaskField,
};
use serde::{Deserialize, Serialize};

use super::gather::{Gather, Terms, strided};
use super::nets::{Mlp, Rows};
use super::worlds::{Activation, activate};

/// Which network of which agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Role {
    /// UAV `u`'s actor.
    Uav(usize),
    /// The HAP's actor.
    Hap,
    /// A centralised critic, reading every observation and action.
    Critic,
}

/// Features per user (UAV actor, HAP actor, critic) and per UAV (HAP actor, critic).
const UAV_USER_FEATURES: usize = 9;
const UAV_OWN_FEATURES: usize = 6;
const HAP_USER_FEATURES: usize = 5;
const HAP_UAV_FEATURES: usize = 4;
const CRITIC_USER_FEATURES: usize = 12;
const CRITIC_UAV_FEATURES: usize = 7;
/// Features per task slot (both actors).
const TASK_FEATURES: usize = 4;

/// A shared network: its parts (named sub-networks, in a fixed order) and the gathers that
/// feed them at one network size.
#[derive(Debug, Clone)]
pub struct SharedNet {
    role: Role,
    size: NetworkSize,
    hidden: usize,
    parts: Vec<(&'static str, Mlp)>,
    gathers: Vec<Gather>,
}

/// The parts of a role's network: `(name, layer sizes, tanh output)`, in initialisation order.
fn part_sizes(role: Role, h: usize) -> Vec<(&'static str, Vec<usize>, bool)> {
    match role {
        Role::Uav(_) => vec![
            ("user", vec![UAV_USER_FEATURES, h, h], false),
            ("context", vec![2 * h + UAV_OWN_FEATURES, h, h], false),
            ("task", vec![2 * h + TASK_FEATURES, h, 1], true),
            ("pair", vec![2 * h + 1, h, 2], true),
            ("motion", vec![h + UAV_OWN_FEATURES, h, 3], true),
        ],
        Role::Hap => vec![
            ("user", vec![HAP_USER_FEATURES, h, h], false),
            ("uav", vec![HAP_UAV_FEATURES, h, h], false),
            ("context", vec![4 * h, h, h], false),
            ("task", vec![2 * h + TASK_FEATURES, h, 1], true),
            ("backhaul", vec![2 * h, h, 1], true),
        ],
        Role::Critic => vec![
            ("user", vec![CRITIC_USER_FEATURES, h, h], false),
            ("uav", vec![CRITIC_UAV_FEATURES, h, h], false),
            ("value", vec![4 * h, h, h, 1], false),
        ],
    }
}

/// The parts that write actions (zeroed to start a correcting actor at no correction).
const HEADS: [&str; 4] = ["task", "pair", "motion", "backhaul"];

impl SharedNet {
    /// A fresh network for `role` at `size`, `hidden` units wide, weights drawn from `rng`.
    pub fn new(role: Role, size: NetworkSize, hidden: usize, rng: &mut StreamRng) -> Result<Self> {
        let parts = part_sizes(role, hidden)
            .into_iter()
            .map(|(name, sizes, tanh)| Ok((name, Mlp::new(&sizes, tanh, rng)?)))
            .collect::<Result<Vec<_>>>()?;
        Ok(SharedNet {
            role,
            size,
            hidden,
            gathers: gathers(role, size)?,
            parts,
        })
    }

    /// The same weights laid out for another network size.
    pub fn resized(&self, size: NetworkSize) -> Result<SharedNet> {
        let role = match self.role {
            Role::Uav(u) if u >= size.uavs => candle_core::bail!(
                "UAV {u}'s actor cannot serve a network of {} UAVs",
                size.uavs
            ),
            r => r,
        };
        Ok(SharedNet {
            role,
            size,
            hidden: self.hidden,
            parts: self.parts.clone(),
            gathers: gathers(role, size)?,
        })
    }

    /// Its role.
    pub fn role(&self) -> Role {
        self.role
    }

    /// The network size its gathers read.
    pub fn size(&self) -> NetworkSize {
        self.size
    }

    /// Every part with its name.
    pub fn parts(&self) -> &[(&'static str, Mlp)] {
        &self.parts
    }

    /// A network with these parts (weights from a checkpoint, or copies).
    pub(crate) fn with_parts(&self, parts: Vec<Mlp>) -> Result<SharedNet> {
        if parts.len() != self.parts.len() {
            candle_core::bail!(
                "{} parts for a network of {}",
                parts.len(),
                self.parts.len()
            );
        }
        let parts = self
            .parts
            .iter()
            .zip(parts)
            .map(|((n, _), p)| (*n, p))
            .collect();
        Ok(SharedNet {
            parts,
            ..self.clone()
        })
    }

    /// Zeroes every action head's output layer (a correcting actor starts at no correction).
    pub(crate) fn zero_heads(&self) -> Result<()> {
        for (name, mlp) in &self.parts {
            if HEADS.contains(name) {
                mlp.zero_output_layer()?;
            }
        }
        Ok(())
    }

    fn part(&self, name: &str) -> Result<&Mlp> {
        self.parts
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| m)
            .ok_or_else(|| candle_core::Error::Msg(format!("no part {name}")))
    }

    /// The network on a batch of flat inputs `[batch, len]` (an observation for an actor, the
    /// joint observations and actions for a critic): actions `[batch, action len]` or values
    /// `[batch, 1]`.
    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        self.forward_rows(x, Rows::Batch)
    }

    /// [`SharedNet::forward`] on inputs whose rows are what `rows` says.
    pub fn forward_rows(&self, x: &Tensor, rows: Rows) -> Result<Tensor> {
        let x = x.contiguous()?;
        let g = |k: usize| self.gathers[k].apply(&x);
        match self.role {
            Role::Uav(_) => self.forward_uav([g(0)?, g(1)?, g(2)?, g(3)?], rows),
            Role::Hap => self.forward_hap([g(0)?, g(1)?, g(2)?], rows),
            Role::Critic => {
                let users = self.encode("user", &g(0)?, rows)?;
                let uavs = self.encode("uav", &g(1)?, rows)?;
                self.part("value")?
                    .forward_rows(&pool(&[&users, &uavs])?, rows)
            }
        }
    }

    /// A part applied to every entity row of `[batch, entities, features]`, ReLU after.
    fn encode(&self, name: &str, x: &Tensor, rows: Rows) -> Result<Tensor> {
        activate(rowwise(self.part(name)?, x, rows)?, rows, Activation::Relu)
    }

    fn forward_uav(&self, [users, own, tasks, se]: [Tensor; 4], rows: Rows) -> Result<Tensor> {
        let (b, m) = (users.dim(0)?, self.size.users);
        let (n, s) = (self.size.subchannels, self.size.tasks_per_user);
        let h = self.encode("user", &users, rows)?;
        let own = own.reshape((b, UAV_OWN_FEATURES))?;
        let ctx = self
            .part("context")?
            .forward_rows(&Tensor::cat(&[&pool(&[&h])?, &own], 1)?, rows)?
            .relu()?;
        let per_user = h.reshape((b * m, self.hidden))?;
        let task_x = tasks.reshape((b * m * s, TASK_FEATURES))?;
        let shares = self
            .part("task")?
            .forward_blocks_rows(&[&per_user, &ctx, &task_x], rows)?;
        let pair = self
            .part("pair")?
            .forward_blocks_rows(&[&per_user, &ctx, &se.reshape((b * m * n, 1))?], rows)?;
        let choice = pair.narrow(1, 0, 1)?.reshape((b, m * n))?;
        let power = pair.narrow(1, 1, 1)?.reshape((b, m * n))?;
        let motion = self
            .part("motion")?
            .forward_rows(&Tensor::cat(&[&ctx, &own], 1)?, rows)?;
        Tensor::cat(&[&motion, &choice, &power, &shares.reshape((b, m * s))?], 1)
    }

    fn forward_hap(&self, [users, uavs, tasks]: [Tensor; 3], rows: Rows) -> Result<Tensor> {
        let (b, m, s) = (users.dim(0)?, self.size.users, self.size.tasks_per_user);
        let h = self.encode("user", &users, rows)?;
        let hu = self.encode("uav", &uavs, rows)?;
        let ctx = self
            .part("context")?
            .forward_rows(&pool(&[&h, &hu])?, rows)?
            .relu()?;
        let per_user = h.reshape((b * m, self.hidden))?;
        let task_x = tasks.reshape((b * m * s, TASK_FEATURES))?;
        let shares = self
            .part("task")?
            .forward_blocks_rows(&[&per_user, &ctx, &task_x], rows)?;
        let per_uav = hu.reshape((b * self.size.uavs, self.hidden))?;
        let backhaul = self
            .part("backhaul")?
            .forward_blocks_rows(&[&per_uav, &ctx], rows)?;
        let backhaul = backhaul.reshape((b, self.size.uavs))?;
        Tensor::cat(&[&backhaul, &shares.reshape((b, m * s))?], 1)
    }
}

/// An MLP applied to every row of `[batch, entities, features]`.
fn rowwise(mlp: &Mlp, x: &Tensor, rows: Rows) -> Result<Tensor> {
    let (b, e, f) = x.dims3()?;
    let y = mlp.forward_rows(&x.reshape((b * e, f))?, rows)?;
    let width = y.dim(1)?;
    y.reshape((b, e, width))
}

/// The mean and the maximum over entities of each set, side by side.
fn pool(sets: &[&Tensor]) -> Result<Tensor> {
    let mut parts = Vec::with_capacity(2 * sets.len());
    for h in sets {
        parts.push(h.mean(1)?);
        parts.push(h.max(1)?);
    }
    Tensor::cat(&parts, D::Minus1)
}

/// The gathers of `role` at `size`, in the order its forward pass reads them.
fn gathers(role: Role, size: NetworkSize) -> Result<Vec<Gather>> {
    match role {
        Role::Uav(u) => uav_gathers(u, size),
        Role::Hap => hap_gathers(size),
        Role::Critic => critic_gathers(size),
    }
}

/// UAV `u`'s features: per user (position relative to the UAV, AoI, association, its task's
/// four fields summed over slots, mean spectral efficiency), the UAV's own position and the
/// UAVs' mean one, per task slot its four fields, per (user, subchannel) the efficiency.
fn uav_gathers(u: usize, size: NetworkSize) -> Result<Vec<Gather>> {
    let o = ObservationLayout::new(size);
    let (m_n, u_n, n_n, s_n) = (size.users, size.uavs, size.subchannels, size.tasks_per_user);
    let len = AgentSizes::for_size(size).uav_observation;
    let fields = [
        UavTaskField::Indicator,
        UavTaskField::UavCycles,
        UavTaskField::AtUser,
        UavTaskField::Buffered,
    ];
    let users = Gather::new(len, m_n, UAV_USER_FEATURES, |m, f| match f {
        0 | 1 => vec![(o.user_position(m, f), 1.0), (o.uav_position(u, f), -1.0)],
        2 => vec![(o.uav_age(m), 1.0)],
        3 => vec![(o.associated(m), 1.0)],
        4..=7 => (0..s_n)
            .map(|s| (o.uav_task(fields[f - 4], m, s), 1.0))
            .collect(),
        _ => strided(o.spectral_efficiency(m, 0), 1, n_n, 1.0 / n_n as f32),
    })?;
    let own = Gather::new(len, 1, UAV_OWN_FEATURES, |_, f| match f {
        0..=2 => vec![(o.uav_position(u, f), 1.0)],
        _ => strided(o.uav_position(0, f - 3), 3, u_n, 1.0 / u_n as f32),
    })?;
    let tasks = Gather::new(len, m_n * s_n, TASK_FEATURES, |e, f| {
        vec![(o.uav_task(fields[f], e / s_n, e % s_n), 1.0)]
    })?;
    let se = Gather::new(len, m_n * n_n, 1, |e, _| {
        vec![(o.spectral_efficiency(e / n_n, e % n_n), 1.0)]
    })?;
    Ok(vec![users, own, tasks, se])
}

/// The HAP's features: per user
/// (AoI, its task's three fields summed over slots, its bits buffered at every UAV), per UAV
/// (position, mean buffered bits per user), per task slot its three fields and buffered bits.
fn hap_gathers(size: NetworkSize) -> Result<Vec<Gather>> {
    let o = ObservationLayout::new(size);
    let (m_n, u_n, s_n) = (size.users, size.uavs, size.tasks_per_user);
    let len = AgentSizes::for_size(size).hap_observation;
    let fields = [
        HapTaskField::Indicator,
        HapTaskField::HapCycles,
        HapTaskField::AtHap,
    ];
    let buffered = |m: usize, s: usize| -> Terms {
        (0..u_n).map(|u| (o.hap_buffered(u, m, s), 1.0)).collect()
    };
    let users = Gather::new(len, m_n, HAP_USER_FEATURES, |m, f| match f {
        0 => vec![(o.hap_age(m), 1.0)],
        1..=3 => (0..s_n)
            .map(|s| (o.hap_task(fields[f - 1], m, s), 1.0))
            .collect(),
        _ => (0..s_n).flat_map(|s| buffered(m, s)).collect(),
    })?;
    let uavs = Gather::new(len, u_n, HAP_UAV_FEATURES, |u, f| match f {
        0..=2 => vec![(o.uav_position(u, f), 1.0)],
        _ => strided(o.hap_buffered(u, 0, 0), 1, m_n * s_n, 1.0 / m_n as f32),
    })?;
    let tasks = Gather::new(len, m_n * s_n, TASK_FEATURES, |e, f| match f {
        0..=2 => vec![(o.hap_task(fields[f], e / s_n, e % s_n), 1.0)],
        _ => buffered(e / s_n, e % s_n),
    })?;
    Ok(vec![users, uavs, tasks])
}

/// A critic's features, from the joint input (every UAV's observation, the HAP's, then every
/// UAV's action and the HAP's): per user what the HAP sees of it, the UAVs' view of its task
/// (averaged over UAVs), its spectral efficiency and the actions about it (summed over UAVs:
/// mostly only its serving UAV's are not idle); per UAV its position, velocity and backhaul
/// power.
fn critic_gathers(size: NetworkSize) -> Result<Vec<Gather>> {
    let o = ObservationLayout::new(size);
    let a = ActionLayout::new(size);
    let (m_n, u_n, n_n, s_n) = (size.users, size.uavs, size.subchannels, size.tasks_per_user);
    let sizes = AgentSizes::for_size(size);
    let (uav_obs, hap_obs, uav_act) = (
        sizes.uav_observation,
        sizes.hap_observation,
        sizes.uav_action,
    );
    let hap = u_n * uav_obs;
    let act = |i: usize| hap + hap_obs + i * uav_act;
    let len = act(u_n) + sizes.hap_action;
    let fields = [
        HapTaskField::Indicator,
        HapTaskField::HapCycles,
        HapTaskField::AtHap,
    ];
    let over_uavs = |w: f32, per: &dyn Fn(usize) -> Terms| -> Terms {
        (0..u_n)
            .flat_map(|u| per(u).into_iter().map(move |(p, x)| (p, x * w)))
            .collect()
    };
    let users = Gather::new(len, m_n, CRITIC_USER_FEATURES, |m, f| {
        let uav_field = |field: UavTaskField| {
            over_uavs(1.0 / u_n as f32, &|u| {
                (0..s_n)
                    .map(|s| (u * uav_obs + o.uav_task(field, m, s), 1.0))
                    .collect()
            })
        };
        let per_subchannel = |pos: &dyn Fn(usize, usize) -> usize| {
            over_uavs(1.0 / n_n as f32, &|u| {
                (0..n_n).map(|n| (pos(u, n), 1.0)).collect()
            })
        };
        match f {
            0 => vec![(hap + o.hap_age(m), 1.0)],
            1..=3 => (0..s_n)
                .map(|s| (hap + o.hap_task(fields[f - 1], m, s), 1.0))
                .collect(),
            4 => (0..u_n)
                .flat_map(|u| (0..s_n).map(move |s| (hap + o.hap_buffered(u, m, s), 1.0)))
                .collect(),
            5 => uav_field(UavTaskField::AtUser),
            6 => uav_field(UavTaskField::UavCycles),
            7 => per_subchannel(&|u, n| u * uav_obs + o.spectral_efficiency(m, n)),
            8 => per_subchannel(&|u, n| act(u) + a.subchannel_choice(m, n)),
            9 => per_subchannel(&|u, n| act(u) + a.power(m, n)),
            10 => over_uavs(1.0, &|u| {
                (0..s_n)
                    .map(|s| (act(u) + a.uav_share(m, s), 1.0))
                    .collect()
            }),
            _ => (0..s_n)
                .map(|s| (act(u_n) + a.hap_share(m, s), 1.0))
                .collect(),
        }
    })?;
    let uavs = Gather::new(len, u_n, CRITIC_UAV_FEATURES, |u, f| match f {
        0..=2 => vec![(hap + o.uav_position(u, f), 1.0)],
        3..=5 => vec![(act(u) + a.velocity(f - 3), 1.0)],
        _ => vec![(act(u_n) + a.backhaul_power(u), 1.0)],
    })?;
    Ok(vec![users, uavs])
}
