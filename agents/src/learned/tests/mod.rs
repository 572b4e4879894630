//! Tests of the learners' kernels, kept inside the crate so the kernels stay private: the
//! hand-written MLP passes against candle's autograd, the sparse gathers and broadcasts
//! against their dense equivalents, many worlds' stacked rows against each alone.

mod dense_passes;
mod sparse_sums;
mod worlds;
