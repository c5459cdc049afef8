//! The messages of SPEC §3–4 as typed values, one enum per direction, with their codecs.
//!
//! Decoding borrows: strings are `&str` into the received bytes and lists are [`List`]s parsed
//! on iteration, so [`ClientMsg::decode`] and [`ServerMsg::decode`] allocate nothing. They
//! validate the whole message first (every field, in wire order, reporting the first defect), so
//! iterating a decoded list cannot fail. They never panic, on any input.
//!
//! Encoding writes into the caller's buffer; the encoder rejects every value the decoder would
//! reject (as [`EncodeError::Invalid`] with the decoder's error), so what encodes decodes.

use kappa_geom::SurfaceKind;

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    DEATH_BY_ROCK, ENTITY_BULLET, ENTITY_ROCK, ENTITY_SHIP, EVENT_DEATH, EVENT_DESTROY,
    EVENT_SCORE, EVENT_SPAWN, EVENT_SPLIT, EVENT_WAVE, MAX_CLIENT_MESSAGE_BYTES,
    MAX_INPUTS_PER_MESSAGE, MAX_NAME_BYTES, MAX_PLAYERS_PER_MATCH, MAX_SERVER_MESSAGE_BYTES,
    MAX_SPECTATORS_PER_MATCH, MSG_ACK, MSG_ERROR, MSG_EVENTS, MSG_INPUT, MSG_JOIN, MSG_KICK,
    MSG_PING, MSG_PONG, MSG_ROSTER, MSG_SNAPSHOT, MSG_WELCOME, OPTIONS_MASK, PROTOCOL_VERSION,
    ROLE_PLAYER, ROLE_SPECTATOR, SPECTATOR_SLOT, SURFACE_ELLIPTIC, SURFACE_GENUS2, SURFACE_TORUS,
    TOKEN_BYTES,
};
use crate::error::{DecodeError, EncodeError};
use crate::list::{List, ListItem, ReadFn};
use crate::snapshot::{Snapshot, read_snapshot, write_snapshot};

/// A rejoin token: all zero asks for a new slot.
pub type Token = [u8; TOKEN_BYTES];

/// `role`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// 0: a player (gets a slot, sends `Input`).
    Player,
    /// 1: a spectator.
    Spectator,
}

impl Role {
    /// The wire value.
    #[inline]
    #[must_use]
    pub const fn to_u8(self) -> u8 {
        match self {
            Self::Player => ROLE_PLAYER,
            Self::Spectator => ROLE_SPECTATOR,
        }
    }

    /// From the wire value; `None` for anything but 0 and 1.
    #[inline]
    #[must_use]
    pub const fn from_u8(v: u8) -> Option<Self> {
        match v {
            ROLE_PLAYER => Some(Self::Player),
            ROLE_SPECTATOR => Some(Self::Spectator),
            _ => None,
        }
    }
}

/// The wire value of a surface (0 torus, 1 elliptic, 2 genus2).
#[inline]
#[must_use]
pub const fn surface_to_u8(s: SurfaceKind) -> u8 {
    match s {
        SurfaceKind::Torus => SURFACE_TORUS,
        SurfaceKind::Elliptic => SURFACE_ELLIPTIC,
        SurfaceKind::Genus2 => SURFACE_GENUS2,
    }
}

/// The surface of a wire value; `None` for 3 and above.
#[inline]
#[must_use]
pub const fn surface_from_u8(v: u8) -> Option<SurfaceKind> {
    match v {
        SURFACE_TORUS => Some(SurfaceKind::Torus),
        SURFACE_ELLIPTIC => Some(SurfaceKind::Elliptic),
        SURFACE_GENUS2 => Some(SurfaceKind::Genus2),
        _ => None,
    }
}

