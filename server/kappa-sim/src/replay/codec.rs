//! The byte format of `REPLAY.md` (version 4; version 3 read too): the header, the frames
//! (check and end) and the records in them (inputs and names). [`FrameWriter`] encodes (for
//! [`super::Recorder`]'s stream and [`super::Replay::to_bytes`] alike, so both give the same
//! bytes); [`parse_prefix`] decodes, never panicking, stopping at a torn last frame. The flag
//! and op codes are shared with the live log (`crate::livelog`).

use kappa_geom::SurfaceKind;
use xxhash_rust::xxh3::xxh3_64;

use super::error::{Field, Inconsistency, ReplayError};
use super::names::valid_name;
use super::{
    Action, CHECKSUM_BYTES, FORMAT_VERSION, FRAME_CHECK, FRAME_END, HEADER_BYTES, MAGIC,
    MAX_FRAME_BYTES, MAX_NAME_BYTES, MAX_REPLAY_TICKS, OLDEST_READ_VERSION, PlayerName, Record,
    Replay,
};
use crate::bytes::Reader;
use crate::config::{MAX_LIVES, MAX_PLAYERS, MatchConfig};
use crate::input::{Buttons, PlayerId};
use crate::integrate::Integrator;

/// Header flag: PvP (here and in the live log's header).
pub(crate) const FLAG_PVP: u8 = 1;
/// Header flag: friendly fire.
pub(crate) const FLAG_FRIENDLY_FIRE: u8 = 2;
/// Header flag: waves.
pub(crate) const FLAG_WAVES: u8 = 4;

/// Record kind (an op byte's bits 6–7): a join (here and in the live log).
pub(crate) const OP_JOIN: u8 = 0;
/// Record kind: a leave.
pub(crate) const OP_LEAVE: u8 = 1;
/// Record kind: a buttons change.
pub(crate) const OP_BUTTONS: u8 = 2;
/// Record kind: a display name (version 4; the replay only).
const OP_NAME: u8 = 3;

/// The smallest record: one tick-delta byte and one op byte.
const MIN_RECORD_BYTES: usize = 2;
/// The length prefix of a frame.
const LENGTH_BYTES: usize = 4;

/// The format's LEB128 integers, on the crate's byte reader.
trait Varint {
    /// LEB128, at most 10 bytes, no bits past 64, shortest form only.
    fn varint(&mut self) -> Result<u64, ReplayError>;
}

impl Varint for Reader<'_> {
    fn varint(&mut self) -> Result<u64, ReplayError> {
        let start = self.pos;
        let bad = ReplayError::BadField {
            offset: start,
            field: Field::Varint,
        };
        let mut v = 0u64;
        for i in 0..10 {
            let b = self
                .u8()
                .map_err(|_| ReplayError::Truncated { offset: start })?;
            if i == 9 && b > 1 {
                return Err(bad);
            }
            v |= u64::from(b & 0x7f) << (7 * i);
            if b & 0x80 == 0 {
                // Canonical only (no trailing zero groups), so each replay has one encoding.
                return if i > 0 && b == 0 { Err(bad) } else { Ok(v) };
            }
        }
        Err(bad)
    }
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

/// The header: the fixed fields and their checksum.
pub(super) fn put_header(out: &mut Vec<u8>, config: &MatchConfig, seed: u64) {
    let start = out.len();
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.push(config.surface.code());
    out.push(config_flags(config));
    out.push(config.lives);
    out.push(config.free_motion.code());
    out.extend_from_slice(&seed.to_le_bytes());
    out.extend_from_slice(&config.round_ticks.to_le_bytes());
    out.extend_from_slice(&config.score_limit.to_le_bytes());
    let sum = xxh3_64(&out[start..]);
    out.extend_from_slice(&sum.to_le_bytes());
}

/// Encodes frames; remembers the last record's tick, since record ticks are deltas across the
/// whole file.
#[derive(Clone, Debug, Default)]
pub(super) struct FrameWriter {
    last_record_tick: u64,
}

