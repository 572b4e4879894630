//! The NTN world end to end: invariants over random worlds and actions, hand-worked slot
//! traces, determinism, and snapshots of short trajectories.

use ntnsim_agents::baselines::{GreedyPolicy, RandomPolicy};
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_env::Env;
use ntnsim_models::channel::{ChannelConfig, Fading, FreeSpace, PathLossConfig};
use ntnsim_models::compute::TransmissionMode;
use ntnsim_models::csi::CsiModel;
use ntnsim_models::mobility::MobilityConfig;
use ntnsim_models::world::{Timing, World, WorldConfig};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

fn small_world(users: usize, uavs: usize, subchannels: usize, tasks: u32) -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = users;
    cfg.uavs.count = uavs;
    cfg.radio.subchannels = subchannels;
    cfg.radio.max_subchannels_per_user = cfg.radio.max_subchannels_per_user.min(subchannels);
    cfg.tasks.tasks_per_user = tasks;
    cfg.horizon_slots = 40;
    cfg.area.width_m = 500.0;
    cfg.area.height_m = 500.0;
    cfg.hap.position_m = [250.0, 250.0, 20_000.0];
    cfg
}

/// Checks every invariant of the world that must hold between two steps.
fn check_invariants(world: &World) -> Result<(), TestCaseError> {
    let cfg = world.config();
    let b = world.bits_breakdown();
    prop_assert_eq!(
        b.generated,
        b.at_users + b.in_uav_buffers + b.at_hap + b.computed,
        "bits not conserved: {:?}",
        b
    );
    let k = &cfg.uavs.kinematics;
    for u in world.uavs() {
        prop_assert!(u.position.z >= k.altitude_min_m && u.position.z <= k.altitude_max_m);
    }
    let links = &world.plan().links;
    for l in links {
        let same_user: Vec<_> = links.iter().filter(|o| o.user == l.user).collect();
        prop_assert!(same_user.len() <= cfg.radio.max_subchannels_per_user);
        prop_assert!(
            same_user.iter().all(|o| o.uav == l.uav),
            "a user on two UAVs"
        );
        let power: f64 = same_user.iter().map(|o| o.power_w).sum();
        prop_assert!(
            power <= cfg.users.max_power_w * (1.0 + 1e-12),
            "C3 violated: {}",
            power
        );
        let cell = links
            .iter()
            .filter(|o| o.uav == l.uav && o.subchannel == l.subchannel)
            .count();
        prop_assert!(cell <= cfg.radio.max_users_per_subchannel);
    }
    for u in world.plan().backhaul_power_w.iter() {
        prop_assert!(*u >= 0.0 && *u <= cfg.hap.backhaul.max_power_w);
    }
    if cfg.mode == TransmissionMode::Fixed {
        for t in world.users().iter().filter_map(|u| u.task.as_ref()) {
            let a = t.size_bits();
            prop_assert!(
                t.at_user_bits() == 0 || t.at_user_bits() == a,
                "Fixed split at the user: {:?}",
                t
            );
            let holders = t
                .buffered_bits()
                .iter()
                .zip(t.fresh_bits())
                .filter(|(b, f)| **b + **f > 0)
                .count();
            prop_assert!(holders <= 1);
            for (b, f) in t.buffered_bits().iter().zip(t.fresh_bits()) {
                prop_assert!(b + f == 0 || b + f == a, "Fixed split in a buffer: {:?}", t);
            }
            prop_assert!(t.computed_uav_bits() == 0 || t.computed_uav_bits() == a);
            prop_assert!(
                t.computed_uav_bits() == 0 || t.computed_hap_bits() == 0,
                "computed at two nodes"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_worlds_keep_every_invariant(
        users in 1usize..6, uavs in 1usize..4, subchannels in 1usize..4, tasks in 1u32..3,
        event in any::<bool>(), fixed in any::<bool>(), noisy in any::<bool>(), seed in any::<u64>(),
        slots in 1usize..15,
    ) {
        let mut cfg = small_world(users, uavs, subchannels, tasks);
        cfg.timing = if event { Timing::Event } else { Timing::Slotted };
        cfg.mode = if fixed { TransmissionMode::Fixed } else { TransmissionMode::Elastic };
        if fixed {
            // A task that fits a slot, so Fixed transfers happen.
            cfg.tasks.size_bits = 2_000_000;
        }
        if noisy {
            cfg.csi = CsiModel { sigma_e: 0.2, outage_probability: 0.1 };
        }
        let mut env = Env::new(cfg).unwrap();
        env.reset(seed).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut actions = action_buffers(&env);
        let d_min = env.config().uavs.kinematics.separation_min_m;
        let feasible = |w: &World| {
            let p: Vec<_> = w.uavs().iter().map(|u| u.position).collect();
            (0..p.len()).all(|i| (0..i).all(|j| (p[i] - p[j]).norm() >= d_min))
        };
        let started_feasible = feasible(env.world());
        check_invariants(env.world())?;
        for _ in 0..slots {
            if env.is_done() { break; }
            for a in actions.iter_mut() {
                for v in a.iter_mut() {
                    // Mostly in range, sometimes beyond it (clipped and counted).
                    *v = rng.random::<f32>() * 2.4 - 1.2;
                }
            }
            let ages: Vec<u64> = env.world().users().iter().map(|u| u.slot_age.get()).collect();
            let done: Vec<u32> = env.world().users().iter().map(|u| u.completed_tasks).collect();
            let step = env.step(&actions).unwrap();
            let world = env.world();
            check_invariants(world)?;
            if started_feasible {
                let p: Vec<_> = world.uavs().iter().map(|u| u.position).collect();
                for i in 0..p.len() {
                    for j in 0..i {
                        prop_assert!((p[i] - p[j]).norm() >= d_min - 1e-6, "C1 violated");
                    }
                }
            }
            for (m, user) in world.users().iter().enumerate() {
                if user.completed_tasks == done[m] {
                    prop_assert_eq!(user.slot_age.get(), ages[m] + 1, "AoI of a user without completion");
                } else {
                    prop_assert!(user.slot_age.get() >= 1 && user.slot_age.get() <= ages[m] + 1);
                }
            }
            prop_assert!(step.reward <= 0.0);
        }
    }
}

#[test]
fn bad_actions_are_named_errors() {
    let mut env = Env::new(small_world(2, 1, 2, 1)).unwrap();
    let e = env.step(&[]).unwrap_err().to_string();
    assert!(e.contains("before reset"), "{e}");
    env.reset(1).unwrap();
    let mut actions = action_buffers(&env);
    assert!(
        env.step(&actions[..1])
            .unwrap_err()
            .to_string()
            .contains("one action vector per agent (2), got 1")
    );
    actions[1].pop();
    let e = env.step(&actions).unwrap_err().to_string();
    assert!(e.contains("agent hap: expected"), "{e}");
    let mut actions = action_buffers(&env);
    actions[0][5] = f32::NAN;
    let e = env.step(&actions).unwrap_err().to_string();
    assert_eq!(e, "agent uav_0: action value 5 is NaN, not a finite number");
    // Nothing changed: the slot is still the first.
    assert_eq!(env.world().slot(), 1);
}

#[test]
fn invalid_configurations_list_every_issue() {
    let mut cfg = WorldConfig::default();
    cfg.uavs.count = 0;
    cfg.users.max_power_w = -1.0;
    cfg.radio.max_users_per_subchannel = 40;
    let issues: Vec<String> = cfg.validate().iter().map(|i| i.to_string()).collect();
    assert!(
        issues.contains(&"uavs.count: must be at least 1 and at most 1024, got 0".to_string()),
        "{issues:?}"
    );
    assert!(
        issues
            .iter()
            .any(|i| i.starts_with("users.max_power_w: must lie in [1e-9, 1000], got -1"))
    );
    assert!(issues.iter().any(|i| {
        i.starts_with("radio.max_users_per_subchannel: must be at least 1 and at most 16, got 40")
    }));
}

/// One user directly below one UAV, no fading, perfect CSI, static users.
fn below_one_uav() -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 1;
    cfg.uavs.count = 1;
    cfg.users.mobility = MobilityConfig::Static;
    cfg.users.initial_positions_m = Some(vec![[1000.0, 1000.0]]);
    cfg.uavs.initial_positions_m = Some(vec![[1000.0, 1000.0]]);
    cfg.channel = ChannelConfig {
        path_loss: PathLossConfig::FreeSpace(FreeSpace::default()),
        fading: Fading::None,
    };
    cfg.tasks.generation_probability = 1.0;
    cfg.tasks.tasks_per_user = 2;
    cfg
}

/// The user on subchannels 0 and 1 at half power each, θ = η = 1, full backhaul power.
fn full_shares(env: &Env) -> Vec<Vec<f32>> {
    let layout = env.layout();
    let mut a = action_buffers(env);
    a[0].fill(-1.0);
    a[1].fill(1.0);
    for axis in 0..3 {
        a[0][layout.velocity(axis)] = 0.0;
    }
    for n in 0..2 {
        a[0][layout.subchannel_choice(0, n)] = 1.0;
        a[0][layout.power(0, n)] = 0.0; // (0 + 1)/2 × 0.2 W = 0.1 W
    }
    for s in 0..env.config().tasks.tasks_per_user as usize {
        a[0][layout.uav_share(0, s)] = 1.0;
    }
    a
}

#[derive(Debug, PartialEq)]
struct Where {
    at_user: u64,
    buffered: u64,
    at_hap: u64,
    computed_uav: u64,
    computed_hap: u64,
}

fn where_bits(env: &Env) -> Option<Where> {
    env.world().users()[0].task.as_ref().map(|t| Where {
        at_user: t.at_user_bits(),
        buffered: t.buffered_total_bits(),
        at_hap: t.at_hap_bits(),
        computed_uav: t.computed_uav_bits(),
        computed_hap: t.computed_hap_bits(),
    })
}

#[test]
fn hand_worked_slots_below_one_uav() {
    // Each subchannel: G = 1e-6/400²/σ² = 1255.943, p = 0.1 W: R = 1.25e6 log2(126.5943) =
    // 8 730 086 bit/s, two of them 17.46 Mbit per slot ≥ α = 10 Mbit: the whole task goes up
    // in slot 1. The UAV computes θ α = 10 Mbit wanted, capped at 1e9/200 = 5 Mbit; 5 Mbit
    // wait in its buffer (fresh, not forwarded in slot 1). A(1) = 1.
    // Slot 2: the backhaul (79.5 Mbit/s at 19.6 km) forwards the 5 Mbit; the HAP computes
    // them (capacity 5e9/500 = 10 Mbit): complete at the end of slot 2, A(2) = 2 − F = 2.
    // Slot 3 (task 2, F = 2): as slot 1, A(3) = 3. Slot 4: complete, A(4) = 4 − 2 = 2; done.
    let mut env = Env::new(below_one_uav()).unwrap();
    env.reset(3).unwrap();
    let a = full_shares(&env);
    let full = Where {
        at_user: 10_000_000,
        buffered: 0,
        at_hap: 0,
        computed_uav: 0,
        computed_hap: 0,
    };
    assert_eq!(where_bits(&env), Some(full));
    let s1 = env.step(&a).unwrap();
    assert_eq!(
        where_bits(&env),
        Some(Where {
            at_user: 0,
            buffered: 5_000_000,
            at_hap: 0,
            computed_uav: 5_000_000,
            computed_hap: 0
        })
    );
    assert_eq!(s1.reward, -1.0);
    let rate: f64 = env.world().plan().links.iter().map(|l| l.rate_bps).sum();
    assert!((rate - 2.0 * 8_730_086.104).abs() < 1.0, "{rate}");
    let s2 = env.step(&a).unwrap();
    assert_eq!(s2.info.completions, 1);
    assert_eq!(s2.reward, -2.0);
    // The next task appeared at the start of slot 3.
    assert_eq!(where_bits(&env).map(|w| w.at_user), Some(10_000_000));
    assert_eq!(
        env.world().users()[0]
            .task
            .as_ref()
            .map(|t| t.generated_slot()),
        Some(2)
    );
    let s3 = env.step(&a).unwrap();
    assert_eq!(s3.reward, -3.0);
    let s4 = env.step(&a).unwrap();
    assert_eq!(s4.reward, -2.0);
    assert!(s4.terminated && !s4.truncated);
    assert!(env.is_done());
    // Continuous AoI: completions at 2 s (generated 0 s) and 4 s (generated 2 s): the area
    // is ∫0^2 t dt + ∫2^4 (t − 0) dt... = 2 + (4² − 2²)/2 = 8, minus nothing; over 4 s: 2 s.
    // Precisely: Δ = t on [0, 2], then t − 0 until the drop at 4? No: at 2 s the newest
    // generation becomes 0 (no change), at 4 s it becomes 2. Area = 4²/2 = 8 → mean 2 s.
    let age = env.world().users()[0].continuous_age;
    assert!((age.mean_s() - 2.0).abs() < 1e-12, "{}", age.mean_s());
}

#[test]
fn a_uav_observes_its_users_spectral_efficiency_per_subchannel() {
    // Below one UAV, no fading, perfect CSI (q = 1): G = 1255.943 on every subchannel (as in
    // the hand-worked slots), so at p_max = 0.2 W the planned efficiency is
    // log2(1 + 1255.943 × 0.2) = log2(252.1886) = 7.978359 bit/s/Hz, observed over 10.
    let mut env = Env::new(below_one_uav()).unwrap();
    env.reset(3).unwrap();
    let obs = &env.observations()[0];
    let n = env.config().radio.subchannels;
    let tail = &obs[obs.len() - n..];
    for &v in tail {
        assert!((f64::from(v) - 0.797_835_9).abs() < 1e-6, "{tail:?}");
    }
    // The association flag just before them says the user is served.
    assert_eq!(obs[obs.len() - n - 1], 1.0);
    // A user another UAV serves is seen as zeros.
    let mut cfg = below_one_uav();
    cfg.users.count = 2;
    cfg.uavs.count = 2;
    cfg.users.initial_positions_m = Some(vec![[1000.0, 1000.0], [200.0, 200.0]]);
    cfg.uavs.initial_positions_m = Some(vec![[1000.0, 1000.0], [200.0, 200.0]]);
    let mut env = Env::new(cfg).unwrap();
    env.reset(3).unwrap();
    let obs = &env.observations()[0];
    let (first, second) = obs[obs.len() - 2 * n..].split_at(n);
    assert!(first.iter().all(|&v| v > 0.5) && second.iter().all(|&v| v == 0.0));
}

#[test]
fn the_hap_queue_carries_bits_over_slots() {
    // The HAP at 1e9 cycles per slot computes 2 Mbit per slot: the 5 Mbit forwarded in slot 2
    // take slots 2, 3 and 4 (2 + 2 + 1 Mbit); the task completes at the end of slot 4: A(4) = 4.
    let mut cfg = below_one_uav();
    cfg.tasks.tasks_per_user = 1;
    cfg.hap.cpu.cycles_per_slot = 1e9;
    let mut env = Env::new(cfg).unwrap();
    env.reset(3).unwrap();
    let a = full_shares(&env);
    env.step(&a).unwrap();
    env.step(&a).unwrap();
    assert_eq!(
        where_bits(&env),
        Some(Where {
            at_user: 0,
            buffered: 0,
            at_hap: 3_000_000,
            computed_uav: 5_000_000,
            computed_hap: 2_000_000
        })
    );
    env.step(&a).unwrap();
    assert_eq!(
        where_bits(&env).map(|w| (w.at_hap, w.computed_hap)),
        Some((1_000_000, 4_000_000))
    );
    let s = env.step(&a).unwrap();
    assert_eq!(s.info.completions, 1);
    assert_eq!(s.reward, -4.0);
}

#[test]
fn event_timing_ends_flows_at_their_exact_instant() {
    // Same single user, event timing: the 10 Mbit at 17 460 172 bit/s end after
    // 10e6 / 17 460 172.2 = 0.572731 s — a transmission_end strictly inside slot 1.
    let mut cfg = below_one_uav();
    cfg.timing = Timing::Event;
    let mut env = Env::new(cfg).unwrap();
    env.reset(3).unwrap();
    let a = full_shares(&env);
    env.step(&a).unwrap();
    assert_eq!(
        where_bits(&env).map(|w| (w.at_user, w.computed_uav)),
        Some((0, 5_000_000))
    );
    // The slotted and the event timings agree on where the bits are at the slot's end.
    let mut slotted = Env::new(below_one_uav()).unwrap();
    slotted.reset(3).unwrap();
    slotted.step(&a).unwrap();
    assert_eq!(where_bits(&env), where_bits(&slotted));
    assert_ne!(
        env.fingerprint(),
        slotted.fingerprint(),
        "the event trace has the flow's own end"
    );
}

fn fingerprint_of(cfg: &WorldConfig, seed: u64, policy: &mut dyn Policy) -> (u64, f64) {
    let mut env = Env::new(cfg.clone()).unwrap();
    let s = run_episode(&mut env, policy, seed, |_, _| {}).unwrap();
    (env.fingerprint().unwrap().value(), s.mean_slot_aoi)
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let mut cfg = small_world(5, 2, 3, 2);
    cfg.horizon_slots = 25;
    for timing in [Timing::Slotted, Timing::Event] {
        cfg.timing = timing;
        let a = fingerprint_of(&cfg, 9, &mut RandomPolicy::default());
        let b = fingerprint_of(&cfg, 9, &mut RandomPolicy::default());
        let c = fingerprint_of(&cfg, 10, &mut RandomPolicy::default());
        assert_eq!(a, b);
        assert_ne!(a.0, c.0);
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let cfg = small_world(6, 2, 4, 2);
    let seeds: Vec<u64> = (0..6).collect();
    let sequential: Vec<(u64, f64)> = seeds
        .iter()
        .map(|&s| fingerprint_of(&cfg, s, &mut GreedyPolicy::default()))
        .collect();
    let parallel: Vec<(u64, f64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds
            .chunks(3)
            .map(|chunk| {
                let cfg = &cfg;
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&s| fingerprint_of(cfg, s, &mut GreedyPolicy::default()))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert_eq!(sequential, parallel);
}

/// Rounds for snapshots: six significant digits survive a libm that differs in the last bit.
fn r6(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(5 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[derive(Serialize)]
/// The world at the end of `slot`.
struct SlotSnapshot {
    slot: u64,
    slot_aoi: Vec<u64>,
    users_xy: Vec<(f64, f64)>,
    uavs_xyz: Vec<(f64, f64, f64)>,
    bits: [u64; 5],
}

fn trajectory(timing: Timing, policy: &mut dyn Policy) -> (Vec<SlotSnapshot>, String) {
    let mut cfg = small_world(4, 2, 3, 2);
    cfg.timing = timing;
    cfg.horizon_slots = 6;
    let mut env = Env::new(cfg).unwrap();
    let mut slots = Vec::new();
    run_episode(&mut env, policy, 2026, |env, step| {
        let w = env.world();
        let b = w.bits_breakdown();
        slots.push(SlotSnapshot {
            slot: step.info.slot,
            slot_aoi: w.users().iter().map(|u| u.slot_age.get()).collect(),
            users_xy: w
                .users()
                .iter()
                .map(|u| (r6(u.mobility.position.x), r6(u.mobility.position.y)))
                .collect(),
            uavs_xyz: w
                .uavs()
                .iter()
                .map(|u| (r6(u.position.x), r6(u.position.y), r6(u.position.z)))
                .collect(),
            bits: [
                b.generated,
                b.at_users,
                b.in_uav_buffers,
                b.at_hap,
                b.computed,
            ],
        });
    })
    .unwrap();
    (slots, env.fingerprint().unwrap().hex())
}

#[test]
fn trajectory_snapshots() {
    insta::with_settings!({prepend_module_to_snapshot => false, snapshot_path => "../../../snapshots/agents"}, {
        for (name, timing) in [("slotted", Timing::Slotted), ("event", Timing::Event)] {
            let (greedy, fp_greedy) = trajectory(timing, &mut GreedyPolicy::default());
            insta::assert_yaml_snapshot!(format!("world_greedy_{name}"), greedy);
            insta::assert_snapshot!(format!("world_greedy_{name}_fingerprint"), fp_greedy);
            let (random, fp_random) = trajectory(timing, &mut RandomPolicy::default());
            insta::assert_yaml_snapshot!(format!("world_random_{name}"), random);
            insta::assert_snapshot!(format!("world_random_{name}_fingerprint"), fp_random);
        }
    });
}

#[test]
fn a_uav_may_compute_its_buffer_when_allowed() {
    // As in the hand-worked case, 5 Mbit wait at the UAV after slot 1. With compute_buffered
    // the UAV's 5 Mbit of capacity in slot 2 (no new arrivals) computes them at once, before
    // the backhaul could forward them: the task completes at the UAV alone.
    let mut cfg = below_one_uav();
    cfg.tasks.tasks_per_user = 1;
    cfg.uavs.compute_buffered = true;
    // A HAP too slow to finish anything in slot 2 (2 000 bits a slot): only the UAV can.
    cfg.hap.cpu.cycles_per_slot = 1e6;
    let mut without = cfg.clone();
    without.uavs.compute_buffered = false;
    let mut env = Env::new(cfg).unwrap();
    env.reset(3).unwrap();
    let a = full_shares(&env);
    env.step(&a).unwrap();
    let s = env.step(&a).unwrap();
    assert_eq!(s.info.completions, 1);
    let u = &env.world().users()[0];
    assert_eq!(u.completed_tasks, 1);
    assert_eq!(env.world().bits_breakdown().computed, 10_000_000);
    // Without the option the same slots leave the task unfinished.
    let mut env = Env::new(without).unwrap();
    env.reset(3).unwrap();
    env.step(&a).unwrap();
    assert_eq!(env.step(&a).unwrap().info.completions, 0);
}

#[test]
fn event_timing_completes_at_the_hap_mid_slot() {
    // Event timing, one user below one UAV. Slot 1 (0–1 s): the 10 Mbit go up; the UAV
    // computes 5 Mbit, 5 Mbit wait. Slot 2 (1–2 s): from 1 s the backhaul, at
    // R = 79.505 Mbit/s, carries the 5 Mbit in 5e6 / 79.505e6 = 0.062889 s; the HAP then
    // computes them at 1e7 bit/s in 0.5 s: the task completes at 1 + 0.062889 + 0.5 =
    // 1.562889 s, inside slot 2, so A(2) = 2 − 0 = 2 as in the slotted timing, while the
    // continuous AoI drops at 1.562889 s instead of 2 s.
    let mut cfg = below_one_uav();
    cfg.timing = Timing::Event;
    cfg.tasks.tasks_per_user = 1;
    let mut env = Env::new(cfg).unwrap();
    env.reset(3).unwrap();
    let a = full_shares(&env);
    env.step(&a).unwrap();
    let s = env.step(&a).unwrap();
    assert_eq!(s.info.completions, 1);
    assert_eq!(s.reward, -2.0);
    // Area: ∫0^1.562889 t dt + ∫1.562889^2 (t − 0) dt = 2²/2 = 2 — the first task was
    // generated at 0, so the drop is to 1.562889 − 0: the sawtooth is unchanged until the
    // next task; check the peak instead: Δ just before the drop = 1.562889 s.
    let age = env.world().users()[0].continuous_age;
    let peak = age.mean_peak_s().unwrap();
    assert!((peak - 1.562_889).abs() < 2e-6, "{peak}");
}
