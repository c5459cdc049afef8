//! Snapshots at the integer level (SPEC §4.2–4.3): the byte header and the five bit-stream
//! sections of records, each record's motion (`crate::motion`) either absolute or residual.
//!
//! - [`SnapshotHeader`], [`Snapshot`] and the records [`ShipRecord`], [`RockRecord`],
//!   [`BulletRecord`], [`PlayerRecord`] (with [`RockSize`]).
//! - The record codecs in SPEC §4.3 field order, and the section/message codecs used by `msg`
//!   and `parts`.
//!
//! Turning floats into these integers (quantization) and predicting residual bases (SPEC §6.3)
//! is `kappa-net`'s layer, above this one.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    BUTTONS_BITS, KEYFRAME_BASELINE, LIVES_BITS, MAX_PLAYERS_PER_MATCH, OWNER_BITS, ROCK_LARGE,
    ROCK_MEDIUM, ROCK_SMALL, SHIP_FLAGS_BITS, SHIP_FLAGS_MASK, SIZE_BITS, SLOT_BITS,
    SNAPSHOT_FLAG_HASH, SNAPSHOT_FLAG_MORE_PARTS, SNAPSHOT_FLAGS_MASK,
};
use crate::error::{DecodeError, EncodeError};
use crate::list::{List, ListItem, ReadFn, read_list};
pub use crate::motion::{BodyMotion, ShipMotion};
use crate::motion::{read_body_motion, read_ship_motion, write_body_motion, write_ship_motion};

/// The byte header of a snapshot (and of each of its parts).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SnapshotHeader {
    /// The snapshot's tick T.
    pub tick: u32,
    /// The baseline tick B of a delta; [`KEYFRAME_BASELINE`] for a keyframe.
    pub baseline: u32,
    /// `flags` bit 1: more parts follow.
    pub more_parts: bool,
    /// This part's number, 0 first.
    pub part: u8,
    /// `flags` bit 0: the `kappa-sim` state hash at T; only in part 0.
    pub hash: Option<u64>,
    /// CRC-32/ISO-HDLC of the canonical encoding of the table T (SPEC §6.4, [`crate::table_crc`]).
    pub table_crc: u32,
    /// The newest input tick applied for the receiver's ship (0 for spectators).
    pub input_ack: u32,
}

impl SnapshotHeader {
    /// Whether this is a keyframe (`baseline == 0xFFFF_FFFF`).
    #[inline]
    #[must_use]
    pub const fn is_keyframe(&self) -> bool {
        self.baseline == KEYFRAME_BASELINE
    }

    /// The encoded size in bytes, message type included: 19, or 27 with a hash.
    #[inline]
    #[must_use]
    pub const fn encoded_len(&self) -> usize {
        if self.hash.is_some() { 27 } else { 19 }
    }
}

/// `size` of a rock.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RockSize {
    /// 0.
    Small,
    /// 1.
    Medium,
    /// 2.
    Large,
}

impl RockSize {
    /// The wire value.
    #[inline]
    #[must_use]
    pub const fn to_u8(self) -> u8 {
        match self {
            Self::Small => ROCK_SMALL,
            Self::Medium => ROCK_MEDIUM,
            Self::Large => ROCK_LARGE,
        }
    }

    /// From the wire value; `None` for 3.
    #[inline]
    #[must_use]
    pub const fn from_u8(v: u8) -> Option<Self> {
        match v {
            ROCK_SMALL => Some(Self::Small),
            ROCK_MEDIUM => Some(Self::Medium),
            ROCK_LARGE => Some(Self::Large),
            _ => None,
        }
    }
}

/// Section 1: a ship's reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ShipRecord {
    /// Entity id (ascending within the section).
    pub id: u32,
    /// The owner's slot, 0..=15.
    pub slot: u8,
    /// Bit 0 invulnerable; bit 1 reserved (0).
    pub flags: u8,
    /// The buttons held from the anchor on (4 bits).
    pub buttons: u8,
    /// Snapshot intervals since the anchor tick.
    pub age: u32,
    /// Pose and velocity.
    pub motion: ShipMotion,
}

