//! Playing a policy in an environment: one step at a time ([`Player`]) or one whole episode
//! ([`run_episode`]). Every front end steps through the same [`Player`] — runs, comparisons,
//! sweeps, training evaluations, the benchmarks, Python's reference loop — so the sparse and
//! the dense path are chosen, and fall back, by one rule.

use ntnsim_env::{Decision, Env, EnvError, StepResult};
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

/// How a [`Player`] steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// By the policy's [`Decision`]s ([`Policy::decide`]), the observations off.
    Sparse,
    /// By its dense action vectors ([`Policy::act`]).
    Dense,
}

impl Path {
    /// `"sparse"` or `"dense"`.
    pub fn name(self) -> &'static str {
        match self {
            Path::Sparse => "sparse",
            Path::Dense => "dense",
        }
    }
}

/// Steps one environment with one policy, by its decisions when it has the sparse path and by
/// its dense action vectors otherwise, with the buffers of both reused from step to step.
///
/// The rule: an episode starts unobserved; a policy that decides plays sparse (it must not
/// read the observations); one that does not — or that gives the sparse path up at some step,
/// or any policy when the player is built with [`Player::dense`] — plays its action vectors
/// from there on, with the observations as the caller set them before [`Player::begin`]
/// ([`Env::set_observing`]; a learned policy needs them on, the default).
pub struct Player {
    decision: Decision,
    actions: Vec<Vec<f32>>,
    path: Path,
    force_dense: bool,
    observing: bool,
}

impl Player {
    /// A player that takes the sparse path where the policy offers it.
    pub fn new() -> Player {
        Player {
            decision: Decision::default(),
            actions: Vec::new(),
            path: Path::Dense,
            force_dense: false,
            observing: true,
        }
    }

    /// A player that plays the dense action vectors whatever the policy (as a learner, or
    /// Python, sees the environment).
    pub fn dense() -> Player {
        Player {
            force_dense: true,
            ..Player::new()
        }
    }

    /// The path of the episode so far.
    pub fn path(&self) -> Path {
        self.path
    }

    /// Resets `env` and `policy` to episode `seed` and chooses the path.
    pub fn begin(
        &mut self,
        env: &mut Env,
        policy: &mut dyn Policy,
        seed: u64,
    ) -> Result<(), EnvError> {
        self.observing = env.observing();
        // Reset unobserved: a policy that decides never needs the observations, and one that
        // does not gets them at once (turning them on observes).
        env.set_observing(false);
        if let Err(e) = env.reset(seed) {
            env.set_observing(self.observing);
            return Err(e);
        }
        policy.reset(seed);
        let world = env.world();
        self.decision = Decision::new(world.uavs().len(), world.users().len());
        let sparse = !self.force_dense && !env.is_done() && policy.decide(env, &mut self.decision);
        self.path = Path::Dense;
        if sparse {
            self.path = Path::Sparse;
        } else {
            self.go_dense(env);
        }
        Ok(())
    }

    /// From here on, the dense path, with the caller's observations.
    fn go_dense(&mut self, env: &mut Env) {
        self.path = Path::Dense;
        env.set_observing(self.observing);
        self.actions = action_buffers(env);
    }

    /// Plays one slot of the episode [`Player::begin`] started (not yet done).
    pub fn step(&mut self, env: &mut Env, policy: &mut dyn Policy) -> Result<StepResult, EnvError> {
        let step = match self.path {
            Path::Sparse => env.step_decision(&self.decision)?,
            Path::Dense => {
                policy.act(env, &mut self.actions);
                env.step(&self.actions)?
            }
        };
        // A policy may give the sparse path up; it is played densely from here on.
        if self.path == Path::Sparse && !env.is_done() && !policy.decide(env, &mut self.decision) {
            self.go_dense(env);
        }
        Ok(step)
    }

    /// Leaves `env` observing as it was before [`Player::begin`].
    pub fn end(&mut self, env: &mut Env) {
        env.set_observing(self.observing);
    }
}

impl Default for Player {
    fn default() -> Self {
        Player::new()
    }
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

/// [`run_episode`] whose `on_step` may fail (a full disk while streaming rows) and may take
/// out what the environment recorded (its trace): the episode stops at the first error,
/// which is returned.
pub fn try_run_episode<E: From<EnvError>>(
    env: &mut Env,
    policy: &mut dyn Policy,
    seed: u64,
    mut on_step: impl FnMut(&mut Env, &StepResult) -> Result<(), E>,
) -> Result<EpisodeSummary, E> {
    let mut player = Player::new();
    player.begin(env, policy, seed)?;
    let played = play_to_end(&mut player, env, policy, &mut on_step);
    player.end(env);
    let (total_reward, terminated) = played?;
    Ok(EpisodeSummary::of(
        env,
        policy,
        seed,
        total_reward,
        terminated,
    ))
}

impl EpisodeSummary {
    /// The summary of the episode `env` has played.
    pub(crate) fn of(
        env: &Env,
        policy: &dyn Policy,
        seed: u64,
        total_reward: f64,
        terminated: bool,
    ) -> EpisodeSummary {
        let stats = env.world().stats();
        EpisodeSummary {
            policy: policy.name().to_owned(),
            seed,
            slots: stats.slots,
            mean_slot_aoi: stats.mean_slot_aoi(),
            total_reward,
            tasks_completed: stats.tasks_completed,
            terminated,
        }
    }
}

/// Steps the begun episode to its end; the sum of rewards and whether it terminated.
fn play_to_end<E: From<EnvError>>(
    player: &mut Player,
    env: &mut Env,
    policy: &mut dyn Policy,
    on_step: &mut impl FnMut(&mut Env, &StepResult) -> Result<(), E>,
) -> Result<(f64, bool), E> {
    let (mut total_reward, mut terminated) = (0.0, false);
    while !env.is_done() {
        let step = player.step(env, policy)?;
        total_reward += f64::from(step.reward);
        terminated = step.terminated;
        on_step(env, &step)?;
    }
    Ok((total_reward, terminated))
}