/// A client → server message (SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClientMsg<'a> {
    /// 0x01: the first message of a session.
    Join {
        /// Always [`PROTOCOL_VERSION`] when decoded (other versions are `VersionMismatch`);
        /// the encoder writes any value, so tests can send a wrong one.
        version: u16,
        /// Player or spectator.
        role: Role,
        /// All zero for a new slot, else the token of the slot to rejoin.
        token: Token,
        /// 1..=24 bytes, no forbidden characters ([`check_name`]).
        name: &'a str,
    },
    /// 0x02: the inputs not yet acknowledged, oldest first.
    Input {
        /// Sequence number of the newest input (+1 per tick).
        seq: u32,
        /// The server tick of the newest input; `buttons[i]` is for tick `tick − len + 1 + i`.
        tick: u32,
        /// 1..=32 button bytes, bits 4–7 zero.
        buttons: &'a [u8],
    },
    /// 0x03: the newest snapshot tick fully received; 0 asks for a keyframe.
    Ack {
        /// A snapshot tick.
        tick: u32,
    },
    /// 0x04: answered by `Pong` with the same nonce.
    Ping {
        /// Any value.
        nonce: u32,
    },
}

/// `Welcome` (SPEC §4.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Welcome<'a> {
    /// Always [`PROTOCOL_VERSION`] when decoded.
    pub version: u16,
    /// The role granted.
    pub role: Role,
    /// The player's slot 0..=15; [`SPECTATOR_SLOT`] for a spectator.
    pub slot: u8,
    /// Players: the secret that rejoins this slot; spectators: zero.
    pub token: Token,
    /// The server's current tick.
    pub tick: u32,
    /// The match's surface.
    pub surface: SurfaceKind,
    /// Simulation rate, Hz (60).
    pub tick_rate: u16,
    /// Snapshot rate, Hz (default 30).
    pub snapshot_rate: u16,
    /// 1..=16.
    pub max_players: u8,
    /// Bit 0 PvP, bit 1 friendly fire; the other bits zero.
    pub options: u8,
    /// The simulation constants in `kappa_sim::constants::WIRE_ORDER` order; finite, ≤ 255.
    pub constants: List<'a, f64>,
    /// Outlines (ship, rock small/medium/large, bullet), ≤ 255 of ≤ 255 vertices each.
    pub shapes: List<'a, Shape<'a>>,
}

/// One outline: vertices `(x, y)` in body coordinates as a fraction ×127 of the body's radius.
pub type Shape<'a> = List<'a, [i8; 2]>;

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

/// One player of a `Roster`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RosterEntry<'a> {
    /// 0..=15, strictly ascending within the roster.
    pub slot: u8,
    /// Whether a connection holds the slot (false during the rejoin grace).
    pub connected: bool,
    /// The player's name ([`check_name`]).
    pub name: &'a str,
}

