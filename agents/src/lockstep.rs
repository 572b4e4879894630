//! Batched evaluation: one policy's episodes in many worlds (seeds, or points of a sweep that
//! share a world) played in lockstep. Each slot, every learned actor's forward pass runs once
//! over the live worlds' stacked observations ([`Net::forward_worlds`]) and each world's outputs
//! go back to that world's own policy ([`Actors`]), whose act composes them (its optimiser, its
//! wrappers) as when it plays alone: world by world the same bytes as [`run_episode`], in far
//! fewer, taller matrix products. A policy without actor networks plays its worlds one after
//! another, as [`run_episode`] does.
//!
//! [`run_episode`]: crate::episode::run_episode

use ntnsim_env::{Env, EnvError, StepResult};
use ntnsim_models::world::WorldConfig;

use crate::episode::{EpisodeSummary, Path, Player, run_episode};
use crate::learned::architecture::Net;
use crate::learned::checkpoint::CheckpointError;
use crate::{Actors, Policy, PolicySpec};

/// At most this many users' rows (over every world stacked) in one forward pass: the paper's
/// 40 users in 16 worlds. Taller passes no longer pay for their products and outgrow the
/// caches.
const STACKED_USERS: usize = 640;

/// At most this many worlds in one lockstep.
const MOST_WORLDS: usize = 16;

/// One world of a [`Lockstep`]: its environment, its own instance of the policy, its seed.
pub struct Lane {
    env: Env,
    policy: Box<dyn Policy>,
    seed: u64,
}

impl Lane {
    /// The environment (after [`Lockstep::play`], at the episode's end).
    pub fn env(&self) -> &Env {
        &self.env
    }

    /// This world's policy (its name, its solver's counts).
    pub fn policy(&self) -> &dyn Policy {
        self.policy.as_ref()
    }

    /// The episode's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

/// Episodes of one policy in worlds of one configuration, played together.
pub struct Lockstep {
    lanes: Vec<Lane>,
}

impl Lockstep {
    /// A world of `world` and an instance of `spec`'s policy for each of `seeds`: every lane's
    /// networks are one checkpoint's, which is what lets one forward pass serve them all.
    pub fn new(
        spec: &PolicySpec,
        world: &WorldConfig,
        seeds: &[u64],
    ) -> Result<Lockstep, LockstepError> {
        let lanes = seeds
            .iter()
            .map(|&seed| {
                let env = Env::new(world.clone())?;
                let policy = spec.build(&env)?;
                Ok(Lane { env, policy, seed })
            })
            .collect::<Result<_, LockstepError>>()?;
        Ok(Lockstep { lanes })
    }

    /// How many of `spec`'s worlds of `world` one lockstep should hold: as many as one forward
    /// pass stacks (at most 16, and 640 users' rows) for a policy that acts through networks;
    /// one for any other, which stacking gains nothing while every world held is memory.
    pub fn worlds_for(spec: &PolicySpec, world: &WorldConfig) -> usize {
        if !spec.acts_through_networks() {
            return 1;
        }
        (STACKED_USERS / world.users.count.max(1)).clamp(1, MOST_WORLDS)
    }

    /// The worlds, in the order of the seeds.
    pub fn lanes(&self) -> &[Lane] {
        &self.lanes
    }

    /// Plays every world's episode to its end: each one's summary, or the error that stopped
    /// it (the others play on).
    pub fn play(&mut self) -> Vec<Result<EpisodeSummary, EnvError>> {
        self.play_observed(|_, _, _| {})
    }

