//! The optimiser's solvers against hand-worked optima, brute force on small cases, and the
//! invariants an exact optimum keeps.

use ntnsim_engine::RandomStreams;
use ntnsim_models::noma::SicOrder;
use proptest::prelude::*;
use rand::RngExt;

use super::knapsack::{CpuItem, fill, worth};
use super::power::{PowerProblem, RadioConstants, RadioLink, RadioUser, SolveEnd};

/// B = 1 Hz, q = 1, Δ = 1 s, p_max = 1 W: a link's bits are `log2(1 + SINR)`.
const UNIT: RadioConstants = RadioConstants {
    bandwidth_hz: 1.0,
    robust_factor: 1.0,
    slot_s: 1.0,
    max_power_w: 1.0,
    order: SicOrder::AscendingGain,
};

fn user(id: usize, worth: f64, bits: f64) -> RadioUser {
    RadioUser {
        id,
        worth_per_bit: worth,
        bits_left: bits,
        useful_bits: bits,
    }
}

fn link(user: usize, subchannel: usize, gain: f64) -> RadioLink {
    RadioLink {
        user,
        subchannel,
        gain_est: gain,
        power_w: 0.0,
    }
}

fn problem(users: Vec<RadioUser>, links: Vec<RadioLink>, subchannels: usize) -> PowerProblem {
    let mut p = PowerProblem::default();
    p.clear(subchannels);
    p.users = users;
    p.links = links;
    p
}

#[test]
fn a_strong_user_with_little_left_sends_just_that() {
    // One subchannel, SIC weakest first: W (Ĝ = 1) is decoded first, interfered with by S
    // (Ĝ = 100). S has log2(11) bits left; W more than it can send; both worth 1 a bit.
    // At full power W gets log2(1 + 1/101) = 0.0142 bits, S is capped at log2(11): 3.4736.
    // For S at p ≤ 0.1 the sum is log2(1 + 100p) + log2((100p + 2)/(100p + 1)) =
    // log2(100p + 2), rising in p, and above 0.1 S's bits stay capped while W's fall: the
    // optimum is p_S = 0.1 (S sends exactly what it has), p_W = 1 (W interferes with no one),
    // worth log2(12) = 3.58496.
    let mut p = problem(
        vec![user(0, 1.0, 100.0), user(1, 1.0, 11f64.log2())],
        vec![link(0, 0, 1.0), link(1, 0, 100.0)],
        1,
    );
    assert_eq!(p.solve(&UNIT), SolveEnd::Converged);
    assert!((p.links[1].power_w - 0.1).abs() < 1e-12, "{:?}", p.links);
    assert_eq!(p.links[0].power_w, 1.0);
    assert!((p.objective(&UNIT) - 12f64.log2()).abs() < 1e-12);
}

#[test]
fn a_worthless_strong_user_falls_silent() {
    // As above, but S's bits are worth nothing: it stops (p_S = 0) and W, alone, gets
    // log2(1 + 1) = 1 bit.
    let mut p = problem(
        vec![user(0, 1.0, 100.0), user(1, 0.0, 100.0)],
        vec![link(0, 0, 1.0), link(1, 0, 100.0)],
        1,
    );
    p.solve(&UNIT);
    assert_eq!(p.links[1].power_w, 0.0);
    assert!((p.objective(&UNIT) - 1.0).abs() < 1e-12);
}

#[test]
fn alone_on_a_subchannel_a_user_keeps_full_power() {
    // Nobody hears it (the other UAVs' users are interference, not an objective here): full
    // power is optimal, and the solver does not move off it for a tie.
    let mut p = problem(vec![user(0, 1.0, 0.5)], vec![link(0, 0, 3.0)], 1);
    p.solve(&UNIT);
    assert_eq!(p.links[0].power_w, 1.0);
}

