//! Which seed each purpose plays: the one home of every seed derivation of ntnsim.
//!
//! A run of ntnsim is seeded by one number; everything that plays more than one episode
//! derives the others from a master seed through [`derive_seed`], by an index whose range says
//! what the episode is for. The ranges are apart, so no two purposes share a seed by accident
//! (a policy is never compared on the seeds it was trained or selected on):
//!
//! | purpose | seed | indices |
//! |---|---|---|
//! | one run (`ntnsim run`, a Python env's first `reset()`) | the master itself | — |
//! | run `i` of a sweep seeded per run | `derive_seed(master, i)` | 0 … runs |
//! | replication `r` of a paired sweep (every point on it) | `derive_seed(master, r)` | 0 … replications |
//! | episode `k` of a sequence (a sweep without axes, Python resets, a vector world's episodes) | the master for `k = 0`, else `derive_seed(master, k)` | 1 … |
//! | training episode `e` (and a search's generations, episode after episode) | `derive_seed(master, e)` | 1 … < 2⁴⁰ |
//! | evaluation episode `k` of a trained policy | `derive_seed(master, 2⁴⁰ + k)` | 2⁴⁰ … |
//! | validation episode `k` (selecting the best actors) | `derive_seed(master, 2⁴¹ + k)` | 2⁴¹ … |
//! | `ntnsim compare`'s default range | `derive_seed(master, 2⁴² + r)` | 2⁴² … |
//! | world `i` of a vector env | its own plan, master `derive_seed(master, i)` | 0 … worlds |
//! | a benchmark's timed run `r`, its episode `k` | `master + 1 000 003 r + k` | — |
//!
//! Training episodes and the first indices of a sweep overlap by design: a sweep is not a
//! held-out test, and its seeds are a sweep's since the first version.

use crate::streams::derive_seed;

/// The seeds of every purpose, derived from one master seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedPlan {
    master: u64,
}

impl SeedPlan {
    /// The first index of a trained policy's evaluation episodes.
    pub const EVALUATION_FIRST: u64 = 1 << 40;
    /// The first index of the validation episodes that select the best actors.
    pub const VALIDATION_FIRST: u64 = 1 << 41;
    /// The first index `ntnsim compare` plays by default: above every training, evaluation
    /// and validation index.
    pub const COMPARISON_FIRST: u64 = 1 << 42;
    /// A benchmark's runs are this many seeds apart (a prime, so runs never share episodes).
    pub(crate) const BENCHMARK_RUN_STRIDE: u64 = 1_000_003;

    /// The plan of master seed `master`.
    pub const fn new(master: u64) -> SeedPlan {
        SeedPlan { master }
    }

    /// The master seed.
    pub const fn master(self) -> u64 {
        self.master
    }

    /// The seed of one run of a scenario: the master itself.
    ///
    /// ```
    /// use ntnsim_engine::SeedPlan;
    /// assert_eq!(SeedPlan::new(42).run(), 42);
    /// ```
    pub const fn run(self) -> u64 {
        self.master
    }

    /// Run `index` of a sweep seeded per run: every run its own seed.
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// assert_eq!(SeedPlan::new(1).sweep_run(3), derive_seed(1, 3));
    /// ```
    pub fn sweep_run(self, index: u64) -> u64 {
        derive_seed(self.master, index)
    }

    /// Replication `r` of a paired sweep, and seed `r` of a comparison: every point (policy,
    /// parameter value) of replication `r` plays it, so their differences are paired.
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// assert_eq!(SeedPlan::new(1).replication(0), derive_seed(1, 0));
    /// ```
    pub fn replication(self, r: u64) -> u64 {
        derive_seed(self.master, r)
    }

    /// Episode `k` of a sequence that starts on the master: the master for `k = 0` (so the
    /// first episode is the run of the scenario), `derive_seed(master, k)` after. A sweep
    /// without axes replicates this way, a Python env resets this way.
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// let plan = SeedPlan::new(7);
    /// assert_eq!(plan.episode(0), plan.run());
    /// assert_eq!(plan.episode(2), derive_seed(7, 2));
    /// ```
    pub fn episode(self, k: u64) -> u64 {
        if k == 0 {
            self.master
        } else {
            derive_seed(self.master, k)
        }
    }

    /// Training episode `episode` (from 1).
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// assert_eq!(SeedPlan::new(1).training_episode(5), derive_seed(1, 5));
    /// ```
    pub fn training_episode(self, episode: u64) -> u64 {
        derive_seed(self.master, episode)
    }

    /// Episode `j` (from 0) of a search's generation `generation` (from 1) of
    /// `per_generation` episodes: the training episodes, one generation after another.
    ///
    /// ```
    /// use ntnsim_engine::SeedPlan;
    /// let plan = SeedPlan::new(1);
    /// assert_eq!(plan.generation_episode(2, 3, 0), plan.training_episode(4));
    /// ```
    pub fn generation_episode(self, generation: u64, per_generation: u64, j: u64) -> u64 {
        let first = generation.saturating_sub(1).saturating_mul(per_generation);
        self.training_episode(first.saturating_add(j).saturating_add(1))
    }

    /// Evaluation episode `k` of a trained policy, apart from its training and validation.
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// assert_eq!(SeedPlan::new(1).evaluation(0), derive_seed(1, 1 << 40));
    /// ```
    pub fn evaluation(self, k: u64) -> u64 {
        derive_seed(self.master, Self::EVALUATION_FIRST + k)
    }

    /// Validation episode `k`, scoring actors during training to keep the best.
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// assert_eq!(SeedPlan::new(1).validation(1), derive_seed(1, (1 << 41) + 1));
    /// ```
    pub fn validation(self, k: u64) -> u64 {
        derive_seed(self.master, Self::VALIDATION_FIRST + k)
    }

    /// The plan of world `i` of a vector env: its episodes are `vector_world(i).episode(k)`,
    /// so a world plays the same episodes however many run beside it.
    ///
    /// ```
    /// use ntnsim_engine::{SeedPlan, derive_seed};
    /// let world = SeedPlan::new(1).vector_world(3);
    /// assert_eq!(world.episode(0), derive_seed(1, 3));
    /// assert_eq!(world.episode(1), derive_seed(derive_seed(1, 3), 1));
    /// ```
    pub fn vector_world(self, i: u64) -> SeedPlan {
        SeedPlan::new(derive_seed(self.master, i))
    }

    /// Episode `k` of a benchmark's timed run `run`: fixed seeds, so two builds time the same
    /// worlds.
    ///
    /// ```
    /// use ntnsim_engine::SeedPlan;
    /// assert_eq!(SeedPlan::new(0).benchmark(2, 5), 2_000_011);
    /// ```
    pub fn benchmark(self, run: u64, k: u64) -> u64 {
        self.master
            .wrapping_add(run.wrapping_mul(Self::BENCHMARK_RUN_STRIDE))
            .wrapping_add(k)
    }
}