impl FrameWriter {
    /// Append one frame of `kind` (check or end) at `tick` with `hash`, the input records
    /// `records` (whose first is number `first` of the replay) and the name records `names`
    /// (each before the input record its `at` says; the ones at or after the end: last).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn frame(
        &mut self,
        out: &mut Vec<u8>,
        kind: u8,
        tick: u64,
        hash: u64,
        records: &[Record],
        first: usize,
        names: &[PlayerName],
    ) {
        let start = out.len();
        out.extend_from_slice(&[0; LENGTH_BYTES]);
        out.push(kind);
        put_varint(out, tick);
        out.extend_from_slice(&hash.to_le_bytes());
        put_varint(out, (records.len() + names.len()) as u64);
        let mut names = names.iter().peekable();
        for (i, rec) in records.iter().enumerate() {
            while let Some(n) = names.next_if(|n| n.at <= first + i) {
                self.name(out, n);
            }
            self.delta(out, rec.tick);
            match rec.action {
                Action::Join(p) => out.push(OP_JOIN << 6 | p.get()),
                Action::Leave(p) => out.push(OP_LEAVE << 6 | p.get()),
                Action::Buttons(p, b) => {
                    out.push(OP_BUTTONS << 6 | p.get());
                    out.push(b.bits());
                }
            }
        }
        for n in names {
            self.name(out, n);
        }
        // A frame is a few kB at most (one second of at most 16 players); a hand-built replay
        // with a longer one is refused by the reader as a bad frame length.
        let len = u32::try_from(out.len() - start - LENGTH_BYTES).unwrap_or(u32::MAX);
        out[start..start + LENGTH_BYTES].copy_from_slice(&len.to_le_bytes());
        let sum = xxh3_64(&out[start..]);
        out.extend_from_slice(&sum.to_le_bytes());
    }

    fn delta(&mut self, out: &mut Vec<u8>, tick: u64) {
        put_varint(out, tick.saturating_sub(self.last_record_tick));
        self.last_record_tick = tick;
    }

    /// A name record: the delta, the op, the length byte and the UTF-8 bytes (a hand-built
    /// name over [`MAX_NAME_BYTES`] is cut to it, at a byte: the reader then refuses it).
    fn name(&mut self, out: &mut Vec<u8>, n: &PlayerName) {
        self.delta(out, n.tick);
        out.push(OP_NAME << 6 | n.player.get());
        let bytes = &n.name.as_bytes()[..n.name.len().min(MAX_NAME_BYTES)];
        out.push(bytes.len() as u8);
        out.extend_from_slice(bytes);
    }
}

/// The whole file of `replay` (see [`Replay::to_bytes`]).
pub(super) fn encode(replay: &Replay) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_BYTES + 3 * replay.records.len() + 64);
    put_header(&mut out, &replay.config, replay.seed);
    let (checks, end) = match (replay.complete, replay.hashes.split_last()) {
        (true, Some((last, rest))) => (rest, Some(last.1)),
        (true, None) => (&[][..], Some(0)),
        (false, _) => (&replay.hashes[..], None),
    };
    let mut w = FrameWriter::default();
    let (mut next, mut next_name) = (0, 0);
    for &(tick, hash) in checks {
        let n = replay.records[next..].partition_point(|r| r.tick < tick);
        let m = replay.names[next_name..].partition_point(|r| r.tick < tick);
        w.frame(
            &mut out,
            FRAME_CHECK,
            tick,
            hash,
            &replay.records[next..next + n],
            next,
            &replay.names[next_name..next_name + m],
        );
        next += n;
        next_name += m;
    }
    if let Some(hash) = end {
        w.frame(
            &mut out,
            FRAME_END,
            replay.ticks,
            hash,
            &replay.records[next..],
            next,
            &replay.names[next_name..],
        );
    }
    out
}

/// What [`parse_frames`] carries from frame to frame.
struct Frames {
    /// The file's format version (3 has no name records).
    version: u16,
    records: Vec<Record>,
    names: Vec<PlayerName>,
    /// Records of every kind so far (what errors count).
    count: usize,
    hashes: Vec<(u64, u64)>,
    present: [bool; MAX_PLAYERS as usize],
    /// The last record's tick (record ticks are deltas from it).
    record_tick: u64,
    /// The last frame's tick.
    frame_tick: u64,
    complete: bool,
}

