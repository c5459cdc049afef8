//! The match's randomness: one short ChaCha8 stream per random draw, keyed by a PRF of the seed.
//!
//! - [`derive_key`]: `key(kind, n)` = 32 bytes of ChaCha8 keyed by the seed (little endian,
//!   zero padded), stream id = the [`KeyKind`] code, from block `n` (word position `16·n`).
//!   ChaCha is a PRF: a key reveals nothing about the seed or about any other key.
//! - [`KeySource`]: where a [`crate::World`] takes its keys from: `Seeded(seed)` (the server and
//!   replays derive them) or `Revealed` (a spectator's re-simulation holds only the keys the
//!   server has published so far, [`RevealedKeys`]).
//! - `Rng` (crate-private): one draw's stream (ChaCha8 keyed by the draw's key); floats are made
//!   here, not by `rand`'s distributions, so their bits depend only on the stream.
//!
//! `rand_chacha`'s output stream is value-stable across releases and platforms (a documented
//! guarantee of the crate), so keys and draws are the same natively and in WASM.

use core::fmt;
use std::collections::BTreeMap;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// What a random draw is for; its code is the ChaCha stream id of [`derive_key`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum KeyKind {
    /// One wave attempt: the places and headings of its rocks (`n` counts wave attempts).
    Wave,
    /// One ship spawn: its place and heading (`n` counts spawns of the match).
    Spawn,
}

impl KeyKind {
    /// Every kind, in code order.
    pub const ALL: [Self; 2] = [Self::Wave, Self::Spawn];

    /// The wire and stream code (1 wave, 2 spawn).
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            Self::Wave => 1,
            Self::Spawn => 2,
        }
    }

    /// The kind of a code.
    #[must_use]
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            1 => Some(Self::Wave),
            2 => Some(Self::Spawn),
            _ => None,
        }
    }

    pub(crate) const fn index(self) -> usize {
        self.code() as usize - 1
    }
}

/// One draw's identity: its kind and its number among the draws of that kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct KeyId {
    /// What the draw is for.
    pub kind: KeyKind,
    /// The draw's number among its kind's (0, 1, 2, … in match order).
    pub n: u64,
}

impl fmt::Display for KeyId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            KeyKind::Wave => "wave",
            KeyKind::Spawn => "spawn",
        };
        write!(f, "{kind} key #{}", self.n)
    }
}

/// A draw's 32-byte key.
pub type DrawKey = [u8; 32];

/// A key with the tick whose step (or whose joins, applied before that step) drew it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RevealedKey {
    /// The tick of the draw.
    pub tick: u64,
    /// Which draw.
    pub id: KeyId,
    /// Its key.
    pub key: DrawKey,
}

/// `key(kind, n)`: ChaCha8 keyed by the seed (u64 little endian, zero padded to 32 bytes), stream
/// id = `kind.code()`, the first 32 bytes of block `n`.
#[must_use]
pub fn derive_key(seed: u64, id: KeyId) -> DrawKey {
    let mut seed_key = [0u8; 32];
    seed_key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut prf = ChaCha8Rng::from_seed(seed_key);
    prf.set_stream(u64::from(id.kind.code()));
    prf.set_word_pos(u128::from(id.n) * 16);
    let mut key = [0u8; 32];
    prf.fill_bytes(&mut key);
    key
}

/// Why a revealed key was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyError {
    /// The world derives its keys from the seed and takes none.
    Seeded,
    /// A different key for this draw is already known.
    Conflict(KeyId),
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Seeded => f.write_str("a seeded world takes no revealed keys"),
            Self::Conflict(id) => write!(f, "{id} was revealed twice with different bytes"),
        }
    }
}

impl std::error::Error for KeyError {}

/// A re-simulation stopped at a draw whose key it has not been given (the world is frozen: its
/// state from that step on is not the match's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NeedsKey {
    /// The missing draw.
    pub id: KeyId,
    /// The tick that needed it.
    pub tick: u64,
}

