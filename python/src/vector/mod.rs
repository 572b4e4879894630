//! Many worlds of one scenario stepped in one call, in Rust, on all cores with the GIL released:
//! what a reinforcement-learning loop spends its time in. World `i` plays the episodes of its
//! own seed plan ([`ntnsim_engine::SeedPlan::vector_world`]): its first on `derive_seed(seed, i)`,
//! its `k`-th later one on `derive_seed(derive_seed(seed, i), k)`. A world that ends starts its
//! next episode as Gymnasium's autoreset mode says (same step or next step, see
//! [`world_step`]). A world's trajectory therefore depends neither on how many run beside it nor
//! on the thread count.

mod world_step;

use ntnsim_agents::interface::{ActionDecoder, ActionInterface};
use ntnsim_env::{AgentSizes, Env as RustEnv, EnvError};
use ntnsim_models::counters::Constraint;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::{bad, failed, load};
use world_step::{
    Autoreset, Slot, Stepped, buffers, copy_rows, decode_into, episode_seed, forget, in_pool,
    on_all_threads, pool_for, rows, start, step_world,
};

/// Worlds of one scenario, stepped together.
#[pyclass(module = "ntnsim._ntnsim")]
pub struct VectorEnv {
    envs: Vec<RustEnv>,
    seed: u64,
    episodes: Vec<u64>,
    /// Each world's action vectors, reused from step to step.
    action_buffers: Vec<Vec<Vec<f32>>>,
    /// Each world's decoder of the action interface, and its input buffers.
    decoders: Vec<ActionDecoder>,
    inputs: Vec<Vec<Vec<f32>>>,
    /// Each world's actions since its episode began, per agent (what a pickle replays).
    histories: Vec<Vec<Vec<f32>>>,
    names: Vec<String>,
    obs_sizes: Vec<usize>,
    act_sizes: Vec<usize>,
    pool: Option<rayon::ThreadPool>,
    /// `threads=1`, or a single world: step in the calling thread (handing one world's step
    /// to a pool and waiting for it costs more than the step: `CHANGELOG.md`).
    sequential: bool,
    /// How a world that ends starts its next episode.
    autoreset: Autoreset,
    /// Under [`Autoreset::NextStep`], the worlds whose episode ended last step.
    pending: Vec<bool>,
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
    fn checked_actions<'a>(
        &self,
        actions: &'a [PyReadonlyArray2<'_, f32>],
    ) -> PyResult<Vec<&'a [f32]>> {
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

/// A step's per-world results, as NumPy arrays.
type StepArrays<'py> = (
    Vec<Bound<'py, PyArray2<f32>>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
    Option<Vec<Bound<'py, PyArray2<f32>>>>,
);

/// The step's infos, one `(n,)` array per key of a single env's info (`mean_slot_aoi`,
/// `slot`, `completions`, `outages`) and `clips` as one array per constraint.
fn info_arrays<'py>(py: Python<'py>, stepped: &[Stepped]) -> PyResult<Bound<'py, PyDict>> {
    let info = PyDict::new(py);
    let counts = |f: fn(&Stepped) -> u64| PyArray1::from_vec(py, stepped.iter().map(f).collect());
    info.set_item(
        "mean_slot_aoi",
        PyArray1::from_vec(py, stepped.iter().map(|s| s.mean_slot_aoi).collect()),
    )?;
    info.set_item("slot", counts(|s| s.slot))?;
    info.set_item("completions", counts(|s| s.completions))?;
    info.set_item("outages", counts(|s| s.outages))?;
    info.set_item("clamped", counts(|s| s.clamped))?;
    let clips = PyDict::new(py);
    for c in Constraint::ALL {
        let column: Vec<u64> = stepped.iter().map(|s| s.clips.get(c)).collect();
        clips.set_item(c.name(), PyArray1::from_vec(py, column))?;
    }
    info.set_item("clips", clips)?;
    Ok(info)
}

