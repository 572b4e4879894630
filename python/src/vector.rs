//! Many worlds of one scenario stepped in one call, in Rust, on all cores with the GIL released:
//! what a reinforcement-learning loop spends its time in. World `i` plays the episodes of its
//! own seed plan ([`SeedPlan::vector_world`]): its first on `derive_seed(seed, i)`, its `k`-th
//! later one on `derive_seed(derive_seed(seed, i), k)`; a world that ends is reset at once (its next
//! episode's first observation is returned in its row, and `done` says so). A world's
//! trajectory therefore depends neither on how many run beside it nor on the thread count.

use ntnsim_engine::SeedPlan;
use ntnsim_models::world::{AgentSizes, Env as RustEnv, EnvError};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::{bad, failed, load};

/// Worlds of one scenario, stepped together.
#[pyclass(module = "ntnsim._ntnsim")]
pub struct VectorEnv {
    envs: Vec<RustEnv>,
    seed: u64,
    episodes: Vec<u64>,
    /// Each world's action vectors, reused from step to step.
    action_buffers: Vec<Vec<Vec<f32>>>,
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
    SeedPlan::new(seed).vector_world(i as u64).episode(k)
}

/// What one world's step returns.
struct Stepped {
    reward: f32,
    terminated: bool,
    truncated: bool,
    mean_slot_aoi: f64,
}

impl VectorEnv {
    /// The stacked observations as `(n, obs)` arrays (the buffers move into NumPy, no copy).
    fn arrays<'py>(
        &self,
        py: Python<'py>,
        out: Vec<Vec<f32>>,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        let n = self.envs.len();
        out.into_iter()
            .zip(&self.obs_sizes)
            .map(|(flat, &k)| PyArray1::from_vec(py, flat).reshape([n, k]))
            .collect()
    }

    /// The actions as one flat `(n × act)` slice per agent, checked whole before any world
    /// moves: the agent, the shape, and the world and index of a value that is not finite.
    fn actions<'a>(&self, actions: &'a [PyReadonlyArray2<'_, f32>]) -> PyResult<Vec<&'a [f32]>> {
        if actions.len() != self.names.len() {
            return Err(bad(format!(
                "expected one action array per agent ({}: {}), got {}",
                self.names.len(),
                self.names.join(", "),
                actions.len()
            )));
        }
        let n = self.envs.len();
        let mut flat = Vec::with_capacity(actions.len());
        for (a, array) in actions.iter().enumerate() {
            let (name, size) = (&self.names[a], self.act_sizes[a]);
            if array.shape() != [n, size] {
                return Err(bad(format!(
                    "agent {name}: expected actions of shape ({n}, {size}), got {:?}",
                    array.shape()
                )));
            }
            let values = array.as_slice().map_err(bad)?;
            // All finite, in one vectorisable pass; the position only on failure.
            if !values.iter().fold(true, |ok, v| ok & v.is_finite())
                && let Some(k) = values.iter().position(|v| !v.is_finite())
            {
                return Err(bad(format!(
                    "agent {name}: world {}, action value {} is {}, not a finite number",
                    k / size,
                    k % size,
                    values[k]
                )));
            }
            flat.push(values);
        }
        Ok(flat)
    }
}

/// One world's share of a step: its env, episode count and action buffers, its rows of the
/// stacked observations.
struct Slot<'a> {
    env: &'a mut RustEnv,
    episode: &'a mut u64,
    actions: &'a mut Vec<Vec<f32>>,
    rows: Vec<&'a mut [f32]>,
}

/// Empty stacked observations, one `(n × obs)` buffer per agent.
fn buffers(n: usize, obs_sizes: &[usize]) -> Vec<Vec<f32>> {
    obs_sizes.iter().map(|&k| vec![0.0; n * k]).collect()
}

/// Each world's rows of the stacked buffers.
fn rows<'a>(n: usize, buffers: &'a mut [Vec<f32>], obs_sizes: &[usize]) -> Vec<Vec<&'a mut [f32]>> {
    let mut rows: Vec<Vec<&mut [f32]>> =
        (0..n).map(|_| Vec::with_capacity(buffers.len())).collect();
    for (buffer, &k) in buffers.iter_mut().zip(obs_sizes) {
        for (w, chunk) in buffer.chunks_mut(k.max(1)).enumerate().take(n) {
            rows[w].push(chunk);
        }
    }
    rows
}

/// Copies an env's observations into its rows.
fn copy_rows(env: &RustEnv, rows: &mut [&mut [f32]]) {
    for (row, obs) in rows.iter_mut().zip(env.observations()) {
        row.copy_from_slice(obs);
    }
}

