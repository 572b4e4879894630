//! Seeded, named random streams.
//!
//! A run has one `u64` master seed. Every consumer of randomness draws from its own named
//! stream (`"fading"`, `"mobility"`, `"tasks"`, …), so adding a new consumer never shifts the
//! numbers another one draws, and per-entity substreams (`substream("mobility", user)`) make a
//! draw independent of the order in which entities are visited.
//!
//! # Construction (a stable contract: changing it changes every result)
//! - Generator: **ChaCha8** (`rand_chacha::ChaCha8Rng`). Simulation needs statistical quality,
//!   not secrecy: ChaCha8 passes PractRand and BigCrush, the best known attack reaches only 7
//!   rounds, and it is about twice as fast as ChaCha20. ChaCha is counter-based, so a stream can
//!   seek to any position (`set_word_pos`) and a draw can be addressed by its coordinates.
//! - Key (256 bits): the four outputs of SplitMix64 seeded with the master seed, little-endian.
//! - Stream number (the 64-bit ChaCha nonce): FNV-1a 64 over the name's UTF-8 bytes; for a
//!   substream, FNV-1a continued over the index's 8 little-endian bytes after a `0xFF`
//!   separator byte (no UTF-8 string contains `0xFF`, so `("a", i)` never equals a plain name).
//!
//! Neither hash is std's `Hasher`, whose output may change between Rust releases.
//!
//! ```
//! use ntnsim_engine::RandomStreams;
//! use rand::Rng;
//! let streams = RandomStreams::new(42);
//! let mut fading = streams.stream("fading");
//! let mut again = RandomStreams::new(42).stream("fading");
//! assert_eq!(fading.next_u64(), again.next_u64());
//! ```

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator behind every stream.
pub type StreamRng = ChaCha8Rng;

/// The FNV-1a 64 offset basis: the state [`fnv1a`] starts from.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64 (Fowler/Noll/Vo) folded over `bytes`, continuing from `state` (start from
/// [`FNV_OFFSET`]): the one hash of the project — stream numbers, fingerprints, digests. It
/// is fixed by its specification, unlike std's `Hasher`, which may change between releases.
///
/// ```
/// use ntnsim_engine::streams::{FNV_OFFSET, fnv1a};
/// assert_eq!(fnv1a(FNV_OFFSET, b"a"), 0xaf63_dc4c_8601_ec8c);
/// ```
pub fn fnv1a(mut state: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        state ^= u64::from(b);
        state = state.wrapping_mul(FNV_PRIME);
    }
    state
}

/// SplitMix64 (Steele, Lea & Flood 2014): advances `state` and returns the next output.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The master seed of run `index` of a sweep whose master seed is `master`: the SplitMix64
/// output after seeding with `master` and skipping `index` steps (SplitMix64 can jump: its state
/// advances by a constant). Stable: a sweep's runs keep their seeds across versions.
///
/// ```
/// use ntnsim_engine::streams::derive_seed;
/// assert_ne!(derive_seed(1, 0), derive_seed(1, 1));
/// assert_eq!(derive_seed(1, 5), derive_seed(1, 5));
/// ```
pub fn derive_seed(master: u64, index: u64) -> u64 {
    let mut state = master.wrapping_add(index.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    splitmix64(&mut state)
}

/// The stream number of a plain named stream.
pub fn stream_number(name: &str) -> u64 {
    fnv1a(FNV_OFFSET, name.as_bytes())
}

/// The stream number of substream `index` of `name`.
pub fn substream_number(name: &str, index: u64) -> u64 {
    let state = fnv1a(FNV_OFFSET, name.as_bytes());
    let state = fnv1a(state, &[0xFF]);
    fnv1a(state, &index.to_le_bytes())
}

/// The source of every random number of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RandomStreams {
    master_seed: u64,
    key: [u8; 32],
}

impl RandomStreams {
    /// Streams derived from `master_seed`.
    pub fn new(master_seed: u64) -> Self {
        let mut state = master_seed;
        let mut key = [0u8; 32];
        for chunk in key.chunks_exact_mut(8) {
            chunk.copy_from_slice(&splitmix64(&mut state).to_le_bytes());
        }
        RandomStreams { master_seed, key }
    }

    /// The master seed these streams derive from.
    pub fn master_seed(&self) -> u64 {
        self.master_seed
    }

    /// The stream called `name`, at its start.
    pub fn stream(&self, name: &str) -> StreamRng {
        self.with_number(stream_number(name))
    }

    /// Substream `index` of `name` (one per user, per UAV, …), at its start.
    pub fn substream(&self, name: &str, index: u64) -> StreamRng {
        self.with_number(substream_number(name, index))
    }

    fn with_number(&self, number: u64) -> StreamRng {
        let mut rng = ChaCha8Rng::from_seed(self.key);
        rng.set_stream(number);
        rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn hashes_match_their_published_definitions() {
        // FNV-1a 64 test vectors from the reference (Fowler/Noll/Vo): "" and "a".
        assert_eq!(stream_number(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(stream_number("a"), 0xaf63_dc4c_8601_ec8c);
        // SplitMix64 seeded with 0: first output 0xe220a8397b1dcdaf (Vigna's reference code).
        let mut s = 0;
        assert_eq!(splitmix64(&mut s), 0xe220_a839_7b1d_cdaf);
    }

    #[test]
    fn substreams_differ_from_each_other_and_from_the_plain_stream() {
        let n = stream_number("mobility");
        let a = substream_number("mobility", 0);
        let b = substream_number("mobility", 1);
        assert!(n != a && a != b && n != b);
        let streams = RandomStreams::new(7);
        assert_ne!(
            streams.substream("mobility", 0).next_u64(),
            streams.substream("mobility", 1).next_u64()
        );
    }
}
