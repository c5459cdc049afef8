//! The events of an `Events` message (SPEC §4.5): [`Event`], [`EntityKind`], the round
//! vocabulary ([`RoundEnd`], [`RoundStats`]), their codec and their encoded sizes.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    DEATH_BY_ROCK, ENTITY_BULLET, ENTITY_ROCK, ENTITY_SHIP, EVENT_DEATH, EVENT_DESTROY,
    EVENT_ROUND_ENDED, EVENT_ROUND_STARTED, EVENT_SCORE, EVENT_SPAWN, EVENT_SPLIT, EVENT_STANDING,
    EVENT_WAVE, ROUND_END_ALL_OUT, ROUND_END_LAST_ALIVE, ROUND_END_SCORE_LIMIT,
    ROUND_END_TIME_LIMIT, ROUND_NO_WINNER,
};
use crate::error::{DecodeError, EncodeError};
use crate::fields::check_slot;
use crate::list::ListItem;

/// `entity_kind` of a `Spawn` event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EntityKind {
    /// 0.
    Ship,
    /// 1.
    Rock,
    /// 2.
    Bullet,
}

impl EntityKind {
    /// The wire value.
    #[inline]
    #[must_use]
    pub const fn to_u8(self) -> u8 {
        match self {
            Self::Ship => ENTITY_SHIP,
            Self::Rock => ENTITY_ROCK,
            Self::Bullet => ENTITY_BULLET,
        }
    }

    /// From the wire value; `None` for 3 and above.
    #[inline]
    #[must_use]
    pub const fn from_u8(v: u8) -> Option<Self> {
        match v {
            ENTITY_SHIP => Some(Self::Ship),
            ENTITY_ROCK => Some(Self::Rock),
            ENTITY_BULLET => Some(Self::Bullet),
            _ => None,
        }
    }
}

/// `reason` of a `RoundEnded` event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoundEnd {
    /// 0: every player is out of lives.
    AllOut,
    /// 1: one player is left with lives (PvP).
    LastAlive,
    /// 2: a score reached the score limit (PvP).
    ScoreLimit,
    /// 3: the round's time limit was reached (PvP).
    TimeLimit,
}

impl RoundEnd {
    /// The wire value.
    #[inline]
    #[must_use]
    pub const fn to_u8(self) -> u8 {
        match self {
            Self::AllOut => ROUND_END_ALL_OUT,
            Self::LastAlive => ROUND_END_LAST_ALIVE,
            Self::ScoreLimit => ROUND_END_SCORE_LIMIT,
            Self::TimeLimit => ROUND_END_TIME_LIMIT,
        }
    }

    /// From the wire value; `None` for 4 and above.
    #[inline]
    #[must_use]
    pub const fn from_u8(v: u8) -> Option<Self> {
        match v {
            ROUND_END_ALL_OUT => Some(Self::AllOut),
            ROUND_END_LAST_ALIVE => Some(Self::LastAlive),
            ROUND_END_SCORE_LIMIT => Some(Self::ScoreLimit),
            ROUND_END_TIME_LIMIT => Some(Self::TimeLimit),
            _ => None,
        }
    }
}

/// A player's statistics for one round, as a `Standing` event carries them (each a `u32`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct RoundStats {
    /// Points this round.
    pub score: u32,
    /// Rocks destroyed by the player's bullets: large, medium, small.
    pub rocks: [u32; 3],
    /// Other players' ships destroyed by the player's bullets.
    pub kills: u32,
    /// The player's ships destroyed.
    pub deaths: u32,
    /// Bullets fired.
    pub shots: u32,
    /// Bullets that hit a rock or a ship.
    pub hits: u32,
    /// Ticks played with a ship.
    pub ticks_alive: u32,
    /// Crossings of glued edges whose deck map keeps orientation.
    pub crossings: u32,
    /// Crossings of glued edges whose deck map reverses orientation (RP²'s rim).
    pub mirrored_crossings: u32,
}

impl RoundStats {
    /// The fields in wire order.
    const fn wire(&self) -> [u32; 11] {
        [
            self.score,
            self.rocks[0],
            self.rocks[1],
            self.rocks[2],
            self.kills,
            self.deaths,
            self.shots,
            self.hits,
            self.ticks_alive,
            self.crossings,
            self.mirrored_crossings,
        ]
    }

    /// From the fields in wire order.
    const fn from_wire(v: [u32; 11]) -> Self {
        Self {
            score: v[0],
            rocks: [v[1], v[2], v[3]],
            kills: v[4],
            deaths: v[5],
            shots: v[6],
            hits: v[7],
            ticks_alive: v[8],
            crossings: v[9],
            mirrored_crossings: v[10],
        }
    }
}

/// One event of an `Events` message (SPEC §4.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Event {
    /// 1: an entity appeared.
    Spawn {
        /// Entity id.
        id: u32,
        /// What it is.
        kind: EntityKind,
    },
    /// 2: an entity was destroyed.
    Destroy {
        /// Entity id.
        id: u32,
    },
    /// 3: a rock split into `a` and `b`.
    Split {
        /// The rock that split.
        parent: u32,
        /// First child.
        a: u32,
        /// Second child.
        b: u32,
    },
    /// 4: a ship died.
    Death {
        /// The dead player's slot (0..=15).
        slot: u8,
        /// The killer's slot, or [`DEATH_BY_ROCK`].
        by: u8,
    },
    /// 5: a score changed.
    Score {
        /// Slot (0..=15).
        slot: u8,
        /// The new score.
        score: u32,
    },
    /// 6: a wave started.
    Wave {
        /// Wave number.
        number: u16,
    },
    /// 7: a round started (its ships' and wave's events follow).
    RoundStarted {
        /// The round, from 1.
        round: u16,
    },
    /// 8: a round ended; the results phase starts and its `Standing`s follow, best first.
    RoundEnded {
        /// The round.
        round: u16,
        /// Why it ended.
        reason: RoundEnd,
        /// The winner's slot, or [`ROUND_NO_WINNER`].
        winner: u8,
        /// Ticks until the next round starts.
        next_in_ticks: u16,
    },
    /// 9: one player's place and statistics in the round that just ended.
    Standing {
        /// The round.
        round: u16,
        /// Place, from 1.
        rank: u8,
        /// The player's slot (0..=15).
        slot: u8,
        /// Their round statistics.
        stats: RoundStats,
    },
}

