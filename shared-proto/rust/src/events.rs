//! The events of an `Events` message (SPEC §4.5): [`Event`], [`EntityKind`], and their codec.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    DEATH_BY_ROCK, ENTITY_BULLET, ENTITY_ROCK, ENTITY_SHIP, EVENT_DEATH, EVENT_DESTROY,
    EVENT_SCORE, EVENT_SPAWN, EVENT_SPLIT, EVENT_WAVE,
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
    }
}
