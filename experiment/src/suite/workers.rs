//! The generalist's search across machines: a coordinator (`train-generalist --workers DIR`)
//! and any number of workers (`train-generalist --worker DIR --index i --of n`, e.g. the tasks
//! of a Slurm array) that share a folder.
//!
//! For generation `g` the coordinator writes `generation-<g>.json` (the suite's digest and the
//! weights `θ`); worker `i` of `n` plays candidates `k ≡ i (mod n)` — it draws generation `g`'s
//! perturbations from the master seed itself ([`es::perturbations`]) — and writes each
//! fitness to `generation-<g>/candidate-<k>.json`, whole (a temporary file renamed). The
//! coordinator waits for every candidate, then steps exactly as a one-machine search would:
//! the fitness values are the same bits wherever they are computed, so the training is
//! byte-identical to one run on one machine. A worker that dies leaves its candidates missing;
//! another started with the same index (a resubmitted array task) plays only what is missing.
//! Nothing is deleted; `finished` tells the workers to stop.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use ntnsim_agents::generalist::es;
use ntnsim_agents::generalist::net::IndexNet;
use serde::{Deserialize, Serialize};

use super::{GeneralistError, Suite};
use crate::output::{OutputError, io_at, write_atomic};
use crate::run::RunError;

/// How often a waiting side looks at the folder.
const POLL: Duration = Duration::from_millis(50);

/// A generation's weights, as the coordinator publishes them.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Published {
    suite_digest: String,
    generation: u64,
    theta: IndexNet,
}

/// One candidate's result, as a worker writes it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Fitness {
    suite_digest: String,
    generation: u64,
    candidate: usize,
    log_aoi: f64,
    slots: u64,
}

/// What a candidate's result can be, for the generation's episodes: a result outside it is
/// no result of this training's, and is refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResultRange {
    /// The fewest and most `ln(mean slot AoI)` an episode can average.
    pub log_aoi: (f64, f64),
    /// The fewest and most slots the episodes can play in all.
    pub slots: (u64, u64),
}

impl ResultRange {
    /// The range of a candidate's result over `episodes` of `worlds`: at least one slot an
    /// episode and at most its horizon; a mean slot AoI between the smallest positive number
    /// (what `ln` is taken of) and one more than the longest horizon.
    pub fn of(worlds: &[es::TrainingWorld], episodes: &[(usize, u64)]) -> ResultRange {
        let horizons = episodes.iter().map(|&(w, _)| worlds[w].world.horizon_slots);
        let longest = horizons.clone().max().unwrap_or(1);
        ResultRange {
            log_aoi: (f64::MIN_POSITIVE.ln(), (longest as f64 + 1.0).ln()),
            slots: (episodes.len() as u64, horizons.sum()),
        }
    }

    /// Why `(log_aoi, slots)` is no possible result, if it is not.
    fn refuses(&self, log_aoi: f64, slots: u64) -> Option<String> {
        let (lo, hi) = self.log_aoi;
        let (fewest, most) = self.slots;
        if !(log_aoi.is_finite() && (lo..=hi).contains(&log_aoi)) {
            return Some(format!(
                "log_aoi {} is outside what its episodes can give ({lo:.3} to {hi:.3})",
                ntnsim_models::validate::readable(log_aoi)
            ));
        }
        if !(fewest..=most).contains(&slots) {
            return Some(format!(
                "slots {slots} is outside what its episodes can play ({fewest} to {most})"
            ));
        }
        None
    }
}

/// The shared folder, from either side.
#[derive(Debug, Clone)]
pub struct Exchange {
    dir: PathBuf,
    /// How long a side waits for the other before it gives up with an error.
    pub timeout: Duration,
}

fn generation_file(dir: &Path, g: u64) -> PathBuf {
    dir.join(format!("generation-{g:06}.json"))
}

fn candidate_file(dir: &Path, g: u64, k: usize) -> PathBuf {
    dir.join(format!("generation-{g:06}"))
        .join(format!("candidate-{k:04}.json"))
}

fn read_json<T: for<'a> Deserialize<'a>>(path: &Path) -> Result<T, GeneralistError> {
    let text = std::fs::read_to_string(path).map_err(io_at(path))?;
    serde_json::from_str(&text).map_err(|e| GeneralistError::Exchange {
        path: path.display().to_string(),
        reason: format!("not a file of the generalist's exchange: {e}"),
    })
}

fn to_json(value: &impl Serialize, path: &Path) -> Result<Vec<u8>, GeneralistError> {
    serde_json::to_vec(value).map_err(|e| {
        GeneralistError::Output(OutputError::Io {
            path: path.to_owned(),
            source: std::io::Error::other(e),
        })
    })
}

impl Exchange {
    /// The exchange in `dir` (made if missing), each side waiting at most `timeout`.
    pub fn new(dir: &Path, timeout: Duration) -> Result<Exchange, GeneralistError> {
        std::fs::create_dir_all(dir).map_err(io_at(dir))?;
        Ok(Exchange {
            dir: dir.to_owned(),
            timeout,
        })
    }

    /// Coordinator: the exchange's lock, held while this coordinator lives; a second
    /// coordinator on the folder is refused by name (workers take none).
    pub fn coordinate(&self) -> Result<std::fs::File, GeneralistError> {
        crate::output::lock(&self.dir).map_err(|e| match e {
            OutputError::Busy { path } => GeneralistError::Exchange {
                path: path.display().to_string(),
                reason: "another coordinator is using this exchange folder; give this training its own --workers folder".into(),
            },
            other => other.into(),
        })
    }

