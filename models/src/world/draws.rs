//! Where every random draw of the world comes from: coordinates in seeded substreams.
//!
//! Each user owns five substreams of the run's seed (`"fading"`, the channel's large-scale
//! stream, `"csi"`, `"tasks"`, `"mobility"`, indexed by the user). A draw is addressed by its coordinates — the slot, the
//! UAV, the subchannel — by seeking the substream to a fixed word offset before drawing, so a
//! draw never depends on which other draws were made: the same fading realizations face
//! every policy (common random numbers), whatever the association, the events of the slot or
//! the thread. The offsets are the ones below, and nowhere else:
//!
//! | stream | block | words per block | what one block holds |
//! |---|---|---|---|
//! | `"fading"` | `(slot, uav)` | [`FADING_BLOCK_WORDS`] | the fading of the `N` estimated gains `Ĝ` towards that UAV |
//! | the large-scale model's (`"tr38811"`, …) | `(slot, uav)` | [`LARGE_SCALE_BLOCK_WORDS`] | the link's LoS state and shadowing (a uniform, a normal) |
//! | `"csi"` | `(slot, uav, subchannel)` | [`CSI_CELL_WORDS`] | the true gain around one estimate (a truncated normal by rejection) |
//! | `"tasks"` | `slot` | [`TASK_SLOT_WORDS`] | whether a new task appears at the slot's end |
//!
//! Mobility draws are made in order, once per user and slot, and need no seeking.

use super::setup::Setup;
use super::{UavState, UserState};
use crate::channel::{GainBlock, Link, LinkDraws};

/// Words (32-bit) of a user's fading substream reserved for one `(slot, UAV)` block: a
/// Rayleigh gain takes two words (one `f64`), so a block holds 2048 subchannels' gains
/// before it would run into the next block.
pub const FADING_BLOCK_WORDS: u128 = 1 << 12;
/// Words of a user's large-scale substream reserved for one `(slot, UAV)` block: a uniform
/// and a normal (two words each, a ziggurat normal rarely more).
pub(crate) const LARGE_SCALE_BLOCK_WORDS: u128 = 64;
/// The stream name of a deterministic large-scale model's users, who never draw from it.
pub(crate) const LARGE_SCALE_UNUSED: &str = "large_scale";
/// Words of a user's CSI substream reserved for one `(slot, UAV, subchannel)` cell: a
/// truncated normal by rejection needs two normals at most in nearly every case.
pub const CSI_CELL_WORDS: u128 = 64;
/// Words of a user's task substream reserved for one slot (one uniform is drawn).
pub const TASK_SLOT_WORDS: u128 = 16;

/// The first word of the `(slot, uav)` block of a fading substream, in a world of `uavs`.
pub(crate) fn fading_word(slot: u64, uavs: usize, uav: usize) -> u128 {
    (u128::from(slot) * uavs as u128 + uav as u128) * FADING_BLOCK_WORDS
}

/// The first word of the `(slot, uav)` block of a large-scale substream.
pub(crate) fn large_scale_word(slot: u64, uavs: usize, uav: usize) -> u128 {
    (u128::from(slot) * uavs as u128 + uav as u128) * LARGE_SCALE_BLOCK_WORDS
}

/// The first word of the `(slot, uav, subchannel)` cell of a CSI substream.
pub(crate) fn csi_word(
    slot: u64,
    uavs: usize,
    uav: usize,
    subchannels: usize,
    subchannel: usize,
) -> u128 {
    ((u128::from(slot) * uavs as u128 + uav as u128) * subchannels as u128 + subchannel as u128)
        * CSI_CELL_WORDS
}

/// The first word of the `slot` block of a task substream.
pub(crate) fn task_word(slot: u64) -> u128 {
    u128::from(slot) * TASK_SLOT_WORDS
}

/// The coordinates a link's draws are addressed by: a user's link towards a UAV in a slot
/// (the subchannel, where one is meant, beside it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct DrawAt {
    /// The user, by index.
    pub(super) user: usize,
    /// The UAV, by index.
    pub(super) uav: usize,
    /// The slot.
    pub(super) slot: u64,
}

impl DrawAt {
    /// The same user and slot towards another UAV.
    pub(super) fn towards(self, uav: usize) -> DrawAt {
        DrawAt { uav, ..self }
    }
}

/// The normalized estimated gain `Ĝ` of `user`'s link `at` on the first `subchannels`
/// subchannels, drawn at its coordinates, into `out` (the user's own `gains_est` if `None`).
/// The block is drawn in subchannel order, so the first `k` gains are the same whatever
/// `subchannels ≥ k` is asked for.
pub(super) fn draw_estimates(
    setup: &Setup,
    user: &mut UserState,
    uavs: &[UavState],
    at: DrawAt,
    subchannels: usize,
    out: Option<&mut Vec<f64>>,
) {
    user.rng_fading
        .set_word_pos(fading_word(at.slot, uavs.len(), at.uav));
    if setup.channel.large_scale_stream().is_some() {
        user.rng_large_scale
            .set_word_pos(large_scale_word(at.slot, uavs.len(), at.uav));
    }
    let ground = user.mobility.position;
    let aerial = uavs[at.uav].position;
    let gains = match out {
        Some(v) => v,
        None => &mut user.gains_est,
    };
    gains.clear();
    let block = GainBlock {
        count: subchannels.min(setup.cfg.radio.subchannels),
        divisor: setup.derived.noise_w,
    };
    let link = Link {
        ground: &ground,
        aerial: &aerial,
    };
    let draws = LinkDraws {
        large_scale: &mut user.rng_large_scale,
        fading: &mut user.rng_fading,
    };
    setup.channel.sample_gains(link, draws, block, gains);
}

/// The true gain around `estimate` of `user`'s link `at` on `subchannel`, in a world of
/// `uavs` UAVs.
pub(super) fn draw_true(
    setup: &Setup,
    user: &mut UserState,
    uavs: usize,
    at: DrawAt,
    subchannel: usize,
    estimate: f64,
) -> f64 {
    let csi = &setup.cfg.csi;
    if csi.is_perfect() {
        return estimate;
    }
    let word = csi_word(
        at.slot,
        uavs,
        at.uav,
        setup.cfg.radio.subchannels,
        subchannel,
    );
    user.rng_csi.set_word_pos(word);
    csi.draw_true_gain(estimate, &mut user.rng_csi)
}
