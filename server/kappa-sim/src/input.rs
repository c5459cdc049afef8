//! Player ids, buttons and per-tick inputs: the types the network layer maps 1:1.

use core::fmt;

use crate::config::MAX_PLAYERS;

/// A player slot, `0..MAX_PLAYERS`; stable for the player's stay in the match.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlayerId(u8);

impl PlayerId {
    /// The id `n`; `None` unless `n < MAX_PLAYERS`.
    #[must_use]
    pub const fn new(n: u8) -> Option<Self> {
        if n < MAX_PLAYERS { Some(Self(n)) } else { None }
    }

    /// The slot number.
    #[must_use]
    pub const fn get(self) -> u8 {
        self.0
    }

    /// The slot as an index.
    #[must_use]
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for PlayerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "player {}", self.0)
    }
}

/// The buttons held during one tick, as bits (the wire byte): [`Buttons::LEFT`] = 1,
/// [`Buttons::RIGHT`] = 2, [`Buttons::THRUST`] = 4, [`Buttons::FIRE`] = 8. Turns are in the
/// ship's own frame: LEFT turns it toward its own left even when it is mirrored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Buttons(u8);

impl Buttons {
    /// Nothing held.
    pub const NONE: Self = Self(0);
    /// Turn toward the ship's own left (counterclockwise in its body frame).
    pub const LEFT: Self = Self(1);
    /// Turn toward the ship's own right.
    pub const RIGHT: Self = Self(2);
    /// Accelerate along the nose.
    pub const THRUST: Self = Self(4);
    /// Fire (repeats while held, at the cooldown).
    pub const FIRE: Self = Self(8);
    /// Every defined bit.
    pub const ALL: Self = Self(15);

    /// From the wire byte; `None` if an undefined bit is set.
    #[must_use]
    pub const fn from_bits(b: u8) -> Option<Self> {
        if b & !Self::ALL.0 == 0 {
            Some(Self(b))
        } else {
            None
        }
    }

    /// From the wire byte, dropping undefined bits.
    #[must_use]
    pub const fn from_bits_truncate(b: u8) -> Self {
        Self(b & Self::ALL.0)
    }

    /// The wire byte.
    #[must_use]
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// Whether every button of `other` is held.
    #[must_use]
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// Both sets.
    #[must_use]
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// The turn direction: +1 left, −1 right, 0 none or both.
    #[must_use]
    pub const fn turn(self) -> i8 {
        (self.contains(Self::LEFT) as i8) - (self.contains(Self::RIGHT) as i8)
    }
}

impl core::ops::BitOr for Buttons {
    type Output = Self;
    fn bitor(self, b: Self) -> Self {
        self.union(b)
    }
}

/// One player's buttons for one tick. `tick` must equal [`crate::World::tick`] at the step it
/// is given to; inputs for another tick or an absent player are ignored. A joined player with no
/// input in a tick holds nothing in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Input {
    /// The tick this input is for.
    pub tick: u64,
    /// Whose input.
    pub player: PlayerId,
    /// The buttons held.
    pub buttons: Buttons,
}
