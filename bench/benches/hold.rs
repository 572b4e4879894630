//! The hold benchmark under divan: `cargo bench --bench hold`.
//!
//! Each iteration delivers 100 000 events of a hold model with `pending` events; divan
//! reports the time per iteration, from which events per second follow (or use
//! `ntnsim bench hold`, which prints them directly).

use ntnsim_bench::hold::hold_simulation;

fn main() {
    divan::main();
}

const EVENTS: u64 = 100_000;

#[divan::bench(args = [1_000, 100_000, 1_000_000], sample_count = 10)]
fn hold(bencher: divan::Bencher, pending: u32) {
    bencher
        .counter(divan::counter::ItemsCount::new(EVENTS))
        .with_inputs(|| hold_simulation(pending, 1).expect("the hold model schedules forward"))
        .bench_local_values(|mut sim| {
            sim.run_for(EVENTS)
                .expect("the hold model schedules forward");
            sim
        });
}
