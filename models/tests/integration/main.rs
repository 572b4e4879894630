//! ntnsim-models's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod atmosphere;
mod bound;
mod channels;
mod physics;
