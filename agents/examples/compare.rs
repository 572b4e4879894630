//! Greedy against random and full power on the paper scenario, over a few seeds.
//!
//! `cargo run --release -p ntnsim-agents --example compare`

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::{FullPower, GreedyPolicy, RandomPolicy};
use ntnsim_agents::episode::run_episode;
use ntnsim_env::Env;
use ntnsim_models::compute::TransmissionMode;
use ntnsim_models::world::{Timing, WorldConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for (timing, mode) in [
        (Timing::Slotted, TransmissionMode::Elastic),
        (Timing::Event, TransmissionMode::Elastic),
        (Timing::Slotted, TransmissionMode::Fixed),
    ] {
        let cfg = WorldConfig {
            timing,
            mode,
            ..WorldConfig::default()
        };
        let mut env = Env::new(cfg)?;
        let mut policies: Vec<Box<dyn Policy>> = vec![
            Box::new(RandomPolicy::default()),
            Box::new(FullPower::new(RandomPolicy::default())),
            Box::new(GreedyPolicy::default()),
        ];
        for p in policies.iter_mut() {
            let mut aoi = Vec::new();
            let start = std::time::Instant::now();
            let mut slots = 0;
            for seed in 1..=5 {
                let s = run_episode(&mut env, p.as_mut(), seed, |_, _| {})?;
                aoi.push(s.mean_slot_aoi);
                slots += s.slots;
            }
            let mean = aoi.iter().sum::<f64>() / aoi.len() as f64;
            println!(
                "{timing:?} {mode:?} {:>10}: mean AoI {mean:7.2} slots  per seed {aoi:.2?}  ({:.0} slots/s)",
                p.name(),
                slots as f64 / start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
