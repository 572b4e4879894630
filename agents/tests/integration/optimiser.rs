//! The resource optimiser as a policy: it never asks the world for more than C3–C6 hold, its
//! Baseline-1 twin differs from it only in the powers, it lowers powers where the radio is
//! crowded, and it runs the same from one seed.

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::FullPower;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::optimiser::Optimiser;
use ntnsim_env::{Decision, Env};
use ntnsim_models::counters::Constraint;
use ntnsim_models::geometry::Area;
use ntnsim_models::world::WorldConfig;

/// The paper's world, smaller: 12 users, 40 slots.
fn paper_small() -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 12;
    cfg.horizon_slots = 40;
    cfg
}

/// The radio-limited regime of the users'-power figure, small: a 6 km area, ample CPU, more
/// users than subchannels, so NOMA cells form.
fn radio_crowded() -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 24;
    cfg.horizon_slots = 30;
    cfg.area = Area {
        width_m: 6000.0,
        height_m: 6000.0,
    };
    cfg.hap.position_m = [3000.0, 3000.0, 20000.0];
    cfg.hap.cpu.cycles_per_slot = 20e9;
    cfg.uavs.cpu.cycles_per_slot = 5e9;
    cfg.radio.subchannels = 4;
    cfg
}

#[test]
fn it_never_asks_for_more_than_the_constraints_hold() {
    // Its plan keeps C3 (powers), the cell caps, C5 and C6 (CPU shares) and the action range
    // itself: the world projects nothing of it.
    for cfg in [paper_small(), radio_crowded()] {
        let mut env = Env::new(cfg).expect("a valid world");
        let mut policy = Optimiser::default();
        run_episode(&mut env, &mut policy, 7, |_, _| {}).expect("the episode runs");
        let clips = env.world().counters();
        for c in [
            Constraint::UserPower,
            Constraint::SubchannelsPerUser,
            Constraint::UsersPerSubchannel,
            Constraint::UavCpu,
            Constraint::HapCpu,
            Constraint::ActionRange,
        ] {
            assert_eq!(clips.get(c), 0, "{c:?} projected");
        }
        assert!(env.world().stats().tasks_completed > 0);
    }
}

#[test]
fn its_twin_plays_the_same_links_at_full_power() {
    let mut env = Env::new(radio_crowded()).expect("a valid world");
    env.reset(5).expect("resets");
    let (mut solved, mut full) = (Decision::default(), Decision::default());
    assert!(Optimiser::default().decide(&env, &mut solved));
    assert!(FullPower::new(Optimiser::default()).decide(&env, &mut full));
    let key = |d: &Decision| -> Vec<(u32, u16)> {
        d.links.iter().map(|l| (l.user.0, l.subchannel.0)).collect()
    };
    assert_eq!(key(&solved), key(&full));
    assert!(full.links.iter().all(|l| l.power == 1.0));
    assert!(full.backhaul_power.iter().all(|&p| p == 1.0));
    assert_eq!(solved.backhaul_power, full.backhaul_power);
    // In this crowded first slot the solve lowers some user's power below its maximum.
    assert!(
        solved.links.iter().any(|l| l.power < 1.0),
        "{:?}",
        solved.links
    );
}

#[test]
fn it_sends_below_full_power_where_the_radio_is_crowded() {
    let mut env = Env::new(radio_crowded()).expect("a valid world");
    run_episode(&mut env, &mut Optimiser::default(), 3, |_, _| {}).expect("runs");
    let fraction = env
        .world()
        .stats()
        .mean_user_power_fraction()
        .expect("users sent");
    assert!(fraction < 1.0, "{fraction}");
    let mut env = Env::new(radio_crowded()).expect("a valid world");
    let mut twin = FullPower::new(Optimiser::default());
    run_episode(&mut env, &mut twin, 3, |_, _| {}).expect("runs");
    let full = env
        .world()
        .stats()
        .mean_user_power_fraction()
        .expect("users sent");
    assert!((full - 1.0).abs() < 1e-12, "{full}");
}

#[test]
fn one_seed_plays_one_episode() {
    let play = || {
        let mut env = Env::new(paper_small()).expect("a valid world");
        let mut policy = Optimiser::default();
        let e = run_episode(&mut env, &mut policy, 11, |_, _| {}).expect("runs");
        (
            e.mean_slot_aoi.to_bits(),
            env.fingerprint().map(|f| f.hex()),
        )
    };
    assert_eq!(play(), play());
}
