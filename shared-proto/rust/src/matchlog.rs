//! The spectators' input log, `MatchLog` (SPEC §4.6): a stretch of a match's ticks as the inputs
//! that drove it (joins, leaves, button changes), the draw keys revealed at their ticks and state
//! hashes to check against, and once, on a spectator's first chunk, the match config. Enough to
//! re-simulate the match locally from its start; nothing that reveals a tick not yet reached.
//!
//! - [`MatchLog`], [`LogConfig`], [`LogRecord`] ([`LogOp`]), [`LogKey`], [`LogHash`]: the values.
//! - `read_match_log` / `write_match_log` (crate-private): the codec used by `msg`.
//!
//! Every section's ticks are non-decreasing (`BAD_ORDER`) and lie in the chunk's range
//! (`BAD_VALUE`, checked after the section's items): records and keys `from ≤ tick < to`,
//! hashes `from < tick ≤ to`.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    BUTTONS_MASK, LOG_CONFIG_FLAGS_MASK, LOG_FLAGS_MASK, LOG_KEY_BYTES, LOG_OP_BUTTONS,
    LOG_OP_JOIN, LOG_OP_LEAVE, MAX_PLAYERS_PER_MATCH,
};
use crate::error::{DecodeError, EncodeError};
use crate::list::{List, ListItem, read_list};
use crate::welcome::SurfaceCode;

/// The match options a re-simulation needs (`kappa_sim::MatchConfig`, as integers; `lives` and
/// `integrator` are checked by the simulation, not the codec).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogConfig {
    /// The surface.
    pub surface: SurfaceCode,
    /// Bit 0 PvP, bit 1 friendly fire, bit 2 waves; bits 3–7 zero.
    pub flags: u8,
    /// Lives per player.
    pub lives: u8,
    /// The free-body integrator's code (REPLAY.md: 0 exact, 1 VI1, 2 VImid, 3 RK4).
    pub integrator: u8,
    /// PvP round time limit in ticks (0 none).
    pub round_ticks: u32,
    /// PvP round score limit (0 none).
    pub score_limit: u32,
}

/// What a record does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogOp {
    /// The player joins (their ship spawns at once while a round is played).
    Join,
    /// The player leaves.
    Leave,
    /// The player holds these buttons from this tick on (bits 4–7 zero).
    Buttons(u8),
}

/// One input record: applied before the step of its tick, in message order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogRecord {
    /// The tick it applies before.
    pub tick: u32,
    /// The player slot, 0..=15.
    pub slot: u8,
    /// What happens.
    pub op: LogOp,
}

/// One draw key (kappa-sim's `RevealedKey`), published at the tick of its draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogKey {
    /// The tick whose joins or step drew it.
    pub tick: u32,
    /// The draw kind: 1 wave, 2 spawn.
    pub kind: u8,
    /// The draw's number among its kind's.
    pub n: u32,
    /// The key.
    pub key: [u8; LOG_KEY_BYTES],
}

/// The authoritative state hash after `tick` steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogHash {
    /// The world's tick (steps done).
    pub tick: u32,
    /// `kappa-sim`'s `World::state_hash`.
    pub hash: u64,
}

/// `MatchLog` (SPEC §4.6): the log of ticks `from..to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchLog<'a> {
    /// The first tick covered.
    pub from: u32,
    /// The end of the range (exclusive for records and keys, inclusive for hashes); ≥ `from`.
    pub to: u32,
    /// The match config (on a spectator's first chunk).
    pub config: Option<LogConfig>,
    /// ≤ 65 535 input records.
    pub records: List<'a, LogRecord>,
    /// ≤ 255 keys.
    pub keys: List<'a, LogKey>,
    /// ≤ 255 hashes.
    pub hashes: List<'a, LogHash>,
}

/// Smallest record (tick, op), key and hash, in bytes.
const MIN_RECORD_BYTES: usize = 5;
const KEY_ITEM_BYTES: usize = 9 + LOG_KEY_BYTES;
const HASH_ITEM_BYTES: usize = 12;

