//! Runs an M/M/1 queue for 100 000 simulated seconds and compares the mean number in the
//! system with queueing theory's ρ / (1 − ρ).
//!
//! `cargo run --release -p ntnsim-engine --example mm1 -- [lambda] [mu] [seed]`

mod model;

use model::Mm1;
use ntnsim_engine::{Fingerprint, SimTime, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse = |i: usize, default: f64| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(args
            .get(i)
            .map(|s| s.parse::<f64>())
            .transpose()?
            .unwrap_or(default))
    };
    let lambda = parse(0, 0.8)?;
    let mu = parse(1, 1.0)?;
    let seed = args
        .get(2)
        .map(|s| s.parse::<u64>())
        .transpose()?
        .unwrap_or(1);
    if !(lambda > 0.0 && mu > lambda && mu.is_finite()) {
        return Err("need 0 < lambda < mu (a stable queue)".into());
    }
    let horizon_s = 100_000u64;
    let mut queue = Mm1::new(lambda, mu, seed);
    let first = queue.first_arrival();
    let mut sim = Simulation::with_observer(queue, Fingerprint::new());
    sim.schedule(SimTime::ZERO, first)?;
    let horizon = SimTime::from_nanos(horizon_s * ntnsim_engine::NANOS_PER_SEC);
    sim.run_until(horizon)?;
    let stats = sim.stats();
    let fingerprint = sim.observer().hex();
    let rho = lambda / mu;
    let (mut queue, _) = sim.into_parts();
    queue.account(horizon);
    println!("M/M/1 with lambda = {lambda}, mu = {mu}, seed = {seed}, {horizon_s} s simulated");
    println!("  served:              {}", queue.served);
    println!("  events delivered:    {}", stats.delivered);
    println!(
        "  mean in system:      {:.4}",
        queue.area_in_system / horizon_s as f64
    );
    println!("  theory rho/(1-rho):  {:.4}", rho / (1.0 - rho));
    println!("  fingerprint:         {fingerprint}");
    Ok(())
}
