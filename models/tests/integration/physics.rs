//! The physics of MODEL.md against numbers worked by hand, invariants, and statistics.

use ntnsim_engine::RandomStreams;
use ntnsim_engine::SimTime;
use ntnsim_models::aoi::{ContinuousAge, SlotAge};
use ntnsim_models::channel::{Fading, FreeSpace, LargeScale};
use ntnsim_models::counters::ConstraintCounters;
use ntnsim_models::csi::CsiModel;
use ntnsim_models::geometry::{Aerial, BoundingBox, Ground};
use ntnsim_models::ids::{SubchannelId, UavId, UserId};
use ntnsim_models::kinematics::UavKinematics;
use ntnsim_models::nalgebra::Vector3;
use ntnsim_models::noma::{
    LinkRequest, NomaCaps, NomaGrid, NomaParams, NomaSolver, SicOrder, Transmission,
    project_requests,
};
use ntnsim_models::units::{Dbm, noise_power_w};
use proptest::prelude::*;

const B_N: f64 = 1.25e6; // 10 MHz over 8 subchannels

/// σ² = N0 B_n = 10^(−20.4) W/Hz × 1.25e6 Hz = 4.976340e-15 W.
fn sigma2() -> f64 {
    noise_power_w(Dbm(-174.0), B_N)
}

fn normalized_gain(ground: Ground, uav: Aerial) -> f64 {
    FreeSpace::default().mean_gain(&ground, &uav) / sigma2()
}

fn params(order: SicOrder, inter: bool) -> NomaParams {
    NomaParams {
        subchannel_bandwidth_hz: B_N,
        order,
        inter_cell_interference: inter,
    }
}