impl VectorEnv {
    /// The number of steps in `actions` (one `(steps, act)` array per agent), checked.
    fn replayed_steps(&self, actions: &[PyReadonlyArray2<'_, f32>]) -> PyResult<usize> {
        if actions.len() != self.act_sizes.len() {
            return Err(bad(format!(
                "expected one action array per agent ({}), got {}",
                self.act_sizes.len(),
                actions.len()
            )));
        }
        let steps = actions.first().map_or(0, |a| a.shape()[0]);
        for (a, (array, &k)) in actions.iter().zip(&self.act_sizes).enumerate() {
            if array.shape() != [steps, k] {
                return Err(bad(format!(
                    "agent {}: expected replayed actions of shape ({steps}, {k}), got {:?}",
                    self.names[a],
                    array.shape()
                )));
            }
        }
        Ok(steps)
    }

    /// The ended episodes' last observations, stacked like the observations (rows of the
    /// worlds that did not end are zero); `None` if no world ended with one.
    fn final_observations(&self, stepped: &[Stepped]) -> Option<Vec<Vec<f32>>> {
        if stepped.iter().all(|s| s.final_observation.is_none()) {
            return None;
        }
        let n = self.envs.len();
        let mut out = buffers(n, &self.obs_sizes);
        for (i, s) in stepped.iter().enumerate() {
            if let Some(last) = &s.final_observation {
                for ((buffer, obs), &k) in out.iter_mut().zip(last).zip(&self.obs_sizes) {
                    buffer[i * k..(i + 1) * k].copy_from_slice(obs);
                }
            }
        }
        Some(out)
    }

    /// Plays one slot in every world (the GIL released).
    fn play(
        &mut self,
        py: Python<'_>,
        flat: &[&[f32]],
        out: &mut [Vec<f32>],
    ) -> Result<Vec<Stepped>, String> {
        let (seed, n) = (self.seed, self.envs.len());
        let rows = rows(n, out, &self.obs_sizes);
        let slots: Vec<Slot> = self
            .envs
            .iter_mut()
            .zip(self.episodes.iter_mut())
            .zip(self.pending.iter_mut())
            .zip(self.action_buffers.iter_mut())
            .zip(self.decoders.iter_mut().zip(self.inputs.iter_mut()))
            .zip(self.histories.iter_mut())
            .zip(rows)
            .map(
                |((((((env, episode), pending), actions), (decoder, inputs)), history), rows)| {
                    Slot {
                        env,
                        episode,
                        pending,
                        actions,
                        decoder,
                        inputs,
                        history,
                        rows,
                    }
                },
            )
            .collect();
        let (pool, sequential) = (self.pool.as_ref(), self.sequential);
        let (sizes, autoreset) = (&self.act_sizes, self.autoreset);
        py.detach(|| {
            let play = |(i, slot): (usize, Slot)| step_world(slot, seed, i, flat, sizes, autoreset);
            if sequential {
                return slots.into_iter().enumerate().map(play).collect();
            }
            on_all_threads(pool, slots, |i, slot| play((i, slot)))
        })
    }
}

/// `n` worlds of `scenario` fit this machine's memory, or a `MemoryError` says how much
/// they would need.
fn check_memory(n: usize, world: &ntnsim_models::world::WorldConfig) -> PyResult<()> {
    let one = AgentSizes::memory_estimate_bytes(world);
    let limit = ntnsim_experiment::memory::limit_bytes();
    if one.saturating_mul(n as u128) > limit {
        return Err(PyMemoryError::new_err(format!(
            "n: {n} worlds of this scenario need about {} MiB, more than the {} MiB this \
             machine has; fewer worlds, users, UAVs or subchannels",
            one.saturating_mul(n as u128) >> 20,
            limit >> 20
        )));
    }
    Ok(())
}

#[pymethods]
impl VectorEnv {
    /// `n` worlds of the scenario `scenario` (of `kind` `path`, `ron` or `json`), with `sets`
    /// and `seed` applied, stepped on `threads` threads (all cores if none), reset in the same
    /// call when they end (`autoreset="same_step"`) or in the next one (`"next_step"`), taking
    /// the actions of the interface `actions` (`ntnsim_agents::interface`).
    #[new]
    #[pyo3(signature = (n, scenario, sets = Vec::new(), seed = None, threads = None, kind = "path", autoreset = "same_step", actions = "paper"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n: usize,
        scenario: &str,
        sets: Vec<String>,
        seed: Option<u64>,
        threads: Option<usize>,
        kind: &str,
        autoreset: &str,
        actions: &str,
    ) -> PyResult<VectorEnv> {
        let interface =
            ActionInterface::parse(actions).map_err(|e| bad(format!("actions: {e}")))?;
        if !(1..=4096).contains(&n) {
            return Err(bad(format!(
                "n: must be at least 1 and at most 4096, got {n}"
            )));
        }
        let autoreset = match autoreset {
            "same_step" => Autoreset::SameStep,
            "next_step" => Autoreset::NextStep,
            other => {
                return Err(bad(format!(
                    "autoreset: expected same_step or next_step, got {other:?}"
                )));
            }
        };
        let scenario = load(scenario, kind, &sets, seed)?;
        // n worlds at once: refused up front where they would not fit (one world's estimate
        // is checked by `load`).
        check_memory(n, &scenario.world)?;
        let envs = (0..n)
            .map(|_| RustEnv::new(scenario.world.clone()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(bad)?;
        let pool = pool_for(threads)?;
        let agents = envs[0].agents().to_vec();
        let input_sizes = interface.action_sizes(&envs[0]);
        Ok(VectorEnv {
            decoders: vec![ActionDecoder::new(interface); n],
            inputs: vec![input_sizes.iter().map(|&k| vec![0.0; k]).collect(); n],
            envs,
            seed: scenario.seed,
            episodes: vec![0; n],
            action_buffers: vec![agents.iter().map(|a| vec![0.0; a.action_size]).collect(); n],
            histories: vec![vec![Vec::new(); agents.len()]; n],
            names: agents.iter().map(|a| a.name.clone()).collect(),
            obs_sizes: agents.iter().map(|a| a.observation_size).collect(),
            act_sizes: input_sizes,
            pool,
            sequential: threads == Some(1) || n == 1,
            autoreset,
            pending: vec![false; n],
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

    /// Each agent's action length under the action interface.
    #[getter]
    fn action_sizes(&self) -> Vec<usize> {
        self.act_sizes.clone()
    }

    /// The action interface's name.
    #[getter]
    fn actions(&self) -> &'static str {
        self.decoders[0].interface().name()
    }

    /// The master seed the worlds' seeds derive from.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// Each world's episode count since the last `reset` (its episode `k` plays
    /// `world_seed(world_seed(seed, i), k)`).
    #[getter]
    fn episodes(&self) -> Vec<u64> {
        self.episodes.clone()
    }

    /// The worlds whose episode ended and that the next step resets (next-step autoreset).
    #[getter]
    fn pending(&self) -> Vec<bool> {
        self.pending.clone()
    }

    /// The seed each world's current episode plays, as a `(n,)` `uint64` array.
    fn episode_seeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        let seeds = (0..self.envs.len()).map(|i| episode_seed(self.seed, i, self.episodes[i]));
        PyArray1::from_iter(py, seeds)
    }

    /// Starts every world's first episode (from master seed `seed` if given, the last one
    /// otherwise); returns one `(n, observation)` array per agent.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        if let Some(seed) = seed {
            self.seed = seed;
        }
        let (seed, n) = (self.seed, self.envs.len());
        self.episodes.iter_mut().for_each(|k| *k = 0);
        self.pending.iter_mut().for_each(|p| *p = false);
        self.histories.iter_mut().for_each(|h| forget(h));
        let mut out = buffers(n, &self.obs_sizes);
        let rows = rows(n, &mut out, &self.obs_sizes);
        let (envs, decoders) = (&mut self.envs, &mut self.decoders);
        let pool = self.pool.as_ref();
        let result = py.detach(|| {
            in_pool(pool, || {
                envs.par_iter_mut()
                    .zip(decoders.par_iter_mut())
                    .zip(rows)
                    .enumerate()
                    .try_for_each(|(i, ((env, decoder), mut rows))| {
                        start(env, decoder, episode_seed(seed, i, 0))?;
                        copy_rows(env, &mut rows);
                        Ok::<(), EnvError>(())
                    })
            })
        });
        result.map_err(failed)?;
        self.arrays(py, out)
    }

    /// Puts world `world` back where a pickled vector left it: episode `episode` of its seed
    /// plan, replayed through `actions` (one `(steps, act)` array per agent, as
    /// [`VectorEnv::history`] gives them), and `pending` its next-step reset.
    fn restore(
        &mut self,
        world: usize,
        episode: u64,
        actions: Vec<PyReadonlyArray2<'_, f32>>,
        pending: bool,
    ) -> PyResult<()> {
        let n = self.envs.len();
        if world >= n {
            return Err(bad(format!("world: must be below {n}, got {world}")));
        }
        let steps = self.replayed_steps(&actions)?;
        let slices = actions
            .iter()
            .map(|a| a.as_slice().map_err(bad))
            .collect::<PyResult<Vec<&[f32]>>>()?;
        let (env, decoder) = (&mut self.envs[world], &mut self.decoders[world]);
        start(env, decoder, episode_seed(self.seed, world, episode)).map_err(failed)?;
        let history = &mut self.histories[world];
        forget(history);
        let (inputs, step) = (&mut self.inputs[world], &mut self.action_buffers[world]);
        for t in 0..steps {
            let rows_of_step = slices
                .iter()
                .zip(&self.act_sizes)
                .map(|(array, &k)| &array[t * k..(t + 1) * k]);
            decode_into(env, decoder, (inputs, step), history, rows_of_step).map_err(bad)?;
            env.step(step).map_err(bad)?;
        }
        self.episodes[world] = episode;
        self.pending[world] = pending;
        Ok(())
    }

    /// World `world`'s actions since its episode began: one `(steps, act)` array per agent.
    fn history<'py>(
        &self,
        py: Python<'py>,
        world: usize,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        let Some(history) = self.histories.get(world) else {
            let n = self.envs.len();
            return Err(bad(format!("world: must be below {n}, got {world}")));
        };
        history
            .iter()
            .zip(&self.act_sizes)
            .map(|(past, &k)| PyArray1::from_slice(py, past).reshape([past.len() / k.max(1), k]))
            .collect()
    }

