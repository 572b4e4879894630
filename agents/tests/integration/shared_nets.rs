//! The shared (per-entity) networks: one set of weights at two network sizes, permuting
//! users permutes the actions (and leaves a critic's value), the ranked decoding with equal
//! scores is greedy, and evolution strategies are bit-reproducible at 1 and 2 threads and
//! across a checkpoint. (Their gathers and head sums, by hand: `sparse_sums.rs`.)

use candle_core::{Device, Tensor};
use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::learned::architecture::{Architecture, SharedConfig};
use ntnsim_agents::learned::checkpoint;
use ntnsim_agents::learned::config::{Algorithm, Decoding, LearnConfig, SearchConfig};
use ntnsim_agents::learned::evolution::centred_ranks;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::policy::LearnedPolicy;
use ntnsim_agents::learned::shared::{Role, SharedNet};
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_engine::RandomStreams;
use ntnsim_env::{ActionLayout, Env, HapTaskField, NetworkSize, ObservationLayout, UavTaskField};
use ntnsim_models::world::WorldConfig;

fn world(users: usize, uavs: usize, subchannels: usize) -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = users;
    cfg.uavs.count = uavs;
    cfg.radio.subchannels = subchannels;
    cfg.tasks.tasks_per_user = 3;
    cfg.horizon_slots = 30;
    cfg
}

/// An environment a few greedy slots in, so that tasks, buffers and ages are not all zero.
fn played(cfg: WorldConfig, slots: usize) -> Env {
    let mut env = Env::new(cfg).unwrap();
    env.reset(4).unwrap();
    let mut greedy = GreedyPolicy::default();
    let mut a = action_buffers(&env);
    for _ in 0..slots {
        greedy.act(&env, &mut a);
        env.step(&a).unwrap();
    }
    env
}

fn forward(net: &SharedNet, x: &[f32]) -> Vec<f32> {
    let t = Tensor::from_vec(x.to_vec(), (1, x.len()), &Device::Cpu).unwrap();
    net.forward(&t)
        .unwrap()
        .flatten_all()
        .unwrap()
        .to_vec1()
        .unwrap()
}

fn shared_config(algorithm_search: bool) -> LearnConfig {
    LearnConfig {
        architecture: Architecture::Shared(SharedConfig { hidden: 8 }),
        decoding: Decoding::Ranked,
        search: SearchConfig {
            population: 3,
            ..SearchConfig::default()
        },
        batch: 4,
        warmup: 4,
        buffer: if algorithm_search { 4 } else { 64 },
        ..LearnConfig::default()
    }
}

#[test]
fn the_same_weights_run_at_two_network_sizes() {
    let (small, large) = (played(world(4, 2, 3), 3), played(world(9, 3, 5), 3));
    let mut rng = RandomStreams::new(1).stream("init");
    for (role, agent) in [
        (Role::Uav(1), 1),
        (Role::Hap, usize::MAX),
        (Role::Critic, 0),
    ] {
        let net = SharedNet::new(role, NetworkSize::of(small.config()), 6, &mut rng).unwrap();
        let big = net.resized(NetworkSize::of(large.config())).unwrap();
        for (env, net) in [(&small, &net), (&large, &big)] {
            let uavs = env.config().uavs.count;
            let input: Vec<f32> = match role {
                Role::Critic => {
                    let mut x: Vec<f32> = env.observations().concat();
                    x.extend(action_buffers(env).concat());
                    x
                }
                _ => env.observations()[agent.min(uavs)].clone(),
            };
            let out = forward(net, &input);
            let want = match role {
                Role::Critic => 1,
                _ => env.agents()[agent.min(uavs)].action_size,
            };
            assert_eq!(out.len(), want, "{role:?}");
            assert!(out.iter().all(|v| v.is_finite()));
        }
        let parts = |n: &SharedNet| -> Vec<f32> {
            n.parts()
                .iter()
                .flat_map(|(_, m)| m.flat_values().unwrap())
                .collect()
        };
        assert_eq!(parts(&net), parts(&big));
    }
}

/// `perm[m]` is where user `m` goes.
fn permute(x: &[f32], perm: &[usize], positions: &dyn Fn(usize) -> Vec<usize>) -> Vec<f32> {
    let mut y = x.to_vec();
    for (m, &to) in perm.iter().enumerate() {
        for (a, b) in positions(m).into_iter().zip(positions(to)) {
            y[b] = x[a];
        }
    }
    y
}

fn uav_obs_positions(o: ObservationLayout, size: NetworkSize) -> impl Fn(usize) -> Vec<usize> {
    move |m| {
        let mut p = vec![o.user_position(m, 0), o.user_position(m, 1)];
        for f in [
            UavTaskField::Indicator,
            UavTaskField::UavCycles,
            UavTaskField::AtUser,
            UavTaskField::Buffered,
        ] {
            p.extend((0..size.tasks_per_user).map(|s| o.uav_task(f, m, s)));
        }
        p.extend([o.uav_age(m), o.associated(m)]);
        p.extend((0..size.subchannels).map(|n| o.spectral_efficiency(m, n)));
        p
    }
}

