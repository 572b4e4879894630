//! A slot's decisions addressed by id: the sparse twin of the dense action vectors.
//!
//! The dense layout ([`ActionLayout`]) gives every UAV a value for every (user, subchannel)
//! and every task's share, `U × (M·N·2 + M·S + 3)` floats a slot (8 × 69 k at 1000 users),
//! most of them "not chosen". A [`Decision`] holds what a policy decides instead: each UAV's
//! velocity, the chosen links with their powers, one UAV and one HAP share per user (for its
//! current task) and each backhaul power — all in the same action units (`[-1, 1]`, decoded
//! by the same rules, MODEL.md "Actions"), so a policy that writes a decision and the dense
//! vectors [`Decision::write_dense`] makes of it drive the world to the same bytes.
//! [`crate::Env::step_decision`] plays one; the built-in and classical schedulers use it.
//! Both decoders live here, the dense one (`decode`) beside it, with the one clip
//! they share.

use ntnsim_models::compute::{decode_binary, decode_share, decode_task_share};
use ntnsim_models::counters::{Constraint, ConstraintCounters};
use ntnsim_models::ids::{SubchannelId, UavId, UserId};
use ntnsim_models::noma::LinkRequest;
use ntnsim_models::world::World;

use crate::action_error::ActionError;
use crate::layout::ActionLayout;

/// One chosen link: a user on a subchannel of its serving UAV, at a power action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkChoice {
    /// The user (its UAV is the one serving it this slot).
    pub user: UserId,
    /// The subchannel.
    pub subchannel: SubchannelId,
    /// The power action: `-1` is no power, `1` the user's maximum.
    pub power: f32,
}

/// What every agent decides for one slot, in action units (see the module doc).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decision {
    /// Per UAV, the velocity action (x, y, z), each in `[-1, 1]` of the maximum speed.
    pub velocity: Vec<[f32; 3]>,
    /// The chosen links, in any order.
    pub links: Vec<LinkChoice>,
    /// Per user, the UAV-share action of its current task at its serving UAV.
    pub uav_share: Vec<f32>,
    /// Per user, the HAP-share action of its current task.
    pub hap_share: Vec<f32>,
    /// Per UAV, the backhaul power action.
    pub backhaul_power: Vec<f32>,
}

/// The action every value starts at: no share, no power, nothing chosen.
pub const UNSET: f32 = -1.0;

impl Decision {
    /// A decision for `uavs` UAVs and `users` users, every value [`UNSET`].
    pub fn new(uavs: usize, users: usize) -> Decision {
        let mut d = Decision::default();
        d.clear(uavs, users);
        d
    }

    /// Every value back to [`UNSET`], at the sizes of `uavs` and `users`.
    pub fn clear(&mut self, uavs: usize, users: usize) {
        for (v, n) in [(&mut self.uav_share, users), (&mut self.hap_share, users)] {
            v.clear();
            v.resize(n, UNSET);
        }
        self.velocity.clear();
        self.velocity.resize(uavs, [UNSET; 3]);
        self.backhaul_power.clear();
        self.backhaul_power.resize(uavs, UNSET);
        self.links.clear();
    }