/// Section 2: a rock's reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RockRecord {
    /// Entity id.
    pub id: u32,
    /// Size class.
    pub size: RockSize,
    /// Snapshot intervals since the anchor tick.
    pub age: u32,
    /// Pose and speed.
    pub motion: BodyMotion,
}

/// Section 3: a bullet's reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BulletRecord {
    /// Entity id.
    pub id: u32,
    /// The shooter's slot, 0..=15.
    pub owner: u8,
    /// Snapshot intervals since the anchor tick.
    pub age: u32,
    /// Pose and speed.
    pub motion: BodyMotion,
}

/// Section 5: a player record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PlayerRecord {
    /// 0..=15, strictly ascending within the section.
    pub slot: u8,
    /// 0..=7.
    pub lives: u8,
    /// Whether the ship is in play.
    pub alive: bool,
    /// Points scored so far in the match.
    pub score: u32,
}

/// A snapshot message (one part of a snapshot that was split, SPEC §4.4).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Snapshot<'a> {
    /// The byte header.
    pub header: SnapshotHeader,
    /// Section 1, ids ascending; at most 16.
    pub ships: List<'a, ShipRecord>,
    /// Section 2, ids ascending.
    pub rocks: List<'a, RockRecord>,
    /// Section 3, ids ascending.
    pub bullets: List<'a, BulletRecord>,
    /// Section 4: ids removed since the baseline, ascending; empty in a keyframe.
    pub removed: List<'a, u32>,
    /// Section 5, slots ascending; at most 16.
    pub players: List<'a, PlayerRecord>,
}

