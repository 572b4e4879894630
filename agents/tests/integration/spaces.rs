//! The named segments of every observation and action (`models::world::spaces`) cover the
//! vectors exactly, and the values the world writes stay within their bounds over whole
//! episodes of random worlds and actions.

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::{GreedyPolicy, RandomPolicy};
use ntnsim_agents::episode::Player;
use ntnsim_env::spaces::{AgentLayout, hap_layout, uav_layout};
use ntnsim_env::{AgentSizes, Env};
use ntnsim_models::world::{Timing, WorldConfig};
use proptest::prelude::*;

fn covers(layout: &[ntnsim_env::spaces::Segment], size: usize) -> bool {
    let contiguous = layout
        .windows(2)
        .all(|w| w[0].start + w[0].len == w[1].start);
    contiguous
        && layout.first().map_or(size == 0, |s| s.start == 0)
        && layout.last().is_none_or(|s| s.start + s.len == size)
}

fn within(layout: &AgentLayout, observation: &[f32]) -> Result<(), String> {
    for s in &layout.observation {
        for (k, &v) in observation[s.start..s.start + s.len].iter().enumerate() {
            if !(v >= s.low && v <= s.high) {
                return Err(format!(
                    "{}[{k}] = {v}, outside [{}, {}]",
                    s.name, s.low, s.high
                ));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn observations_stay_within_their_segments(
        users in 1usize..7, uavs in 1usize..4, subchannels in 1usize..5, tasks in 1u32..4,
        seed in 0u64..1000, event in any::<bool>(), greedy in any::<bool>(),
    ) {
        let mut cfg = WorldConfig::default();
        cfg.users.count = users;
        cfg.uavs.count = uavs;
        cfg.radio.subchannels = subchannels;
        cfg.radio.max_subchannels_per_user = cfg.radio.max_subchannels_per_user.min(subchannels);
        cfg.tasks.tasks_per_user = tasks;
        cfg.horizon_slots = 30;
        cfg.timing = if event { Timing::Event } else { Timing::Slotted };
        let sizes = AgentSizes::of(&cfg);
        let (uav, hap) = (uav_layout(&cfg), hap_layout(&cfg));
        prop_assert!(covers(&uav.observation, sizes.uav_observation));
        prop_assert!(covers(&uav.action, sizes.uav_action));
        prop_assert!(covers(&hap.observation, sizes.hap_observation));
        prop_assert!(covers(&hap.action, sizes.hap_action));
        let mut env = Env::new(cfg).unwrap();
        let mut policy: Box<dyn Policy> = if greedy {
            Box::new(GreedyPolicy::default())
        } else {
            Box::new(RandomPolicy::default())
        };
        // Played by its action vectors (as a learner plays), so the observations are written.
        let (mut bad, mut checked) = (None, 0usize);
        let mut player = Player::dense();
        player.begin(&mut env, policy.as_mut(), seed).unwrap();
        while !env.is_done() {
            player.step(&mut env, policy.as_mut()).unwrap();
            let observations = env.observations();
            for (a, obs) in observations.iter().enumerate() {
                checked += 1;
                let layout = if a + 1 == observations.len() { &hap } else { &uav };
                if let Err(e) = within(layout, obs) {
                    bad.get_or_insert(format!("agent {a}: {e}"));
                }
            }
        }
        prop_assert!(bad.is_none(), "{:?}", bad);
        prop_assert!(checked > 0, "no observation was written");
    }
}