/// A server → client message (SPEC §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ServerMsg<'a> {
    /// 0x81.
    Welcome(Welcome<'a>),
    /// 0x82.
    Snapshot(Snapshot<'a>),
    /// 0x83.
    Events {
        /// The tick the events happened at.
        tick: u32,
        /// ≤ 65 535 events.
        events: List<'a, Event>,
    },
    /// 0x84.
    Pong {
        /// The `Ping`'s nonce.
        nonce: u32,
        /// The server's current tick.
        tick: u32,
    },
    /// 0x85: a protocol violation (SPEC §5 code); a close follows.
    Error {
        /// An `ERR_*` code.
        code: u16,
        /// For humans, ≤ 255 bytes.
        text: &'a str,
    },
    /// 0x86: the server ends the session (SPEC §5 code); a close follows.
    Kick {
        /// A `KICK_*` code.
        code: u16,
        /// For humans, ≤ 255 bytes.
        text: &'a str,
    },
    /// 0x87.
    Roster {
        /// The number of spectators (≤ `MAX_SPECTATORS_PER_MATCH`).
        spectators: u16,
        /// The players, ≤ 16, slots ascending.
        players: List<'a, RosterEntry<'a>>,
    },
}

// ---------------------------------------------------------------------------------------------
// Names

/// Whether `c` may not appear in a name: C0/C1 controls and DEL, soft hyphen, zero-width and
/// bidirectional formatting characters, line/paragraph separators, BOM and interlinear
/// annotation (SPEC §3).
#[inline]
#[must_use]
pub const fn is_forbidden_name_char(c: char) -> bool {
    matches!(c as u32,
        0x00..=0x1F | 0x7F..=0x9F | 0xAD | 0x200B..=0x200F | 0x2028..=0x202E | 0x2060..=0x206F
        | 0xFEFF | 0xFFF9..=0xFFFB)
}

/// The name rules of SPEC §3: 1..=`MAX_NAME_BYTES` bytes, no forbidden character, not starting
/// or ending with a space.
///
/// # Errors
/// [`DecodeError::BadName`].
pub fn check_name(name: &str) -> Result<(), DecodeError> {
    if name.is_empty() || name.len() > MAX_NAME_BYTES {
        return Err(DecodeError::BadName);
    }
    if name.starts_with(' ') || name.ends_with(' ') || name.chars().any(is_forbidden_name_char) {
        return Err(DecodeError::BadName);
    }
    Ok(())
}

fn read_name<'a>(r: &mut BitReader<'a>) -> Result<&'a str, DecodeError> {
    let len = usize::from(r.read_u8()?);
    if len == 0 || len > MAX_NAME_BYTES {
        return Err(DecodeError::BadName);
    }
    let bytes = r.read_bytes(len)?;
    let name = core::str::from_utf8(bytes).map_err(|_| DecodeError::BadUtf8)?;
    check_name(name)?;
    Ok(name)
}

fn write_name(w: &mut BitWriter<'_>, name: &str) -> Result<(), EncodeError> {
    check_name(name)?;
    w.write_str(name)
}

// ---------------------------------------------------------------------------------------------
// Shared helpers

/// Parse and validate `count` items, returning the lazy list over them.
pub(crate) fn read_list<'a, T: ListItem<'a>>(
    r: &mut BitReader<'a>,
    count: usize,
    read: ReadFn<'a, T>,
) -> Result<List<'a, T>, DecodeError> {
    let start = *r;
    let mut prev = -1;
    for _ in 0..count {
        read(r, &mut prev)?;
    }
    Ok(List::wire(start, count))
}

