//! How the bytes of a malformed case are made, as data: a [`Recipe`] is literal bytes, an
//! [`Edit`] list applied to the encoding of a valid [`Base`] message, a `Join` with raw name
//! bytes, or a snapshot header followed by a hand-written bit stream of [`Field`]s.
//!
//! A recipe that cannot be followed (an edit past the end) leaves the bytes as they are; the
//! case then fails to give its expected error, so the generator reports it.

use kappa_proto::bits::BitWriter;
use kappa_proto::consts::{KEYFRAME_BASELINE, MSG_SNAPSHOT};
use kappa_proto::{ClientMsg, ServerMsg};

/// A valid message whose encoding an [`Edit`] list changes; its value is in `cases`.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Base {
    /// `Join` of "Ada".
    Join,
    /// `Input` of three buttons at tick 9.
    Input,
    /// The player `Welcome` of the valid cases.
    Welcome,
    /// The same `Welcome` for a spectator.
    SpectatorWelcome,
    /// The small keyframe of the valid cases (hash, one record per section).
    SmallSnapshot,
    /// `Events` holding one `Death`.
    DeathEvent,
    /// `Events` holding one `Spawn`.
    SpawnEvent,
    /// `Events` holding one `RoundEnded`.
    RoundEndedEvent,
    /// `Events` holding one `Standing`.
    StandingEvent,
    /// `Error` with the text "ab".
    Error,
    /// A two-player `Roster`.
    Roster,
}

/// One change to a message's bytes.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Edit {
    /// Set the byte at an offset.
    Set(usize, u8),
    /// Overwrite bytes from an offset.
    Splice(usize, &'static [u8]),
    /// Keep only the first n bytes.
    Truncate(usize),
    /// Drop the last byte.
    DropLast,
    /// Append a byte.
    Append(u8),
}

/// Which snapshot header precedes a hand-written stream: tick 100, a delta against tick 90 or
/// a keyframe.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Header {
    /// Baseline 90.
    Delta,
    /// Baseline `KEYFRAME_BASELINE`.
    Keyframe,
}

/// One field of a hand-written snapshot bit stream (SPEC §7).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Field {
    /// `ue(v)`.
    Ue(u64),
    /// `se(v)`.
    Se(i64),
    /// `v` in `n` bits.
    Bits(u64, u32),
    /// 33 zero bits, a one and 33 bits: an Exp-Golomb code with L = 33.
    UeL33,
    /// `ue(2³²)`: L = 32, a value past u32.
    UePastU32,
    /// A ship record head: id gap, mode bit, slot 1, the flags, buttons 5, age 3.
    ShipHead {
        /// `ue` id gap.
        gap: u64,
        /// The mode bit.
        residual: bool,
        /// The 2 flag bits.
        flags: u64,
    },
    /// An absolute pose with this `qx` (18 bits), `qy = 0`, `h = 0`, parity 0.
    AbsPose(i64),
}

/// The bytes of a malformed case.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Recipe {
    /// These bytes.
    Literal(&'static [u8]),
    /// A byte repeated.
    Repeat(u8, usize),
    /// A valid message, edited in order.
    Edited(Base, &'static [Edit]),
    /// A `Join` whose name is these bytes (length byte included by the recipe).
    JoinName(&'static [u8]),
    /// A snapshot header and a hand-written bit stream.
    Stream(Header, &'static [Field]),
}

/// The encodings of the [`Base`] messages.
pub(crate) trait Bases {
    /// The encoding of `base`.
    fn bytes(&self, base: Base) -> Vec<u8>;
}

impl Recipe {
    /// The bytes this recipe makes.
    pub(crate) fn bytes(&self, bases: &impl Bases) -> Vec<u8> {
        match *self {
            Self::Literal(b) => b.to_vec(),
            Self::Repeat(b, n) => vec![b; n],
            Self::Edited(base, edits) => edits.iter().fold(bases.bytes(base), |b, e| apply(b, *e)),
            Self::JoinName(name) => {
                let mut b = bases.bytes(Base::Join);
                // Cut the base's name: its length byte and the three bytes of "Ada".
                b.truncate(b.len().saturating_sub(4));
                // A name is ≤ 255 bytes here (the table's names are short).
                b.push(name.len() as u8);
                b.extend_from_slice(name);
                b
            }
            Self::Stream(header, fields) => stream(header, fields),
        }
    }
}

fn apply(mut bytes: Vec<u8>, e: Edit) -> Vec<u8> {
    match e {
        Edit::Set(at, v) => {
            if let Some(b) = bytes.get_mut(at) {
                *b = v;
            }
        }
        Edit::Splice(at, with) => {
            if let Some(b) = bytes.get_mut(at..at + with.len()) {
                b.copy_from_slice(with);
            }
        }
        Edit::Truncate(n) => bytes.truncate(n),
        Edit::DropLast => {
            bytes.pop();
        }
        Edit::Append(v) => bytes.push(v),
    }
    bytes
}

fn stream(header: Header, fields: &[Field]) -> Vec<u8> {
    let baseline = match header {
        Header::Delta => 90,
        Header::Keyframe => KEYFRAME_BASELINE,
    };
    let mut b = vec![MSG_SNAPSHOT];
    b.extend_from_slice(&100u32.to_le_bytes());
    b.extend_from_slice(&baseline.to_le_bytes());
    // Flags 0, part 0, no hash; a fixed CRC and input ack.
    b.extend_from_slice(&[0, 0]);
    b.extend_from_slice(&0xA5A5_5A5Au32.to_le_bytes());
    b.extend_from_slice(&99u32.to_le_bytes());
    let mut buf = [0u8; 256];
    let mut w = BitWriter::new(&mut buf);
    for f in fields {
        write_field(&mut w, *f);
    }
    let n = w.finish();
    b.extend_from_slice(&buf[..n]);
    b
}

/// A write that fails (a stream longer than the buffer) is a generator bug and shows up as a
/// case that does not give its expected error.
fn write_field(w: &mut BitWriter<'_>, f: Field) {
    let _ = match f {
        Field::Ue(v) => w.write_ue(v),
        Field::Se(v) => w.write_se(v),
        Field::Bits(v, n) => w.write_bits(v, n),
        Field::UeL33 => w
            .write_bits(0, 33)
            .and_then(|()| w.write_bit(true))
            .and_then(|()| w.write_bits(0, 33)),
        Field::UePastU32 => w.write_ue(1 << 32),
        Field::ShipHead {
            gap,
            residual,
            flags,
        } => w
            .write_ue(gap)
            .and_then(|()| w.write_bits(u64::from(residual), 1))
            .and_then(|()| w.write_bits(1, 4))
            .and_then(|()| w.write_bits(flags, 2))
            .and_then(|()| w.write_bits(5, 4))
            .and_then(|()| w.write_ue(3)),
        Field::AbsPose(qx) => w
            .write_signed(qx, 18)
            .and_then(|()| w.write_signed(0, 18))
            .and_then(|()| w.write_bits(0, 11))
            .and_then(|()| w.write_bits(0, 1)),
    };
}

/// The encoding of a client message; empty if it does not encode (then the case fails).
pub(crate) fn enc_client(m: &ClientMsg<'_>) -> Vec<u8> {
    m.encode_vec().unwrap_or_default()
}

/// The encoding of a server message; empty if it does not encode (then the case fails).
pub(crate) fn enc_server(m: &ServerMsg<'_>) -> Vec<u8> {
    m.encode_vec().unwrap_or_default()
}
