//! ntnsim's integration tests, one binary with a module per concern (linked once, not
//! once per file).

mod channels;
mod cli;
mod cluster;
mod common;
mod data_loss;
mod docs;
mod hostile;
mod layers;
mod messages;
mod per_seed_files;
mod recovery;
mod reproduce;
mod round_four;
mod suite;
mod train;
mod train_shared;