/// A random small problem: 2–3 users on 1–2 subchannels, 3 links at most, one user on two.
fn random_problem(rng: &mut impl rand::Rng) -> PowerProblem {
    let users: Vec<RadioUser> = (0..rng.random_range(2..=3usize))
        .map(|i| {
            let bits = 10f64.powf(rng.random_range(-0.5..1.0));
            user(i, rng.random_range(0.0..3.0), bits)
        })
        .collect();
    let subchannels = rng.random_range(1..=2usize);
    let mut links: Vec<RadioLink> = (0..users.len())
        .map(|i| {
            link(
                i,
                rng.random_range(0..subchannels),
                10f64.powf(rng.random_range(-1.0..3.0)),
            )
        })
        .collect();
    if subchannels == 2 && links.len() < 3 && links[0].subchannel == 0 {
        links.push(link(0, 1, 10f64.powf(rng.random_range(-1.0..3.0))));
    }
    let mut p = problem(users, links, subchannels);
    p.interference = (0..subchannels)
        .map(|_| rng.random_range(0.0..2.0))
        .collect();
    p
}

/// The best objective over a grid of `steps + 1` powers per link in `[0, p_max]` (C3 kept).
fn brute_force(p: &mut PowerProblem, k: &RadioConstants, steps: usize) -> f64 {
    let n = p.links.len();
    let mut best = f64::NEG_INFINITY;
    let mut idx = vec![0usize; n];
    loop {
        for (l, &i) in idx.iter().enumerate() {
            p.links[l].power_w = k.max_power_w * i as f64 / steps as f64;
        }
        let mut used = vec![0.0; p.users.len()];
        for l in &p.links {
            used[l.user] += l.power_w;
        }
        if used.iter().all(|&w| w <= k.max_power_w + 1e-12) {
            best = best.max(p.objective(k));
        }
        let mut l = 0;
        while l < n && idx[l] == steps {
            idx[l] = 0;
            l += 1;
        }
        if l == n {
            return best;
        }
        idx[l] += 1;
    }
}

#[test]
fn the_solver_is_within_a_hair_of_brute_force_and_never_below_full_power() {
    // 300 random small problems: the solver's optimum against the best of a 41-step grid per
    // link (68 921 points at 3 links). Coordinate ascent can stop where no move it tries
    // improves: measured, the worst is 4.9 % below the grid, one problem of 300 more than 1 %,
    // and the mean 2.3 % above it (the finishing powers lie between grid points). Single-link
    // moves alone left a gap of 30 %; the split and pair moves closed it. Every solution is at
    // least Baseline 1's (full power split evenly) and keeps C3.
    let mut rng = RandomStreams::new(40).stream("optimiser-power");
    let mut worst_gap: f64 = 0.0;
    let mut gaps = Vec::new();
    for _ in 0..300 {
        let mut p = random_problem(&mut rng);
        let mut full = p.clone();
        full.solve_at_full_power(&UNIT);
        let full_power = full.objective(&UNIT);
        p.solve(&UNIT);
        let solved = p.objective(&UNIT);
        assert!(
            solved >= full_power - 1e-12,
            "{solved} < full power {full_power}"
        );
        let used: f64 = p
            .links
            .iter()
            .filter(|l| l.user == 0)
            .map(|l| l.power_w)
            .sum();
        assert!(used <= UNIT.max_power_w + 1e-12, "C3: {used}");
        let mut grid = p.clone();
        let brute = brute_force(&mut grid, &UNIT, 40);
        let gap = (brute - solved) / brute.max(1e-12);
        worst_gap = worst_gap.max(gap);
        gaps.push(gap);
    }
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let above_1pc = gaps.iter().filter(|&&g| g > 0.01).count();
    assert!(worst_gap < 0.05, "worst gap to brute force {worst_gap}");
    assert!(
        above_1pc <= 1,
        "{above_1pc} problems more than 1 % below brute force"
    );
    assert!(mean <= 0.0, "mean gap {mean}");
}

