//! ntnsim-experiment's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod fuzz;
mod fuzz_inputs;
mod fuzz_learn;
mod plan;
mod plot;
mod records;
mod scenario;
mod sources;
mod suite;
mod validation;
