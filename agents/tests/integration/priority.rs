//! Priority-residual actors (`GuideMode::Priority`): the greedy heuristic's CPU order shifted
//! by learned offsets, every CPU still filled as greedy fills it.

use ntnsim_agents::baselines::{GreedyPolicy, PriorityOffsets};
use ntnsim_agents::learned::config::{Algorithm, GuideConfig, GuideMode};
use ntnsim_agents::learned::priority::PriorityComposer;
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_engine::RandomStreams;
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;
use rand::RngExt;

/// 12 users, 2 UAVs, 4 subchannels, 3 tasks each, 40 slots: more users than subchannels, so
/// that the CPUs have several tasks to order.
fn crowded_env() -> Env {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 12;
    cfg.radio.subchannels = 4;
    cfg.tasks.tasks_per_user = 3;
    cfg.horizon_slots = 40;
    Env::new(cfg).unwrap()
}

fn priority_guide(slots: f64) -> GuideConfig {
    GuideConfig {
        mode: GuideMode::Priority,
        priority_slots: slots,
        ..GuideConfig::default()
    }
}

/// The decoded shares at `positions` of `action`, summed.
fn share_sum(action: &[f32], positions: std::ops::Range<usize>) -> f64 {
    positions.map(|k| f64::from((action[k] + 1.0) / 2.0)).sum()
}

#[test]
fn a_priority_policy_without_correction_is_greedy() {
    // A uniform offset shifts every key alike, so the CPU order stays greedy's; what changes
    // the play of the near-1 actors is the residual correction of the other values (every
    // power and velocity moved half way toward its maximum).
    let guide = priority_guide(50.0);
    crate::common::zero_correction_plays_greedy(
        &mut crowded_env(),
        &guide,
        "maddpg+greedy-priority",
    );
}

#[test]
fn random_priorities_reorder_the_cpus_but_fill_them_as_greedy_does() {
    let mut env = crowded_env();
    let layout = env.layout();
    let uavs = env.config().uavs.count;
    let mut composer = PriorityComposer::of(Some(&priority_guide(100.0))).unwrap();
    let mut greedy = GreedyPolicy::default();
    let mut rng = RandomStreams::new(7).stream("offsets");
    let mut reordered = 0;
    for seed in 0..4 {
        env.reset(seed).unwrap();
        let mut corrections = action_buffers(&env);
        let (mut played, mut plain) = (action_buffers(&env), action_buffers(&env));
        while !env.is_done() {
            for (i, c) in corrections.iter_mut().enumerate() {
                let shares = if i < uavs {
                    layout.uav_shares()
                } else {
                    layout.hap_shares()
                };
                for k in shares {
                    c[k] = rng.random::<f32>() * 2.0 - 1.0;
                }
            }
            composer.compose(&env, &corrections, &mut played);
            greedy.act(&env, &mut plain);
            // The HAP's shares sum to what greedy's do, whatever the order: its CPU is
            // filled as far as the bits allow, never beyond.
            let hap = &played[uavs];
            let (p, g) = (
                share_sum(hap, layout.hap_shares()),
                share_sum(&plain[uavs], layout.hap_shares()),
            );
            assert!((p - g).abs() < 1e-5, "HAP shares {p} against greedy's {g}");
            assert!(p <= 1.0 + 1e-6);
            if hap[layout.hap_shares()] != plain[uavs][layout.hap_shares()] {
                reordered += 1;
            }
            env.step(&played).unwrap();
        }
    }
    assert!(
        reordered > 10,
        "the offsets changed the HAP's shares in {reordered} slots"
    );
}