#[test]
fn skipping_the_moves_known_idle_changes_no_bit_of_the_solve() {
    // The reference makes every move of every pass; the solver skips a move whose inputs have
    // not changed since it last found nothing. 500 random problems of up to 24 links, both SIC
    // orders: the same powers to the bit, the same end. (Leaving out the users' stamps of a
    // single link's move fails it.)
    let mut rng = RandomStreams::new(41).stream("optimiser-stamps");
    let mut solves_skipping = 0;
    // 6–12 users on 2–4 subchannels, a third of them on two.
    let shape = CellShape {
        users: 6..=12,
        subchannels: 2..=4,
        second_link: 1.0 / 3.0,
    };
    for case in 0..500 {
        let p = random_cell(&mut rng, &shape);
        let k = constants_of(case);
        let (mut fast, mut every) = (p.clone(), p);
        every.stamps.never_skip = true;
        assert_eq!(fast.solve(&k), every.solve(&k), "case {case}");
        let bits = |q: &PowerProblem| {
            q.links
                .iter()
                .map(|l| l.power_w.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&fast), bits(&every), "case {case}");
        solves_skipping += usize::from(fast.stamps.skipped() > 0);
    }
    // The skipping is exercised: most solves skip some move.
    assert!(
        solves_skipping > 250,
        "{solves_skipping} of 500 solves skipped a move"
    );
}

#[test]
fn fill_takes_the_most_worth_first() {
    // Worth 3, 5, 1 a bit with 4, 2, 10 bits, capacity 5: the 2 bits at 5, then 3 of the 4 at
    // 3; worth 10 + 9 = 19. Nothing is shared in proportion.
    let items = [
        CpuItem {
            worth_per_bit: 3.0,
            bits: 4.0,
        },
        CpuItem {
            worth_per_bit: 5.0,
            bits: 2.0,
        },
        CpuItem {
            worth_per_bit: 1.0,
            bits: 10.0,
        },
    ];
    let (mut order, mut taken) = (Vec::new(), Vec::new());
    fill(&items, 5.0, false, &mut order, &mut taken);
    assert_eq!(taken, [3.0, 2.0, 0.0]);
    assert_eq!(worth(&items, &taken), 19.0);
    // Whole tasks only: the 2 bits, then the 4 do not fit in 3; the 10 neither.
    fill(&items, 5.0, true, &mut order, &mut taken);
    assert_eq!(taken, [0.0, 2.0, 0.0]);
}

fn items_strategy() -> impl Strategy<Value = Vec<CpuItem>> {
    prop::collection::vec(
        (0.0..10.0f64, 0.0..5.0f64).prop_map(|(w, b)| CpuItem {
            worth_per_bit: w,
            bits: b,
        }),
        0..8,
    )
}

proptest! {
    #[test]
    fn the_fill_is_optimal_and_more_capacity_never_worsens_it(
        items in items_strategy(),
        capacity in 0.0..20.0f64,
        more in 0.0..10.0f64,
    ) {
        let (mut order, mut taken) = (Vec::new(), Vec::new());
        fill(&items, capacity, false, &mut order, &mut taken);
        let total: f64 = taken.iter().sum();
        let available: f64 = items.iter().map(|i| i.bits).sum();
        // Feasible, and the CPU is full or every bit is taken.
        prop_assert!(total <= capacity + 1e-9);
        prop_assert!((total - capacity.min(available)).abs() < 1e-9);
        // The LP's optimality (exchange argument): no bit left out is worth more than a bit
        // taken.
        for (i, a) in items.iter().enumerate() {
            for (j, b) in items.iter().enumerate() {
                if taken[i] < a.bits - 1e-12 && taken[j] > 1e-12 {
                    prop_assert!(a.worth_per_bit <= b.worth_per_bit, "{i} left, {j} taken");
                }
            }
        }
        let before = worth(&items, &taken);
        fill(&items, capacity + more, false, &mut order, &mut taken);
        prop_assert!(worth(&items, &taken) >= before - 1e-9);
    }

    #[test]
    fn whole_tasks_of_one_size_fill_as_the_best_subset(
        worths in prop::collection::vec(0.0..10.0f64, 0..8),
        capacity in 0.0..9.0f64,
    ) {
        // Every whole task is one task's size (1 bit here): the fill against every subset.
        let items: Vec<CpuItem> =
            worths.iter().map(|&w| CpuItem { worth_per_bit: w, bits: 1.0 }).collect();
        let (mut order, mut taken) = (Vec::new(), Vec::new());
        fill(&items, capacity, true, &mut order, &mut taken);
        let mut best: f64 = 0.0;
        for mask in 0u32..(1 << items.len()) {
            if f64::from(mask.count_ones()) <= capacity {
                let w: f64 = (0..items.len()).filter(|i| mask >> i & 1 == 1).map(|i| worths[i]).sum();
                best = best.max(w);
            }
        }
        prop_assert!((worth(&items, &taken) - best).abs() < 1e-9);
    }
}