fn hap_obs_positions(o: ObservationLayout, size: NetworkSize) -> impl Fn(usize) -> Vec<usize> {
    move |m| {
        let mut p = vec![o.hap_age(m)];
        for f in [
            HapTaskField::Indicator,
            HapTaskField::HapCycles,
            HapTaskField::AtHap,
        ] {
            p.extend((0..size.tasks_per_user).map(|s| o.hap_task(f, m, s)));
        }
        for u in 0..size.uavs {
            p.extend((0..size.tasks_per_user).map(|s| o.hap_buffered(u, m, s)));
        }
        p
    }
}

fn uav_action_positions(a: ActionLayout, size: NetworkSize) -> impl Fn(usize) -> Vec<usize> {
    move |m| {
        let mut p: Vec<usize> = (0..size.subchannels)
            .map(|n| a.subchannel_choice(m, n))
            .collect();
        p.extend((0..size.subchannels).map(|n| a.power(m, n)));
        p.extend((0..size.tasks_per_user).map(|s| a.uav_share(m, s)));
        p
    }
}

fn close(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-5 * (1.0 + x.abs()))
}

#[test]
fn permuting_users_permutes_the_actions_and_not_the_value() {
    let env = played(world(6, 2, 3), 4);
    let size = NetworkSize::of(env.config());
    let (o, a) = (ObservationLayout::new(size), ActionLayout::new(size));
    let perm = [3, 0, 5, 1, 4, 2];
    let mut rng = RandomStreams::new(2).stream("init");
    let uav = SharedNet::new(Role::Uav(0), size, 8, &mut rng).unwrap();
    let obs = &env.observations()[0];
    let before = forward(&uav, obs);
    let after = forward(&uav, &permute(obs, &perm, &uav_obs_positions(o, size)));
    assert!(close(
        &permute(&before, &perm, &uav_action_positions(a, size)),
        &after
    ));
    assert!(
        close(&before[..3], &after[..3]),
        "the velocity sees no order"
    );

    let hap = SharedNet::new(Role::Hap, size, 8, &mut rng).unwrap();
    let obs = &env.observations()[2];
    let before = forward(&hap, obs);
    let after = forward(&hap, &permute(obs, &perm, &hap_obs_positions(o, size)));
    let hap_shares = |m: usize| {
        (0..size.tasks_per_user)
            .map(|s| a.hap_share(m, s))
            .collect()
    };
    assert!(close(&permute(&before, &perm, &hap_shares), &after));

    // The critic: every observation and action permuted alike, the same value.
    let critic = SharedNet::new(Role::Critic, size, 8, &mut rng).unwrap();
    let mut actions = action_buffers(&env);
    GreedyPolicy::default().act(&env, &mut actions);
    let joint = |obs: &[Vec<f32>], act: &[Vec<f32>]| -> Vec<f32> {
        let mut x = obs.concat();
        x.extend(act.concat());
        x
    };
    let obs = env.observations();
    let p_obs = [
        permute(&obs[0], &perm, &uav_obs_positions(o, size)),
        permute(&obs[1], &perm, &uav_obs_positions(o, size)),
        permute(&obs[2], &perm, &hap_obs_positions(o, size)),
    ];
    let p_act = [
        permute(&actions[0], &perm, &uav_action_positions(a, size)),
        permute(&actions[1], &perm, &uav_action_positions(a, size)),
        permute(&actions[2], &perm, &hap_shares),
    ];
    let q = forward(&critic, &joint(obs, &actions));
    let q_perm = forward(&critic, &joint(&p_obs, &p_act));
    assert!(close(&q, &q_perm), "{q:?} vs {q_perm:?}");
}

#[test]
fn ranked_decoding_with_equal_scores_plays_greedy() {
    // Equal scores leave every order greedy's (the sorts are stable after greedy's own).
    let mut env = Env::new(world(8, 2, 3)).unwrap();
    let actors = crate::common::constant_actors(&env, 0.3);
    let mut ranked = LearnedPolicy::new(actors, Algorithm::Search, None, Decoding::Ranked);
    assert_eq!(ranked.name(), "search-ranked");
    let a = run_episode(&mut env, &mut ranked, 5, |_, _| {}).unwrap();
    let fa = env.fingerprint();
    let g = run_episode(&mut env, &mut GreedyPolicy::default(), 5, |_, _| {}).unwrap();
    assert_eq!(fa, env.fingerprint());
    assert_eq!(a.mean_slot_aoi, g.mean_slot_aoi);
}

#[test]
fn centred_ranks_give_the_lowest_aoi_the_top_utility() {
    // AoI [3, 1, 2]: ranked worst to best 3 (rank 0), 2 (1), 1 (2); u = rank/2 − ½.
    assert_eq!(centred_ranks(&[3.0, 1.0, 2.0]), vec![-0.5, 0.5, 0.0]);
}