/// Steps world `i` with its rows of the agents' flat actions, resets it into its next
/// episode if this one ended, and copies its observations into its rows of the output.
fn step_world(
    slot: Slot<'_>,
    seed: u64,
    i: usize,
    flat: &[&[f32]],
    sizes: &[usize],
) -> Result<Stepped, String> {
    for ((buffer, values), &k) in slot.actions.iter_mut().zip(flat).zip(sizes) {
        buffer.copy_from_slice(&values[i * k..(i + 1) * k]);
    }
    let step = slot.env.step(slot.actions).map_err(|e| e.to_string())?;
    if step.terminated || step.truncated {
        *slot.episode += 1;
        slot.env
            .reset(episode_seed(seed, i, *slot.episode))
            .map_err(|e| e.to_string())?;
    }
    let mut rows = slot.rows;
    copy_rows(slot.env, &mut rows);
    Ok(Stepped {
        reward: step.reward,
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
        // n worlds at once: refused up front where they would not fit (one world's estimate
        // is checked by `load`).
        let world = AgentSizes::memory_estimate_bytes(&scenario.world);
        let limit = ntnsim_experiment::memory::limit_bytes();
        if world.saturating_mul(n as u128) > limit {
            return Err(PyMemoryError::new_err(format!(
                "n: {n} worlds of this scenario need about {} MiB, more than the {} MiB this \
                 machine has; fewer worlds, users, UAVs or subchannels",
                world.saturating_mul(n as u128) >> 20,
                limit >> 20
            )));
        }
        let envs = (0..n)
            .map(|_| RustEnv::new(scenario.world.clone()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(bad)?;
        let pool = match threads {
            Some(t) if !(1..=1024).contains(&t) => {
                return Err(bad(format!(
                    "threads: must be at least 1 and at most 1024, got {t}"
                )));
            }
            Some(t) if t > 1 => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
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
            action_buffers: vec![agents.iter().map(|a| vec![0.0; a.action_size]).collect(); n],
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
        let (seed, n) = (self.seed, self.envs.len());
        self.episodes.iter_mut().for_each(|k| *k = 0);
        let mut out = buffers(n, &self.obs_sizes);
        let rows = rows(n, &mut out, &self.obs_sizes);
        let envs = &mut self.envs;
        let pool = self.pool.as_ref();
        let result = py.detach(|| {
            in_pool(pool, || {
                envs.par_iter_mut()
                    .zip(rows)
                    .enumerate()
                    .try_for_each(|(i, (env, mut rows))| {
                        env.reset(episode_seed(seed, i, 0))?;
                        copy_rows(env, &mut rows);
                        Ok::<(), EnvError>(())
                    })
            })
        });
        result.map_err(failed)?;
        self.arrays(py, out)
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
        let flat = self.actions(&actions)?;
        if self.envs.iter().any(|e| e.try_world().is_none()) {
            return Err(bad("step called before reset"));
        }
        let (seed, n) = (self.seed, self.envs.len());
        let mut out = buffers(n, &self.obs_sizes);
        let rows = rows(n, &mut out, &self.obs_sizes);
        let slots: Vec<Slot> = self
            .envs
            .iter_mut()
            .zip(self.episodes.iter_mut())
            .zip(self.action_buffers.iter_mut())
            .zip(rows)
            .map(|(((env, episode), actions), rows)| Slot {
                env,
                episode,
                actions,
                rows,
            })
            .collect();
        let pool = self.pool.as_ref();
        let sequential = self.sequential;
        let sizes = &self.act_sizes;
        let result: Result<Vec<Stepped>, String> = py.detach(|| {
            let play = |(i, slot): (usize, Slot)| step_world(slot, seed, i, &flat, sizes);
            if sequential {
                return slots.into_iter().enumerate().map(play).collect();
            }
            in_pool(pool, || {
                slots.into_par_iter().enumerate().map(play).collect()
            })
        });
        let stepped = result.map_err(failed)?;
        Ok((
            self.arrays(py, out)?,
            PyArray1::from_vec(py, stepped.iter().map(|s| s.reward).collect()),
            PyArray1::from_vec(py, stepped.iter().map(|s| s.terminated).collect()),
            PyArray1::from_vec(py, stepped.iter().map(|s| s.truncated).collect()),
            PyArray1::from_vec(py, stepped.iter().map(|s| s.mean_slot_aoi).collect()),
        ))
    }
}
