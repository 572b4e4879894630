//! Many worlds of one scenario stepped in one call, in Rust, on all cores with the GIL released:
//! what a reinforcement-learning loop spends its time in. World `i`'s first episode runs on
//! `derive_seed(seed, i)` (a sweep's run `i`), its `k`-th later one on
//! `derive_seed(derive_seed(seed, i), k)`; a world that ends is reset at once (its next
//! episode's first observation is returned in its row, and `done` says so). A world's
//! trajectory therefore depends neither on how many run beside it nor on the thread count.

use ntnsim::models::world::Env as RustEnv;
use ntnsim_engine::derive_seed;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::{bad, failed, load};

/// Worlds of one scenario, stepped together.
#[pyclass(module = "ntnsim._ntnsim")]
pub struct VectorEnv {
    envs: Vec<RustEnv>,
    seed: u64,
    episodes: Vec<u64>,
    names: Vec<String>,
    obs_sizes: Vec<usize>,
    act_sizes: Vec<usize>,
    pool: Option<rayon::ThreadPool>,
    /// `threads=1`: step in the calling thread (handing the work to a one-thread pool and
    /// waiting costs 20 µs a call, measured).
    sequential: bool,
}

/// The seed of world `i`'s episode `k`.
fn episode_seed(seed: u64, i: usize, k: u64) -> u64 {
    let world = derive_seed(seed, i as u64);
    if k == 0 { world } else { derive_seed(world, k) }
}

/// What one world's step returns.
struct Stepped {
    reward: f32,
    terminated: bool,
    truncated: bool,
    mean_slot_aoi: f64,
}

impl VectorEnv {
    fn stack<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        (0..self.names.len())
            .map(|a| {
                let mut flat = Vec::with_capacity(self.envs.len() * self.obs_sizes[a]);
                for env in &self.envs {
                    flat.extend_from_slice(&env.observations()[a]);
                }
                PyArray1::from_vec(py, flat).reshape([self.envs.len(), self.obs_sizes[a]])
            })
            .collect()
    }

    /// The actions, world by world, checked whole before any world moves: the agent, the
    /// shape, and the world and index of a value that is not finite.
    fn actions(&self, actions: &[PyReadonlyArray2<'_, f32>]) -> PyResult<Vec<Vec<Vec<f32>>>> {
        if actions.len() != self.names.len() {
            return Err(bad(format!(
                "expected one action array per agent ({}: {}), got {}",
                self.names.len(),
                self.names.join(", "),
                actions.len()
            )));
        }
        let n = self.envs.len();
        let mut per_world: Vec<Vec<Vec<f32>>> = vec![Vec::with_capacity(self.names.len()); n];
        for (a, array) in actions.iter().enumerate() {
            let (name, size) = (&self.names[a], self.act_sizes[a]);
            if array.shape() != [n, size] {
                return Err(bad(format!(
                    "agent {name}: expected actions of shape ({n}, {size}), got {:?}",
                    array.shape()
                )));
            }
            let flat = array.to_vec().map_err(bad)?;
            if let Some(k) = flat.iter().position(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "agent {name}: world {}, action value {} is {}, not a finite number",
                    k / size,
                    k % size,
                    flat[k]
                )));
            }
            for (w, chunk) in flat.chunks_exact(size.max(1)).enumerate().take(n) {
                per_world[w].push(chunk.to_vec());
            }
        }
        Ok(per_world)
    }
}

/// Steps world `i` (episode `k`) with `actions`, and resets it into its next episode if this
/// one ended.
fn step_world(
    env: &mut RustEnv,
    seed: u64,
    i: usize,
    k: &mut u64,
    actions: &[Vec<f32>],
) -> Result<Stepped, String> {
    let step = env.step(actions).map_err(|e| e.to_string())?;
    if step.terminated || step.truncated {
        *k += 1;
        env.reset(episode_seed(seed, i, *k))
            .map_err(|e| e.to_string())?;
    }
    Ok(Stepped {
        reward: step.rewards[0],
        terminated: step.terminated,
        truncated: step.truncated,
        mean_slot_aoi: step.info.mean_slot_aoi,
    })
}

/// Runs `work` on `pool`, or on rayon's global pool.
fn in_pool<R: Send>(pool: Option<&rayon::ThreadPool>, work: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(pool) => pool.install(work),
        None => work(),
    }
}