/// Encode with the direction's limit: the writer sees at most `max` bytes of `out`.
fn encode_limited(
    out: &mut [u8],
    max: usize,
    write: impl FnOnce(&mut BitWriter<'_>) -> Result<(), EncodeError>,
) -> Result<usize, EncodeError> {
    let big = out.len() >= max;
    let cap = out.len().min(max);
    let Some(buf) = out.get_mut(..cap) else {
        return Err(EncodeError::BufferTooSmall);
    };
    let mut w = BitWriter::new(buf);
    match write(&mut w) {
        Ok(()) => Ok(w.finish()),
        Err(EncodeError::BufferTooSmall) if big => Err(EncodeError::TooLarge),
        Err(e) => Err(e),
    }
}

fn check_slot(slot: u8) -> Result<u8, DecodeError> {
    if usize::from(slot) < MAX_PLAYERS_PER_MATCH {
        Ok(slot)
    } else {
        Err(DecodeError::BadValue)
    }
}

// ---------------------------------------------------------------------------------------------
// Client messages

impl<'a> ClientMsg<'a> {
    /// Decode one client → server message.
    ///
    /// # Errors
    /// The first defect, in wire order; never panics.
    pub fn decode(bytes: &'a [u8]) -> Result<Self, DecodeError> {
        if bytes.len() > MAX_CLIENT_MESSAGE_BYTES {
            return Err(DecodeError::Oversize);
        }
        let mut r = BitReader::new(bytes);
        let msg = match r.read_u8()? {
            MSG_JOIN => {
                let version = r.read_u16()?;
                if version != PROTOCOL_VERSION {
                    return Err(DecodeError::VersionMismatch);
                }
                let role = Role::from_u8(r.read_u8()?).ok_or(DecodeError::BadValue)?;
                let token = read_token(&mut r)?;
                let name = read_name(&mut r)?;
                Self::Join {
                    version,
                    role,
                    token,
                    name,
                }
            }
            MSG_INPUT => {
                let seq = r.read_u32()?;
                let tick = r.read_u32()?;
                let count = usize::from(r.read_u8()?);
                if count == 0 || count > MAX_INPUTS_PER_MESSAGE {
                    return Err(DecodeError::BadCount);
                }
                if u64::from(tick) + 1 < count as u64 {
                    return Err(DecodeError::BadValue);
                }
                let buttons = r.read_bytes(count)?;
                if buttons
                    .iter()
                    .any(|b| b & !crate::consts::BUTTONS_MASK != 0)
                {
                    return Err(DecodeError::ReservedBits);
                }
                Self::Input { seq, tick, buttons }
            }
            MSG_ACK => Self::Ack {
                tick: r.read_u32()?,
            },
            MSG_PING => Self::Ping {
                nonce: r.read_u32()?,
            },
            _ => return Err(DecodeError::UnknownType),
        };
        r.finish_bytes()?;
        Ok(msg)
    }

    /// Encode into `out`; returns the length. A buffer of `MAX_CLIENT_MESSAGE_BYTES` always
    /// suffices (the largest message, a `Join`, is 45 bytes).
    ///
    /// # Errors
    /// [`EncodeError::Invalid`] for a value the decoder would reject, [`EncodeError::BufferTooSmall`].
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        encode_limited(out, MAX_CLIENT_MESSAGE_BYTES, |w| self.write(w))
    }

    /// [`ClientMsg::encode`] into a new `Vec`.
    ///
    /// # Errors
    /// As [`ClientMsg::encode`].
    pub fn encode_vec(&self) -> Result<Vec<u8>, EncodeError> {
        let mut v = vec![0u8; MAX_CLIENT_MESSAGE_BYTES];
        let n = self.encode(&mut v)?;
        v.truncate(n);
        Ok(v)
    }

    /// The message type byte.
    #[must_use]
    pub const fn type_byte(&self) -> u8 {
        match self {
            Self::Join { .. } => MSG_JOIN,
            Self::Input { .. } => MSG_INPUT,
            Self::Ack { .. } => MSG_ACK,
            Self::Ping { .. } => MSG_PING,
        }
    }

    fn write(&self, w: &mut BitWriter<'_>) -> Result<(), EncodeError> {
        w.write_u8(self.type_byte())?;
        match *self {
            Self::Join {
                version,
                role,
                token,
                name,
            } => {
                w.write_u16(version)?;
                w.write_u8(role.to_u8())?;
                w.write_bytes(&token)?;
                write_name(w, name)
            }
            Self::Input { seq, tick, buttons } => {
                let count = buttons.len();
                if count == 0 || count > MAX_INPUTS_PER_MESSAGE {
                    return Err(DecodeError::BadCount.into());
                }
                if u64::from(tick) + 1 < count as u64 {
                    return Err(DecodeError::BadValue.into());
                }
                if buttons
                    .iter()
                    .any(|b| b & !crate::consts::BUTTONS_MASK != 0)
                {
                    return Err(DecodeError::ReservedBits.into());
                }
                w.write_u32(seq)?;
                w.write_u32(tick)?;
                // count ≤ 32 was checked above.
                w.write_u8(count as u8)?;
                w.write_bytes(buttons)
            }
            Self::Ack { tick } => w.write_u32(tick),
            Self::Ping { nonce } => w.write_u32(nonce),
        }
    }
}

fn read_token(r: &mut BitReader<'_>) -> Result<Token, DecodeError> {
    let bytes = r.read_bytes(TOKEN_BYTES)?;
    let mut token = [0u8; TOKEN_BYTES];
    token.copy_from_slice(bytes);
    Ok(token)
}

