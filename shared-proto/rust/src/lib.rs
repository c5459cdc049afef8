//! # Layout
//! The Kappa Arcade wire protocol (`shared-proto/SPEC.md`, version `PROTOCOL_VERSION`; §n below
//! refers to it) as a pure codec: bytes in, typed messages out, and back. No I/O, no clock, no allocation on the decode
//! path, and no geometry: every field is an integer (or a float constant of the `Welcome`), and
//! turning poses into isometries is `kappa-net`'s layer. The TypeScript mirror is `shared-proto/ts`; both reproduce
//! `shared-proto/vectors/proto.json` byte for byte.
//!
//! - [`consts`]: every protocol constant, once, with units (exported to TypeScript by
//!   `kappa-proto-codegen`).
//! - [`bits`]: [`BitReader`]/[`BitWriter`] (§7): LSB-first bit streams, `ue`/`se` Exp-Golomb, and
//!   through them every little-endian byte field.
//! - [`msg`]: [`ClientMsg`] and [`ServerMsg`] (§3–4), decode by borrowing, encode into the
//!   caller's buffer; the parts of messages in [`fields`] (token, role, names, slots),
//!   [`welcome`] ([`Welcome`], [`SurfaceCode`], outlines) and [`events`] ([`Event`]).
//! - [`matchlog`]: [`MatchLog`], the spectators' input log with revealed draw keys and hashes
//!   (§4.6).
//! - [`snapshot`]: [`Snapshot`] at the integer level: header and the five sections of records.
//! - [`motion`]: the records' motion: one quantized pose [`QPose`] (and [`PoseResidual`]) for
//!   every record, with [`ShipMotion`]/[`BodyMotion`] absolute or residual (§4.3, §6.1–6.3).
//! - [`parts`]: splitting a snapshot into parts of at most `MAX_SERVER_MESSAGE_BYTES` (§4.4).
//! - [`framing`]: length-prefixed frames of the WebTransport control stream (§1.1), and
//!   [`FrameReader`], which reassembles them from a stream's chunks.
//! - [`list`]: [`List`], a message's sequence: the sender's slice, or validated wire bytes
//!   parsed on iteration.
//! - [`quant`]: quantization of poses and velocities (§6.1–6.2), pure scalar functions.
//! - [`crc`]: the table CRC (§6.4).
//! - [`session`]: the server side of one connection as a pure state machine (§2, §3, §5).
//! - [`error`]: [`DecodeError`] (mapped to §5 codes) and [`EncodeError`].
//! - `json` (feature `json`, on by default, off for the crates that depend on this one): the
//!   JSON form of messages used by the golden vectors (§9).
//! - `samples` (hidden): deterministic sample tables for tests, vectors and size figures.
//!
//! Binaries: `kappa-proto-codegen [--check]` (TypeScript constants) and
//! `kappa-proto-vectors [--check] shared-proto/vectors/proto.json` (golden vectors). The fuzz
//! targets live in `fuzz/` (a workspace of its own: `cargo +nightly fuzz run client_msg`).
//!
//! ## Invariants
//! - Decoders never panic: every read is length-checked, arithmetic is checked or bounded, and a
//!   count is compared with what the remaining bytes can hold before any item is parsed.
//! - Encoding is canonical and total on valid messages: every field has exactly one encoding, so
//!   `encode(decode(b)) == b` for every `b` that decodes, and the encoder rejects what the
//!   decoder would (as [`EncodeError::Invalid`]).

pub mod bits;
pub mod consts;
pub mod crc;
pub mod error;
pub mod events;
pub mod fields;
pub mod framing;
#[cfg(feature = "json")]
pub mod json;
#[cfg(feature = "json")]
mod json_log;
pub mod list;
pub mod matchlog;
pub mod motion;
pub mod msg;
pub mod parts;
pub mod quant;
#[doc(hidden)]
pub mod samples;
pub mod session;
pub mod snapshot;
pub mod welcome;

pub use bits::{BitReader, BitWriter};
pub use crc::{crc32, table_crc};
pub use error::{DecodeError, EncodeError};
pub use framing::{FrameReader, encode_frame, frame_vec};
pub use list::{List, ListItem, ListIter};
pub use matchlog::{LogConfig, LogHash, LogKey, LogOp, LogRecord, MatchLog};
pub use motion::{BodyMotion, PoseResidual, QPose, ShipMotion};
pub use msg::{
    ClientMsg, EntityKind, Event, Role, RosterEntry, RoundEnd, RoundStats, ServerMsg, Shape,
    SurfaceCode, Token, Welcome, check_name,
};
pub use parts::{encode_snapshot_parts, encode_snapshot_parts_vec};
pub use quant::{dequantize_pose, quantize_pose};
pub use snapshot::{
    BulletRecord, PlayerRecord, RockRecord, RockSize, ShipRecord, Snapshot, SnapshotHeader,
};
