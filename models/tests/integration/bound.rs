//! The AoI lower bound against numbers worked by hand.

use ntnsim_models::bound::{BoundInputs, lower_bound};
use ntnsim_models::world::WorldConfig;

fn inputs(users: u64, tasks: u64, alpha: f64, uav: f64, pooled: f64) -> BoundInputs {
    BoundInputs {
        users,
        tasks_per_user: tasks,
        task_bits: alpha,
        uav_bits_per_slot: uav,
        pooled_bits_per_slot: pooled,
        generation_probability: 1.0,
        horizon_slots: 100,
    }
}

#[test]
fn two_users_two_tasks_two_completions_a_slot() {
    // M = 2, S = 2, α = 10, C_u = 10 (d_min = 1), K = 20: two completions a slot.
    // T_min = ⌈2·2·10/20⌉ = 2. ℓ_1 = max(2, ⌈20/20⌉) − 1 = 1, ℓ_2 = max(2, ⌈40/20⌉) − 1 = 1.
    // T = 2, one drop: free L0 = (1·0 + 2)/2 = 1, area 1·2/2 + seg(1) = 1 + 1 = 2 a user;
    // mean 4 / (2·2) = 1. T = 3 cannot do better: (3/2 + 1)/2 = 1.25 ≥ 1.
    // Attainable: both first tasks in slot 1 (A = 1), both second tasks in slot 2 (A = 2 − 1).
    let b = lower_bound(&inputs(2, 2, 10.0, 10.0, 20.0));
    assert!((b.episode_mean_slot_aoi - 1.0).abs() < 1e-9, "{b:?}");
    assert_eq!(b.episode_slots, 2);
    assert_eq!(b.min_episode_slots, 2);
    assert_eq!(b.min_age_after_completion_slots, 1);
}

#[test]
fn three_users_one_completion_a_slot() {
    // M = 3, S = 2, α = C_u = K = 10: one completion a slot, T_min = 6.
    // ℓ_j = max(2, 2j) − 1 = 1, 3, 5. T = 6, one drop, free L0 = 6/2 = 3:
    //   users 1, 2: 3·4/2 + seg(3) = 6 + (3 + 3) = 12; user 3: 5·6/2 + seg(1) = 15 + 1 = 16.
    // Mean 40 / 18 = 2.2222; T = 7 stops the scan: (7/2 + 1)/2 = 2.25.
    let b = lower_bound(&inputs(3, 2, 10.0, 10.0, 10.0));
    assert!(
        (b.episode_mean_slot_aoi - 40.0 / 18.0).abs() < 1e-9,
        "{b:?}"
    );
    assert_eq!(b.episode_slots, 6);
    // Long run: stretch ≥ max(1 + 0, 3·10/10) = 3, so 1 + (3 − 1)/2 = 2.
    assert!((b.long_run_mean_slot_aoi - 2.0).abs() < 1e-4, "{b:?}");
}

#[test]
fn a_task_larger_than_a_uav_takes_two_slots() {
    // α = 10, C_u = 5, K = 20: the first slot computes at most 5 bits at the UAV, the rest
    // waits a slot for the HAP: d_min = 1 + ⌈5/20⌉ = 2.
    let b = lower_bound(&inputs(2, 2, 10.0, 5.0, 20.0));
    assert_eq!(b.min_age_after_completion_slots, 2);
}

#[test]
fn the_paper_scenario() {
    // M = 40, S = 5, α = 10⁷, C_u = 10⁹/200 = 5·10⁶, K = 2·5·10⁶ + 5·10⁹/500 = 2·10⁷ bits a
    // slot: two completions a slot, d_min = 1 + ⌈5·10⁶/2·10⁷⌉ = 2, T_min = ⌈40·5·10⁷/2·10⁷⌉
    // = 100. Long run: stretch ≥ max(2 + 1, 40/2) = 20: 2 + 19/2 = 11.5. The episode bound
    // must lie between the long-run one's order and the policies' (about 27–34).
    let b = lower_bound(&BoundInputs::of(&WorldConfig::default()));
    assert_eq!(b.min_episode_slots, 100);
    assert_eq!(b.min_age_after_completion_slots, 2);
    assert!((b.completions_per_slot - 2.0).abs() < 1e-6);
    assert!((b.long_run_mean_slot_aoi - 11.5).abs() < 1e-4, "{b:?}");
    assert!(
        b.episode_mean_slot_aoi > 10.0 && b.episode_mean_slot_aoi < 20.0,
        "{b:?}"
    );
}

#[test]
fn a_short_horizon_ends_the_episode() {
    // Horizon 3 < T_min = 6: the episode is 3 slots. ℓ = 1, 3, 5 → clamped to T = 3 for users
    // 2 and 3. T = 3, one drop, free L0 = 1.5: user 1: 1.5·2.5/2 + seg(1.5) = 1.875 + (1.5 +
    // 0.375) = 3.75; users 2, 3: L0 = 3: 6 + 0 = 6. Mean (3.75 + 12) / 9 = 1.75.
    let mut i = inputs(3, 2, 10.0, 10.0, 10.0);
    i.horizon_slots = 3;
    let b = lower_bound(&i);
    assert_eq!(b.episode_slots, 3);
    assert!((b.episode_mean_slot_aoi - 1.75).abs() < 1e-9, "{b:?}");
}