// ---------------------------------------------------------------------------------------------
// Server messages

fn read_f64_item(r: &mut BitReader<'_>, _: &mut i64) -> Result<f64, DecodeError> {
    let v = r.read_f64()?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(DecodeError::BadValue)
    }
}

fn read_vertex(r: &mut BitReader<'_>, _: &mut i64) -> Result<[i8; 2], DecodeError> {
    let x = r.read_u8()?.cast_signed();
    let y = r.read_u8()?.cast_signed();
    Ok([x, y])
}

fn read_shape<'a>(r: &mut BitReader<'a>, _: &mut i64) -> Result<Shape<'a>, DecodeError> {
    let n = usize::from(r.read_u8()?);
    if n * 2 > r.remaining_bytes() {
        return Err(DecodeError::Truncated);
    }
    read_list(r, n, read_vertex)
}

fn read_event(r: &mut BitReader<'_>, _: &mut i64) -> Result<Event, DecodeError> {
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

impl ListItem<'_> for f64 {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_f64_item(r, prev)
    }
}
impl ListItem<'_> for [i8; 2] {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_vertex(r, prev)
    }
}
impl<'a> ListItem<'a> for Shape<'a> {
    fn read_item(r: &mut BitReader<'a>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_shape(r, prev)
    }
}
impl ListItem<'_> for Event {
    fn read_item(r: &mut BitReader<'_>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_event(r, prev)
    }
}
impl<'a> ListItem<'a> for RosterEntry<'a> {
    fn read_item(r: &mut BitReader<'a>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_roster_entry(r, prev)
    }
}

/// The smallest event (`Death`, `Wave`): kind + 2 bytes.
const MIN_EVENT_BYTES: usize = 3;
/// The smallest roster entry: slot, connected, a 1-byte name.
const MIN_ROSTER_ENTRY_BYTES: usize = 4;

fn write_event(w: &mut BitWriter<'_>, e: Event) -> Result<(), EncodeError> {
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

fn read_roster_entry<'a>(
    r: &mut BitReader<'a>,
    prev: &mut i64,
) -> Result<RosterEntry<'a>, DecodeError> {
    let slot = check_slot(r.read_u8()?)?;
    if i64::from(slot) <= *prev {
        return Err(DecodeError::BadOrder);
    }
    *prev = i64::from(slot);
    let connected = r.read_bool()?;
    let name = read_name(r)?;
    Ok(RosterEntry {
        slot,
        connected,
        name,
    })
}

fn read_welcome<'a>(r: &mut BitReader<'a>) -> Result<Welcome<'a>, DecodeError> {
    let version = r.read_u16()?;
    if version != PROTOCOL_VERSION {
        return Err(DecodeError::VersionMismatch);
    }
    let role = Role::from_u8(r.read_u8()?).ok_or(DecodeError::BadValue)?;
    let slot = r.read_u8()?;
    match role {
        Role::Player => {
            check_slot(slot)?;
        }
        Role::Spectator if slot != SPECTATOR_SLOT => return Err(DecodeError::BadValue),
        Role::Spectator => {}
    }
    let token = read_token(r)?;
    if role == Role::Spectator && token != [0; TOKEN_BYTES] {
        return Err(DecodeError::BadValue);
    }
    let tick = r.read_u32()?;
    let surface = surface_from_u8(r.read_u8()?).ok_or(DecodeError::BadValue)?;
    let tick_rate = r.read_u16()?;
    let snapshot_rate = r.read_u16()?;
    let max_players = r.read_u8()?;
    if max_players == 0 || usize::from(max_players) > MAX_PLAYERS_PER_MATCH {
        return Err(DecodeError::BadValue);
    }
    let options = r.read_u8()?;
    if options & !OPTIONS_MASK != 0 {
        return Err(DecodeError::ReservedBits);
    }
    let nc = usize::from(r.read_u8()?);
    if nc * 8 > r.remaining_bytes() {
        return Err(DecodeError::Truncated);
    }
    let constants = read_list(r, nc, read_f64_item)?;
    let ns = usize::from(r.read_u8()?);
    if ns > r.remaining_bytes() {
        return Err(DecodeError::Truncated);
    }
    let shapes = read_list(r, ns, read_shape)?;
    Ok(Welcome {
        version,
        role,
        slot,
        token,
        tick,
        surface,
        tick_rate,
        snapshot_rate,
        max_players,
        options,
        constants,
        shapes,
    })
}

