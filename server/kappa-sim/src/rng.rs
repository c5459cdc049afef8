//! The match's seeded PRNG: ChaCha8 from `rand_chacha`, whose output stream is value-stable
//! across releases and platforms (a documented guarantee of the crate). Floats are made here, not
//! by `rand`'s distributions, so their bits depend only on the stream.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// The simulation's random source (part of the state: its stream position is hashed).
#[derive(Clone, Debug)]
pub(crate) struct Rng(ChaCha8Rng);

impl Rng {
    /// The 32-byte ChaCha key is the seed, little endian, zero padded (no seed expansion
    /// whose algorithm could change).
    pub(crate) fn new(seed: u64) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        Self(ChaCha8Rng::from_seed(key))
    }

    /// A uniform float in [0, 1) with 53 random bits.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform float in [a, b).
    pub(crate) fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// The position in the stream, in 32-bit words (hashed as state).
    pub(crate) fn word_pos(&self) -> u128 {
        self.0.get_word_pos()
    }
}
