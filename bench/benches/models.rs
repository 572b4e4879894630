//! divan benchmarks of the physics and the environment: `cargo bench --bench models`.
//! (`ntnsim bench noma|slots|train` report the same quantities as plain figures.)

use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_bench::noma::paper_like_grid;
use ntnsim_env::Env;
use ntnsim_models::noma::{NomaParams, NomaSolver, SicOrder};
use ntnsim_models::world::WorldConfig;

fn main() {
    divan::main();
}

/// One NOMA rate computation, all users scheduled up to the caps: (users, UAVs, subchannels).
#[divan::bench(args = [(40, 2, 8), (1000, 8, 32)])]
fn noma(bencher: divan::Bencher, (users, uavs, subchannels): (usize, usize, usize)) {
    let grid = paper_like_grid(users, uavs, subchannels, 1).expect("valid sizes");
    let params = NomaParams {
        subchannel_bandwidth_hz: 10e6 / subchannels as f64,
        order: SicOrder::AscendingGain,
        inter_cell_interference: true,
    };
    let mut solver = NomaSolver::new();
    bencher.bench_local(|| {
        solver.solve(divan::black_box(&grid), &params);
    });
}

/// One environment slot with the greedy policy on the paper scenario (40 users, 2 UAVs).
#[divan::bench(sample_count = 20)]
fn slot_greedy(bencher: divan::Bencher) {
    let mut env = Env::new(WorldConfig::default()).expect("the paper scenario is valid");
    let mut policy = GreedyPolicy::default();
    let mut actions = action_buffers(&env);
    let mut seed = 0;
    env.reset(seed).expect("reset");
    bencher.bench_local(|| {
        if env.is_done() {
            seed += 1;
            env.reset(seed).expect("reset");
        }
        policy.act(&env, &mut actions);
        env.step(&actions).expect("valid actions");
    });
}