impl Default for SnapshotHeader {
    fn default() -> Self {
        Self {
            tick: 0,
            baseline: KEYFRAME_BASELINE,
            more_parts: false,
            part: 0,
            hash: None,
            table_crc: 0,
            input_ack: 0,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Fields

fn read_id(r: &mut BitReader<'_>, prev: &mut i64) -> Result<u32, DecodeError> {
    let gap = r.read_ue()?;
    // gap ≤ 2³³ − 2 and prev ≤ 2³² − 1: no overflow in i64.
    let id = *prev + 1 + gap.cast_signed();
    let id32 = u32::try_from(id).map_err(|_| DecodeError::BadValue)?;
    *prev = id;
    Ok(id32)
}

fn write_id(w: &mut BitWriter<'_>, id: u32, prev: &mut i64) -> Result<(), EncodeError> {
    let id = i64::from(id);
    if id <= *prev {
        return Err(DecodeError::BadOrder.into());
    }
    w.write_ue((id - *prev - 1).cast_unsigned())?;
    *prev = id;
    Ok(())
}

/// Reads the mode bit; `true` for residual, rejected in a keyframe.
fn read_mode<const KEYFRAME: bool>(r: &mut BitReader<'_>) -> Result<bool, DecodeError> {
    let residual = r.read_bit()?;
    if residual && KEYFRAME {
        return Err(DecodeError::BadValue);
    }
    Ok(residual)
}

fn read_u32_ue(r: &mut BitReader<'_>) -> Result<u32, DecodeError> {
    u32::try_from(r.read_ue()?).map_err(|_| DecodeError::BadValue)
}

fn small(r: &mut BitReader<'_>, n: u32) -> Result<u8, DecodeError> {
    // n ≤ 8 here.
    r.read_bits(n).map(|v| v as u8)
}

// ---------------------------------------------------------------------------------------------
// Records (field order: SPEC §4.3)

fn read_ship<const KEYFRAME: bool>(
    r: &mut BitReader<'_>,
    prev: &mut i64,
) -> Result<ShipRecord, DecodeError> {
    let id = read_id(r, prev)?;
    let residual = read_mode::<KEYFRAME>(r)?;
    let slot = small(r, SLOT_BITS)?;
    let flags = small(r, SHIP_FLAGS_BITS)?;
    if flags & !SHIP_FLAGS_MASK != 0 {
        return Err(DecodeError::ReservedBits);
    }
    let buttons = small(r, BUTTONS_BITS)?;
    let age = read_u32_ue(r)?;
    let motion = read_ship_motion(r, residual)?;
    Ok(ShipRecord {
        id,
        slot,
        flags,
        buttons,
        age,
        motion,
    })
}

fn write_ship(
    w: &mut BitWriter<'_>,
    s: &ShipRecord,
    prev: &mut i64,
    keyframe: bool,
) -> Result<(), EncodeError> {
    if usize::from(s.slot) >= MAX_PLAYERS_PER_MATCH || s.buttons >= 1 << BUTTONS_BITS {
        return Err(DecodeError::BadValue.into());
    }
    if s.flags & !SHIP_FLAGS_MASK != 0 {
        return Err(DecodeError::ReservedBits.into());
    }
    write_id(w, s.id, prev)?;
    let residual = s.motion.is_residual();
    if residual && keyframe {
        return Err(DecodeError::BadValue.into());
    }
    w.write_bit(residual)?;
    w.write_bits(u64::from(s.slot), SLOT_BITS)?;
    w.write_bits(u64::from(s.flags), SHIP_FLAGS_BITS)?;
    w.write_bits(u64::from(s.buttons), BUTTONS_BITS)?;
    w.write_ue(u64::from(s.age))?;
    write_ship_motion(w, &s.motion)
}

fn read_rock<const KEYFRAME: bool>(
    r: &mut BitReader<'_>,
    prev: &mut i64,
) -> Result<RockRecord, DecodeError> {
    let id = read_id(r, prev)?;
    let residual = read_mode::<KEYFRAME>(r)?;
    let size = RockSize::from_u8(small(r, SIZE_BITS)?).ok_or(DecodeError::BadValue)?;
    let age = read_u32_ue(r)?;
    let motion = read_body_motion(r, residual)?;
    Ok(RockRecord {
        id,
        size,
        age,
        motion,
    })
}

fn write_rock(
    w: &mut BitWriter<'_>,
    s: &RockRecord,
    prev: &mut i64,
    keyframe: bool,
) -> Result<(), EncodeError> {
    write_id(w, s.id, prev)?;
    let residual = s.motion.is_residual();
    if residual && keyframe {
        return Err(DecodeError::BadValue.into());
    }
    w.write_bit(residual)?;
    w.write_bits(u64::from(s.size.to_u8()), SIZE_BITS)?;
    w.write_ue(u64::from(s.age))?;
    write_body_motion(w, &s.motion)
}

fn read_bullet<const KEYFRAME: bool>(
    r: &mut BitReader<'_>,
    prev: &mut i64,
) -> Result<BulletRecord, DecodeError> {
    let id = read_id(r, prev)?;
    let residual = read_mode::<KEYFRAME>(r)?;
    let owner = small(r, OWNER_BITS)?;
    let age = read_u32_ue(r)?;
    let motion = read_body_motion(r, residual)?;
    Ok(BulletRecord {
        id,
        owner,
        age,
        motion,
    })
}

fn write_bullet(
    w: &mut BitWriter<'_>,
    s: &BulletRecord,
    prev: &mut i64,
    keyframe: bool,
) -> Result<(), EncodeError> {
    if usize::from(s.owner) >= MAX_PLAYERS_PER_MATCH {
        return Err(DecodeError::BadValue.into());
    }
    write_id(w, s.id, prev)?;
    let residual = s.motion.is_residual();
    if residual && keyframe {
        return Err(DecodeError::BadValue.into());
    }
    w.write_bit(residual)?;
    w.write_bits(u64::from(s.owner), OWNER_BITS)?;
    w.write_ue(u64::from(s.age))?;
    write_body_motion(w, &s.motion)
}

fn read_removed(r: &mut BitReader<'_>, prev: &mut i64) -> Result<u32, DecodeError> {
    read_id(r, prev)
}

fn write_removed(
    w: &mut BitWriter<'_>,
    id: &u32,
    prev: &mut i64,
    _keyframe: bool,
) -> Result<(), EncodeError> {
    write_id(w, *id, prev)
}

fn read_player(r: &mut BitReader<'_>, prev: &mut i64) -> Result<PlayerRecord, DecodeError> {
    let slot = small(r, SLOT_BITS)?;
    if i64::from(slot) <= *prev {
        return Err(DecodeError::BadOrder);
    }
    *prev = i64::from(slot);
    let lives = small(r, LIVES_BITS)?;
    let alive = r.read_bit()?;
    let score = read_u32_ue(r)?;
    Ok(PlayerRecord {
        slot,
        lives,
        alive,
        score,
    })
}

fn write_player(
    w: &mut BitWriter<'_>,
    p: &PlayerRecord,
    prev: &mut i64,
    _keyframe: bool,
) -> Result<(), EncodeError> {
    if usize::from(p.slot) >= MAX_PLAYERS_PER_MATCH || p.lives >= 1 << LIVES_BITS {
        return Err(DecodeError::BadValue.into());
    }
    if i64::from(p.slot) <= *prev {
        return Err(DecodeError::BadOrder.into());
    }
    *prev = i64::from(p.slot);
    w.write_bits(u64::from(p.slot), SLOT_BITS)?;
    w.write_bits(u64::from(p.lives), LIVES_BITS)?;
    w.write_bit(p.alive)?;
    w.write_ue(u64::from(p.score))
}

impl ListItem<'_> for ShipRecord {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_ship::<false>(r, prev)
    }
}
impl ListItem<'_> for RockRecord {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_rock::<false>(r, prev)
    }
}
impl ListItem<'_> for BulletRecord {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_bullet::<false>(r, prev)
    }
}
/// The ids of the `removed` section.
impl ListItem<'_> for u32 {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_removed(r, prev)
    }
}
impl ListItem<'_> for PlayerRecord {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_player(r, prev)
    }
}