/// Parse a replay file up to its last complete frame: the replay and how many bytes of the
/// input it covers (all of them but a torn last frame). Never panics; allocates at most in
/// proportion to the input.
///
/// # Errors
/// As [`super::parse`].
pub fn parse_prefix(data: &[u8]) -> Result<(Replay, usize), ReplayError> {
    let n = data.len().min(MAGIC.len());
    if data[..n] != MAGIC[..n] {
        return Err(ReplayError::NotAReplay);
    }
    let mut r = Reader { data, pos: 0 };
    r.bytes(MAGIC.len())?;
    let version = r.u16()?;
    if !(OLDEST_READ_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(ReplayError::UnsupportedVersion(version));
    }
    let (config, seed) = header_fields(&mut r)?;
    let stored = r.u64()?;
    let computed = xxh3_64(&data[..HEADER_BYTES - CHECKSUM_BYTES]);
    if stored != computed {
        return Err(ReplayError::Checksum {
            offset: 0,
            stored,
            computed,
        });
    }
    let mut st = Frames {
        version,
        records: Vec::new(),
        names: Vec::new(),
        count: 0,
        hashes: Vec::new(),
        present: [false; MAX_PLAYERS as usize],
        record_tick: 0,
        frame_tick: 0,
        complete: false,
    };
    while r.remaining() > 0 && !st.complete {
        let start = r.pos;
        // A frame that the file ends inside of, or whose checksum fails where the file ends,
        // is a torn last write: the replay stops before it.
        let Ok(len) = r.u32() else {
            r.pos = start;
            break;
        };
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|l| l.checked_add(LENGTH_BYTES + CHECKSUM_BYTES))
            .and_then(|l| start.checked_add(l))
            .filter(|&e| e <= data.len())
        else {
            r.pos = start;
            break;
        };
        let body_end = end - CHECKSUM_BYTES;
        let mut sum = [0u8; CHECKSUM_BYTES];
        sum.copy_from_slice(&data[body_end..end]);
        let stored = u64::from_le_bytes(sum);
        let computed = xxh3_64(&data[start..body_end]);
        if stored != computed {
            if end == data.len() {
                r.pos = start;
                break;
            }
            return Err(ReplayError::Checksum {
                offset: start,
                stored,
                computed,
            });
        }
        if len > MAX_FRAME_BYTES {
            return Err(ReplayError::BadField {
                offset: start,
                field: Field::FrameLength,
            });
        }
        let mut body = Reader {
            data: &data[..body_end],
            pos: r.pos,
        };
        parse_frame(&mut body, start, &mut st).map_err(|e| match e {
            // Checksummed but shorter than its content: a bad length, not a torn file.
            ReplayError::Truncated { .. } => ReplayError::BadField {
                offset: start,
                field: Field::FrameLength,
            },
            e => e,
        })?;
        if body.remaining() != 0 {
            return Err(ReplayError::BadField {
                offset: start,
                field: Field::FrameLength,
            });
        }
        r.pos = end;
    }
    if st.complete && r.remaining() > 0 {
        return Err(ReplayError::TrailingBytes { offset: r.pos });
    }
    let covered = r.pos;
    Ok((
        Replay {
            config,
            seed,
            ticks: st.frame_tick,
            records: st.records,
            hashes: st.hashes,
            complete: st.complete,
            names: st.names,
        },
        covered,
    ))
}

/// The header after the version, up to its checksum.
/// The config's flags byte (pvp, friendly fire, waves), as the replay's header and the live log's
/// hold it.
pub(crate) fn config_flags(config: &MatchConfig) -> u8 {
    let flag = |on, bit| if on { bit } else { 0 };
    flag(config.pvp, FLAG_PVP)
        | flag(config.friendly_fire, FLAG_FRIENDLY_FIRE)
        | flag(config.waves, FLAG_WAVES)
}

/// `(pvp, friendly_fire, waves)` of a flags byte, `None` when an unknown bit is set.
pub(crate) fn flags_of(flags: u8) -> Option<(bool, bool, bool)> {
    (flags & !(FLAG_PVP | FLAG_FRIENDLY_FIRE | FLAG_WAVES) == 0).then_some((
        flags & FLAG_PVP != 0,
        flags & FLAG_FRIENDLY_FIRE != 0,
        flags & FLAG_WAVES != 0,
    ))
}

fn header_fields(r: &mut Reader<'_>) -> Result<(MatchConfig, u64), ReplayError> {
    let bad = |offset, field| ReplayError::BadField { offset, field };
    let at = r.pos;
    let surface = SurfaceKind::from_code(r.u8()?).ok_or(bad(at, Field::Surface))?;
    let at = r.pos;
    let (pvp, friendly_fire, waves) = flags_of(r.u8()?).ok_or(bad(at, Field::Flags))?;
    let at = r.pos;
    let lives = r.u8()?;
    if !(1..=MAX_LIVES).contains(&lives) {
        return Err(bad(at, Field::Lives));
    }
    let at = r.pos;
    let free_motion = Integrator::from_code(r.u8()?).ok_or(bad(at, Field::Integrator))?;
    let seed = r.u64()?;
    let round_ticks = r.u32()?;
    let score_limit = r.u32()?;
    let config = MatchConfig {
        surface,
        pvp,
        friendly_fire,
        lives,
        waves,
        free_motion,
        round_ticks,
        score_limit,
    };
    Ok((config, seed))
}

