//! The `ntnsim` command line: flags and dispatch over the library crates. Each command is one
//! module of [`commands`] (its flags, its call, its printed text); progress bars are
//! [`progress`]'s; whose an error is — exit code 2 for bad input, 1 for a failure — is each
//! error type's own `Blame`.

// The commands' doc comments are their `--help` text, where `<NAME>` is a placeholder to
// read, not an HTML tag.
#![allow(rustdoc::invalid_html_tags)]

mod commands;
mod progress;

use std::process::ExitCode;

use clap::Parser;

use commands::{Cli, Failure};

// candle's autograd and optimiser allocate many small tensors per step, which mimalloc serves
// far faster than the system allocator (`ntnsim bench train` measures it).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Exit codes: 0 success, 1 failure, 2 bad input.
fn main() -> ExitCode {
    settle_thread_count();
    let cli = Cli::parse();
    match cli.command.execute(cli.quiet) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { error, bad_input }) => {
            eprintln!("error: {}", message(&error));
            ExitCode::from(if bad_input { 2 } else { 1 })
        }
    }
}

/// Sets `RAYON_NUM_THREADS` to the number of logical cores when it is unset. candle asks for
/// its thread count before every matrix product and, without the variable, re-reads
/// `/proc/cpuinfo` each time (`num_cpus::get_physical`), which cost a search generation half
/// its wall time (`CHANGELOG.md`). Rayon's own default is the same count, so no pool changes
/// size; results never depend on it anyway.
fn settle_thread_count() {
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        let n = std::thread::available_parallelism().map_or(1, |n| n.get());
        // SAFETY: the first statement of `main`, before any thread is spawned.
        unsafe { std::env::set_var("RAYON_NUM_THREADS", n.to_string()) };
    }
}

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already holds (an I/O error its path's message quotes) is not repeated.
fn message(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    text
}
