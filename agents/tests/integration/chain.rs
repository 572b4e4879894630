//! MADDPG assigns credit over many steps: on the chain task (reward only at the 30th step,
//! γ = 0.99) the tuned hyperparameters take the deterministic policy from standing still
//! (score about −0.5; `x_T` from starts in [−1, 0]) to the optimum's neighbourhood (1 is the
//! best, reached by always moving right). A sign error in the TD target, a `done` flag
//! read the wrong way round or a critic blind to the action would all leave it below 0.
//! Seeds 1 to 8 with these settings (measured): seven end at 1.00, one at −0.20; seed 1 is
//! one of the seven.

use ntnsim_agents::learned::chain::Chain;
use ntnsim_agents::learned::config::LearnConfig;

#[test]
fn maddpg_learns_a_delayed_reward_over_thirty_steps() {
    let config = LearnConfig {
        actor_hidden: vec![32, 32],
        critic_hidden: vec![64, 64],
        actor_lr: 1e-3,
        critic_lr: 1e-3,
        tau: 0.02,
        batch: 32,
        warmup: 128,
        noise_decay: 0.95,
        ..LearnConfig::default()
    };
    let chain = Chain {
        steps: 30,
        distractors: 0,
    };
    let o = chain.train(config, 60, 1).unwrap();
    let best = o.after.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let last = *o.after.last().unwrap();
    assert!(
        o.before < 0.5,
        "an untrained actor is not already good: {}",
        o.before
    );
    assert!(
        best > 0.9 && last > 0.8,
        "before {}, best {best}, last {last}",
        o.before
    );
}
