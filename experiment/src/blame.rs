//! Which errors are the user's input and which are failures: the command line exits with 2
//! for bad input (a scenario, an argument, an existing result folder, an unusable checkpoint)
//! and with 1 for a failure, and Python raises `ValueError` or `RuntimeError` the same way.
//! Every error type says which it is through its one [`Blame::is_bad_input`], here for the
//! errors of this crate and of the crates below it, in the benchmark and study crates for
//! theirs — so no command decides it differently.

use ntnsim_agents::UnknownPolicy;
use ntnsim_agents::learned::checkpoint::CheckpointError;
use ntnsim_env::EnvError;

use crate::channel::ProbeError;
use crate::output::OutputError;
use crate::run::RunError;
use crate::scenario::ScenarioError;
use crate::suite::GeneralistError;
use crate::suite::SuiteError;
use crate::sweep::SweepError;
use crate::threads::ThreadPoolError;
use crate::train::TrainError;

/// Whose an error is.
pub trait Blame {
    /// True when the input was at fault (exit code 2), false for a failure (exit code 1).
    fn is_bad_input(&self) -> bool;
}

impl Blame for ScenarioError {
    fn is_bad_input(&self) -> bool {
        true
    }
}

impl Blame for ProbeError {
    fn is_bad_input(&self) -> bool {
        // Every probe error is a geometry flag out of its range.
        true
    }
}

impl Blame for UnknownPolicy {
    fn is_bad_input(&self) -> bool {
        true
    }
}

impl Blame for CheckpointError {
    fn is_bad_input(&self) -> bool {
        // A checkpoint read is always given by the user: missing, corrupt or mismatched, it is
        // input. One that could not be written (a full disk) is a failure.
        !matches!(self, CheckpointError::Write { .. })
    }
}

impl Blame for EnvError {
    fn is_bad_input(&self) -> bool {
        matches!(self, EnvError::Config(_))
    }
}

impl Blame for ThreadPoolError {
    fn is_bad_input(&self) -> bool {
        // The count was checked (1 to 1024); the system refusing threads is no one's input.
        false
    }
}

impl Blame for OutputError {
    fn is_bad_input(&self) -> bool {
        matches!(
            self,
            OutputError::Exists(_)
                | OutputError::Refused { .. }
                | OutputError::Input { .. }
                | OutputError::Busy { .. }
        )
    }
}

impl Blame for RunError {
    fn is_bad_input(&self) -> bool {
        match self {
            RunError::Env(e) => e.is_bad_input(),
            RunError::Checkpoint(e) => e.is_bad_input(),
            RunError::Output(e) => e.is_bad_input(),
            RunError::SeedRange { .. } => true,
        }
    }
}

impl Blame for SweepError {
    fn is_bad_input(&self) -> bool {
        match self {
            SweepError::Scenario(_) | SweepError::Mismatch(_) => true,
            SweepError::Output(e) => e.is_bad_input(),
            SweepError::Threads(e) => e.is_bad_input(),
            SweepError::Run { .. } => false,
        }
    }
}

impl Blame for TrainError {
    fn is_bad_input(&self) -> bool {
        match self {
            TrainError::Input(_) => true,
            TrainError::Checkpoint(e) => e.is_bad_input(),
            TrainError::Env(e) => e.is_bad_input(),
            TrainError::Output(e) => e.is_bad_input(),
            TrainError::Tensor(_) => false,
        }
    }
}

impl Blame for SuiteError {
    fn is_bad_input(&self) -> bool {
        true
    }
}

impl Blame for GeneralistError {
    fn is_bad_input(&self) -> bool {
        match self {
            GeneralistError::Output(e) => e.is_bad_input(),
            GeneralistError::Run(e) => e.is_bad_input(),
            GeneralistError::Resume { .. } | GeneralistError::Exchange { .. } => true,
            GeneralistError::Workers(_) => false,
        }
    }
}
