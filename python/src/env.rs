//! One environment: the Rust `Env` behind the PettingZoo `ParallelEnv` of the Python package.
//! Observations leave as NumPy arrays (one copy out of the world's buffers), actions come in
//! as `float32` arrays, checked before anything changes: a wrong length or a NaN raises
//! `ValueError` naming the agent and the index, and the episode goes on as if the call had
//! not been made. An env made with a structured action interface (`actions=`,
//! [`ntnsim_agents::interface`]) takes that interface's actions and decodes them into the
//! paper's before the world steps.

use std::collections::BTreeMap;
use std::sync::Mutex;

use ntnsim_agents::Policy;
use ntnsim_agents::interface::{ActionDecoder, ActionInterface};
use ntnsim_env::{Env as RustEnv, EnvError, spaces};
use ntnsim_experiment::plot::Chart;
use ntnsim_experiment::run::trajectories_chart;
use ntnsim_experiment::scenario::{PolicySpec, Scenario};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::runs::json_to_py;
use crate::{bad, blamed, failed, load};

/// Slots of positions a render keeps (the first ones; a longer episode draws them).
const TRAIL_SLOTS: usize = 4096;

/// The multi-agent environment of one scenario. `Send`: any thread may use it, one at a time
/// (a call while another thread's is running is refused as a borrow error).
#[pyclass(module = "ntnsim._ntnsim")]
pub struct Env {
    scenario: Scenario,
    env: RustEnv,
    /// What the actions `step` takes mean, and the paper's actions they decode to.
    decoder: ActionDecoder,
    input_sizes: Vec<usize>,
    played: Vec<Vec<f32>>,
    /// The policies `policy_actions` has built, behind a mutex only so that the class is
    /// `Sync` (every use holds `&mut self`, so it is never locked).
    baselines: Mutex<Vec<(String, Box<dyn Policy>)>>,
    episode_seed: Option<u64>,
    /// Positions are kept for `render` only when asked (they cost every step).
    keep_trail: bool,
    trail: Vec<Vec<(bool, u32, f64, f64)>>,
}

pub(crate) fn arrays<'py>(py: Python<'py>, xs: &[Vec<f32>]) -> Vec<Bound<'py, PyArray1<f32>>> {
    xs.iter().map(|x| PyArray1::from_slice(py, x)).collect()
}