fn ordered(tick: u32, prev: &mut i64) -> Result<(), DecodeError> {
    if i64::from(tick) < *prev {
        return Err(DecodeError::BadOrder);
    }
    *prev = i64::from(tick);
    Ok(())
}

fn read_record(r: &mut BitReader<'_>, prev: &mut i64) -> Result<LogRecord, DecodeError> {
    let tick = r.read_u32()?;
    ordered(tick, prev)?;
    let op = r.read_u8()?;
    if op & 0x30 != 0 {
        return Err(DecodeError::ReservedBits);
    }
    let slot = op & 0x0F;
    let op = match op >> 6 {
        LOG_OP_JOIN => LogOp::Join,
        LOG_OP_LEAVE => LogOp::Leave,
        LOG_OP_BUTTONS => {
            let b = r.read_u8()?;
            if b & !BUTTONS_MASK != 0 {
                return Err(DecodeError::ReservedBits);
            }
            LogOp::Buttons(b)
        }
        _ => return Err(DecodeError::BadValue),
    };
    Ok(LogRecord { tick, slot, op })
}

fn read_key(r: &mut BitReader<'_>, prev: &mut i64) -> Result<LogKey, DecodeError> {
    let tick = r.read_u32()?;
    ordered(tick, prev)?;
    let kind = r.read_u8()?;
    if !(1..=2).contains(&kind) {
        return Err(DecodeError::BadValue);
    }
    let n = r.read_u32()?;
    let mut key = [0u8; LOG_KEY_BYTES];
    key.copy_from_slice(r.read_bytes(LOG_KEY_BYTES)?);
    Ok(LogKey { tick, kind, n, key })
}

fn read_hash(r: &mut BitReader<'_>, prev: &mut i64) -> Result<LogHash, DecodeError> {
    let tick = r.read_u32()?;
    ordered(tick, prev)?;
    Ok(LogHash {
        tick,
        hash: r.read_u64()?,
    })
}

impl ListItem<'_> for LogRecord {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_record(r, prev)
    }
}
impl ListItem<'_> for LogKey {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_key(r, prev)
    }
}
impl ListItem<'_> for LogHash {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_hash(r, prev)
    }
}

fn read_config(r: &mut BitReader<'_>) -> Result<LogConfig, DecodeError> {
    let surface = SurfaceCode::new(r.read_u8()?).ok_or(DecodeError::BadValue)?;
    let flags = r.read_u8()?;
    if flags & !LOG_CONFIG_FLAGS_MASK != 0 {
        return Err(DecodeError::ReservedBits);
    }
    Ok(LogConfig {
        surface,
        flags,
        lives: r.read_u8()?,
        integrator: r.read_u8()?,
        round_ticks: r.read_u32()?,
        score_limit: r.read_u32()?,
    })
}

/// The range rule of a section: records and keys in `from..to`, hashes in `from+1..=to`.
fn in_range(tick: u32, from: u32, to: u32, hash: bool) -> bool {
    if hash {
        tick > from && tick <= to
    } else {
        tick >= from && tick < to
    }
}

/// Decode the body of a `MatchLog` (after the type byte).
pub(crate) fn read_match_log<'a>(r: &mut BitReader<'a>) -> Result<MatchLog<'a>, DecodeError> {
    let from = r.read_u32()?;
    let to = r.read_u32()?;
    if to < from {
        return Err(DecodeError::BadValue);
    }
    let flags = r.read_u8()?;
    if flags & !LOG_FLAGS_MASK != 0 {
        return Err(DecodeError::ReservedBits);
    }
    let config = if flags & 1 != 0 {
        Some(read_config(r)?)
    } else {
        None
    };
    let count = usize::from(r.read_u16()?);
    if count * MIN_RECORD_BYTES > r.remaining_bytes() {
        return Err(DecodeError::Truncated);
    }
    let records: List<'a, LogRecord> = read_list(r, count, read_record)?;
    if records.iter().any(|x| !in_range(x.tick, from, to, false)) {
        return Err(DecodeError::BadValue);
    }
    let count = usize::from(r.read_u8()?);
    if count * KEY_ITEM_BYTES > r.remaining_bytes() {
        return Err(DecodeError::Truncated);
    }
    let keys: List<'a, LogKey> = read_list(r, count, read_key)?;
    if keys.iter().any(|x| !in_range(x.tick, from, to, false)) {
        return Err(DecodeError::BadValue);
    }
    let count = usize::from(r.read_u8()?);
    if count * HASH_ITEM_BYTES > r.remaining_bytes() {
        return Err(DecodeError::Truncated);
    }
    let hashes: List<'a, LogHash> = read_list(r, count, read_hash)?;
    if hashes.iter().any(|x| !in_range(x.tick, from, to, true)) {
        return Err(DecodeError::BadValue);
    }
    Ok(MatchLog {
        from,
        to,
        config,
        records,
        keys,
        hashes,
    })
}