    /// The dense action vectors (one per agent, UAVs then the HAP, each of its
    /// [`crate::AgentSpec::action_size`]) that decode to this decision in `world`'s current
    /// slot; what the decision lacks (a shorter vector, a user beyond it) stays [`UNSET`].
    /// O(dense size): the dense API's path.
    pub fn write_dense(&self, world: &World, layout: &ActionLayout, actions: &mut [Vec<f32>]) {
        let uavs = world.uavs().len();
        let tasks_per_user = world.config().tasks.tasks_per_user;
        for a in actions.iter_mut() {
            a.fill(UNSET);
        }
        for (a, v) in actions.iter_mut().zip(&self.velocity) {
            for (axis, &value) in v.iter().enumerate() {
                a[layout.velocity(axis)] = value;
            }
        }
        for link in &self.links {
            let (m, n) = (link.user.index(), link.subchannel.index());
            let serving = world.users().get(m).and_then(|u| u.serving);
            if let Some(u) = serving
                && n < world.config().radio.subchannels
            {
                actions[u.index()][layout.subchannel_choice(m, n)] = 1.0;
                actions[u.index()][layout.power(m, n)] = link.power;
            }
        }
        for (m, user) in world.users().iter().enumerate() {
            let Some(task) = user.task.as_ref() else {
                continue;
            };
            let s = task.id().share_index(tasks_per_user);
            if let Some(u) = user.serving {
                actions[u.index()][layout.uav_share(m, s)] =
                    self.uav_share.get(m).copied().unwrap_or(UNSET);
            }
            actions[uavs][layout.hap_share(m, s)] = self.hap_share.get(m).copied().unwrap_or(UNSET);
        }
        for (u, &p) in self.backhaul_power.iter().enumerate() {
            actions[uavs][layout.backhaul_power(u)] = p;
        }
    }
}

fn length(field: &'static str, expected: usize, got: usize) -> Result<(), ActionError> {
    if expected == got {
        return Ok(());
    }
    Err(ActionError::DecisionLength {
        field,
        expected,
        got,
    })
}