    /// Every world's current observations, one `(n, observation)` array per agent.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        let n = self.envs.len();
        let mut out = buffers(n, &self.obs_sizes);
        for (env, mut rows) in self.envs.iter().zip(rows(n, &mut out, &self.obs_sizes)) {
            copy_rows(env, &mut rows);
        }
        self.arrays(py, out)
    }

    /// Plays one slot in every world: `(observations, rewards, terminated, truncated, infos,
    /// final_observations)` — one `(n, observation)` array per agent, then `(n,)` arrays,
    /// then the infos ([`info_arrays`]), then the ended episodes' last observations
    /// (same-step autoreset; `None` if none ended).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<PyReadonlyArray2<'py, f32>>,
    ) -> PyResult<StepArrays<'py>> {
        let flat = self.checked_actions(&actions)?;
        if self.envs.iter().any(|e| e.try_world().is_none()) {
            return Err(bad("step called before reset"));
        }
        let mut out = buffers(self.envs.len(), &self.obs_sizes);
        let stepped = self.play(py, &flat, &mut out).map_err(failed)?;
        let finals = self
            .final_observations(&stepped)
            .map(|f| self.arrays(py, f))
            .transpose()?;
        let column =
            |f: fn(&Stepped) -> bool| PyArray1::from_vec(py, stepped.iter().map(f).collect());
        Ok((
            self.arrays(py, out)?,
            PyArray1::from_vec(py, stepped.iter().map(|s| s.reward).collect()),
            column(|s| s.terminated),
            column(|s| s.truncated),
            info_arrays(py, &stepped)?,
            finals,
        ))
    }
}
