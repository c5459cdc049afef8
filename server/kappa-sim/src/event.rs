//! Events: what happened in a step, for the protocol (and the client's sounds and effects),
//! round boundaries and results included, so replays re-create them.

use crate::entity::{EntityId, EntityKind};
use crate::input::PlayerId;
use crate::round::{RoundEndReason, RoundStats};

/// Why an entity left the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DestroyCause {
    /// A bullet travelled its full range.
    Expired,
    /// Hit by (or hit) something; see the accompanying [`Event::Split`] / [`Event::Died`].
    Hit,
    /// Its player left the match.
    Left,
    /// The round ended and the next one cleared the field.
    RoundOver,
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
    /// A round ended; the results phase starts. One [`Event::Standing`] per player follows,
    /// best first.
    RoundEnded {
        /// The round, from 1.
        round: u32,
        /// Why it ended.
        reason: RoundEndReason,
        /// The survivor for [`RoundEndReason::LastAlive`], else the best-ranked player (`None`
        /// if nobody was in the match).
        winner: Option<PlayerId>,
        /// How many [`Event::Standing`]s follow.
        players: u8,
    },
    /// One player's place and statistics in a round that just ended (after its
    /// [`Event::RoundEnded`]). Ranked by score, then kills, then fewer deaths, then player id.
    Standing {
        /// The round.
        round: u32,
        /// Place, from 1.
        rank: u8,
        /// Who.
        player: PlayerId,
        /// Their round statistics.
        stats: RoundStats,
    },
    /// A round started (round 1 in the match's first step; later ones after a results phase,
    /// before the field is re-populated: the ships' and the wave's events follow).
    RoundStarted {
        /// The round, from 1.
        round: u32,
    },
}
