//! One world's share of a vector step: its autoreset, its episodes' seeds, its rows of the
//! stacked observations, and the worker pool the worlds are stepped on.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use ntnsim_agents::interface::{ActionDecoder, ActionInterface};
use ntnsim_engine::SeedPlan;
use ntnsim_env::{ActionError, Env as RustEnv, EnvError};
use ntnsim_models::counters::ConstraintCounters;
use pyo3::prelude::*;

use crate::{bad, failed};

/// Gymnasium 1.x's autoreset modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Autoreset {
    /// A world that ends is reset in the same call: its row holds its next episode's first
    /// observation, and the last one of the ended episode is returned beside it.
    SameStep,
    /// A world that ends returns its last observation; the next call resets it (its actions
    /// ignored, reward 0, not done) and returns the new episode's first.
    NextStep,
}

/// The seed of world `i`'s episode `k`.
pub(super) fn episode_seed(seed: u64, i: usize, k: u64) -> u64 {
    SeedPlan::new(seed).vector_world(i as u64).episode(k)
}

/// What one world's step returns.
pub(super) struct Stepped {
    pub(super) reward: f32,
    pub(super) terminated: bool,
    pub(super) truncated: bool,
    pub(super) mean_slot_aoi: f64,
    /// The slot played, the tasks completed and the link outages in it, and the constraint
    /// projections per constraint: a single env's info (all zero for a world reset this step).
    pub(super) slot: u64,
    pub(super) completions: u64,
    pub(super) outages: u64,
    pub(super) clips: ConstraintCounters,
    /// The action interface's values clamped into `[-1, 1]`.
    pub(super) clamped: u64,
    /// The ended episode's last observation (same-step autoreset), one per agent.
    pub(super) final_observation: Option<Vec<Vec<f32>>>,
}

/// One world's share of a step: its env, episode count and action buffers, its rows of the
/// stacked observations.
pub(super) struct Slot<'a> {
    pub(super) env: &'a mut RustEnv,
    pub(super) episode: &'a mut u64,
    pub(super) pending: &'a mut bool,
    pub(super) actions: &'a mut Vec<Vec<f32>>,
    /// The action interface's decoder, and its inputs (unused for `paper`, whose actions are
    /// copied into `actions` as they come).
    pub(super) decoder: &'a mut ActionDecoder,
    pub(super) inputs: &'a mut Vec<Vec<f32>>,
    /// The actions of the world's episode so far, per agent, step after step (what a pickled
    /// copy replays: the interface's, not the decoded ones); appended here, in the worker,
    /// with the capacity kept across episodes.
    pub(super) history: &'a mut Vec<Vec<f32>>,
    pub(super) rows: Vec<&'a mut [f32]>,
}

/// Forgets an episode's actions (a new one begins), keeping the buffers.
pub(super) fn forget(history: &mut [Vec<f32>]) {
    history.iter_mut().for_each(Vec::clear);
}

/// Copies one step's actions, a row per agent, into the world's action buffers and appends
/// them to its episode's history.
pub(super) fn play_into<'r>(
    actions: &mut [Vec<f32>],
    history: &mut [Vec<f32>],
    rows: impl Iterator<Item = &'r [f32]>,
) {
    for ((buffer, past), row) in actions.iter_mut().zip(history.iter_mut()).zip(rows) {
        buffer.copy_from_slice(row);
        past.extend_from_slice(row);
    }
}

/// Starts an episode of `env` on `seed`, and its decoder's.
pub(super) fn start(
    env: &mut RustEnv,
    decoder: &mut ActionDecoder,
    seed: u64,
) -> Result<(), EnvError> {
    env.reset(seed)?;
    decoder.reset(seed);
    Ok(())
}

/// Copies one step's actions (a row per agent, of the decoder's interface) into the history
/// and the world's action buffers, decoded where the interface is not the paper's; returns
/// how many values the decoding clamped.
pub(super) fn decode_into<'r>(
    env: &RustEnv,
    decoder: &mut ActionDecoder,
    (inputs, actions): (&mut [Vec<f32>], &mut [Vec<f32>]),
    history: &mut [Vec<f32>],
    rows: impl Iterator<Item = &'r [f32]>,
) -> Result<u64, ActionError> {
    if decoder.interface() == ActionInterface::Paper {
        play_into(actions, history, rows);
        return Ok(0);
    }
    play_into(inputs, history, rows);
    decoder.decode(env, inputs, actions)
}

/// Empty stacked observations, one `(n × obs)` buffer per agent.
pub(super) fn buffers(n: usize, obs_sizes: &[usize]) -> Vec<Vec<f32>> {
    obs_sizes.iter().map(|&k| vec![0.0; n * k]).collect()
}

/// Each world's rows of the stacked buffers.
pub(super) fn rows<'a>(
    n: usize,
    buffers: &'a mut [Vec<f32>],
    obs_sizes: &[usize],
) -> Vec<Vec<&'a mut [f32]>> {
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
pub(super) fn copy_rows(env: &RustEnv, rows: &mut [&mut [f32]]) {
    for (row, obs) in rows.iter_mut().zip(env.observations()) {
        row.copy_from_slice(obs);
    }
}

