//! # ntnsim-experiment: experiments on the simulator
//!
//! What a study is made of, above the world and the policies and below any front end (the
//! command line, the Python package): nothing here draws to a terminal — long work reports
//! through [`progress::Progress`] — and every error says whose it is ([`blame::Blame`]).
//!
//! | module | what it is |
//! |---|---|
//! | [`scenario`] | scenario files: the schema, parsing with positions, overrides, validation, [`scenario::resolve`] |
//! | [`run`] | one run: its summary, its per-slot rows, its result folder and plots |
//! | [`sweep`] | sweeps: expansion and seeds, shards, records, tables, paired tables, plots, merges |
//! | [`compare`] | policies on paired seeds, and the lower bound beside them |
//! | [`suite`] | regime suites: every policy against the classical schedulers in named worlds; the generalist's training over them |
//! | [`train`] | a training run's files: episodes, checkpoints, selection, evaluation, curves |
//! | [`output`] | files written whole, result folders claimed and replaced by ntnsim's rules |
//! | [`plot`] | charts as PNG, SVG or pixels, in the bundled font |
//! | [`channel`] | `ntnsim channel`'s probe: a scenario's link budgets at a geometry, and charts of every model |
//! | [`stats`] | means, standard errors, intervals, paired differences |
//! | [`aggregate`] | several training runs as rliable reports them: interquartile means, stratified bootstrap intervals, probability of improvement |
//! | [`progress`], [`threads`], [`memory`], [`blame`] | progress reports, worker pools, the memory limit, exit codes |
//!
//! Dependencies point one way: `engine ← models ← env ← agents ← experiment ← {reproduce,
//! bench, python, the binary}`.

#![warn(missing_docs)]

pub mod aggregate;
pub mod blame;
pub mod channel;
pub mod compare;
pub mod memory;
pub mod output;
pub mod plot;
pub mod progress;
pub mod run;
pub mod scenario;
pub mod stats;
pub mod suite;
pub mod sweep;
pub mod threads;
pub mod train;
