//! The classical schedulers: their indexes against numbers worked by hand, MaxAge against the
//! brute-force optimum of a tiny symmetric case, and the AoI lower bound below every policy
//! on every seed of random small worlds.

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::{GreedyPolicy, RandomPolicy};
use ntnsim_agents::classical::IndexPolicy;
use ntnsim_agents::classical::index::{IndexInputs, IndexRule, drift_reduction, whittle_index};
use ntnsim_agents::episode::run_episode;
use ntnsim_env::Env;
use ntnsim_models::bound::{BoundInputs, lower_bound};
use ntnsim_models::compute::TransmissionMode;
use ntnsim_models::world::{Timing, WorldConfig};
use proptest::prelude::*;

/// A task at slot `t` of a user of age `h`, generated at `F`, `r` bits left, on a CPU of
/// `C = 10` bits a slot at 2 cycles a bit.
fn task(h: u64, t: u64, f: u64, r: u64) -> IndexInputs {
    IndexInputs {
        age_slots: h,
        slot: t,
        generated_slot: f,
        remaining_bits: r,
        capacity_bits_per_slot: 10.0,
        cycles_per_bit: 2.0,
    }
}

#[test]
fn indexes_by_hand() {
    // h = 7, t = 10, F = 6: done now, A = 10 − 6 = 4 instead of 8, so d = 7 + 1 − 4 = 4.
    let a = task(7, 10, 6, 40);
    assert_eq!(a.age_drop_slots(), 4.0);
    assert_eq!(a.gain_slots(), 4.0);
    // MaxWeight: w = (h+1)² − (t−F)² = 64 − 16 = 48, per bit left: 48 / 40 = 1.2.
    assert_eq!(drift_reduction(&a), 48.0);
    assert_eq!(IndexRule::MaxWeight.index(&a), 1.2);
    // Whittle: p = min(1, 10/40) = 0.25, W = (0.25/2)·4·(4 + 8 − 1) = 0.125·44 = 5.5.
    assert_eq!(IndexRule::Whittle.index(&a), 5.5);
    assert_eq!(whittle_index(4.0, 0.25), 5.5);
    // Kadota's reliable channel (p = 1): W(h) = h(h + 1)/2; h = 3 → 6.
    assert_eq!(whittle_index(3.0, 1.0), 6.0);
    // Age drop per cycle: 4 / (40 bits · 2 cycles) = 0.05.
    assert_eq!(IndexRule::AgeDropPerCycle.index(&a), 0.05);
    // MaxAge: the age, then the drop, then fewer bits left.
    assert_eq!(IndexRule::MaxAge.key(&a), [7.0, 4.0, -40.0]);
}

#[test]
fn a_first_task_counts_as_fresh() {
    // F = 0, h = t − 1 = 9: completing it leaves A = 10 = h + 1, a drop of 0; the rules that
    // weigh a gain count it as h = 9 (it gates every later drop).
    let first = task(9, 10, 0, 10);
    assert_eq!(first.age_drop_slots(), 0.0);
    assert_eq!(first.gain_slots(), 9.0);
    // MaxWeight: (h+1)² − (h+1−g)² = 100 − 1 = 99, per bit: 9.9.
    assert!((IndexRule::MaxWeight.index(&first) - 9.9).abs() < 1e-12);
}

#[test]
fn the_rules_order_two_users_as_worked() {
    // At t = 6. User x: h = 5, F = 4 (d = 5 + 1 − 2 = 4), 30 bits left.
    // User y: h = 8, F = 1 (d = 8 + 1 − 5 = 4), 10 bits left.
    let x = task(5, 6, 4, 30);
    let y = task(8, 6, 1, 10);
    // MaxAge: y (age 8 > 5).
    assert!(IndexRule::MaxAge.key(&y) > IndexRule::MaxAge.key(&x));
    // Age drop per cycle: x 4/60 = 0.067, y 4/20 = 0.2: y.
    assert!(IndexRule::AgeDropPerCycle.index(&y) > IndexRule::AgeDropPerCycle.index(&x));
    // MaxWeight: x (36 − 4)/30 = 1.067, y (81 − 25)/10 = 5.6: y.
    assert!((IndexRule::MaxWeight.index(&x) - 32.0 / 30.0).abs() < 1e-12);
    assert!((IndexRule::MaxWeight.index(&y) - 5.6).abs() < 1e-12);
    // Whittle: x p = 1/3, W = (1/6)·4·(4 + 6 − 1) = 6; y p = 1, W = 0.5·4·5 = 10: y.
    assert!((IndexRule::Whittle.index(&x) - 6.0).abs() < 1e-12);
    assert!((IndexRule::Whittle.index(&y) - 10.0).abs() < 1e-12);
}