/// Steps world `i` with its rows of the agents' flat actions (or, under next-step autoreset
/// with its episode ended, resets it and ignores them), resets it into its next episode if
/// this one ended and the mode says so, and copies its observations into its rows.
pub(super) fn step_world(
    slot: Slot<'_>,
    seed: u64,
    i: usize,
    flat: &[&[f32]],
    sizes: &[usize],
    autoreset: Autoreset,
) -> Result<Stepped, String> {
    let mut rows = slot.rows;
    if *slot.pending {
        *slot.pending = false;
        *slot.episode += 1;
        let seed = episode_seed(seed, i, *slot.episode);
        start(slot.env, slot.decoder, seed).map_err(|e| e.to_string())?;
        forget(slot.history);
        copy_rows(slot.env, &mut rows);
        return Ok(Stepped {
            reward: 0.0,
            terminated: false,
            truncated: false,
            mean_slot_aoi: 0.0,
            slot: 0,
            completions: 0,
            outages: 0,
            clips: ConstraintCounters::default(),
            clamped: 0,
            final_observation: None,
        });
    }
    let rows_of_world = flat
        .iter()
        .zip(sizes)
        .map(|(values, &k)| &values[i * k..(i + 1) * k]);
    let clamped = decode_into(
        slot.env,
        slot.decoder,
        (slot.inputs, slot.actions),
        slot.history,
        rows_of_world,
    )
    .map_err(|e| e.to_string())?;
    let step = slot.env.step(slot.actions).map_err(|e| e.to_string())?;
    let ended = step.terminated || step.truncated;
    let mut final_observation = None;
    if ended && autoreset == Autoreset::SameStep {
        final_observation = Some(slot.env.observations().to_vec());
        *slot.episode += 1;
        start(slot.env, slot.decoder, episode_seed(seed, i, *slot.episode))
            .map_err(|e| e.to_string())?;
        forget(slot.history);
    } else if ended {
        *slot.pending = true;
    }
    copy_rows(slot.env, &mut rows);
    Ok(Stepped {
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        mean_slot_aoi: step.info.mean_slot_aoi,
        slot: step.info.slot,
        completions: step.info.completions,
        outages: step.info.outages,
        clips: step.info.clips,
        clamped,
        final_observation,
    })
}

/// Runs `work(i, slot)` for every slot, on the calling thread and the pool's other threads
/// (rayon's global pool if none), each taking the next world not yet taken until none is
/// left; the results in world order, the first error by world if any. The calling thread
/// works instead of waiting: one worker is woken a call, not the whole pool and then the caller
/// (handing everything to the pool and waiting cost more than the second core gave at one
/// to four worlds, and a tenth of a step at sixteen).
pub(super) fn on_all_threads<T: Send>(
    pool: Option<&rayon::ThreadPool>,
    slots: Vec<T>,
    work: impl Fn(usize, T) -> Result<Stepped, String> + Sync,
) -> Result<Vec<Stepped>, String> {
    let n = slots.len();
    let cells: Vec<Mutex<Option<T>>> = slots.into_iter().map(|s| Mutex::new(Some(s))).collect();
    let results: Vec<Mutex<Option<Result<Stepped, String>>>> =
        (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let take_worlds = || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(cell) = cells.get(i) else { break };
            let slot = cell.lock().ok().and_then(|mut c| c.take());
            let result = slot.map_or_else(|| Err(format!("world {i} taken twice")), |s| work(i, s));
            if let Ok(mut r) = results[i].lock() {
                *r = Some(result);
            }
        }
    };
    let threads = pool.map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
    let helpers = threads.min(n).saturating_sub(1);
    match pool {
        Some(pool) => pool.in_place_scope(|s| beside_helpers(s, helpers, &take_worlds)),
        None => rayon::in_place_scope(|s| beside_helpers(s, helpers, &take_worlds)),
    }
    results
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            r.into_inner()
                .ok()
                .flatten()
                .unwrap_or_else(|| Err(format!("world {i} was not stepped")))
        })
        .collect()
}

/// Runs `f` on `helpers` of the scope's pool threads and on the calling thread.
fn beside_helpers<'s, F: Fn() + Sync>(s: &rayon::Scope<'s>, helpers: usize, f: &'s F) {
    for _ in 0..helpers {
        s.spawn(move |_| f());
    }
    f();
}

/// Runs `work` on `pool`, or on rayon's global pool.
pub(super) fn in_pool<R: Send>(
    pool: Option<&rayon::ThreadPool>,
    work: impl FnOnce() -> R + Send,
) -> R {
    match pool {
        Some(pool) => pool.install(work),
        None => work(),
    }
}

/// The worker pool for `threads` (none: rayon's global pool; one: the calling thread).
pub(super) fn pool_for(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    if let Some(why) = threads.and_then(ntnsim_experiment::threads::thread_count_issue) {
        return Err(bad(format!("threads: {why}")));
    }
    match threads {
        Some(t) if t > 1 => Ok(Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(failed)?,
        )),
        _ => Ok(None),
    }
}