/// Writes one item of a section: `(writer, item, previous id or slot, keyframe)`.
pub(crate) type WriteFn<T> = fn(&mut BitWriter<'_>, &T, &mut i64, bool) -> Result<(), EncodeError>;

/// The five sections' writers, in order, for the part splitter.
pub(crate) const WRITE_SHIP: WriteFn<ShipRecord> = write_ship;
pub(crate) const WRITE_ROCK: WriteFn<RockRecord> = write_rock;
pub(crate) const WRITE_BULLET: WriteFn<BulletRecord> = write_bullet;
pub(crate) const WRITE_REMOVED: WriteFn<u32> = write_removed;
pub(crate) const WRITE_PLAYER: WriteFn<PlayerRecord> = write_player;

// ---------------------------------------------------------------------------------------------
// Sections and the whole message

fn read_section<'a, T: ListItem<'a>>(
    r: &mut BitReader<'a>,
    limit: Option<u64>,
    read: ReadFn<'a, T>,
) -> Result<List<'a, T>, DecodeError> {
    let count = r.read_ue()?;
    if limit.is_some_and(|l| count > l) {
        return Err(DecodeError::BadCount);
    }
    // Every item takes at least one bit: a cheap bound before any item is parsed.
    if count > r.remaining_bits() as u64 {
        return Err(DecodeError::Truncated);
    }
    // ≤ remaining bits, so it fits usize.
    read_list(r, count as usize, read)
}