#[test]
fn a_task_moved_first_gets_the_hap_before_every_other() {
    let mut env = crowded_env();
    let layout = env.layout();
    let uavs = env.config().uavs.count;
    let capacity = env.config().hap.cpu.bits_per_slot();
    let mut greedy = GreedyPolicy::default();
    let mut offsets = action_buffers(&env);
    let mut played = action_buffers(&env);
    let (mut checked, mut greedy_gave_less) = (0, 0);
    for seed in 0..4 {
        env.reset(seed).unwrap();
        while !env.is_done() {
            // The youngest task with bits for the HAP, moved ahead of every other.
            let users = env.world().users();
            let tasks_per_user = env.config().tasks.tasks_per_user;
            let youngest = (0..users.len())
                .filter_map(|m| {
                    let t = users[m].task.as_ref()?;
                    let bits = t.at_hap_bits() + t.buffered_bits().iter().sum::<u64>();
                    (bits > 0).then_some((
                        t.generated_slot(),
                        m,
                        t.id().share_index(tasks_per_user),
                        bits,
                    ))
                })
                .max();
            greedy.act(&env, &mut played);
            if let Some((_, m, s, bits)) = youngest {
                let k = layout.hap_share(m, s);
                let plain = (played[uavs][k] + 1.0) / 2.0;
                offsets.iter_mut().for_each(|o| o.fill(0.0));
                offsets[uavs][k] = 1.0;
                let first = PriorityOffsets {
                    offsets: &offsets,
                    slots: 1e6,
                };
                greedy.act_with_priorities(&env, first, &mut played);
                // First in line, it gets all its bits' worth (greedy's slack included), or
                // the whole CPU.
                let want = ((bits as f64 + 1e-5 * capacity).min(capacity) / capacity) as f32;
                let got = (played[uavs][k] + 1.0) / 2.0;
                assert!((got - want).abs() < 1e-6, "share {got}, want {want}");
                checked += 1;
                if plain < got - 1e-6 {
                    greedy_gave_less += 1;
                }
            }
            env.step(&played).unwrap();
        }
    }
    assert!(
        checked > 20 && greedy_gave_less > 0,
        "{checked} checked, {greedy_gave_less}"
    );
}

#[test]
fn a_priority_trainer_starts_at_greedy_and_learns_from_its_corrections() {
    use ntnsim_agents::learned::config::LearnConfig;
    use ntnsim_agents::learned::maddpg::Trainer;
    use ntnsim_agents::learned::replay::Transition;
    let mut env = crowded_env();
    let obs_sizes: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act_sizes: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    let config = LearnConfig {
        actor_hidden: vec![16],
        critic_hidden: vec![16],
        actor_lr: 1e-3,
        batch: 8,
        warmup: 8,
        guide: Some(priority_guide(2.0)),
        ..LearnConfig::default()
    };
    let mut m = Trainer::new(Algorithm::Maddpg, config, &obs_sizes, &act_sizes, 3).unwrap();
    let mut composer = PriorityComposer::of(m.config.guide.as_ref()).unwrap();
    let mut corrections = action_buffers(&env);
    let mut played = action_buffers(&env);
    let mut greedy_actions = action_buffers(&env);
    env.reset(1).unwrap();
    // Zero correction: the composed play is greedy's (to the rounding of the residual's
    // decode and re-encode, which the world's decoding does not see: the fingerprint test).
    m.act(env.observations(), None, &mut corrections).unwrap();
    assert!(corrections.iter().flatten().all(|&v| v == 0.0));
    composer.compose(&env, &corrections, &mut played);
    GreedyPolicy::default().act(&env, &mut greedy_actions);
    for (p, g) in played.iter().flatten().zip(greedy_actions.iter().flatten()) {
        assert!((p - g).abs() < 1e-6, "{p} against greedy's {g}");
    }
    // The demonstration episodes' "actions" are noisy corrections, not greedy's values.
    m.explore_demo(&greedy_actions, &mut corrections);
    let values: Vec<f32> = corrections.iter().flatten().copied().collect();
    let mean = values.iter().map(|v| f64::from(*v)).sum::<f64>() / values.len() as f64;
    assert!(
        mean.abs() < 0.05 && values.iter().any(|&v| v != 0.0),
        "mean {mean}"
    );
    // Learning from stored corrections moves the actors off zero.
    let mut obs = env.observations().to_vec();
    let mut updated = 0;
    while !env.is_done() {
        m.explore(&obs, None, &mut corrections).unwrap();
        composer.compose(&env, &corrections, &mut played);
        let step = env.step(&played).unwrap();
        m.remember(&Transition {
            obs: &obs,
            actions: &corrections,
            guide: None,
            next_guide: None,
            reward: step.reward,
            next_obs: env.observations(),
            done: step.terminated || step.truncated,
        });
        obs.clone_from_slice(env.observations());
        if m.update().unwrap().is_some() {
            updated += 1;
        }
    }
    assert!(updated > 10, "{updated} updates");
    m.act(&obs, None, &mut corrections).unwrap();
    assert!(corrections.iter().flatten().any(|&v| v != 0.0));
}