    /// [`Lockstep::play`], `on_step` seeing every world's every step (with the world's index).
    pub fn play_observed(
        &mut self,
        mut on_step: impl FnMut(usize, &Env, &StepResult),
    ) -> Vec<Result<EpisodeSummary, EnvError>> {
        let batched =
            self.lanes.len() > 1 && self.lanes.iter_mut().all(|l| l.policy.actors().is_some());
        if !batched {
            return (self.lanes.iter_mut().enumerate())
                .map(|(i, l)| {
                    run_episode(&mut l.env, l.policy.as_mut(), l.seed, |env, step| {
                        on_step(i, env, step)
                    })
                })
                .collect();
        }
        let n = self.lanes.len();
        let mut players: Vec<Player> = (0..n).map(|_| Player::new()).collect();
        let mut stopped: Vec<Option<EnvError>> = (0..n).map(|_| None).collect();
        let mut totals = vec![(0.0f64, false); n];
        for ((lane, player), stop) in self.lanes.iter_mut().zip(&mut players).zip(&mut stopped) {
            *stop = player
                .begin(&mut lane.env, lane.policy.as_mut(), lane.seed)
                .err();
        }
        loop {
            let live: Vec<usize> = (0..n)
                .filter(|&i| stopped[i].is_none() && !self.lanes[i].env.is_done())
                .collect();
            if live.is_empty() {
                break;
            }
            self.forward(&live, &players);
            for &i in &live {
                let lane = &mut self.lanes[i];
                match players[i].step(&mut lane.env, lane.policy.as_mut()) {
                    Ok(step) => {
                        totals[i] = (totals[i].0 + f64::from(step.reward), step.terminated);
                        on_step(i, &lane.env, &step);
                    }
                    Err(e) => stopped[i] = Some(e),
                }
            }
        }
        let lanes = self
            .lanes
            .iter_mut()
            .zip(&mut players)
            .zip(stopped)
            .zip(totals);
        lanes
            .map(|(((lane, player), stop), (reward, terminated))| {
                player.end(&mut lane.env);
                match stop {
                    Some(e) => Err(e),
                    None => Ok(EpisodeSummary::of(
                        &lane.env,
                        lane.policy.as_ref(),
                        lane.seed,
                        reward,
                        terminated,
                    )),
                }
            })
            .collect()
    }

    /// Every actor's outputs for the live worlds that act densely this slot, from one forward
    /// pass over their stacked observations, handed to each world's policy. Where the pass
    /// fails each policy runs its own (the same outputs, or its own handling of the failure).
    fn forward(&mut self, live: &[usize], players: &[Player]) {
        let acting: Vec<usize> = live
            .iter()
            .copied()
            .filter(|&i| players[i].path() == Path::Dense)
            .collect();
        let Some(&first) = acting.first() else { return };
        let users = self.lanes[first].env.config().users.count.max(1);
        for group in acting.chunks((STACKED_USERS / users).max(1)) {
            self.forward_group(group);
        }
    }

    /// [`Lockstep::forward`] over the worlds `group`.
    fn forward_group(&mut self, group: &[usize]) {
        let first = group[0];
        let agents = self.lanes[first].env.observations().len();
        for agent in 0..agents {
            let stacked: Vec<f32> = group
                .iter()
                .flat_map(|&i| self.lanes[i].env.observations()[agent].iter().copied())
                .collect();
            let Some(outputs) = self.lanes[first]
                .policy
                .actors()
                .and_then(|a| stacked_outputs(a, agent, stacked, group.len()))
            else {
                continue;
            };
            let width = outputs.len() / group.len();
            for (k, &i) in group.iter().enumerate() {
                if let Some(actors) = self.lanes[i].policy.actors() {
                    actors.set_outputs(agent, &outputs[k * width..(k + 1) * width]);
                }
            }
        }
    }
}

/// Agent `agent`'s network over `worlds` worlds' stacked observations, flat; `None` if there
/// is no such network or the pass fails.
fn stacked_outputs(
    actors: &mut dyn Actors,
    agent: usize,
    stacked: Vec<f32>,
    worlds: usize,
) -> Option<Vec<f32>> {
    let net: &Net = actors.nets().get(agent)?;
    let len = stacked.len() / worlds.max(1);
    let x =
        candle_core::Tensor::from_vec(stacked, (worlds, len), &candle_core::Device::Cpu).ok()?;
    let y = net.forward_worlds(&x, worlds).ok()?;
    y.flatten_all().ok()?.to_vec1::<f32>().ok()
}

/// A lockstep's worlds could not be made.
#[derive(Debug, thiserror::Error)]
pub enum LockstepError {
    /// A world's environment.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The policy (a checkpoint that does not load or fit).
    #[error(transparent)]
    Policy(#[from] CheckpointError),
}
