//! The messages of SPEC §3–4 as typed values, one enum per direction, with their codecs.
//!
//! Decoding borrows: strings are `&str` into the received bytes and lists are [`List`]s parsed
//! on iteration, so [`ClientMsg::decode`] and [`ServerMsg::decode`] allocate nothing. They
//! validate the whole message first (every field, in wire order, reporting the first defect), so
//! iterating a decoded list cannot fail. They never panic, on any input.
//!
//! The fields both directions share are in `fields`, `Welcome` in `welcome`, events in
//! `events`; their types are re-exported here, so `msg` names every message type.
//!
//! Encoding writes into the caller's buffer; the encoder rejects every value the decoder would
//! reject (as [`EncodeError::Invalid`] with the decoder's error), so what encodes decodes.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    MAX_CLIENT_MESSAGE_BYTES, MAX_INPUTS_PER_MESSAGE, MAX_PLAYERS_PER_MATCH,
    MAX_SERVER_MESSAGE_BYTES, MAX_SPECTATORS_PER_MATCH, MSG_ACK, MSG_ERROR, MSG_EVENTS, MSG_INPUT,
    MSG_JOIN, MSG_KICK, MSG_MATCH_LOG, MSG_PING, MSG_PONG, MSG_ROSTER, MSG_SNAPSHOT, MSG_WELCOME,
    PROTOCOL_VERSION,
};
use crate::error::{DecodeError, EncodeError};
pub use crate::events::{EntityKind, Event, RoundEnd, RoundStats};
use crate::events::{MIN_EVENT_BYTES, read_event, write_event};
pub use crate::fields::{Role, Token, check_name, is_forbidden_name_char};
use crate::fields::{check_slot, read_name, read_token, write_name};
use crate::list::{List, ListItem, read_list};
pub use crate::matchlog::{LogConfig, LogHash, LogKey, LogOp, LogRecord, MatchLog};
use crate::matchlog::{read_match_log, write_match_log};
use crate::snapshot::{Snapshot, read_snapshot, write_snapshot};
pub use crate::welcome::{Shape, SurfaceCode, Welcome};
use crate::welcome::{read_welcome, write_welcome};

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
    /// 0x88: spectators only.
    MatchLog(MatchLog<'a>),
}

// ---------------------------------------------------------------------------------------------
// Shared helpers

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

// ---------------------------------------------------------------------------------------------
// Server messages

impl<'a> ListItem<'a> for RosterEntry<'a> {
    fn read_item(r: &mut BitReader<'a>, prev: &mut i64) -> Result<Self, DecodeError> {
        read_roster_entry(r, prev)
    }
}

/// The smallest roster entry: slot, connected, a 1-byte name.
const MIN_ROSTER_ENTRY_BYTES: usize = 4;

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
            MSG_MATCH_LOG => Self::MatchLog(read_match_log(&mut r)?),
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
            Self::MatchLog(_) => MSG_MATCH_LOG,
        }
    }

    fn write(&self, w: &mut BitWriter<'_>) -> Result<(), EncodeError> {
        w.write_u8(self.type_byte())?;
        match self {
            Self::Welcome(m) => write_welcome(w, m),
            Self::Snapshot(s) => write_snapshot(w, s),
            Self::MatchLog(m) => write_match_log(w, m),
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
