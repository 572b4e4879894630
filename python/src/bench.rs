//! The reference of `python -m ntnsim.bench`: the same loop as the Python benchmark's — random
//! actions drawn up front, one `step` per slot, a `reset` when an episode ends — in Rust, with
//! no Python in it, so the difference is the cost of crossing the boundary.

use std::time::Instant;

use ntnsim_agents::baselines::RandomPolicy;
use ntnsim_agents::episode::Player;
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_engine::SeedPlan;
use ntnsim_env::Env as RustEnv;
use pyo3::prelude::*;

use crate::{failed, load};

/// Action sets drawn up front, played in turn (as the Python benchmark does).
struct Replayed {
    sets: Vec<Vec<Vec<f32>>>,
    next: usize,
}

impl Policy for Replayed {
    fn name(&self) -> &str {
        "replayed random"
    }

    fn act(&mut self, _env: &RustEnv, actions: &mut [Vec<f32>]) {
        for (out, set) in actions
            .iter_mut()
            .zip(&self.sets[self.next % self.sets.len()])
        {
            out.copy_from_slice(set);
        }
        self.next += 1;
    }
}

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
    let s = load(scenario, "path", &sets, None)?;
    py.detach(|| {
        let plan = SeedPlan::new(s.seed);
        let mut env = RustEnv::new(s.world.clone()).map_err(failed)?;
        env.reset(plan.run()).map_err(failed)?;
        let mut random = RandomPolicy::default();
        random.reset(plan.run());
        let sets = (0..64)
            .map(|_| {
                let mut a = action_buffers(&env);
                random.act(&env, &mut a);
                a
            })
            .collect();
        let mut replayed = Replayed { sets, next: 0 };
        let mut player = Player::dense();
        let mut episode = 0;
        player
            .begin(&mut env, &mut replayed, plan.episode(episode))
            .map_err(failed)?;
        let start = Instant::now();
        for _ in 0..steps {
            let step = player.step(&mut env, &mut replayed).map_err(failed)?;
            if step.terminated || step.truncated {
                episode += 1;
                player
                    .begin(&mut env, &mut replayed, plan.episode(episode))
                    .map_err(failed)?;
            }
        }
        Ok(start.elapsed().as_secs_f64())
    })
}