#[pymethods]
impl VectorEnv {
    /// `n` worlds of the scenario file `scenario` (with `sets` and `seed` applied), stepped on
    /// `threads` threads (all cores if none).
    #[new]
    #[pyo3(signature = (n, scenario, sets = Vec::new(), seed = None, threads = None))]
    fn new(
        n: usize,
        scenario: &str,
        sets: Vec<String>,
        seed: Option<u64>,
        threads: Option<usize>,
    ) -> PyResult<VectorEnv> {
        if !(1..=4096).contains(&n) {
            return Err(bad(format!(
                "n: must be at least 1 and at most 4096, got {n}"
            )));
        }
        let scenario = load(scenario, &sets, seed)?;
        let envs = (0..n)
            .map(|_| RustEnv::new(scenario.world.clone()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(bad)?;
        let pool = match threads {
            Some(t) if t > 1 => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t.clamp(1, 1024))
                    .build()
                    .map_err(failed)?,
            ),
            _ => None,
        };
        let agents = envs[0].agents().to_vec();
        Ok(VectorEnv {
            envs,
            seed: scenario.seed,
            episodes: vec![0; n],
            names: agents.iter().map(|a| a.name.clone()).collect(),
            obs_sizes: agents.iter().map(|a| a.observation_size).collect(),
            act_sizes: agents.iter().map(|a| a.action_size).collect(),
            pool,
            sequential: threads == Some(1),
        })
    }

    /// How many worlds.
    fn __len__(&self) -> usize {
        self.envs.len()
    }

    /// The agents' names.
    #[getter]
    fn agents(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Each agent's observation length.
    #[getter]
    fn observation_sizes(&self) -> Vec<usize> {
        self.obs_sizes.clone()
    }

    /// Each agent's action length.
    #[getter]
    fn action_sizes(&self) -> Vec<usize> {
        self.act_sizes.clone()
    }

    /// Starts every world's first episode; returns one `(n, observation)` array per agent.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        let seed = self.seed;
        self.episodes.iter_mut().for_each(|k| *k = 0);
        let mut envs = std::mem::take(&mut self.envs);
        let pool = self.pool.as_ref();
        let result = py.detach(|| {
            in_pool(pool, || {
                envs.par_iter_mut()
                    .enumerate()
                    .try_for_each(|(i, env)| env.reset(episode_seed(seed, i, 0)).map(|_| ()))
            })
        });
        self.envs = envs;
        result.map_err(failed)?;
        self.stack(py)
    }

    /// Plays one slot in every world: `(observations, rewards, terminated, truncated,
    /// mean_slot_aoi)`, the first one `(n, observation)` array per agent, the others `(n,)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<PyReadonlyArray2<'py, f32>>,
    ) -> PyResult<(
        Vec<Bound<'py, PyArray2<f32>>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let per_world = self.actions(&actions)?;
        if self.envs.iter().any(|e| e.try_world().is_none()) {
            return Err(bad("step called before reset"));
        }
        let seed = self.seed;
        let mut envs = std::mem::take(&mut self.envs);
        let mut episodes = std::mem::take(&mut self.episodes);
        let pool = self.pool.as_ref();
        let sequential = self.sequential;
        let result: Result<Vec<Stepped>, String> = py.detach(|| {
            let jobs = envs.iter_mut().zip(episodes.iter_mut()).zip(&per_world);
            if sequential {
                return jobs
                    .enumerate()
                    .map(|(i, ((env, k), acts))| step_world(env, seed, i, k, acts))
                    .collect();
            }
            let jobs: Vec<_> = jobs.collect();
            in_pool(pool, || {
                jobs.into_par_iter()
                    .enumerate()
                    .map(|(i, ((env, k), acts))| step_world(env, seed, i, k, acts))
                    .collect()
            })
        });
        self.envs = envs;
        self.episodes = episodes;
        let stepped = result.map_err(failed)?;
        Ok((
            self.stack(py)?,
            PyArray1::from_vec(py, stepped.iter().map(|s| s.reward).collect()),
            PyArray1::from_vec(py, stepped.iter().map(|s| s.terminated).collect()),
            PyArray1::from_vec(py, stepped.iter().map(|s| s.truncated).collect()),
            PyArray1::from_vec(py, stepped.iter().map(|s| s.mean_slot_aoi).collect()),
        ))
    }
}
