//! Every constant of the wire protocol (SPEC.md), defined once, with its unit.
//!
//! `kappa-proto-codegen` writes these into `shared-proto/ts/src/consts.generated.ts` from
//! [`table`], so the TypeScript codec reads the same values (STYLE.md 12). Add a constant inside
//! one of the `protocol_consts!` blocks below and it is exported to TypeScript automatically.

/// A constant's value as the code generator sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConstValue {
    /// An integer (every integer constant fits an `i64`, and a JavaScript number: < 2⁵³).
    Int(i64),
    /// A float.
    Float(f64),
}

impl From<u8> for ConstValue {
    fn from(v: u8) -> Self {
        Self::Int(i64::from(v))
    }
}
impl From<u16> for ConstValue {
    fn from(v: u16) -> Self {
        Self::Int(i64::from(v))
    }
}
impl From<u32> for ConstValue {
    fn from(v: u32) -> Self {
        Self::Int(i64::from(v))
    }
}
impl From<i32> for ConstValue {
    fn from(v: i32) -> Self {
        Self::Int(i64::from(v))
    }
}
impl From<usize> for ConstValue {
    fn from(v: usize) -> Self {
        // Every usize constant here is a small byte count or limit.
        Self::Int(i64::try_from(v).unwrap_or(i64::MAX))
    }
}
impl From<f64> for ConstValue {
    fn from(v: f64) -> Self {
        Self::Float(v)
    }
}

/// One exported constant: its name, value and doc text (for the generated file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant {
    /// The Rust (and TypeScript) name, e.g. `MAX_NAME_BYTES`.
    pub name: &'static str,
    /// The value.
    pub value: ConstValue,
    /// The doc comment, one line per `///` line.
    pub doc: &'static str,
    /// The group heading it is listed under.
    pub group: &'static str,
}

