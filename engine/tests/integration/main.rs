//! ntnsim-engine's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod properties;
mod queue_edges;
