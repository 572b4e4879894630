//! ntnsim-bench's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod median;
mod torch_reference;