/// A tiny symmetric model: `users` users with `tasks` unit tasks each, one CPU that completes
/// one task a slot, and a new task at the next slot start after each completion (p_gen = 1).
/// Returns the episode's sum of ages over users and slots for the served users `schedule`.
fn tiny_episode_area(users: usize, tasks: u64, schedule: &[usize]) -> Option<u64> {
    let mut age = vec![0u64; users];
    let mut done = vec![0u64; users];
    let mut generated = vec![0u64; users];
    let mut area = 0;
    for (i, &m) in schedule.iter().enumerate() {
        let t = i as u64 + 1;
        if done[m] >= tasks {
            return None;
        }
        for (k, a) in age.iter_mut().enumerate() {
            *a = if k == m { t - generated[k] } else { *a + 1 };
        }
        done[m] += 1;
        generated[m] = t;
        area += age.iter().sum::<u64>();
    }
    Some(area)
}

/// MaxAge's schedule in the tiny model, ranked by the library's key.
fn max_age_schedule(users: usize, tasks: u64) -> Vec<usize> {
    let mut age = vec![0u64; users];
    let mut done = vec![0u64; users];
    let mut generated = vec![0u64; users];
    let mut schedule = Vec::new();
    for t in 1..=users as u64 * tasks {
        let pick = (0..users)
            .filter(|&m| done[m] < tasks)
            .max_by(|&x, &y| {
                let key = |m: usize| {
                    IndexRule::MaxAge.key(&IndexInputs {
                        age_slots: age[m],
                        slot: t,
                        generated_slot: generated[m],
                        remaining_bits: 1,
                        capacity_bits_per_slot: 1.0,
                        cycles_per_bit: 1.0,
                    })
                };
                let (kx, ky) = (key(x), key(y));
                kx.partial_cmp(&ky).unwrap().then(y.cmp(&x))
            })
            .unwrap();
        for (k, a) in age.iter_mut().enumerate() {
            *a = if k == pick { t - generated[k] } else { *a + 1 };
        }
        done[pick] += 1;
        generated[pick] = t;
        schedule.push(pick);
    }
    schedule
}

#[test]
fn max_age_is_optimal_on_a_tiny_symmetric_case_and_the_bound_is_below_it() {
    // 3 users × 2 unit tasks: 3⁶ = 729 schedules of 6 slots, every one enumerated.
    let (users, tasks) = (3usize, 2u64);
    let slots = users * tasks as usize;
    let mut best = u64::MAX;
    for code in 0..users.pow(slots as u32) {
        let schedule: Vec<usize> = (0..slots)
            .map(|i| code / users.pow(i as u32) % users)
            .collect();
        if let Some(area) = tiny_episode_area(users, tasks, &schedule) {
            best = best.min(area);
        }
    }
    // MaxAge serves a1, a2, b1, b2, c1, c2 (worked in the module's terms: at t = 2 every
    // age is 1 and a2's drop is 1 + 1 − 1 = 1 against 0 for the first tasks): ages a 1 1 2 3
    // 4 5, b 1 2 3 1 2 3, c 1 2 3 4 5 1: 16 + 12 + 16 = 44.
    let max_age = tiny_episode_area(users, tasks, &max_age_schedule(users, tasks)).unwrap();
    assert_eq!(max_age, 44);
    assert_eq!(best, 44, "MaxAge is optimal here");
    // The bound of the same model (C_u = K = α: one completion a slot, d_min = 1).
    let bound = lower_bound(&BoundInputs {
        users: users as u64,
        tasks_per_user: tasks,
        task_bits: 1.0,
        uav_bits_per_slot: 1.0,
        pooled_bits_per_slot: 1.0,
        generation_probability: 1.0,
        horizon_slots: 100,
    });
    let optimum = best as f64 / (users * slots) as f64;
    assert!(
        bound.episode_mean_slot_aoi <= optimum,
        "{bound:?} vs {optimum}"
    );
}