    /// Coordinator: publishes generation `g`'s weights and waits for all `candidates`'
    /// fitness, returned in candidate order; a result outside `range` is refused.
    pub fn evaluate(
        &self,
        digest: &str,
        g: u64,
        range: ResultRange,
        theta: &IndexNet,
        candidates: usize,
    ) -> Result<Vec<(f64, u64)>, GeneralistError> {
        let path = generation_file(&self.dir, g);
        if path.is_file() {
            let earlier: Published = read_json(&path)?;
            if earlier.suite_digest != digest {
                return Err(GeneralistError::Exchange {
                    path: path.display().to_string(),
                    reason: format!(
                        "another training's generation (suite {}); give this training an empty exchange folder",
                        earlier.suite_digest
                    ),
                });
            }
        }
        let published = Published {
            suite_digest: digest.to_owned(),
            generation: g,
            theta: theta.clone(),
        };
        write_atomic(&path, &to_json(&published, &path)?)?;
        let started = Instant::now();
        let mut scores = vec![None; candidates];
        loop {
            for (k, score) in scores.iter_mut().enumerate() {
                let file = candidate_file(&self.dir, g, k);
                if score.is_none() && file.is_file() {
                    let f: Fitness = read_json(&file)?;
                    let refused = |reason: String| GeneralistError::Exchange {
                        path: file.display().to_string(),
                        reason,
                    };
                    if f.suite_digest != digest {
                        return Err(refused(format!(
                            "another training's result (suite {}, this one's is {digest}); give this training an empty exchange folder",
                            f.suite_digest
                        )));
                    }
                    if f.generation != g || f.candidate != k {
                        return Err(refused(format!(
                            "it holds candidate {} of generation {}, not candidate {k} of generation {g}: a file moved or renamed; remove it and its worker writes it again",
                            f.candidate, f.generation
                        )));
                    }
                    if let Some(why) = range.refuses(f.log_aoi, f.slots) {
                        return Err(refused(format!("{why}: no result of this training")));
                    }
                    *score = Some((f.log_aoi, f.slots));
                }
            }
            if scores.iter().all(Option::is_some) {
                return Ok(scores.into_iter().flatten().collect());
            }
            if started.elapsed() > self.timeout {
                let missing: Vec<usize> =
                    (0..candidates).filter(|&k| scores[k].is_none()).collect();
                return Err(GeneralistError::Workers(format!(
                    "{}: generation {g}: no result for candidates {missing:?} after {} s; start (or resubmit) the workers that play them",
                    self.dir.display(),
                    self.timeout.as_secs()
                )));
            }
            std::thread::sleep(POLL);
        }
    }

    /// Coordinator: tells the workers the training is over.
    pub fn finish(&self) -> Result<(), GeneralistError> {
        Ok(write_atomic(&self.dir.join("finished"), b"")?)
    }

    /// Worker `index` of `of`: plays its candidates of every published generation until the
    /// coordinator finishes (or nothing new comes for the timeout); returns how many it played.
    pub fn work(&self, suite: &Suite, index: usize, of: usize) -> Result<u64, GeneralistError> {
        let worlds = suite.training_worlds();
        let (cfg, seed) = (&suite.file.generalist, suite.file.training.seed);
        let (mut played, mut g, mut idle) = (0, 1, Instant::now());
        loop {
            let path = generation_file(&self.dir, g);
            if path.is_file() {
                let p: Published = read_json(&path)?;
                if p.suite_digest != suite.digest || p.generation != g {
                    return Err(GeneralistError::Exchange {
                        path: path.display().to_string(),
                        reason: format!(
                            "generation {} of suite {}, not of this one ({})",
                            p.generation, p.suite_digest, suite.digest
                        ),
                    });
                }
                if p.theta.hidden != cfg.hidden || !p.theta.is_consistent() {
                    return Err(GeneralistError::Exchange {
                        path: path.display().to_string(),
                        reason: format!(
                            "weights for a network {} wide ({} values), not this suite's ({} wide)",
                            p.theta.hidden,
                            p.theta.weights.len(),
                            cfg.hidden
                        ),
                    });
                }
                // The generation's perturbations and episodes, the coordinator's own.
                let noise = es::perturbations(cfg, p.theta.weights.len(), seed, g);
                let episodes = es::generation_episodes(&worlds, g, cfg.episodes);
                let mine = (0..2 * cfg.population).filter(|k| k % of == index);
                for k in mine {
                    let file = candidate_file(&self.dir, g, k);
                    if file.is_file() {
                        continue;
                    }
                    let candidate = es::candidate(&p.theta, &noise, cfg.sigma, k);
                    let (log_aoi, slots) =
                        es::log_aoi(&candidate, &worlds, &episodes).map_err(RunError::from)?;
                    let f = Fitness {
                        suite_digest: suite.digest.clone(),
                        generation: g,
                        candidate: k,
                        log_aoi,
                        slots,
                    };
                    if let Some(parent) = file.parent() {
                        std::fs::create_dir_all(parent).map_err(io_at(parent))?;
                    }
                    write_atomic(&file, &to_json(&f, &file)?)?;
                    played += 1;
                }
                g += 1;
                idle = Instant::now();
            } else if self.dir.join("finished").is_file() {
                return Ok(played);
            } else if idle.elapsed() > self.timeout {
                return Err(GeneralistError::Workers(format!(
                    "{}: no generation {g} after {} s; is the coordinator running?",
                    self.dir.display(),
                    self.timeout.as_secs()
                )));
            } else {
                std::thread::sleep(POLL);
            }
        }
    }
}