impl Event {
    /// The encoded size in bytes (kind byte included).
    #[must_use]
    pub const fn wire_len(&self) -> usize {
        match self {
            Self::Spawn { .. } => 6,
            Self::Destroy { .. } => 5,
            Self::Split { .. } => 13,
            Self::Death { .. } | Self::Wave { .. } | Self::RoundStarted { .. } => 3,
            Self::Score { .. } => 6,
            Self::RoundEnded { .. } => 7,
            Self::Standing { .. } => 5 + 4 * 11,
        }
    }
}

/// The smallest event (`Death`, `Wave`): kind + 2 bytes.
pub(crate) const MIN_EVENT_BYTES: usize = 3;

pub(crate) fn read_event(r: &mut BitReader<'_>, _: &mut i64) -> Result<Event, DecodeError> {
    Ok(match r.read_u8()? {
        EVENT_SPAWN => {
            let id = r.read_u32()?;
            let kind = EntityKind::from_u8(r.read_u8()?).ok_or(DecodeError::BadValue)?;
            Event::Spawn { id, kind }
        }
        EVENT_DESTROY => Event::Destroy { id: r.read_u32()? },
        EVENT_SPLIT => Event::Split {
            parent: r.read_u32()?,
            a: r.read_u32()?,
            b: r.read_u32()?,
        },
        EVENT_DEATH => {
            let slot = check_slot(r.read_u8()?)?;
            let by = r.read_u8()?;
            if by != DEATH_BY_ROCK {
                check_slot(by)?;
            }
            Event::Death { slot, by }
        }
        EVENT_SCORE => Event::Score {
            slot: check_slot(r.read_u8()?)?,
            score: r.read_u32()?,
        },
        EVENT_WAVE => Event::Wave {
            number: r.read_u16()?,
        },
        EVENT_ROUND_STARTED => Event::RoundStarted {
            round: r.read_u16()?,
        },
        EVENT_ROUND_ENDED => {
            let round = r.read_u16()?;
            let reason = RoundEnd::from_u8(r.read_u8()?).ok_or(DecodeError::BadValue)?;
            let winner = r.read_u8()?;
            if winner != ROUND_NO_WINNER {
                check_slot(winner)?;
            }
            Event::RoundEnded {
                round,
                reason,
                winner,
                next_in_ticks: r.read_u16()?,
            }
        }
        EVENT_STANDING => {
            let round = r.read_u16()?;
            let rank = r.read_u8()?;
            if rank == 0 {
                return Err(DecodeError::BadValue);
            }
            let slot = check_slot(r.read_u8()?)?;
            let mut v = [0u32; 11];
            for x in &mut v {
                *x = r.read_u32()?;
            }
            Event::Standing {
                round,
                rank,
                slot,
                stats: RoundStats::from_wire(v),
            }
        }
        _ => return Err(DecodeError::BadValue),
    })
}

impl ListItem<'_> for Event {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_event(r, prev)
    }
}

pub(crate) fn write_event(w: &mut BitWriter<'_>, e: Event) -> Result<(), EncodeError> {
    match e {
        Event::Spawn { id, kind } => {
            w.write_u8(EVENT_SPAWN)?;
            w.write_u32(id)?;
            w.write_u8(kind.to_u8())
        }
        Event::Destroy { id } => {
            w.write_u8(EVENT_DESTROY)?;
            w.write_u32(id)
        }
        Event::Split { parent, a, b } => {
            w.write_u8(EVENT_SPLIT)?;
            w.write_u32(parent)?;
            w.write_u32(a)?;
            w.write_u32(b)
        }
        Event::Death { slot, by } => {
            check_slot(slot)?;
            if by != DEATH_BY_ROCK {
                check_slot(by)?;
            }
            w.write_u8(EVENT_DEATH)?;
            w.write_u8(slot)?;
            w.write_u8(by)
        }
        Event::Score { slot, score } => {
            check_slot(slot)?;
            w.write_u8(EVENT_SCORE)?;
            w.write_u8(slot)?;
            w.write_u32(score)
        }
        Event::Wave { number } => {
            w.write_u8(EVENT_WAVE)?;
            w.write_u16(number)
        }
        Event::RoundStarted { round } => {
            w.write_u8(EVENT_ROUND_STARTED)?;
            w.write_u16(round)
        }
        Event::RoundEnded {
            round,
            reason,
            winner,
            next_in_ticks,
        } => {
            if winner != ROUND_NO_WINNER {
                check_slot(winner)?;
            }
            w.write_u8(EVENT_ROUND_ENDED)?;
            w.write_u16(round)?;
            w.write_u8(reason.to_u8())?;
            w.write_u8(winner)?;
            w.write_u16(next_in_ticks)
        }
        Event::Standing {
            round,
            rank,
            slot,
            stats,
        } => {
            check_slot(slot)?;
            if rank == 0 {
                return Err(DecodeError::BadValue.into());
            }
            w.write_u8(EVENT_STANDING)?;
            w.write_u16(round)?;
            w.write_u8(rank)?;
            w.write_u8(slot)?;
            for x in stats.wire() {
                w.write_u32(x)?;
            }
            Ok(())
        }
    }
}