fn finite(field: &'static str, values: impl Iterator<Item = f32>) -> Result<(), ActionError> {
    for (index, value) in values.enumerate() {
        if !value.is_finite() {
            return Err(ActionError::DecisionNotFinite {
                field,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// Checks `d` against this slot, before anything changes: sizes, finite values, and each
/// link a served user on an existing subchannel, chosen once. Sorts `links` (a scratch
/// copy of `d.links`) into the dense decoder's order: by UAV, then user, then subchannel.
pub(crate) fn check_decision(
    world: &World,
    d: &Decision,
    links: &mut Vec<LinkChoice>,
) -> Result<(), ActionError> {
    let (uavs, users, n_sub) = (
        world.uavs().len(),
        world.users().len(),
        world.config().radio.subchannels,
    );
    length("velocity", uavs, d.velocity.len())?;
    length("uav_share", users, d.uav_share.len())?;
    length("hap_share", users, d.hap_share.len())?;
    length("backhaul_power", uavs, d.backhaul_power.len())?;
    finite("velocity", d.velocity.iter().flatten().copied())?;
    finite("links.power", d.links.iter().map(|l| l.power))?;
    finite("uav_share", d.uav_share.iter().copied())?;
    finite("hap_share", d.hap_share.iter().copied())?;
    finite("backhaul_power", d.backhaul_power.iter().copied())?;
    let bad = |l: &LinkChoice, reason: String| ActionError::DecisionLink {
        user: l.user.0,
        subchannel: l.subchannel.0,
        reason,
    };
    for l in &d.links {
        if l.user.index() >= users {
            return Err(bad(l, format!("there are {users} users (0..{users})")));
        }
        if l.subchannel.index() >= n_sub {
            return Err(bad(
                l,
                format!("there are {n_sub} subchannels (0..{n_sub})"),
            ));
        }
        if world.users()[l.user.index()].serving.is_none() {
            return Err(bad(l, "the user is served by no UAV this slot".into()));
        }
    }
    links.clear();
    links.extend_from_slice(&d.links);
    let serving = |l: &LinkChoice| world.users()[l.user.index()].serving.map(UavId::index);
    links.sort_by_key(|l| (serving(l), l.user, l.subchannel));
    if let Some(w) = links
        .windows(2)
        .find(|w| (w[0].user, w[0].subchannel) == (w[1].user, w[1].subchannel))
    {
        return Err(bad(&w[0], "the link is chosen twice".into()));
    }
    Ok(())
}

/// Decodes a checked decision (its links in `sorted` order) into the slot's plan, by the
/// rules and in the order of the dense decoder.
pub(crate) fn decode_decision(world: &mut World, d: &Decision, sorted: &[LinkChoice]) {
    let w = world.decide();
    let v_max = w.config.uavs.kinematics.v_max_m_per_s;
    let p_max = w.config.users.max_power_w;
    let mode = w.config.mode;
    let share = |a: f64| decode_task_share(mode, a);
    for (u, v) in d.velocity.iter().enumerate() {
        for (axis, &value) in v.iter().enumerate() {
            w.plan.uav_velocity[u][axis] = clip(value, w.counters) * v_max;
        }
    }
    for (m, user) in w.users.iter().enumerate() {
        if user.task.is_none() {
            continue;
        }
        if user.serving.is_some() {
            w.plan.uav_share[m] = share(clip(d.uav_share[m], w.counters));
        }
        w.plan.hap_share[m] = share(clip(d.hap_share[m], w.counters));
    }
    for l in sorted {
        let user = &w.users[l.user.index()];
        let (Some(uav), Some(task)) = (user.serving, user.task.as_ref()) else {
            continue;
        };
        if task.at_user_bits() == 0 {
            continue;
        }
        w.plan.requests.push(LinkRequest {
            user: l.user,
            uav,
            subchannel: l.subchannel,
            power_w: decode_share(clip(l.power, w.counters)) * p_max,
        });
    }
    let max_w = w.config.hap.backhaul.max_power_w;
    for (u, &p) in d.backhaul_power.iter().enumerate() {
        w.plan.backhaul_power_w[u] = decode_share(clip(p, w.counters)) * max_w;
    }
}

/// Clips an action value into `[-1, 1]`, counting a clip.
fn clip(v: f32, counters: &mut ConstraintCounters) -> f64 {
    let v = f64::from(v);
    if !(-1.0..=1.0).contains(&v) {
        counters.record(Constraint::ActionRange);
        return v.clamp(-1.0, 1.0);
    }
    v
}

/// Decodes the agents' actions into the slot's plan (checked by [`crate::Env::step`] already).
pub(crate) fn decode(world: &mut World, actions: &[Vec<f32>], layout: &ActionLayout) {
    let w = world.decide();
    let uavs = w.config.uavs.count;
    let n_sub = w.config.radio.subchannels;
    let v_max = w.config.uavs.kinematics.v_max_m_per_s;
    let p_max = w.config.users.max_power_w;
    let mode = w.config.mode;
    let share = |a: f64| decode_task_share(mode, a);
    for (u, a) in actions.iter().enumerate().take(uavs) {
        for axis in 0..3 {
            w.plan.uav_velocity[u][axis] = clip(a[layout.velocity(axis)], w.counters) * v_max;
        }
        for m in 0..w.users.len() {
            let user = &w.users[m];
            if user.serving.map(|s| s.index()) != Some(u) {
                continue;
            }
            let Some(task) = user.task.as_ref() else {
                continue;
            };
            let s = task.id().share_index(w.config.tasks.tasks_per_user);
            w.plan.uav_share[m] = share(clip(a[layout.uav_share(m, s)], w.counters));
            if task.at_user_bits() == 0 {
                continue;
            }
            for n in 0..n_sub {
                if !decode_binary(clip(a[layout.subchannel_choice(m, n)], w.counters)) {
                    continue;
                }
                let power_w = decode_share(clip(a[layout.power(m, n)], w.counters)) * p_max;
                w.plan.requests.push(LinkRequest {
                    user: UserId::at(m),
                    uav: UavId::at(u),
                    subchannel: SubchannelId::at(n),
                    power_w,
                });
            }
        }
    }
    let hap = &actions[uavs];
    let max_w = w.config.hap.backhaul.max_power_w;
    for u in 0..uavs {
        w.plan.backhaul_power_w[u] =
            decode_share(clip(hap[layout.backhaul_power(u)], w.counters)) * max_w;
    }
    for m in 0..w.users.len() {
        if let Some(task) = w.users[m].task.as_ref() {
            let s = task.id().share_index(w.config.tasks.tasks_per_user);
            w.plan.hap_share[m] = share(clip(hap[layout.hap_share(m, s)], w.counters));
        }
    }
}