fn write_welcome(w: &mut BitWriter<'_>, m: &Welcome<'_>) -> Result<(), EncodeError> {
    match m.role {
        Role::Player => {
            check_slot(m.slot)?;
        }
        Role::Spectator => {
            if m.slot != SPECTATOR_SLOT || m.token != [0; TOKEN_BYTES] {
                return Err(DecodeError::BadValue.into());
            }
        }
    }
    if m.max_players == 0 || usize::from(m.max_players) > MAX_PLAYERS_PER_MATCH {
        return Err(DecodeError::BadValue.into());
    }
    if m.options & !OPTIONS_MASK != 0 {
        return Err(DecodeError::ReservedBits.into());
    }
    let nc = u8::try_from(m.constants.len()).map_err(|_| DecodeError::BadCount)?;
    let ns = u8::try_from(m.shapes.len()).map_err(|_| DecodeError::BadCount)?;
    w.write_u16(m.version)?;
    w.write_u8(m.role.to_u8())?;
    w.write_u8(m.slot)?;
    w.write_bytes(&m.token)?;
    w.write_u32(m.tick)?;
    w.write_u8(surface_to_u8(m.surface))?;
    w.write_u16(m.tick_rate)?;
    w.write_u16(m.snapshot_rate)?;
    w.write_u8(m.max_players)?;
    w.write_u8(m.options)?;
    w.write_u8(nc)?;
    for c in &m.constants {
        if !c.is_finite() {
            return Err(DecodeError::BadValue.into());
        }
        w.write_f64(c)?;
    }
    w.write_u8(ns)?;
    for shape in &m.shapes {
        let nv = u8::try_from(shape.len()).map_err(|_| DecodeError::BadCount)?;
        w.write_u8(nv)?;
        for [x, y] in &shape {
            w.write_u8(x.cast_unsigned())?;
            w.write_u8(y.cast_unsigned())?;
        }
    }
    Ok(())
}

impl<'a> ServerMsg<'a> {
    /// Decode one server → client message (what the client and the bots call).
    ///
    /// # Errors
    /// The first defect, in wire order; never panics.
    pub fn decode(bytes: &'a [u8]) -> Result<Self, DecodeError> {
        if bytes.len() > MAX_SERVER_MESSAGE_BYTES {
            return Err(DecodeError::Oversize);
        }
        let mut r = BitReader::new(bytes);
        let msg = match r.read_u8()? {
            MSG_WELCOME => Self::Welcome(read_welcome(&mut r)?),
            MSG_SNAPSHOT => {
                // The snapshot ends in a bit stream: its own padding rule instead of finish_bytes.
                return Ok(Self::Snapshot(read_snapshot(&mut r)?));
            }
            MSG_EVENTS => {
                let tick = r.read_u32()?;
                let count = usize::from(r.read_u16()?);
                if count * MIN_EVENT_BYTES > r.remaining_bytes() {
                    return Err(DecodeError::Truncated);
                }
                Self::Events {
                    tick,
                    events: read_list(&mut r, count, read_event)?,
                }
            }
            MSG_PONG => Self::Pong {
                nonce: r.read_u32()?,
                tick: r.read_u32()?,
            },
            MSG_ERROR => Self::Error {
                code: r.read_u16()?,
                text: r.read_str()?,
            },
            MSG_KICK => Self::Kick {
                code: r.read_u16()?,
                text: r.read_str()?,
            },
            MSG_ROSTER => {
                let spectators = r.read_u16()?;
                if u32::from(spectators) > MAX_SPECTATORS_PER_MATCH {
                    return Err(DecodeError::BadCount);
                }
                let count = usize::from(r.read_u8()?);
                if count > MAX_PLAYERS_PER_MATCH {
                    return Err(DecodeError::BadCount);
                }
                if count * MIN_ROSTER_ENTRY_BYTES > r.remaining_bytes() {
                    return Err(DecodeError::Truncated);
                }
                Self::Roster {
                    spectators,
                    players: read_list(&mut r, count, read_roster_entry)?,
                }
            }
            _ => return Err(DecodeError::UnknownType),
        };
        r.finish_bytes()?;
        Ok(msg)
    }

