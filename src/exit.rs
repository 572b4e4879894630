//! Which errors are the user's input and which are failures: the command line exits with 2
//! for bad input (a scenario, an argument, an existing result folder, an unusable checkpoint)
//! and with 1 for a failure. Every error type says which it is through [`Blame::is_bad_input`],
//! in one place each, so that no command decides it differently.

use ntnsim_agents::learned::checkpoint::CheckpointError;
use ntnsim_models::world::EnvError;

use crate::bench::hold::HoldError;
use crate::bench::noma::NomaBenchError;
use crate::bench::scale::ScaleError;
use crate::bench::slots::SlotsBenchError;
use crate::output::OutputError;
use crate::reproduce::ReproduceError;
use crate::run::RunError;
use crate::scenario::ScenarioError;
use crate::sweep::SweepError;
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

impl Blame for CheckpointError {
    fn is_bad_input(&self) -> bool {
        // A checkpoint is always given by the user: missing, corrupt or mismatched, it is input.
        true
    }
}

impl Blame for EnvError {
    fn is_bad_input(&self) -> bool {
        matches!(self, EnvError::Config(_))
    }
}

impl Blame for OutputError {
    fn is_bad_input(&self) -> bool {
        matches!(self, OutputError::Exists(_) | OutputError::Refused { .. })
    }
}

impl Blame for RunError {
    fn is_bad_input(&self) -> bool {
        match self {
            RunError::Env(e) => e.is_bad_input(),
            RunError::Checkpoint(_) => true,
            RunError::Output(o) => o.is_bad_input(),
        }
    }
}

impl Blame for SweepError {
    fn is_bad_input(&self) -> bool {
        match self {
            SweepError::Scenario(_) | SweepError::Mismatch(_) => true,
            SweepError::Output(o) => o.is_bad_input(),
            SweepError::Run { .. } => false,
        }
    }
}

impl Blame for TrainError {
    fn is_bad_input(&self) -> bool {
        match self {
            TrainError::Input(_) | TrainError::Checkpoint(_) => true,
            TrainError::Env(e) => e.is_bad_input(),
            TrainError::Output(o) => o.is_bad_input(),
            TrainError::Tensor(_) => false,
        }
    }
}

impl Blame for HoldError {
    fn is_bad_input(&self) -> bool {
        matches!(self, HoldError::Argument(_))
    }
}

impl Blame for ScaleError {
    fn is_bad_input(&self) -> bool {
        match self {
            ScaleError::Argument(_) => true,
            ScaleError::Output(e) => e.is_bad_input(),
            ScaleError::Hold(e) => e.is_bad_input(),
            ScaleError::Child { .. } => false,
        }
    }
}

impl Blame for NomaBenchError {
    fn is_bad_input(&self) -> bool {
        matches!(self, NomaBenchError::Argument(_))
    }
}

impl Blame for SlotsBenchError {
    fn is_bad_input(&self) -> bool {
        match self {
            SlotsBenchError::Argument(_) => true,
            SlotsBenchError::Env(e) => e.is_bad_input(),
            SlotsBenchError::Policy(e) => e.is_bad_input(),
        }
    }
}

impl Blame for ReproduceError {
    fn is_bad_input(&self) -> bool {
        match self {
            ReproduceError::Scenario(_) => true,
            ReproduceError::Sweep(e) => e.is_bad_input(),
            ReproduceError::Output(e) => e.is_bad_input(),
            ReproduceError::Run(e) => e.is_bad_input(),
            ReproduceError::Threads(_) => false,
        }
    }
}
