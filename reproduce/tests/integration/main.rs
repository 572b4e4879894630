//! ntnsim-reproduce's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod claims;
mod convergence;
mod figures;
mod findings;
mod over_runs;
mod spread;