/// Check a section's order and range as the decoder would.
fn check_ticks(
    ticks: impl Iterator<Item = u32>,
    from: u32,
    to: u32,
    hash: bool,
) -> Result<(), DecodeError> {
    let mut prev = -1i64;
    let mut range_ok = true;
    for t in ticks {
        ordered(t, &mut prev)?;
        range_ok &= in_range(t, from, to, hash);
    }
    if range_ok {
        Ok(())
    } else {
        Err(DecodeError::BadValue)
    }
}

/// Encode the body of a `MatchLog`.
pub(crate) fn write_match_log(w: &mut BitWriter<'_>, m: &MatchLog<'_>) -> Result<(), EncodeError> {
    if m.to < m.from {
        return Err(DecodeError::BadValue.into());
    }
    w.write_u32(m.from)?;
    w.write_u32(m.to)?;
    w.write_u8(u8::from(m.config.is_some()))?;
    if let Some(c) = m.config {
        if c.flags & !LOG_CONFIG_FLAGS_MASK != 0 {
            return Err(DecodeError::ReservedBits.into());
        }
        w.write_u8(c.surface.get())?;
        w.write_u8(c.flags)?;
        w.write_u8(c.lives)?;
        w.write_u8(c.integrator)?;
        w.write_u32(c.round_ticks)?;
        w.write_u32(c.score_limit)?;
    }
    let count = u16::try_from(m.records.len()).map_err(|_| DecodeError::BadCount)?;
    w.write_u16(count)?;
    for x in &m.records {
        if usize::from(x.slot) >= MAX_PLAYERS_PER_MATCH {
            return Err(DecodeError::BadValue.into());
        }
        w.write_u32(x.tick)?;
        match x.op {
            LogOp::Join => w.write_u8(LOG_OP_JOIN << 6 | x.slot)?,
            LogOp::Leave => w.write_u8(LOG_OP_LEAVE << 6 | x.slot)?,
            LogOp::Buttons(b) => {
                if b & !BUTTONS_MASK != 0 {
                    return Err(DecodeError::ReservedBits.into());
                }
                w.write_u8(LOG_OP_BUTTONS << 6 | x.slot)?;
                w.write_u8(b)?;
            }
        }
    }
    check_ticks(m.records.iter().map(|x| x.tick), m.from, m.to, false)?;
    let count = u8::try_from(m.keys.len()).map_err(|_| DecodeError::BadCount)?;
    w.write_u8(count)?;
    for k in &m.keys {
        if !(1..=2).contains(&k.kind) {
            return Err(DecodeError::BadValue.into());
        }
        w.write_u32(k.tick)?;
        w.write_u8(k.kind)?;
        w.write_u32(k.n)?;
        w.write_bytes(&k.key)?;
    }
    check_ticks(m.keys.iter().map(|x| x.tick), m.from, m.to, false)?;
    let count = u8::try_from(m.hashes.len()).map_err(|_| DecodeError::BadCount)?;
    w.write_u8(count)?;
    for h in &m.hashes {
        w.write_u32(h.tick)?;
        w.write_u64(h.hash)?;
    }
    Ok(check_ticks(
        m.hashes.iter().map(|x| x.tick),
        m.from,
        m.to,
        true,
    )?)
}