fn search_trainer(cfg: &WorldConfig) -> Trainer {
    let env = Env::new(cfg.clone()).unwrap();
    let obs: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    Trainer::for_size(
        Algorithm::Search,
        shared_config(true),
        Some(NetworkSize::of(cfg)),
        &obs,
        &act,
        7,
    )
    .unwrap()
}

fn generations(
    m: &mut Trainer,
    cfg: &WorldConfig,
    range: std::ops::RangeInclusive<u64>,
    threads: usize,
) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    for g in range {
        pool.install(|| m.search_generation(cfg, g, 7)).unwrap();
    }
}

#[test]
fn a_search_is_the_same_at_1_and_2_threads_and_after_a_checkpoint() {
    let cfg = world(5, 2, 3);
    let mut one = search_trainer(&cfg);
    generations(&mut one, &cfg, 1..=2, 1);
    let mut two = search_trainer(&cfg);
    generations(&mut two, &cfg, 1..=2, 2);
    let start = search_trainer(&cfg).actor_weights().unwrap();
    assert_eq!(one.actor_weights().unwrap(), two.actor_weights().unwrap());
    assert_ne!(one.actor_weights().unwrap(), start, "the weights moved");

    let dir = tempfile::tempdir().unwrap();
    let mut half = search_trainer(&cfg);
    generations(&mut half, &cfg, 1..=1, 2);
    checkpoint::save(dir.path(), &half, "digest", 1, 7).unwrap();
    let mut resumed = checkpoint::load(dir.path()).unwrap().trainer().unwrap();
    generations(&mut resumed, &cfg, 2..=2, 2);
    assert_eq!(
        resumed.actor_weights().unwrap(),
        one.actor_weights().unwrap()
    );

    // The shared policy runs at another size (4 UAVs: the trained UAV actors in turn).
    let loaded = checkpoint::load(dir.path()).unwrap();
    let mut other = Env::new(world(11, 4, 2)).unwrap();
    let mut policy = loaded.policy_for(&other).unwrap();
    let r = run_episode(&mut other, &mut policy, 3, |_, _| {}).unwrap();
    assert!(r.mean_slot_aoi.is_finite() && r.slots > 0);
}

#[test]
fn p2p_averaging_makes_the_shared_uav_actors_equal_and_leaves_the_hap_alone() {
    let cfg = world(5, 3, 3);
    let env = Env::new(cfg.clone()).unwrap();
    let obs: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    let size = Some(NetworkSize::of(&cfg));
    let m = Trainer::for_size(Algorithm::Vfrl, shared_config(false), size, &obs, &act, 1).unwrap();
    let values = |i: usize| m.learners[i].actor.flat_values().unwrap();
    let (u0, u1, u2, hap) = (values(0), values(1), values(2), values(3));
    assert_ne!(u0, u1, "independent initial weights");
    m.average_actors().unwrap();
    // Element by element: the mean of the three UAVs' values (summed in agent order).
    let mean: Vec<f32> = (0..u0.len())
        .map(|k| (u0[k] + u1[k] + u2[k]) / 3.0)
        .collect();
    assert_eq!(values(0), values(1));
    assert_eq!(values(1), values(2));
    assert!(close(&values(0), &mean));
    assert_eq!(values(3), hap);
}

#[test]
fn the_observation_layout_names_what_the_writers_put_there() {
    // The shared networks read the flat observations through `ObservationLayout`; the
    // writers (`observe.rs`) fill them in order. Checked against the world itself.
    let env = played(world(6, 2, 3), 5);
    let size = NetworkSize::of(env.config());
    let o = ObservationLayout::new(size);
    let w = env.world();
    let (uavs, users) = (w.uavs(), w.users());
    let width = env.config().area.width_m;
    for (u, obs) in env.observations()[..2].iter().enumerate() {
        assert_eq!(o.spectral_efficiency(5, 2), obs.len() - 1, "the last value");
        assert_eq!(
            obs[o.uav_position(1, 0)],
            (uavs[1].position.x / width) as f32
        );
        for (m, user) in users.iter().enumerate() {
            assert_eq!(obs[o.uav_age(m)], user.slot_age.get() as f32 / 10.0);
            let mine = user.serving.is_some_and(|s| s.index() == u);
            assert_eq!(obs[o.associated(m)], f32::from(u8::from(mine)));
            assert_eq!(
                obs[o.user_position(m, 0)],
                (user.mobility.position.x / width) as f32
            );
            if let Some(t) = user.task.as_ref() {
                let s = t.id().share_index(3);
                assert_eq!(obs[o.uav_task(UavTaskField::Indicator, m, s)], 1.0);
            }
        }
    }
    let hap = &env.observations()[2];
    assert_eq!(o.hap_buffered(1, 5, 2), hap.len() - 1, "the last value");
    for (m, user) in users.iter().enumerate() {
        assert_eq!(hap[o.hap_age(m)], user.slot_age.get() as f32 / 10.0);
        if let Some(t) = user.task.as_ref() {
            let s = t.id().share_index(3);
            assert_eq!(hap[o.hap_task(HapTaskField::Indicator, m, s)], 1.0);
        }
    }
}