fn policies() -> Vec<Box<dyn Policy>> {
    let mut all: Vec<Box<dyn Policy>> = vec![
        Box::new(GreedyPolicy::default()),
        Box::new(RandomPolicy::default()),
    ];
    for (rule, _) in IndexRule::ALL {
        all.push(Box::new(IndexPolicy::new(rule)));
    }
    all
}

#[allow(clippy::too_many_arguments)]
fn small_world(
    users: usize,
    uavs: usize,
    tasks: u32,
    size_bits: u64,
    uav_cycles: f64,
    hap_cycles: f64,
    horizon: u64,
    event: bool,
    fixed: bool,
) -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = users;
    cfg.uavs.count = uavs;
    cfg.tasks.tasks_per_user = tasks;
    cfg.tasks.size_bits = size_bits;
    cfg.uavs.cpu.cycles_per_slot = uav_cycles;
    cfg.hap.cpu.cycles_per_slot = hap_cycles;
    cfg.horizon_slots = horizon;
    cfg.area.width_m = 400.0;
    cfg.area.height_m = 400.0;
    cfg.hap.position_m = [200.0, 200.0, 20_000.0];
    cfg.timing = if event {
        Timing::Event
    } else {
        Timing::Slotted
    };
    if fixed {
        cfg.mode = TransmissionMode::Fixed;
    }
    cfg
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn the_bound_is_below_every_policy_on_every_seed(
        users in 1usize..7,
        uavs in 1usize..3,
        tasks in 1u32..4,
        size_mbit in 1u64..12,
        uav_gcycles in 0.2f64..2.0,
        hap_gcycles in 1.0f64..8.0,
        horizon in 4u64..60,
        event in any::<bool>(),
        fixed in any::<bool>(),
        backhaul_mw in 0.5f64..500.0,
        seed in 0u64..1000,
    ) {
        let mut cfg = small_world(
            users, uavs, tasks, size_mbit * 1_000_000, uav_gcycles * 1e9, hap_gcycles * 1e9,
            horizon, event, fixed,
        );
        // Down to a backhaul that brings the HAP less than its CPU could compute.
        cfg.hap.backhaul.max_power_w = backhaul_mw / 1000.0;
        let bound = lower_bound(&BoundInputs::of(&cfg));
        let mut env = Env::new(cfg).unwrap();
        for mut policy in policies() {
            let s = run_episode(&mut env, policy.as_mut(), seed, |_, _| {}).unwrap();
            prop_assert!(
                s.mean_slot_aoi >= bound.episode_mean_slot_aoi - 1e-9,
                "{}: {} below the bound {:?}", policy.name(), s.mean_slot_aoi, bound
            );
        }
    }
}

#[test]
fn the_classical_policies_are_deterministic() {
    let cfg = small_world(8, 2, 3, 8_000_000, 0.5e9, 2e9, 120, false, false);
    let mut env = Env::new(cfg).unwrap();
    for (rule, name) in IndexRule::ALL {
        let mut p = IndexPolicy::new(rule);
        assert_eq!(p.name(), name);
        let a = run_episode(&mut env, &mut p, 3, |_, _| {}).unwrap();
        let fa = env.fingerprint();
        let b = run_episode(&mut env, &mut IndexPolicy::new(rule), 3, |_, _| {}).unwrap();
        assert_eq!(fa, env.fingerprint(), "{name}");
        assert_eq!(a, b);
    }
}

#[test]
fn classical_trajectory_fingerprints() {
    // A regression guard: any change of what a classical policy decides changes these.
    let cfg = small_world(8, 2, 3, 8_000_000, 0.5e9, 2e9, 120, false, false);
    let mut env = Env::new(cfg).unwrap();
    let mut lines = Vec::new();
    for (rule, name) in IndexRule::ALL {
        let s = run_episode(&mut env, &mut IndexPolicy::new(rule), 7, |_, _| {}).unwrap();
        let fp = env.fingerprint().map(|f| f.hex()).unwrap_or_default();
        lines.push(format!(
            "{name} {fp} {} slots, mean slot AoI {:.6}",
            s.slots, s.mean_slot_aoi
        ));
    }
    insta::with_settings!({prepend_module_to_snapshot => false, snapshot_path => "../../../snapshots/agents"}, {
        insta::assert_snapshot!("classical_fingerprints", lines.join("\n"));
    });
}
