//! A subchannel's bandwidth `B_n`, the factor of every uplink rate (MODEL.md, "Uplink NOMA":
//! `R = B_n log2(1 + SINR)`, noise `σ² = N0 · B_n`).

use serde::{Deserialize, Serialize};

/// A subchannel's bandwidth `B_n`. The paper's setup divides `B` into `N` subchannels; its
/// subchannel figure's text reads the other way ("by increasing the number of subcarriers, in
/// other words, by increasing the bandwidth of each UAV-BS"), which is `Fixed`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum SubchannelBandwidth {
    /// `B_n = B / N`: more subchannels share the same bandwidth (the paper's setup text).
    #[default]
    Split,
    /// `B_n` is this many Hz at every `N` (`bandwidth_hz` is then not used): more subchannels
    /// add bandwidth (the subchannel figure's reading; 1.25 MHz is the paper's `B/N` at N = 8).
    Fixed(f64),
}

impl SubchannelBandwidth {
    /// `B_n` for a UAV of `bandwidth_hz` divided into `subchannels`, Hz.
    pub(crate) fn hz(self, bandwidth_hz: f64, subchannels: usize) -> f64 {
        match self {
            SubchannelBandwidth::Split => bandwidth_hz / subchannels as f64,
            SubchannelBandwidth::Fixed(hz) => hz,
        }
    }
}