    /// Encode into `out`; returns the length. A buffer of `MAX_SERVER_MESSAGE_BYTES` always
    /// suffices for a message that can be sent.
    ///
    /// # Errors
    /// [`EncodeError::TooLarge`] past `MAX_SERVER_MESSAGE_BYTES` (split snapshots with
    /// [`crate::parts::encode_snapshot_parts`]), [`EncodeError::Invalid`] for a value the decoder
    /// would reject, [`EncodeError::BufferTooSmall`].
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        encode_limited(out, MAX_SERVER_MESSAGE_BYTES, |w| self.write(w))
    }

    /// [`ServerMsg::encode`] into a new `Vec`.
    ///
    /// # Errors
    /// As [`ServerMsg::encode`].
    pub fn encode_vec(&self) -> Result<Vec<u8>, EncodeError> {
        let mut v = vec![0u8; MAX_SERVER_MESSAGE_BYTES];
        let n = self.encode(&mut v)?;
        v.truncate(n);
        Ok(v)
    }

    /// The message type byte.
    #[must_use]
    pub const fn type_byte(&self) -> u8 {
        match self {
            Self::Welcome(_) => MSG_WELCOME,
            Self::Snapshot(_) => MSG_SNAPSHOT,
            Self::Events { .. } => MSG_EVENTS,
            Self::Pong { .. } => MSG_PONG,
            Self::Error { .. } => MSG_ERROR,
            Self::Kick { .. } => MSG_KICK,
            Self::Roster { .. } => MSG_ROSTER,
        }
    }

    fn write(&self, w: &mut BitWriter<'_>) -> Result<(), EncodeError> {
        w.write_u8(self.type_byte())?;
        match self {
            Self::Welcome(m) => write_welcome(w, m),
            Self::Snapshot(s) => write_snapshot(w, s),
            Self::Events { tick, events } => {
                let count = u16::try_from(events.len()).map_err(|_| DecodeError::BadCount)?;
                w.write_u32(*tick)?;
                w.write_u16(count)?;
                for e in events {
                    write_event(w, e)?;
                }
                Ok(())
            }
            Self::Pong { nonce, tick } => {
                w.write_u32(*nonce)?;
                w.write_u32(*tick)
            }
            Self::Error { code, text } | Self::Kick { code, text } => {
                w.write_u16(*code)?;
                w.write_str(text)
            }
            Self::Roster {
                spectators,
                players,
            } => {
                if u32::from(*spectators) > MAX_SPECTATORS_PER_MATCH
                    || players.len() > MAX_PLAYERS_PER_MATCH
                {
                    return Err(DecodeError::BadCount.into());
                }
                w.write_u16(*spectators)?;
                // ≤ 16, checked above.
                w.write_u8(players.len() as u8)?;
                let mut prev = -1i64;
                for p in players {
                    check_slot(p.slot)?;
                    if i64::from(p.slot) <= prev {
                        return Err(DecodeError::BadOrder.into());
                    }
                    prev = i64::from(p.slot);
                    w.write_u8(p.slot)?;
                    w.write_bool(p.connected)?;
                    write_name(w, p.name)?;
                }
                Ok(())
            }
        }
    }
}