/// Parse a snapshot after its type byte, up to and including the padding check.
pub(crate) fn read_snapshot<'a>(r: &mut BitReader<'a>) -> Result<Snapshot<'a>, DecodeError> {
    let tick = r.read_u32()?;
    let baseline = r.read_u32()?;
    let flags = r.read_u8()?;
    if flags & !SNAPSHOT_FLAGS_MASK != 0 {
        return Err(DecodeError::ReservedBits);
    }
    let part = r.read_u8()?;
    let hash = if flags & SNAPSHOT_FLAG_HASH != 0 {
        if part != 0 {
            return Err(DecodeError::BadValue);
        }
        Some(r.read_u64()?)
    } else {
        None
    };
    let table_crc = r.read_u32()?;
    let input_ack = r.read_u32()?;
    let header = SnapshotHeader {
        tick,
        baseline,
        more_parts: flags & SNAPSHOT_FLAG_MORE_PARTS != 0,
        part,
        hash,
        table_crc,
        input_ack,
    };
    let keyframe = header.is_keyframe();
    let max_players = Some(MAX_PLAYERS_PER_MATCH as u64);
    let ships = if keyframe {
        read_section(r, max_players, read_ship::<true>)?
    } else {
        read_section(r, max_players, read_ship::<false>)?
    };
    let rocks = if keyframe {
        read_section(r, None, read_rock::<true>)?
    } else {
        read_section(r, None, read_rock::<false>)?
    };
    let bullets = if keyframe {
        read_section(r, None, read_bullet::<true>)?
    } else {
        read_section(r, None, read_bullet::<false>)?
    };
    let removed = read_section(r, if keyframe { Some(0) } else { None }, read_removed)?;
    let players = read_section(r, max_players, read_player)?;
    r.finish_bits()?;
    Ok(Snapshot {
        header,
        ships,
        rocks,
        bullets,
        removed,
        players,
    })
}

/// Write the header (after the type byte).
pub(crate) fn write_header(w: &mut BitWriter<'_>, h: &SnapshotHeader) -> Result<(), EncodeError> {
    if h.hash.is_some() && h.part != 0 {
        return Err(DecodeError::BadValue.into());
    }
    let mut flags = 0u8;
    if h.hash.is_some() {
        flags |= SNAPSHOT_FLAG_HASH;
    }
    if h.more_parts {
        flags |= SNAPSHOT_FLAG_MORE_PARTS;
    }
    w.write_u32(h.tick)?;
    w.write_u32(h.baseline)?;
    w.write_u8(flags)?;
    w.write_u8(h.part)?;
    if let Some(hash) = h.hash {
        w.write_u64(hash)?;
    }
    w.write_u32(h.table_crc)?;
    w.write_u32(h.input_ack)
}

/// Write a section's count and items.
pub(crate) fn write_section<T>(
    w: &mut BitWriter<'_>,
    items: impl ExactSizeIterator<Item = T>,
    limit: Option<usize>,
    keyframe: bool,
    write: WriteFn<T>,
) -> Result<(), EncodeError> {
    let n = items.len();
    if limit.is_some_and(|l| n > l) {
        return Err(DecodeError::BadCount.into());
    }
    w.write_ue(n as u64)?;
    let mut prev = -1;
    for item in items {
        write(w, &item, &mut prev, keyframe)?;
    }
    Ok(())
}

/// Write a whole snapshot (after the type byte).
pub(crate) fn write_snapshot(w: &mut BitWriter<'_>, s: &Snapshot<'_>) -> Result<(), EncodeError> {
    write_header(w, &s.header)?;
    let kf = s.header.is_keyframe();
    write_section(
        w,
        s.ships.iter(),
        Some(MAX_PLAYERS_PER_MATCH),
        kf,
        write_ship,
    )?;
    write_section(w, s.rocks.iter(), None, kf, write_rock)?;
    write_section(w, s.bullets.iter(), None, kf, write_bullet)?;
    write_section(
        w,
        s.removed.iter(),
        if kf { Some(0) } else { None },
        kf,
        write_removed,
    )?;
    write_section(
        w,
        s.players.iter(),
        Some(MAX_PLAYERS_PER_MATCH),
        kf,
        write_player,
    )
}