fn perfect(user: u32, power_w: f64, gain: f64) -> Transmission {
    Transmission {
        user: UserId(user),
        power_w,
        gain_est: gain,
        gain_plan: gain,
        gain_true: gain,
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn single_user_below_a_uav() {
    // UAV at 400 m straight above: g = 1e-6 / 400² = 6.25e-12; G = g / σ² = 1255.943.
    // p = 0.2 W: SNR = 251.1886; R = 1.25e6 × log2(252.1886) = 9.972949 Mbit/s.
    let uav = Aerial::new(0.0, 0.0, 400.0);
    let g = normalized_gain(Ground::new(0.0, 0.0), uav);
    assert!(close(g, 1_255.943_215_75, 1e-9), "{g}");
    let mut grid = NomaGrid::new(1, 8, 4).unwrap();
    grid.push(
        UavId(0),
        SubchannelId(3),
        perfect(0, 0.2, g),
        |_| unreachable!(),
    )
    .unwrap();
    let r = NomaSolver::new().solve(&grid, &params(SicOrder::AscendingGain, true))[0];
    assert!(close(r.rate_bps, 9_972_949.372, 1e-9), "{}", r.rate_bps);
    assert!(!r.outage);
}

#[test]
fn two_noma_users_with_and_without_an_inter_cell_interferer() {
    // A below UAV 0 (G_A = 1255.943), B 300 m aside (d = 500 m, G_B = 1e-6/500²/σ² = 803.8037),
    // both at 0.1 W on subchannel 0. Paper order (ascending gain): B is interfered with by A.
    // SINR_B = 80.38037 / (125.5943 + 1) = 0.6349445 → R_B = 1.25e6 log2(1.6349445) = 0.8865521 Mbit/s
    // SINR_A = 125.5943                             → R_A = 1.25e6 log2(126.5943)  = 8.7300861 Mbit/s
    // and R_A + R_B = 1.25e6 log2(1 + 125.5943 + 80.38037) = 9.6166382 Mbit/s.
    let uav0 = Aerial::new(0.0, 0.0, 400.0);
    let uav1 = Aerial::new(1500.0, 0.0, 400.0);
    let (a, b) = (Ground::new(0.0, 0.0), Ground::new(300.0, 0.0));
    let (ga, gb) = (normalized_gain(a, uav0), normalized_gain(b, uav0));
    let mut grid = NomaGrid::new(2, 8, 4).unwrap();
    let far = |g: Ground| {
        move |_: UavId| {
            let x = normalized_gain(g, uav1);
            (x, x)
        }
    };
    grid.push(UavId(0), SubchannelId(0), perfect(0, 0.1, ga), far(a))
        .unwrap();
    grid.push(UavId(0), SubchannelId(0), perfect(1, 0.1, gb), far(b))
        .unwrap();
    let mut solver = NomaSolver::new();
    let r = solver
        .solve(&grid, &params(SicOrder::AscendingGain, true))
        .to_vec();
    assert!(
        close(r[0].rate_bps, 8_730_086.104, 1e-9),
        "{}",
        r[0].rate_bps
    );
    assert!(close(r[1].rate_bps, 886_552.057, 1e-9), "{}", r[1].rate_bps);
    assert!(close(r[0].rate_bps + r[1].rate_bps, 9_616_638.162, 1e-9));

    // C, served by UAV 1 on subchannel 0 at 0.2 W, stands at (1000, 0): its gain to UAV 0 is
    // 1e-6 / (1000² + 400²) / σ² = 173.2335, so I_inter = 34.64671 at UAV 0.
    // SINR_B = 80.38037 / (125.5943 + 34.64671 + 1) = 0.4985106 → R_B = 0.7294116 Mbit/s
    // SINR_A = 125.5943 / (34.64671 + 1)            = 3.523308  → R_A = 2.7217226 Mbit/s
    let c = Ground::new(1000.0, 0.0);
    let gc_own = normalized_gain(c, uav1);
    let gc_to_uav0 = normalized_gain(c, uav0);
    grid.push(UavId(1), SubchannelId(0), perfect(2, 0.2, gc_own), |_| {
        (gc_to_uav0, gc_to_uav0)
    })
    .unwrap();
    let r = solver
        .solve(&grid, &params(SicOrder::AscendingGain, true))
        .to_vec();
    assert!(
        close(r[0].rate_bps, 2_721_722.628, 1e-9),
        "{}",
        r[0].rate_bps
    );
    assert!(close(r[1].rate_bps, 729_411.632, 1e-9), "{}", r[1].rate_bps);
    // Switched off, the interference disappears again.
    let r = solver
        .solve(&grid, &params(SicOrder::AscendingGain, false))
        .to_vec();
    assert!(close(r[0].rate_bps, 8_730_086.104, 1e-9));
}

#[test]
fn the_other_sic_order_interferes_the_strong_user() {
    // Strongest first: A sees B: SINR_A = 125.5943 / (80.38037 + 1); B sees nobody.
    // Still R_A + R_B = 1.25e6 log2(1 + 205.9747) = 9.6166382 Mbit/s.
    let uav0 = Aerial::new(0.0, 0.0, 400.0);
    let ga = normalized_gain(Ground::new(0.0, 0.0), uav0);
    let gb = normalized_gain(Ground::new(300.0, 0.0), uav0);
    let mut grid = NomaGrid::new(1, 1, 2).unwrap();
    grid.push(
        UavId(0),
        SubchannelId(0),
        perfect(0, 0.1, ga),
        |_| unreachable!(),
    )
    .unwrap();
    grid.push(
        UavId(0),
        SubchannelId(0),
        perfect(1, 0.1, gb),
        |_| unreachable!(),
    )
    .unwrap();
    let r = NomaSolver::new()
        .solve(&grid, &params(SicOrder::DescendingGain, true))
        .to_vec();
    assert!(close(
        r[0].rate_bps,
        B_N * (1.0f64 + 125.594_321_575 / 81.380_365_808).log2(),
        1e-9
    ));
    assert!(close(
        r[1].rate_bps,
        B_N * (1.0f64 + 80.380_365_808).log2(),
        1e-9
    ));
    assert!(close(r[0].rate_bps + r[1].rate_bps, 9_616_638.162, 1e-9));
}

fn cell_users() -> impl Strategy<Value = Vec<(f64, f64)>> {
    // (normalized gain, power W): gains over five decades, powers up to p_max.
    prop::collection::vec((1e-1f64..1e4, 1e-4f64..0.2), 1..=4)
}

fn solve_one_cell(users: &[(f64, f64)], order: SicOrder, inter: Option<(f64, f64)>) -> Vec<f64> {
    let uavs = if inter.is_some() { 2 } else { 1 };
    let mut grid = NomaGrid::new(uavs, 1, 4).unwrap();
    for (i, &(g, p)) in users.iter().enumerate() {
        grid.push(UavId(0), SubchannelId(0), perfect(i as u32, p, g), |_| {
            (0.0, 0.0)
        })
        .unwrap();
    }
    if let Some((g, p)) = inter {
        grid.push(UavId(1), SubchannelId(0), perfect(99, p, 1.0), |_| (g, g))
            .unwrap();
    }
    let mut solver = NomaSolver::new();
    let r = solver.solve(&grid, &params(order, true));
    r[..users.len()].iter().map(|l| l.rate_bps).collect()
}

proptest! {
    #[test]
    fn sic_rates_sum_to_the_cell_capacity(users in cell_users(), descending in any::<bool>()) {
        let order = if descending { SicOrder::DescendingGain } else { SicOrder::AscendingGain };
        let total: f64 = solve_one_cell(&users, order, None).iter().sum();
        let capacity = B_N * (1.0 + users.iter().map(|(g, p)| g * p).sum::<f64>()).log2();
        prop_assert!(close(total, capacity, 1e-9), "{} vs {}", total, capacity);
    }

    #[test]
    fn a_rate_grows_with_its_own_power_and_falls_with_interference(
        users in cell_users(), k in 0usize..4, factor in 1.01f64..10.0,
        inter_gain in 1.0f64..1e3, inter_power in 1e-3f64..0.2, descending in any::<bool>(),
    ) {
        let order = if descending { SicOrder::DescendingGain } else { SicOrder::AscendingGain };
        let k = k % users.len();
        let base = solve_one_cell(&users, order, Some((inter_gain, inter_power)));
        let mut louder = users.clone();
        louder[k].1 *= factor;
        let r = solve_one_cell(&louder, order, Some((inter_gain, inter_power)));
        prop_assert!(r[k] > base[k], "own power up, rate {} -> {}", base[k], r[k]);
        // Every other user's rate can only fall: k interferes with some of them.
        for j in 0..users.len() {
            if j != k {
                prop_assert!(r[j] <= base[j] * (1.0 + 1e-12), "user {} rose {} -> {}", j, base[j], r[j]);
            }
        }
        let r = solve_one_cell(&users, order, Some((inter_gain, inter_power * factor)));
        for j in 0..users.len() {
            prop_assert!(r[j] < base[j], "inter-cell interference up, user {} did not fall", j);
        }
    }

    #[test]
    fn projected_requests_respect_every_cap(
        raw in prop::collection::vec((0u32..12, 0u16..3, 0u16..4, -0.1f64..0.3), 0..80),
        per_user in 1usize..3, per_cell in 1usize..5,
    ) {
        let mut requests: Vec<LinkRequest> = raw.iter().map(|&(u, uav, n, p)| LinkRequest {
            user: UserId(u), uav: UavId(uav), subchannel: SubchannelId(n), power_w: p,
        }).collect();
        let caps = NomaCaps { max_subchannels_per_user: per_user, max_users_per_subchannel: per_cell, max_power_w: 0.2 };
        let mut counters = ConstraintCounters::default();
        project_requests(&mut requests, &caps, &mut counters);
        let mut by_user = std::collections::BTreeMap::<UserId, Vec<&LinkRequest>>::new();
        let mut by_cell = std::collections::BTreeMap::<(UavId, SubchannelId), usize>::new();
        for r in &requests {
            prop_assert!(r.power_w >= 0.0);
            by_user.entry(r.user).or_default().push(r);
            *by_cell.entry((r.uav, r.subchannel)).or_default() += 1;
        }
        for links in by_user.values() {
            prop_assert!(links.len() <= per_user);
            prop_assert!(links.iter().all(|l| l.uav == links[0].uav), "a user on two UAVs");
            prop_assert!(links.iter().map(|l| l.power_w).sum::<f64>() <= 0.2 * (1.0 + 1e-12));
        }
        prop_assert!(by_cell.values().all(|&n| n <= per_cell));
        // Shuffling the input does not change the result.
        let mut reversed: Vec<LinkRequest> = raw.iter().rev().map(|&(u, uav, n, p)| LinkRequest {
            user: UserId(u), uav: UavId(uav), subchannel: SubchannelId(n), power_w: p,
        }).collect();
        project_requests(&mut reversed, &caps, &mut ConstraintCounters::default());
        prop_assert_eq!(reversed, requests);
    }

    #[test]
    fn uav_kinematics_keep_every_limit(
        starts in prop::collection::vec((0.0f64..200.0, 0.0f64..200.0, 100.0f64..500.0), 2..6),
        velocities in prop::collection::vec((-150.0f64..150.0, -150.0f64..150.0, -150.0f64..150.0), 6),
    ) {
        let k = UavKinematics::default();
        let mut positions: Vec<Aerial> = starts.iter().map(|&(x, y, z)| Aerial::new(x, y, z)).collect();
        // Keep the premise: the start is feasible (pairwise at least d_min apart).
        for i in 0..positions.len() {
            for j in 0..i {
                prop_assume!((positions[i] - positions[j]).norm() >= k.separation_min_m);
            }
        }
        let v: Vec<Vector3<f64>> = velocities[..positions.len()].iter().map(|&(x, y, z)| Vector3::new(x, y, z)).collect();
        let b = BoundingBox { min: Ground::new(0.0, 0.0), max: Ground::new(200.0, 200.0) };
        let before = positions.clone();
        k.step(&mut positions, &v, 1.0, Some(&b), &mut ConstraintCounters::default());
        for (p, q) in positions.iter().zip(&before) {
            prop_assert!((p - q).norm() <= k.v_max_m_per_s * (1.0 + 1e-12));
            prop_assert!((k.altitude_min_m..=k.altitude_max_m).contains(&p.z));
            prop_assert!(b.contains_xy(p.x, p.y));
        }
        for i in 0..positions.len() {
            for j in 0..i {
                prop_assert!((positions[i] - positions[j]).norm() >= k.separation_min_m - 1e-6);
            }
        }
    }

    #[test]
    fn sawtooth_area_is_the_sum_of_its_trapezoids(
        events in prop::collection::vec((1u64..1_000_000_000_000, 0u64..1_000_000_000_000), 0..30),
        tail in 0u64..1_000_000_000_000,
    ) {
        // Completion times increasing; each generated no later than it completes.
        let mut t = 0u64;
        let mut age = ContinuousAge::default();
        let mut u = 0u64;
        let mut trapezoids: u128 = 0;
        let mut last = 0u64;
        let mut first = true;
        for (gap, back) in events {
            t += gap;
            let generated = t.saturating_sub(back);
            // One trapezoid per piece: twice its area is (v_a + v_b)(t_b − t_a).
            trapezoids += u128::from((last - u) + (t - u)) * u128::from(t - last);
            last = t;
            age.complete(SimTime::from_nanos(t), SimTime::from_nanos(generated));
            if generated > u || (first && generated >= u) {
                u = generated;
                first = false;
            }
            prop_assert!(age.at(SimTime::from_nanos(t)).as_nanos() == t - u);
        }
        let end = t + tail;
        trapezoids += u128::from((last - u) + (end - u)) * u128::from(end - last);
        age.advance(SimTime::from_nanos(end));
        prop_assert_eq!(age.twice_area_ns2(), trapezoids);
    }

    #[test]
    fn slot_age_is_positive_and_grows_by_one_without_completions(
        completions in prop::collection::vec(prop::option::of(0u64..3), 1..100),
    ) {
        let mut a = SlotAge::default();
        let mut newest = None::<u64>;
        for (i, c) in completions.iter().enumerate() {
            let t = i as u64 + 1;
            // A completion's task was generated at most `back` slots before this one, never
            // after the newest already completed, and at F ≤ t − 1.
            let f = c.map(|back| (t - 1).saturating_sub(back).max(newest.unwrap_or(0)));
            let before = a.get();
            a.end_slot(t, f);
            match f {
                None => prop_assert_eq!(a.get(), before + 1),
                Some(f) => {
                    newest = Some(f);
                    prop_assert_eq!(a.get(), t - f);
                }
            }
            prop_assert!(a.get() >= 1 && a.get() <= t);
        }
    }
}

/// n draws of a unit-variance quantity have a standard error 1/√n; tests allow 5 of them, so
/// a correct model fails about once in 1.7 million runs (and never with the fixed seed).
fn tolerance(std_dev: f64, n: usize) -> f64 {
    5.0 * std_dev / (n as f64).sqrt()
}

#[test]
fn rayleigh_power_gain_has_mean_one() {
    let n = 200_000;
    let mut rng = RandomStreams::new(2026).stream("fading");
    let mean = (0..n)
        .map(|_| Fading::Rayleigh.sample(&mut rng))
        .sum::<f64>()
        / n as f64;
    // Exp(1) has standard deviation 1: tolerance 5/√200000 = 0.0112.
    assert!((mean - 1.0).abs() < tolerance(1.0, n), "mean {mean}");
    // Rician K = 3 also has unit mean; its power has variance (1 + 2K)/(1 + K)² = 7/16.
    let rician = Fading::Rician { k_factor: 3.0 };
    let mean = (0..n).map(|_| rician.sample(&mut rng)).sum::<f64>() / n as f64;
    assert!(
        (mean - 1.0).abs() < tolerance((7.0f64 / 16.0).sqrt(), n),
        "rician mean {mean}"
    );
}

#[test]
fn robust_rate_outage_frequency_is_epsilon() {
    let n = 100_000;
    for (sigma_e, eps) in [(0.1, 0.05), (0.2, 0.1), (0.5, 0.01)] {
        let csi = CsiModel {
            sigma_e,
            outage_probability: eps,
        };
        let q = csi.robust_factor();
        let mut rng = RandomStreams::new(7).stream("csi");
        let mut grid = NomaGrid::new(1, 1, 1).unwrap();
        let mut solver = NomaSolver::new();
        let estimate = 800.0;
        let mut outages = 0usize;
        for i in 0..n {
            grid.clear();
            let tx = Transmission {
                user: UserId(i as u32),
                power_w: 0.2,
                gain_est: estimate,
                gain_plan: q * estimate,
                gain_true: csi.draw_true_gain(estimate, &mut rng),
            };
            grid.push(UavId(0), SubchannelId(0), tx, |_| unreachable!())
                .unwrap();
            outages +=
                usize::from(solver.solve(&grid, &params(SicOrder::AscendingGain, false))[0].outage);
        }
        let freq = outages as f64 / n as f64;
        // A Bernoulli(ε) frequency has standard deviation √(ε(1−ε)).
        let tol = tolerance((eps * (1.0 - eps)).sqrt(), n);
        assert!(
            (freq - eps).abs() < tol,
            "σ_e {sigma_e}: outage {freq} vs ε {eps} ± {tol}"
        );
    }
}