#[test]
fn the_grid_brute_force_finds_the_hand_worked_optimum() {
    // The checker itself against the first hand-worked case: p_S = 0.1 lies on a 10-step grid.
    let mut p = problem(
        vec![user(0, 1.0, 100.0), user(1, 1.0, 11f64.log2())],
        vec![link(0, 0, 1.0), link(1, 0, 100.0)],
        1,
    );
    assert!((brute_force(&mut p, &UNIT, 10) - 12f64.log2()).abs() < 1e-12);
}

/// The shape of a random cell: its users and subchannels, and the chance a user has a second
/// link (on the next subchannel).
struct CellShape {
    users: std::ops::RangeInclusive<usize>,
    subchannels: std::ops::RangeInclusive<usize>,
    second_link: f64,
}

/// 3–8 users on 1–3 subchannels, half of them on two.
const SMALL_CELLS: CellShape = CellShape {
    users: 3..=8,
    subchannels: 1..=3,
    second_link: 0.5,
};

/// A random cell of `shape`.
fn random_cell(rng: &mut impl rand::Rng, shape: &CellShape) -> PowerProblem {
    let subchannels = rng.random_range(shape.subchannels.clone());
    let users: Vec<RadioUser> = (0..rng.random_range(shape.users.clone()))
        .map(|i| {
            user(
                i,
                rng.random_range(0.0..3.0),
                10f64.powf(rng.random_range(-0.5..1.0)),
            )
        })
        .collect();
    let mut links = Vec::new();
    for i in 0..users.len() {
        let first = rng.random_range(0..subchannels);
        links.push(link(i, first, 10f64.powf(rng.random_range(-1.0..3.0))));
        if subchannels > 1 && rng.random_bool(shape.second_link) {
            let second = (first + 1) % subchannels;
            links.push(link(i, second, 10f64.powf(rng.random_range(-1.0..3.0))));
        }
    }
    let mut p = problem(users, links, subchannels);
    p.interference = (0..subchannels)
        .map(|_| rng.random_range(0.0..2.0))
        .collect();
    p
}

/// Case `case`'s constants: the SIC orders in turn.
fn constants_of(case: usize) -> RadioConstants {
    RadioConstants {
        order: if case.is_multiple_of(2) {
            SicOrder::AscendingGain
        } else {
            SicOrder::DescendingGain
        },
        ..UNIT
    }
}

#[test]
fn the_rates_the_solver_keeps_are_the_formulas_to_the_bit() {
    // The solver keeps each link's rate and recomputes only those a move changes (the links
    // the moved one interferes with, found once a solve from the SIC order). After a solve,
    // every kept rate must be the number the general formula gives at the final powers —
    // bit for bit, since the optimiser's decisions, and so a run's bytes, are made from them.
    let mut rng = RandomStreams::new(41).stream("optimiser-rates");
    for case in 0..200 {
        let mut p = random_cell(&mut rng, &SMALL_CELLS);
        let k = constants_of(case);
        p.solve(&k);
        for l in 0..p.links.len() {
            let general = p.link_rate_bps(&k, l);
            assert_eq!(
                p.kept_rates()[l].to_bits(),
                general.to_bits(),
                "case {case}, link {l}: kept {} vs formula {general}",
                p.kept_rates()[l]
            );
        }
    }
}
