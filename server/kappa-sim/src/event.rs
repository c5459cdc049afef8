//! Events: what happened in a step, for the protocol (and the client's sounds and effects).

use crate::entity::{EntityId, EntityKind};
use crate::input::PlayerId;

/// Why an entity left the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DestroyCause {
    /// A bullet travelled its full range.
    Expired,
    /// Hit by (or hit) something; see the accompanying [`Event::Split`] / [`Event::Died`].
    Hit,
    /// Its player left the match.
    Left,
}

/// What killed a ship.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Killer {
    /// Rammed a rock.
    Rock(EntityId),
    /// Shot by a player's bullet (possibly its own, with friendly fire).
    Bullet {
        /// The bullet.
        bullet: EntityId,
        /// Who fired it.
        owner: PlayerId,
    },
    /// Rammed another ship (PvP).
    Ship(EntityId),
}

/// One thing that happened. A step reports, in order, the joins and leaves since the last step
/// and then the step's own events.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Event {
    /// A player joined.
    PlayerJoined {
        /// Who.
        player: PlayerId,
    },
    /// A player left (their ship and bullets are destroyed with [`DestroyCause::Left`]).
    PlayerLeft {
        /// Who.
        player: PlayerId,
    },
    /// An entity appeared.
    Spawned {
        /// Its id.
        id: EntityId,
        /// What it is.
        kind: EntityKind,
        /// The owner of a ship or bullet.
        owner: Option<PlayerId>,
    },
    /// An entity was removed.
    Destroyed {
        /// Its id.
        id: EntityId,
        /// Why.
        cause: DestroyCause,
    },
    /// A rock split into two (their [`Event::Spawned`] follow).
    Split {
        /// The destroyed rock.
        parent: EntityId,
        /// The two new rocks.
        children: [EntityId; 2],
    },
    /// A ship was destroyed and its player lost a life.
    Died {
        /// Whose ship.
        player: PlayerId,
        /// The ship.
        ship: EntityId,
        /// What killed it.
        killer: Killer,
        /// Lives left after this death.
        lives_left: u8,
    },
    /// A player scored.
    Scored {
        /// Who.
        player: PlayerId,
        /// Points gained.
        points: u32,
        /// New total.
        total: u32,
    },
    /// A new wave of rocks started.
    WaveStarted {
        /// Wave number, from 1.
        wave: u32,
    },
}
