//! Running one episode of a policy in an environment.

use ntnsim_models::world::{Decision, Env, EnvError, StepResult};
use serde::Serialize;

use crate::{Policy, action_buffers};

/// The outcome of one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeSummary {
    /// The policy's name.
    pub policy: String,
    /// The episode's seed.
    pub seed: u64,
    /// Slots played.
    pub slots: u64,
    /// The average over slots of the mean slot AoI (the paper's objective), slots.
    pub mean_slot_aoi: f64,
    /// The sum of rewards.
    pub total_reward: f64,
    /// Tasks completed.
    pub tasks_completed: u64,
    /// Whether every user completed every task before the horizon.
    pub terminated: bool,
}

/// Plays one episode of `policy` in `env` from `seed`; `on_step` sees every step's result.
pub fn run_episode(
    env: &mut Env,
    policy: &mut dyn Policy,
    seed: u64,
    mut on_step: impl FnMut(&Env, &StepResult),
) -> Result<EpisodeSummary, EnvError> {
    try_run_episode(env, policy, seed, |env, step| {
        on_step(env, step);
        Ok::<(), EnvError>(())
    })
}

/// [`run_episode`] whose `on_step` may fail (a full disk while streaming rows): the episode
/// stops at the first error, which is returned.
pub fn try_run_episode<E: From<EnvError>>(
    env: &mut Env,
    policy: &mut dyn Policy,
    seed: u64,
    mut on_step: impl FnMut(&Env, &StepResult) -> Result<(), E>,
) -> Result<EpisodeSummary, E> {
    let observing = env.observing();
    // Reset unobserved: a policy that decides never needs the observations, and one that
    // does not gets them at once (turning them on observes).
    env.set_observing(false);
    let played = match env.reset(seed) {
        Ok(_) => {
            policy.reset(seed);
            play(env, policy, observing, &mut on_step)
        }
        Err(e) => Err(E::from(e)),
    };
    env.set_observing(observing);
    let (total_reward, terminated) = played?;
    let stats = env.world().stats();
    Ok(EpisodeSummary {
        policy: policy.name().to_owned(),
        seed,
        slots: stats.slots,
        mean_slot_aoi: stats.sum_mean_slot_aoi / stats.slots.max(1) as f64,
        total_reward,
        tasks_completed: stats.tasks_completed,
        terminated,
    })
}

/// Steps `env` (just reset, unobserved) to the episode's end with `policy`: by its
/// decisions if it has the sparse path ([`Policy::decide`]), else by its dense action
/// vectors with the observations turned back to `observing`. Returns the sum of rewards and
/// whether the episode terminated.
fn play<E: From<EnvError>>(
    env: &mut Env,
    policy: &mut dyn Policy,
    observing: bool,
    on_step: &mut impl FnMut(&Env, &StepResult) -> Result<(), E>,
) -> Result<(f64, bool), E> {
    let world = env.world();
    let mut decision = Decision::new(world.uavs().len(), world.users().len());
    let mut sparse = !env.is_done() && policy.decide(env, &mut decision);
    let mut actions = if sparse {
        Vec::new()
    } else {
        env.set_observing(observing);
        action_buffers(env)
    };
    let (mut total_reward, mut terminated) = (0.0, false);
    while !env.is_done() {
        let step = if sparse {
            env.step_decision(&decision)?
        } else {
            policy.act(env, &mut actions);
            env.step(&actions)?
        };
        total_reward += f64::from(step.rewards[0]);
        terminated = step.terminated;
        on_step(env, &step)?;
        if sparse && !env.is_done() {
            sparse = policy.decide(env, &mut decision);
            if !sparse {
                // A policy may give the sparse path up; it is played densely from here on.
                env.set_observing(true);
                actions = action_buffers(env);
            }
        }
    }
    Ok((total_reward, terminated))
}