/// Defines the constants and a function listing them for the code generator.
macro_rules! protocol_consts {
    ($list:ident, $group:literal; $( $(#[doc = $doc:literal])+ pub const $name:ident: $ty:ty = $value:expr; )+) => {
        $( $(#[doc = $doc])+ pub const $name: $ty = $value; )+
        fn $list(out: &mut Vec<Constant>) {
            $( out.push(Constant {
                name: stringify!($name),
                value: ConstValue::from($name),
                doc: concat!($($doc, "\n"),+),
                group: $group,
            }); )+
        }
    };
}

protocol_consts! { list_version, "Version";
    /// The protocol version carried by `Join` and `Welcome` (SPEC §3, §4.1).
    pub const PROTOCOL_VERSION: u16 = 3;
}

protocol_consts! { list_types, "Message types (byte 0 of every message, SPEC §3–4)";
    /// Client → server: join a match (SPEC §3).
    pub const MSG_JOIN: u8 = 0x01;
    /// Client → server: the player's unacknowledged inputs.
    pub const MSG_INPUT: u8 = 0x02;
    /// Client → server: the newest snapshot tick fully received.
    pub const MSG_ACK: u8 = 0x03;
    /// Client → server: a ping, answered by `Pong`.
    pub const MSG_PING: u8 = 0x04;
    /// Server → client: session parameters and simulation constants (SPEC §4.1).
    pub const MSG_WELCOME: u8 = 0x81;
    /// Server → client: a keyframe or delta snapshot, or one part of it (SPEC §4.2–4.4).
    pub const MSG_SNAPSHOT: u8 = 0x82;
    /// Server → client: game events for effects and the HUD (SPEC §4.5).
    pub const MSG_EVENTS: u8 = 0x83;
    /// Server → client: the answer to `Ping`.
    pub const MSG_PONG: u8 = 0x84;
    /// Server → client: a protocol violation; the server closes next.
    pub const MSG_ERROR: u8 = 0x85;
    /// Server → client: the server ends the session; it closes next.
    pub const MSG_KICK: u8 = 0x86;
    /// Server → client: the players and the spectator count.
    pub const MSG_ROSTER: u8 = 0x87;
    /// Server → spectators: a stretch of the match's input log, keys and hashes (SPEC §4.6).
    pub const MSG_MATCH_LOG: u8 = 0x88;
}

protocol_consts! { list_codes, "Error and kick codes (SPEC §5)";
    /// Malformed: truncated, trailing bytes, bad field value, text frame.
    pub const ERR_BAD_MESSAGE: u16 = 1;
    /// Unknown message type.
    pub const ERR_UNKNOWN_TYPE: u16 = 2;
    /// `Join.version` (or `Welcome.version`) is not [`PROTOCOL_VERSION`].
    pub const ERR_VERSION_MISMATCH: u16 = 3;
    /// A message larger than its direction's limit.
    pub const ERR_OVERSIZE: u16 = 4;
    /// A message the role may not send (Input from a spectator).
    pub const ERR_NOT_ALLOWED: u16 = 5;
    /// Rejoin token unknown, or its slot is connected.
    pub const ERR_BAD_TOKEN: u16 = 6;
    /// More than [`MAX_MESSAGES_PER_SECOND`] messages per second.
    pub const ERR_FLOOD: u16 = 7;
    /// No free player slot.
    pub const ERR_MATCH_FULL: u16 = 8;
    /// No such match.
    pub const ERR_UNKNOWN_MATCH: u16 = 9;
    /// Name empty, too long or with a forbidden character.
    pub const ERR_BAD_NAME: u16 = 10;
    /// Connection limit reached.
    pub const ERR_SERVER_FULL: u16 = 11;
    /// First message not Join, or Join sent twice.
    pub const ERR_JOIN_EXPECTED: u16 = 12;
    /// (Kick) the server is stopping.
    pub const KICK_SHUTTING_DOWN: u16 = 100;
    /// (Kick) the match is over.
    pub const KICK_MATCH_ENDED: u16 = 101;
    /// (Kick) the slot was rejoined from another connection.
    pub const KICK_REPLACED: u16 = 102;
    /// (Kick) nothing received for [`IDLE_TIMEOUT_SECONDS`].
    pub const KICK_TIMEOUT: u16 = 103;
}

protocol_consts! { list_limits, "Limits (SPEC §1, §3, §8)";
    /// Largest client → server message, bytes. The largest real one, a `Join` with a 24-byte name,
    /// is 45 bytes; the WebSocket layer rejects bigger frames.
    pub const MAX_CLIENT_MESSAGE_BYTES: usize = 1024;
    /// Largest server → client message, bytes (a snapshot beyond it is split into parts; one
    /// WebSocket frame of it fits a 1500-byte MTU with headroom).
    pub const MAX_SERVER_MESSAGE_BYTES: usize = 1200;
    /// Longest player name, UTF-8 bytes.
    pub const MAX_NAME_BYTES: usize = 24;
    /// Most inputs (ticks) in one `Input` message.
    pub const MAX_INPUTS_PER_MESSAGE: usize = 32;
    /// Sustained client message rate, messages per second (token bucket refill).
    pub const MAX_MESSAGES_PER_SECOND: u32 = 120;
    /// Token bucket size, messages (a burst of two seconds' worth).
    pub const MESSAGE_BURST: u32 = 240;
    /// Player slots per match (slots are 4 bits: 0..=15).
    pub const MAX_PLAYERS_PER_MATCH: usize = 16;
    /// Spectators per match.
    pub const MAX_SPECTATORS_PER_MATCH: u32 = 16_384;
    /// WebSocket connections per server.
    pub const MAX_CONNECTIONS: u32 = 16_384;
    /// A connection that sends nothing for this long is kicked, seconds.
    pub const IDLE_TIMEOUT_SECONDS: u32 = 15;
    /// A disconnected player's slot is kept for this long for a rejoin, seconds.
    pub const REJOIN_GRACE_SECONDS: u32 = 30;
    /// A client acknowledges a received snapshot at most once in this many snapshots (one
    /// second at the default rate); `Ack 0` (a keyframe, please) goes at once. Deltas need no
    /// acknowledgement (their baseline is the last snapshot handed to TCP, SPEC §4.2), so an
    /// `Ack` per snapshot would only cost every connection a message and the server a read.
    pub const ACK_INTERVAL_SNAPSHOTS: u32 = 30;
    /// Over WebTransport datagrams (SPEC §1.1) a client acknowledges every complete snapshot:
    /// a delta's baseline must be one the client acknowledged (datagrams are lost and
    /// reordered), so the older the newest acknowledgement, the longer every delta.
    pub const DATAGRAM_ACK_INTERVAL_SNAPSHOTS: u32 = 1;
    /// Bytes of the length prefix of a frame on the WebTransport control stream (SPEC §1.1):
    /// a `u16`, little-endian.
    pub const STREAM_FRAME_HEADER_BYTES: usize = 2;
    /// Snapshots per write to a spectator (SPEC §4.2): spectators get consecutive snapshots in
    /// batches of this many, one TCP write per batch (a player gets each one at once). Each is
    /// still its own message; a spectator's snapshot arrives up to `SPECTATOR_BATCH − 1`
    /// intervals later than a player's, and a spectator's client draws that much further
    /// behind the arrival of snapshots. A third of the writes (and of the kernel's TCP work
    /// per spectator) against a snapshot per write, for at most 67 ms more delay to someone
    /// who watches.
    pub const SPECTATOR_BATCH: usize = 3;
    /// A client draws remote entities this many snapshot intervals behind the arrival of
    /// snapshots (the tick they arrive with on average, [`ARRIVAL_CLOCK_GAIN`]: the server's
    /// tick less the path's one-way delay; at most [`MAX_RENDER_DELAY_MS`]; a spectator
    /// `SPECTATOR_BATCH − 1` intervals more), so that a snapshot to interpolate to has usually
    /// arrived, on a path of any length. The browser's
    /// `defaultDelayTicks` and the bots' held-frame figure read it from here.
    pub const RENDER_DELAY_INTERVALS: u32 = 3;
    /// Gain of the arrival clock, up and down alike, per table: a client's estimate of the tick
    /// snapshots arrive with follows their mean arrival (a time constant of 20 tables), not the
    /// earliest, so that the usual lateness of handling one is behind the drawn tick instead of
    /// out of the margin for loss. The browser's arrival clock and the bots' held-frame figure
    /// read it from here.
    pub const ARRIVAL_CLOCK_GAIN: f64 = 0.05;
    /// A client's clock observation (the server clock's, the arrival clock's) this many ticks
    /// off resets the estimate (a stall, a reconnect).
    pub const CLOCK_SNAP_TICKS: u32 = 20;
    /// The longest a player's remote delay may be, ms.
    pub const MAX_RENDER_DELAY_MS: u32 = 100;
    /// A reference older than this many snapshot intervals is republished (SPEC §4.2).
    pub const MAX_REF_AGE_SNAPSHOTS: u32 = 120;
    /// A reference is republished when the true state leaves its prediction by more than this,
    /// metric units (1 unit = 1 km: 1 m). About 45 quantization half-steps on the octagon.
    pub const REF_TOLERANCE: f64 = 1e-3;
}

protocol_consts! { list_fields, "Field values (SPEC §3–4)";
    /// Length of a rejoin token, bytes.
    pub const TOKEN_BYTES: usize = 16;
    /// `role`: a player.
    pub const ROLE_PLAYER: u8 = 0;
    /// `role`: a spectator.
    pub const ROLE_SPECTATOR: u8 = 1;
    /// `Welcome.slot` of a spectator.
    pub const SPECTATOR_SLOT: u8 = 0xFF;
    /// `surface`: the flat torus.
    pub const SURFACE_TORUS: u8 = 0;
    /// `surface`: the elliptic plane RP².
    pub const SURFACE_ELLIPTIC: u8 = 1;
    /// `surface`: the genus-2 surface (octagon).
    pub const SURFACE_GENUS2: u8 = 2;
    /// Default snapshot rate, Hz.
    pub const DEFAULT_SNAPSHOT_RATE: u16 = 30;
    /// `Welcome.options` bit 0: player-versus-player damage.
    pub const OPTION_PVP: u8 = 0x01;
    /// `Welcome.options` bit 1: friendly fire.
    pub const OPTION_FRIENDLY_FIRE: u8 = 0x02;
    /// `Welcome.options`: the bits in use (the others must be 0).
    pub const OPTIONS_MASK: u8 = 0x03;
    /// `buttons` bit 0: turn left.
    pub const BUTTON_TURN_LEFT: u8 = 0x01;
    /// `buttons` bit 1: turn right.
    pub const BUTTON_TURN_RIGHT: u8 = 0x02;
    /// `buttons` bit 2: thrust.
    pub const BUTTON_THRUST: u8 = 0x04;
    /// `buttons` bit 3: fire.
    pub const BUTTON_FIRE: u8 = 0x08;
    /// `buttons`: the bits in use (bits 4–7 must be 0).
    pub const BUTTONS_MASK: u8 = 0x0F;
    /// `MatchLog.flags` bit 0: the match config follows.
    pub const LOG_FLAG_CONFIG: u8 = 0x01;
    /// `MatchLog.flags`: the bits in use (bits 1–7 must be 0).
    pub const LOG_FLAGS_MASK: u8 = 0x01;
    /// `MatchLog` config `flags`: bit 0 PvP, bit 1 friendly fire, bit 2 waves (bits 3–7 zero).
    pub const LOG_CONFIG_FLAGS_MASK: u8 = 0x07;
    /// `MatchLog` record op kind (bits 6–7): join.
    pub const LOG_OP_JOIN: u8 = 0;
    /// `MatchLog` record op kind: leave.
    pub const LOG_OP_LEAVE: u8 = 1;
    /// `MatchLog` record op kind: buttons (a buttons byte follows).
    pub const LOG_OP_BUTTONS: u8 = 2;
    /// `MatchLog` key: the bytes of one draw key.
    pub const LOG_KEY_BYTES: usize = 32;
    /// Snapshot `baseline` of a keyframe.
    pub const KEYFRAME_BASELINE: u32 = 0xFFFF_FFFF;
    /// Snapshot `flags` bit 0: a state hash follows.
    pub const SNAPSHOT_FLAG_HASH: u8 = 0x01;
    /// Snapshot `flags` bit 1: more parts follow.
    pub const SNAPSHOT_FLAG_MORE_PARTS: u8 = 0x02;
    /// Snapshot `flags`: the bits in use (bits 2–7 must be 0).
    pub const SNAPSHOT_FLAGS_MASK: u8 = 0x03;
    /// Ship record `flags` bit 0: invulnerable.
    pub const SHIP_FLAG_INVULNERABLE: u8 = 0x01;
    /// Ship record `flags`: the bits in use (bit 1 is reserved, 0).
    pub const SHIP_FLAGS_MASK: u8 = 0x01;
    /// Rock `size`: small.
    pub const ROCK_SMALL: u8 = 0;
    /// Rock `size`: medium.
    pub const ROCK_MEDIUM: u8 = 1;
    /// Rock `size`: large.
    pub const ROCK_LARGE: u8 = 2;
    /// `entity_kind`: ship.
    pub const ENTITY_SHIP: u8 = 0;
    /// `entity_kind`: rock.
    pub const ENTITY_ROCK: u8 = 1;
    /// `entity_kind`: bullet.
    pub const ENTITY_BULLET: u8 = 2;
    /// Event kind: an entity spawned.
    pub const EVENT_SPAWN: u8 = 1;
    /// Event kind: an entity was destroyed.
    pub const EVENT_DESTROY: u8 = 2;
    /// Event kind: a rock split in two.
    pub const EVENT_SPLIT: u8 = 3;
    /// Event kind: a ship died.
    pub const EVENT_DEATH: u8 = 4;
    /// Event kind: a player's score changed.
    pub const EVENT_SCORE: u8 = 5;
    /// Event kind: a new wave started.
    pub const EVENT_WAVE: u8 = 6;
    /// Event kind: a round started.
    pub const EVENT_ROUND_STARTED: u8 = 7;
    /// Event kind: a round ended; its standings follow.
    pub const EVENT_ROUND_ENDED: u8 = 8;
    /// Event kind: one player's place and statistics in the round that just ended.
    pub const EVENT_STANDING: u8 = 9;
    /// `RoundEnded.reason`: every player is out of lives.
    pub const ROUND_END_ALL_OUT: u8 = 0;
    /// `RoundEnded.reason`: one player is left with lives (PvP).
    pub const ROUND_END_LAST_ALIVE: u8 = 1;
    /// `RoundEnded.reason`: a score reached the score limit (PvP).
    pub const ROUND_END_SCORE_LIMIT: u8 = 2;
    /// `RoundEnded.reason`: the round's time limit was reached (PvP).
    pub const ROUND_END_TIME_LIMIT: u8 = 3;
    /// `RoundEnded.winner` when nobody was in the round.
    pub const ROUND_NO_WINNER: u8 = 0xFF;
    /// `Death.by` when a rock killed the ship.
    pub const DEATH_BY_ROCK: u8 = 0xFF;
}

protocol_consts! { list_bits, "Snapshot bit widths (SPEC §4.3, §6)";
    /// Record `mode`: 0 absolute, 1 residual.
    pub const MODE_BITS: u32 = 1;
    /// A player slot.
    pub const SLOT_BITS: u32 = 4;
    /// Ship record `flags`.
    pub const SHIP_FLAGS_BITS: u32 = 2;
    /// Ship record `buttons`.
    pub const BUTTONS_BITS: u32 = 4;
    /// Rock `size`.
    pub const SIZE_BITS: u32 = 2;
    /// Bullet `owner` (a slot).
    pub const OWNER_BITS: u32 = 4;
    /// Pose `qx`, `qy`: two's complement each.
    pub const POSITION_BITS: u32 = 18;
    /// Pose `h` (heading).
    pub const HEADING_BITS: u32 = 11;
    /// Pose `ε` (parity).
    pub const PARITY_BITS: u32 = 1;
    /// Rock and bullet `speed`, unsigned.
    pub const SPEED_BITS: u32 = 14;
    /// Ship body velocity, per component, two's complement.
    pub const SHIP_VELOCITY_BITS: u32 = 16;
    /// Player record `lives`.
    pub const LIVES_BITS: u32 = 3;
    /// Player record `alive`.
    pub const ALIVE_BITS: u32 = 1;
    /// Longest Exp-Golomb prefix a decoder accepts (SPEC §7): values up to 2³³ − 2.
    pub const MAX_GOLOMB_PREFIX: u32 = 32;
}

protocol_consts! { list_quant, "Quantization (SPEC §6)";
    /// Chart position scale: `qx = round(a_x/ρ · Q)`, clamped to ±Q (−2¹⁷ is never sent).
    pub const Q: i32 = (1 << 17) - 1;
    /// Heading steps per turn: `h = round(θ/2π · 2048) mod 2048`.
    pub const HEADING_STEPS: u32 = 2048;
    /// Velocity quantum, units/s (2⁻¹¹; 1 unit = 1 km, so ≈ 0.49 m/s).
    pub const VEL_STEP: f64 = 1.0 / 2048.0;
    /// Largest rock/bullet `speed` code (14 bits): `MAX_SPEED_CODE · VEL_STEP` ≈ 8 units/s.
    pub const MAX_SPEED_CODE: i32 = (1 << 14) - 1;
    /// Largest |residual| of `qx`, `qy`: the difference of two values in ±Q.
    pub const MAX_POSITION_RESIDUAL: i32 = 2 * Q;
    /// Residual `dh` lies in `-HEADING_STEPS/2 ..= HEADING_STEPS/2 − 1` (−1024..=1023).
    pub const MIN_HEADING_RESIDUAL: i32 = -1024;
    /// See [`MIN_HEADING_RESIDUAL`].
    pub const MAX_HEADING_RESIDUAL: i32 = 1023;
    /// Largest |residual| of a ship velocity component: the difference of two 16-bit values.
    pub const MAX_SHIP_VELOCITY_RESIDUAL: i32 = 65_535;
    /// Largest |residual| of a rock/bullet speed: the difference of two 14-bit values.
    pub const MAX_SPEED_RESIDUAL: i32 = MAX_SPEED_CODE;
}

/// Every constant above, in file order, for the code generator.
#[must_use]
pub fn table() -> Vec<Constant> {
    let mut out = Vec::new();
    list_version(&mut out);
    list_types(&mut out);
    list_codes(&mut out);
    list_limits(&mut out);
    list_fields(&mut out);
    list_bits(&mut out);
    list_quant(&mut out);
    out
}

/// The header stamped on the generated TypeScript file.
pub const GENERATED_HEADER: &str = "GENERATED by `make codegen` (cargo run -q -p kappa-proto --bin kappa-proto-codegen) from shared-proto/rust/src/consts.rs. Do not edit.";

/// The repository path of the generated TypeScript constants.
pub const TS_CONSTS_PATH: &str = "shared-proto/ts/src/consts.generated.ts";

/// The text of `shared-proto/ts/src/consts.generated.ts`.
#[must_use]
pub fn consts_ts() -> String {
    use core::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(o, "// {GENERATED_HEADER}");
    let mut group = "";
    for c in table() {
        if c.group != group {
            group = c.group;
            let _ = writeln!(o, "\n// ## {group}\n");
        }
        let doc: Vec<&str> = c.doc.lines().map(str::trim).collect();
        let doc = doc.join(" ").replace("*/", "* /");
        // Rust intra-doc links `[`X`]` read as plain code in TypeScript.
        let doc = doc.replace("[`", "`").replace("`]", "`");
        let value = match c.value {
            ConstValue::Int(v) if c.name.starts_with("KEYFRAME") => format!("0x{v:X}"),
            ConstValue::Int(v) if c.name.starts_with("MSG_") => format!("0x{v:02X}"),
            ConstValue::Int(v) => v.to_string(),
            ConstValue::Float(v) => format!("{v:?}"),
        };
        let _ = writeln!(o, "/** {doc} */");
        let _ = writeln!(o, "export const {} = {value};", c.name);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_values_fit_javascript() {
        let t = table();
        let mut names: Vec<_> = t.iter().map(|c| c.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), t.len());
        for c in &t {
            if let ConstValue::Int(v) = c.value {
                assert!(v.unsigned_abs() < 1 << 53, "{} = {v}", c.name);
            }
        }
    }

    #[test]
    fn generated_typescript_is_current() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../ts/src/consts.generated.ts");
        let on_disk = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            on_disk == consts_ts(),
            "{path} is stale: run `make codegen`"
        );
    }

    #[test]
    fn derived_values() {
        assert_eq!(Q, 131_071);
        assert_eq!(MAX_POSITION_RESIDUAL, 262_142);
        assert_eq!(MAX_SPEED_CODE, 16_383);
        assert!((f64::from(MAX_SPEED_CODE) * VEL_STEP - 8.0).abs() < 1e-3);
        assert_eq!(HEADING_STEPS, 1 << HEADING_BITS);
    }
}
