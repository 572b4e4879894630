//! Does MADDPG assign credit over many steps? The chain task of
//! `ntnsim_agents::learned::chain` (reward only at the 50th step, γ = 0.99, optimum score 1,
//! standing still about −0.5), trained with the paper's hyperparameters and with the tuned ones
//! of `scenarios/paper_train.ron`, with 0, 63 and 699 distractor action values (the paper's
//! UAV actions number 707 at 40 users).
//!
//! cargo run --release -p ntnsim-agents --example credit_assignment [episodes] [seeds]

use std::time::Instant;

use ntnsim_agents::learned::chain::Chain;
use ntnsim_agents::learned::config::LearnConfig;

fn tuned() -> LearnConfig {
    LearnConfig {
        actor_hidden: vec![128, 64],
        critic_hidden: vec![256, 128],
        actor_lr: 1e-4,
        critic_lr: 1e-3,
        tau: 0.01,
        batch: 64,
        warmup: 512,
        noise_decay: 0.98,
        ..LearnConfig::default()
    }
}

/// The `index`-th argument as a count of at least 1, or `default` if it is not given.
fn count_arg(index: usize, name: &str, default: u64) -> Result<u64, String> {
    match std::env::args().nth(index) {
        None => Ok(default),
        Some(a) => match a.parse::<u64>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(format!(
                "{name} must be a whole number of at least 1, got {a:?}"
            )),
        },
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let episodes = count_arg(1, "episodes", 200)? as usize;
    let seeds = count_arg(2, "seeds", 3)?;
    println!(
        "| hyperparameters | distractors | score before | after {episodes} episodes (mean ± s.e. over {seeds} seeds) | best episode's | s per training |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, config) in [
        ("paper", LearnConfig::default()),
        ("paper_train.ron", tuned()),
    ] {
        for distractors in [0, 63, 699] {
            let chain = Chain {
                steps: 50,
                distractors,
            };
            let (mut before, mut last, mut best, mut secs) =
                (Vec::new(), Vec::new(), Vec::new(), 0.0);
            for seed in 1..=seeds {
                let t = Instant::now();
                let o = chain.train(config.clone(), episodes, seed)?;
                secs += t.elapsed().as_secs_f64();
                before.push(o.before);
                last.push(*o.after.last().unwrap_or(&o.before));
                best.push(o.after.iter().copied().fold(f64::NEG_INFINITY, f64::max));
            }
            let (mb, ml, mx) = (mean(&before), mean(&last), mean(&best));
            println!(
                "| {name} | {distractors} | {mb:.2} | {ml:.2} ± {:.2} | {mx:.2} | {:.0} |",
                se(&last),
                secs / seeds as f64
            );
        }
    }
    Ok(())
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

fn se(x: &[f64]) -> f64 {
    let m = mean(x);
    let n = x.len() as f64;
    if n < 2.0 {
        return 0.0;
    }
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
}
