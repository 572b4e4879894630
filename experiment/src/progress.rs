//! How long work reports how far it is: a sweep's runs, a training's episodes, a long run's
//! slots. The library never draws anything; the command line draws a [`Progress`] as a bar,
//! Python ignores it ([`Silent`]). Progress is only shown, never part of a result.

/// What long work tells whoever watches it. Sweeps call it from their worker threads.
pub trait Progress: Sync {
    /// The work has `total` steps, `done` of them done already (a resumed sweep).
    fn start(&self, total: u64, done: u64) {
        let _ = (total, done);
    }

    /// `steps` more steps are done.
    fn advance(&self, steps: u64) {
        let _ = steps;
    }

    /// A line about the latest step (a training episode's reward and AoI).
    fn message(&self, text: &str) {
        let _ = text;
    }

    /// The work is over (done or failed).
    fn finish(&self) {}
}

/// Progress nobody watches.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
