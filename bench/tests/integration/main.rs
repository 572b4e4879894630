//! ntnsim-bench's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod median;
mod numpy_reference;
mod torch_reference;