/// One checksummed frame's content (`r` ends where its checksum starts).
fn parse_frame(r: &mut Reader<'_>, start: usize, st: &mut Frames) -> Result<(), ReplayError> {
    let bad = |offset, field| ReplayError::BadField { offset, field };
    let at = r.pos;
    let kind = r.u8()?;
    if kind != FRAME_CHECK && kind != FRAME_END {
        return Err(bad(at, Field::FrameKind));
    }
    let at = r.pos;
    let tick = r.varint()?;
    if tick > MAX_REPLAY_TICKS {
        return Err(bad(at, Field::Ticks));
    }
    let first = st.count;
    let in_order = if kind == FRAME_CHECK {
        tick > st.frame_tick
    } else {
        tick >= st.frame_tick
    };
    if !in_order {
        return Err(ReplayError::Inconsistent {
            offset: start,
            index: first,
            what: Inconsistency::FrameTick,
        });
    }
    let hash = r.u64()?;
    let at = r.pos;
    let count = r.varint()?;
    // At most a join, a leave and a buttons change per player and tick of the span (and, from
    // version 4, a name).
    let kinds = if st.version >= 4 { 4 } else { 3 };
    let most = (tick - st.frame_tick + 1) * kinds * u64::from(MAX_PLAYERS);
    if count > most {
        return Err(bad(at, Field::RecordCount));
    }
    // Never allocate more than the bytes left can hold.
    let count = usize::try_from(count)
        .ok()
        .filter(|&c| c <= r.remaining() / MIN_RECORD_BYTES)
        .ok_or(ReplayError::Truncated { offset: at })?;
    st.records.reserve(count);
    st.count += count;
    // Records of a check frame apply before the steps of its span, so they precede its tick;
    // an end frame also holds those after the last step (its tick).
    let last = if kind == FRAME_CHECK { tick - 1 } else { tick };
    for index in first..first + count {
        let rec_start = r.pos;
        let inconsistent = |what| ReplayError::Inconsistent {
            offset: rec_start,
            index,
            what,
        };
        let delta = r.varint()?;
        let t = st
            .record_tick
            .checked_add(delta)
            .filter(|t| (st.frame_tick..=last).contains(t))
            .ok_or(inconsistent(Inconsistency::OutsideFrame))?;
        st.record_tick = t;
        let at = r.pos;
        let op = r.u8()?;
        let player = PlayerId::new(op & 0x3f).ok_or(bad(at, Field::Player))?;
        let here = &mut st.present[player.index()];
        let action = match op >> 6 {
            OP_JOIN => {
                if *here {
                    return Err(inconsistent(Inconsistency::JoinTwice));
                }
                *here = true;
                Action::Join(player)
            }
            OP_LEAVE => {
                if !*here {
                    return Err(inconsistent(Inconsistency::AbsentPlayer));
                }
                *here = false;
                Action::Leave(player)
            }
            OP_BUTTONS => {
                let at = r.pos;
                let b = Buttons::from_bits(r.u8()?).ok_or(bad(at, Field::Buttons))?;
                if !*here {
                    return Err(inconsistent(Inconsistency::AbsentPlayer));
                }
                Action::Buttons(player, b)
            }
            OP_NAME if st.version >= 4 => {
                let at = r.pos;
                let len = usize::from(r.u8()?);
                let name = core::str::from_utf8(r.bytes(len)?)
                    .ok()
                    .filter(|n| valid_name(n))
                    .ok_or(bad(at, Field::Name))?;
                if !*here {
                    return Err(inconsistent(Inconsistency::AbsentPlayer));
                }
                st.names.push(PlayerName {
                    tick: t,
                    at: st.records.len(),
                    player,
                    name: name.to_owned(),
                });
                continue;
            }
            _ => return Err(bad(at, Field::Op)),
        };
        st.records.push(Record { tick: t, action });
    }
    st.hashes.push((tick, hash));
    st.frame_tick = tick;
    st.complete = kind == FRAME_END;
    Ok(())
}
