//! The reference of `python -m ntnsim.bench`: the same loop as the Python benchmark's — random
//! actions drawn up front, one `step` per slot, a `reset` when an episode ends — in Rust, with
//! no Python in it, so the difference is the cost of crossing the boundary.

use std::time::Instant;

use ntnsim::agents::Policy;
use ntnsim::agents::baselines::RandomPolicy;
use ntnsim::models::world::Env as RustEnv;
use pyo3::prelude::*;

use crate::{failed, load};

/// Seconds that `steps` steps of the scenario file `scenario` take in Rust alone, with
/// `sets` applied (a benchmark: wall-clock time, never a result).
#[pyfunction]
#[pyo3(signature = (scenario, steps, sets = Vec::new()))]
pub(crate) fn bench_rust_steps(
    py: Python<'_>,
    scenario: &str,
    steps: u64,
    sets: Vec<String>,
) -> PyResult<f64> {
    let s = load(scenario, &sets, None)?;
    py.detach(|| {
        let mut env = RustEnv::new(s.world.clone()).map_err(failed)?;
        env.reset(s.seed).map_err(failed)?;
        let mut random = RandomPolicy::default();
        random.reset(s.seed);
        let sets: Vec<Vec<Vec<f32>>> = (0..64)
            .map(|_| {
                let mut a = ntnsim::agents::action_buffers(&env);
                random.act(&env, &mut a);
                a
            })
            .collect();
        let mut episode = 0;
        let start = Instant::now();
        for t in 0..steps {
            let step = env.step(&sets[t as usize % sets.len()]).map_err(failed)?;
            if step.terminated || step.truncated {
                episode += 1;
                env.reset(ntnsim_engine::derive_seed(s.seed, episode))
                    .map_err(failed)?;
            }
        }
        Ok(start.elapsed().as_secs_f64())
    })
}
