//! A training's scores: the current actors on the validation seeds (to keep the best), and
//! the final evaluation on held-out seeds — the last actors, the selected ones (kept alone in
//! `policy/`), greedy, random and MaxAge — written to `evaluation.json`.

use ntnsim_agents::PolicySpec;
use ntnsim_agents::learned::checkpoint;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::training::{HeldOutSeeds, current_policy, evaluate};
use ntnsim_env::Env;

use super::records::{BestScore, TrainReport};
use super::{TrainError, TrainOptions};
use crate::output::ResultFolder;
use crate::scenario::Scenario;

/// The current actors' score on the validation seeds.
pub(crate) fn validate(
    env: &mut Env,
    m: &Trainer,
    scenario: &Scenario,
    opts: &TrainOptions,
) -> Result<f64, TrainError> {
    let mut policy = current_policy(m)?;
    let episodes = opts.select_episodes.max(1);
    Ok(evaluate(
        env,
        &mut policy,
        scenario.seed,
        HeldOutSeeds::Validation,
        episodes,
    )?)
}

/// Where a training ended: the best validation score so far (its episode), the last episode
/// trained, the scenario's digest.
pub(crate) struct Done<'a> {
    pub(crate) best: Option<BestScore>,
    pub(crate) last_episode: u64,
    pub(crate) digest: &'a str,
}

/// Saves the last trainer in `final/`, then the final evaluation on held-out seeds — the last
/// actors, the selected ones (kept alone in `policy/`), greedy, random and MaxAge — written
/// to `evaluation.json`.
pub(crate) fn finish(
    env: &mut Env,
    m: Trainer,
    done: &Done<'_>,
    scenario: &Scenario,
    opts: &TrainOptions,
    folder: &mut ResultFolder,
) -> Result<TrainReport, TrainError> {
    let (seed, digest) = (scenario.seed, done.digest);
    checkpoint::save(&opts.out.join("final"), &m, digest, done.last_episode, seed)?;
    let n = opts.eval_episodes.max(1);
    let ev = HeldOutSeeds::Evaluation;
    let score = |env: &mut Env, spec: PolicySpec| -> Result<f64, TrainError> {
        let mut policy = spec.build(env)?;
        Ok(evaluate(env, policy.as_mut(), seed, ev, n)?)
    };
    let last = evaluate(env, &mut current_policy(&m)?, seed, ev, n)?;
    // The selected actors (read once), their score, and them alone in `policy/`.
    let (learned, policy, policy_episode, selected) = match done.best {
        Some(BestScore { episode, .. }) => {
            let loaded = checkpoint::load(&opts.out.join("best"))?;
            let score = evaluate(env, &mut loaded.policy_for(env)?, seed, ev, n)?;
            (score, "best", episode, loaded.trainer()?)
        }
        None => (last, "final", done.last_episode, m),
    };
    let actors = checkpoint::Contents::Actors;
    let policy_dir = opts.out.join("policy");
    checkpoint::save_contents(&policy_dir, &selected, digest, policy_episode, seed, actors)?;
    let greedy = score(env, const { PolicySpec::built_in("greedy") })?;
    let greedy_validation = if opts.select_every > 0 {
        let k = opts.select_episodes.max(1);
        let mut greedy = const { PolicySpec::built_in("greedy") }.build(env)?;
        Some(evaluate(
            env,
            greedy.as_mut(),
            seed,
            HeldOutSeeds::Validation,
            k,
        )?)
    } else {
        None
    };
    let report = TrainReport {
        algorithm: opts.algorithm,
        episodes: opts.episodes,
        learned_mean_slot_aoi: learned,
        policy: policy.into(),
        policy_episode,
        last_mean_slot_aoi: last,
        greedy_mean_slot_aoi: greedy,
        random_mean_slot_aoi: score(env, const { PolicySpec::built_in("random") })?,
        max_age_mean_slot_aoi: Some(score(env, const { PolicySpec::built_in("max_age") })?),
        greedy_validation_mean_slot_aoi: greedy_validation,
        steps_per_sec: 0.0,
    };
    let mut text =
        serde_json::to_string_pretty(&report).map_err(|e| TrainError::Input(e.to_string()))?;
    text.push('\n');
    folder.write("evaluation.json", text.as_bytes())?;
    Ok(report)
}
