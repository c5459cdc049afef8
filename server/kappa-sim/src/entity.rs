//! Entities (ships, rocks, bullets), their stable ids, and the read-only views the server sends.

use core::fmt;

use kappa_geom::{Complex, Isometry, Twist};

use crate::config::{BULLET_RADIUS, ROCK_RADIUS, SHIP_RADIUS};
use crate::input::PlayerId;
use crate::round::RoundStats;

/// A stable entity id: assigned in increasing order from 1, never reused within a match.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EntityId(pub u32);

impl fmt::Display for EntityId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// Rock sizes; a hit rock splits into two of the next smaller size, a small one is destroyed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RockSize {
    /// Radius `ROCK_RADIUS[0]` (0.16).
    Large,
    /// Radius `ROCK_RADIUS[1]` (0.09).
    Medium,
    /// Radius `ROCK_RADIUS[2]` (0.05).
    Small,
}

impl RockSize {
    /// All sizes, largest first.
    pub const ALL: [Self; 3] = [Self::Large, Self::Medium, Self::Small];

    /// 0, 1, 2 (index into the per-size constants; also the wire code).
    #[must_use]
    pub const fn index(self) -> usize {
        match self {
            Self::Large => 0,
            Self::Medium => 1,
            Self::Small => 2,
        }
    }

    /// The metric radius.
    #[must_use]
    pub const fn radius(self) -> f64 {
        ROCK_RADIUS[self.index()]
    }

    /// The size of the children of a split, `None` for a small rock.
    #[must_use]
    pub const fn smaller(self) -> Option<Self> {
        match self {
            Self::Large => Some(Self::Medium),
            Self::Medium => Some(Self::Small),
            Self::Small => None,
        }
    }
}

/// What an entity is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EntityKind {
    /// A player's ship.
    Ship,
    /// A rock of a size.
    Rock(RockSize),
    /// A bullet.
    Bullet,
}

impl EntityKind {
    /// The metric radius of this kind.
    #[must_use]
    pub const fn radius(self) -> f64 {
        match self {
            Self::Ship => SHIP_RADIUS,
            Self::Rock(s) => s.radius(),
            Self::Bullet => BULLET_RADIUS,
        }
    }
}

/// A ship (state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ship {
    pub(crate) id: EntityId,
    pub(crate) owner: PlayerId,
    /// Pose in D, with parity (mirrored after an odd number of RP² crossings).
    pub(crate) pose: Isometry,
    /// Body velocity, metric units/s (Re forward, Im to the ship's left).
    pub(crate) vel: Complex,
    /// The turn rate applied in the last tick, rad/s (for views and client prediction).
    pub(crate) turn_rate: f64,
    /// Ticks until the next shot may leave.
    pub(crate) cooldown: u16,
    /// Ticks of invulnerability left.
    pub(crate) invulnerable: u16,
}

/// A rock (state). Free: its body velocity never changes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rock {
    pub(crate) id: EntityId,
    pub(crate) size: RockSize,
    pub(crate) pose: Isometry,
    pub(crate) vel: Complex,
    /// Cache of `exp(h·(0, vel))` (derived from `vel`, not hashed).
    pub(crate) step: Isometry,
}

/// A bullet (state). Free, expires after a fixed travel distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bullet {
    pub(crate) id: EntityId,
    pub(crate) owner: PlayerId,
    pub(crate) pose: Isometry,
    pub(crate) vel: Complex,
    /// Metric distance it may still travel.
    pub(crate) range_left: f64,
    /// Cache of `exp(h·(0, vel))` (derived, not hashed).
    pub(crate) step: Isometry,
    /// Cache of `|vel|·h` (derived, not hashed).
    pub(crate) step_len: f64,
}

/// A read-only view of one entity, as the protocol sends it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntityView {
    /// Stable id.
    pub id: EntityId,
    /// Ship, rock (with size) or bullet.
    pub kind: EntityKind,
    /// Pose in the fundamental domain: position `pose.position()`, heading `pose.heading()`,
    /// mirrored iff `pose.parity` is odd.
    pub pose: Isometry,
    /// Body velocity (ω = the ship's current turn rate; 0 for rocks and bullets).
    pub velocity: Twist,
    /// Metric radius.
    pub radius: f64,
    /// The player of a ship or bullet.
    pub owner: Option<PlayerId>,
    /// A ship's owner's lives left (0 for rocks and bullets).
    pub lives: u8,
    /// A ship's owner's score (0 for rocks and bullets).
    pub score: u32,
    /// A ship's ticks of invulnerability left (0 otherwise).
    pub invulnerable_ticks: u16,
}

/// A read-only view of one player.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlayerView {
    /// Slot.
    pub id: PlayerId,
    /// Lives left (a player at 0 is out: a watcher until the next round).
    pub lives: u8,
    /// Score this round (`stats.score`).
    pub score: u32,
    /// The current ship, if alive.
    pub ship: Option<EntityId>,
    /// Ticks until the respawn (0 when alive or out).
    pub respawn_in: u16,
    /// This round's statistics.
    pub stats: RoundStats,
}
