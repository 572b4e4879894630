//! The terminal's progress bars: the library's [`Progress`] reports drawn with indicatif, on
//! standard error, hidden with `--quiet`.

use indicatif::{ProgressBar, ProgressStyle};
use ntnsim_experiment::progress::Progress;

/// A progress bar in one of the command line's styles.
pub(crate) struct Bar {
    bar: ProgressBar,
}

impl Bar {
    /// A bar drawn with `template` (indicatif's), or hidden.
    pub(crate) fn new(template: &str, quiet: bool) -> Bar {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(0)
        };
        bar.set_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Bar { bar }
    }

    /// A sweep's runs.
    pub(crate) fn runs(quiet: bool) -> Bar {
        Bar::new(
            "{bar:40} {pos}/{len} runs  {per_sec}  eta {eta}  {msg}",
            quiet,
        )
    }

    /// A training's episodes.
    pub(crate) fn episodes(quiet: bool) -> Bar {
        Bar::new("{bar:30} episode {pos}/{len}  eta {eta}  {msg}", quiet)
    }

    /// A long run's slots.
    pub(crate) fn slots(quiet: bool) -> Bar {
        Bar::new("{bar:40} {pos}/{len} slots  eta {eta}", quiet)
    }
}

impl Progress for Bar {
    fn start(&self, total: u64, done: u64) {
        self.bar.set_length(total);
        self.bar.set_position(done);
    }

    fn advance(&self, steps: u64) {
        self.bar.inc(steps);
    }

    fn message(&self, text: &str) {
        self.bar.set_message(text.to_owned());
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