/// Copies `actions` into owned vectors (the env checks lengths and values).
pub(crate) fn owned(actions: &[PyReadonlyArray1<'_, f32>]) -> PyResult<Vec<Vec<f32>>> {
    actions.iter().map(|a| a.to_vec().map_err(bad)).collect()
}

/// The built baselines, through `&mut` (which needs no lock, and no lock is ever taken, so
/// none is poisoned).
fn unlocked(
    baselines: &mut Mutex<Vec<(String, Box<dyn Policy>)>>,
) -> &mut Vec<(String, Box<dyn Policy>)> {
    baselines
        .get_mut()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Env {
    /// Decodes the interface's `inputs` into `self.played` (nothing for `paper`, whose
    /// actions the world checks and plays as they are); returns how many values were clamped
    /// into `[-1, 1]`. Refuses, changing nothing, inputs of the wrong length or not finite.
    fn decoded(&mut self, inputs: &[Vec<f32>]) -> PyResult<u64> {
        if self.decoder.interface() == ActionInterface::Paper {
            return Ok(0);
        }
        if self.env.try_world().is_none() {
            return Err(bad("step called before reset"));
        }
        self.decoder
            .decode(&self.env, inputs, &mut self.played)
            .map_err(bad)
    }

    fn record_positions(&mut self) {
        if !self.keep_trail || self.trail.len() >= TRAIL_SLOTS {
            return;
        }
        let Some(world) = self.env.try_world() else {
            return;
        };
        let mut slot = Vec::new();
        for (m, u) in world.users().iter().enumerate() {
            let p = u.mobility.position;
            slot.push((false, m as u32, p.x, p.y));
        }
        for (k, uav) in world.uavs().iter().enumerate() {
            slot.push((true, k as u32, uav.position.x, uav.position.y));
        }
        self.trail.push(slot);
    }

    /// The trajectories of the last `recent` slots kept (all of them for `None`).
    fn chart(&self, recent: Option<usize>) -> Chart {
        let start = recent.map_or(0, |k| self.trail.len().saturating_sub(k));
        let mut tracks: BTreeMap<(bool, u32), Vec<(f64, f64)>> = BTreeMap::new();
        for slot in &self.trail[start..] {
            for &(is_uav, id, x, y) in slot {
                tracks.entry((is_uav, id)).or_default().push((x, y));
            }
        }
        trajectories_chart(&tracks, &self.scenario.world.area)
    }
}

#[pymethods]
impl Env {
    /// The environment of the scenario `scenario` (of `kind` `path`, `ron` or `json`: see
    /// `load`), with `sets` (`PATH=VALUE`, the command line's `--set`) and `seed` (the master
    /// seed) applied; `trail` keeps the positions `render_rgb` and `render_png` draw.
    #[new]
    #[pyo3(signature = (scenario, sets = Vec::new(), seed = None, trail = false, kind = "path", actions = "paper"))]
    fn new(
        scenario: &str,
        sets: Vec<String>,
        seed: Option<u64>,
        trail: bool,
        kind: &str,
        actions: &str,
    ) -> PyResult<Env> {
        let interface =
            ActionInterface::parse(actions).map_err(|e| bad(format!("actions: {e}")))?;
        let scenario = load(scenario, kind, &sets, seed)?;
        let env = RustEnv::new(scenario.world.clone()).map_err(blamed)?;
        Ok(Env {
            scenario,
            decoder: ActionDecoder::new(interface),
            input_sizes: interface.action_sizes(&env),
            played: ntnsim_agents::action_buffers(&env),
            env,
            baselines: Mutex::new(Vec::new()),
            episode_seed: None,
            keep_trail: trail,
            trail: Vec::new(),
        })
    }

    /// The agents' names: `uav_0`, `uav_1`, …, `hap`.
    #[getter]
    fn agents(&self) -> Vec<String> {
        self.env.agents().iter().map(|a| a.name.clone()).collect()
    }

    /// Each agent's observation length.
    #[getter]
    fn observation_sizes(&self) -> Vec<usize> {
        self.env
            .agents()
            .iter()
            .map(|a| a.observation_size)
            .collect()
    }

    /// Each agent's action length under the env's action interface.
    #[getter]
    fn action_sizes(&self) -> Vec<usize> {
        self.input_sizes.clone()
    }

    /// The action interface's name (`paper`, `ranked`, …).
    #[getter]
    fn actions(&self) -> &'static str {
        self.decoder.interface().name()
    }

    /// The scenario's master seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.scenario.seed
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// The scenario, every default filled in (RON).
    fn scenario_ron(&self) -> String {
        self.scenario.to_ron()
    }

    /// Starts an episode on `seed`; returns one observation per agent.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<Vec<Bound<'py, PyArray1<f32>>>> {
        self.env.reset(seed).map_err(failed)?;
        self.decoder.reset(seed);
        for (_, p) in unlocked(&mut self.baselines) {
            p.reset(seed);
        }
        self.episode_seed = Some(seed);
        self.trail.clear();
        self.record_positions();
        Ok(arrays(py, self.env.observations()))
    }

    /// Plays one slot: `(observations, rewards, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<PyReadonlyArray1<'py, f32>>,
    ) -> PyResult<(
        Vec<Bound<'py, PyArray1<f32>>>,
        Vec<f32>,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let actions = owned(&actions)?;
        let clamped = self.decoded(&actions)?;
        let played = if self.decoder.interface() == ActionInterface::Paper {
            &actions
        } else {
            &self.played
        };
        let step = self.env.step(played).map_err(|e| match e {
            EnvError::Action(a) => bad(a),
            EnvError::State(s) => bad(s),
            other => failed(other),
        })?;
        self.record_positions();
        let info = PyDict::new(py);
        info.set_item("clamped", clamped)?;
        info.set_item("slot", step.info.slot)?;
        info.set_item("mean_slot_aoi", step.info.mean_slot_aoi)?;
        info.set_item("completions", step.info.completions)?;
        info.set_item("outages", step.info.outages)?;
        let clips = serde_json::to_value(step.info.clips).map_err(failed)?;
        info.set_item("clips", json_to_py(py, &clips)?)?;
        Ok((
            arrays(py, self.env.observations()),
            vec![step.reward; self.env.agents().len()],
            step.terminated,
            step.truncated,
            info,
        ))
    }

    /// Every agent's layout (`ntnsim_env::spaces`): per agent, the named segments of
    /// its observation and action with their bounds, as plain Python lists of dicts.
    fn layouts<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let cfg = &self.scenario.world;
        let (mut uav, mut hap) = (spaces::uav_layout(cfg), spaces::hap_layout(cfg));
        let interface = self.decoder.interface();
        for (layout, is_hap) in [(&mut uav, false), (&mut hap, true)] {
            if let Some(segments) = interface.action_segments(cfg, is_hap) {
                layout.action = segments;
            }
        }
        let mut out = Vec::new();
        for _ in 0..cfg.uavs.count {
            out.push(json_to_py(
                py,
                &serde_json::to_value(&uav).map_err(failed)?,
            )?);
        }
        out.push(json_to_py(
            py,
            &serde_json::to_value(&hap).map_err(failed)?,
        )?);
        Ok(out)
    }

    /// The global state for centralised critics: every agent's observation, concatenated.
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let all: Vec<f32> = self.env.observations().concat();
        PyArray1::from_vec(py, all)
    }

    /// Builds the policy `name` (a built-in or a checkpoint folder) for this environment, or
    /// says why it cannot be (`ValueError`).
    fn check_policy(&mut self, name: &str) -> PyResult<()> {
        if !unlocked(&mut self.baselines).iter().any(|(n, _)| n == name) {
            let spec = PolicySpec::parse(name).map_err(blamed)?;
            let mut policy = spec.build(&self.env).map_err(blamed)?;
            if let Some(seed) = self.episode_seed {
                policy.reset(seed);
            }
            unlocked(&mut self.baselines).push((name.to_owned(), policy));
        }
        Ok(())
    }

    /// What the built-in policy `name` (`greedy`, `max_age`, `random`, `full_power+NAME`, …, or
    /// a checkpoint folder) would do now: one action per agent. It reads the world, as the
    /// built-in policies do, not only the observations.
    fn policy_actions<'py>(
        &mut self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<Vec<Bound<'py, PyArray1<f32>>>> {
        if self.decoder.interface() != ActionInterface::Paper {
            return Err(bad(format!(
                "policy {name:?}: a built-in policy gives the paper's actions, and this env takes \
                 {:?} actions; play it in an env with actions=\"paper\"",
                self.actions()
            )));
        }
        self.check_policy(name)?;
        if self.env.try_world().is_none() {
            return Err(bad("policy_actions called before reset"));
        }
        let mut actions = ntnsim_agents::action_buffers(&self.env);
        let baselines = unlocked(&mut self.baselines);
        if let Some((_, policy)) = baselines.iter_mut().find(|(n, _)| n == name) {
            policy.act(&self.env, &mut actions);
        }
        Ok(arrays(py, &actions))
    }

    /// The fingerprint of the events so far (the summary's `fingerprint` at the episode's end).
    fn fingerprint(&self) -> Option<String> {
        self.env.fingerprint().map(|f| f.hex())
    }

    /// Whether the episode has ended.
    fn is_done(&self) -> bool {
        self.env.is_done()
    }

    /// The trajectories of the last `recent` slots (every slot so far for `None`) as an RGB
    /// image, `(height, width, 3)` `uint8`.
    #[pyo3(signature = (recent=None))]
    fn render_rgb<'py>(
        &self,
        py: Python<'py>,
        recent: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let chart = self.chart(recent);
        let (pixels, (w, h)) = ntnsim_experiment::plot::rgb(&chart).map_err(failed)?;
        PyArray1::from_vec(py, pixels).reshape([h as usize, w as usize, 3])
    }

    /// Draws the trajectories so far to `stem.png` and `stem.svg`.
    fn render_png(&self, stem: &str) -> PyResult<()> {
        ntnsim_experiment::plot::save(&self.chart(None), std::path::Path::new(stem)).map_err(failed)
    }
}