impl fmt::Display for NeedsKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "tick {} needs {}, not revealed yet", self.tick, self.id)
    }
}

impl std::error::Error for NeedsKey {}

/// The keys a spectator has received, by draw.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RevealedKeys(BTreeMap<KeyId, DrawKey>);

impl RevealedKeys {
    /// No keys.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a key (the same key twice is fine).
    ///
    /// # Errors
    /// [`KeyError::Conflict`] if another key is known for that draw.
    pub fn insert(&mut self, id: KeyId, key: DrawKey) -> Result<(), KeyError> {
        match self.0.get(&id) {
            Some(k) if *k != key => Err(KeyError::Conflict(id)),
            Some(_) => Ok(()),
            None => {
                self.0.insert(id, key);
                Ok(())
            }
        }
    }

    /// A draw's key, if revealed.
    #[must_use]
    pub fn get(&self, id: KeyId) -> Option<DrawKey> {
        self.0.get(&id).copied()
    }

    /// How many keys are known.
    #[must_use]
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether none is.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// Where a world's draws take their keys from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum KeySource {
    /// Derived from the match seed ([`derive_key`]): the server, replays.
    Seeded(u64),
    /// Only the keys published so far: a spectator's local re-simulation.
    Revealed(RevealedKeys),
}

impl KeySource {
    /// The key of a draw, if this source has it.
    #[must_use]
    pub fn key(&self, id: KeyId) -> Option<DrawKey> {
        match self {
            Self::Seeded(seed) => Some(derive_key(*seed, id)),
            Self::Revealed(keys) => keys.get(id),
        }
    }
}

/// One draw's random stream (scratch, not state: every draw starts a fresh one).
#[derive(Clone, Debug)]
pub(crate) struct Rng(ChaCha8Rng);

impl Rng {
    /// The scenario's stream: the 32-byte ChaCha key is the seed, little endian, zero padded.
    pub(crate) fn new(seed: u64) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        Self::from_key(key)
    }

    /// A draw's stream.
    pub(crate) fn from_key(key: DrawKey) -> Self {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_differ_by_kind_and_number_and_seed() {
        let a = derive_key(
            1,
            KeyId {
                kind: KeyKind::Wave,
                n: 0,
            },
        );
        let b = derive_key(
            1,
            KeyId {
                kind: KeyKind::Spawn,
                n: 0,
            },
        );
        let c = derive_key(
            1,
            KeyId {
                kind: KeyKind::Wave,
                n: 1,
            },
        );
        let d = derive_key(
            2,
            KeyId {
                kind: KeyKind::Wave,
                n: 0,
            },
        );
        assert!(a != b && a != c && a != d && b != c);
        assert_eq!(
            a,
            derive_key(
                1,
                KeyId {
                    kind: KeyKind::Wave,
                    n: 0
                }
            )
        );
    }

    #[test]
    fn revealed_keys_refuse_a_conflict() {
        let id = KeyId {
            kind: KeyKind::Spawn,
            n: 3,
        };
        let mut keys = RevealedKeys::new();
        assert_eq!(keys.insert(id, [1; 32]), Ok(()));
        assert_eq!(keys.insert(id, [1; 32]), Ok(()));
        assert_eq!(keys.insert(id, [2; 32]), Err(KeyError::Conflict(id)));
        assert_eq!(keys.len(), 1);
        assert_eq!(
            KeySource::Revealed(keys).key(KeyId {
                kind: KeyKind::Wave,
                n: 3
            }),
            None
        );
    }

    #[test]
    fn kind_codes_round_trip() {
        for k in KeyKind::ALL {
            assert_eq!(KeyKind::from_code(k.code()), Some(k));
        }
        assert_eq!(KeyKind::from_code(0), None);
        assert_eq!(KeyKind::from_code(3), None);
    }
}
