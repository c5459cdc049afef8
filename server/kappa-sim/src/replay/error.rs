//! Why bytes are not a replay ([`ReplayError`], with the [`Field`] or [`Inconsistency`] at
//! fault) and why a re-run failed ([`PlayError`]: a bad config or the first hash that differs).

use core::fmt;

use super::{FORMAT_VERSION, OLDEST_READ_VERSION};
use crate::world::ConfigError;

/// A header field or record part, for [`ReplayError::BadField`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// Surface code (0 torus, 1 elliptic, 2 genus2).
    Surface,
    /// Flag byte (undefined bits set).
    Flags,
    /// Lives (outside `1..=MAX_LIVES`).
    Lives,
    /// Integrator code (0…3).
    Integrator,
    /// A frame's tick (over [`super::MAX_REPLAY_TICKS`]).
    Ticks,
    /// A frame's record count (more than three per player and tick of the frame's span).
    RecordCount,
    /// A varint (over 10 bytes, over 64 bits, or not in its shortest form).
    Varint,
    /// A record's op (unknown kind).
    Op,
    /// A record's player (not below `MAX_PLAYERS`).
    Player,
    /// A record's buttons (undefined bits set).
    Buttons,
    /// A frame's kind byte (neither check nor end).
    FrameKind,
    /// A frame's length (over [`super::MAX_FRAME_BYTES`], or not the length of its content).
    FrameLength,
    /// A name record's name (empty, over [`super::MAX_NAME_BYTES`], not UTF-8, or with a
    /// control character).
    Name,
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Surface => "surface code",
            Self::Flags => "flag byte",
            Self::Lives => "lives",
            Self::Integrator => "integrator code",
            Self::Ticks => "tick count",
            Self::RecordCount => "record count",
            Self::Varint => "varint",
            Self::Op => "record op",
            Self::Player => "player id",
            Self::Buttons => "buttons",
            Self::FrameKind => "frame kind",
            Self::FrameLength => "frame length",
            Self::Name => "player name",
        })
    }
}

/// A record or frame that does not fit the match so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inconsistency {
    /// A record's tick is not inside its frame's span (`[previous frame's tick, this frame's
    /// tick)`, or up to and including the tick of an end frame).
    OutsideFrame,
    /// A check frame's tick is not after the previous frame's (or an end frame's is before it).
    FrameTick,
    /// A join of a player already in the match.
    JoinTwice,
    /// A leave or buttons of a player not in the match.
    AbsentPlayer,
}

impl fmt::Display for Inconsistency {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::OutsideFrame => "record outside its frame's ticks",
            Self::FrameTick => "frame tick not after the previous frame's",
            Self::JoinTwice => "join of a player already in the match",
            Self::AbsentPlayer => "input or leave of a player not in the match",
        })
    }
}

/// Why bytes are not a valid replay. Offsets are byte offsets into the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayError {
    /// The input does not start with [`super::MAGIC`]: not a replay file.
    NotAReplay,
    /// A replay of a format version this code does not read.
    UnsupportedVersion(u16),
    /// The input ends inside the header (a file cut before its first frame is still a
    /// replay; one cut inside its header is not).
    Truncated {
        /// Where the incomplete item starts.
        offset: usize,
    },
    /// A value out of range.
    BadField {
        /// Where it starts.
        offset: usize,
        /// Which field.
        field: Field,
    },
    /// Record number `index` (counted over the whole file, name records too), or the frame
    /// holding it, does not
    /// fit the match.
    Inconsistent {
        /// Where the record or frame starts.
        offset: usize,
        /// The record's index (the frame's first record's, for a frame).
        index: usize,
        /// How.
        what: Inconsistency,
    },
    /// Bytes after the end frame.
    TrailingBytes {
        /// Where the extra bytes start.
        offset: usize,
    },
    /// The header's or a frame's checksum does not match, and it is not the file's torn
    /// last write (more bytes follow it): the file is corrupt.
    Checksum {
        /// Where the header or frame starts.
        offset: usize,
        /// As stored.
        stored: u64,
        /// As computed.
        computed: u64,
    },
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotAReplay => write!(f, "not a kappa-sim replay (bad magic)"),
            Self::UnsupportedVersion(1) => write!(
                f,
                "replay format version 1 was recorded under older game rules (before rounds) \
                 and cannot be re-run identically by this build (it reads versions \
                 {OLDEST_READ_VERSION}–{FORMAT_VERSION})"
            ),
            Self::UnsupportedVersion(2) => write!(
                f,
                "replay format version 2 (one block written when the match ended) is no longer \
                 read: this build reads versions {OLDEST_READ_VERSION}–{FORMAT_VERSION} \
                 (streamed frames with state hashes); re-record the match"
            ),
            Self::UnsupportedVersion(v) => write!(
                f,
                "unsupported replay format version {v} (this build reads \
                 {OLDEST_READ_VERSION}–{FORMAT_VERSION})"
            ),
            Self::Truncated { offset } => {
                write!(f, "replay truncated inside its header at byte {offset}")
            }
            Self::BadField { offset, field } => write!(f, "bad {field} at byte {offset}"),
            Self::Inconsistent {
                offset,
                index,
                what,
            } => write!(f, "record {index} at byte {offset}: {what}"),
            Self::TrailingBytes { offset } => {
                write!(f, "unexpected bytes after the end frame at byte {offset}")
            }
            Self::Checksum {
                offset,
                stored,
                computed,
            } => write!(
                f,
                "checksum mismatch at byte {offset} (stored {stored:016x}, computed \
                 {computed:016x}): corrupt file"
            ),
        }
    }
}

impl std::error::Error for ReplayError {}

/// Why [`super::Replay::play`] failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlayError {
    /// A hand-built replay with an invalid config (parsed ones are valid).
    Config(ConfigError),
    /// The re-run's state hash differs from the recorded one: the first such tick.
    Diverged {
        /// After this many steps.
        tick: u64,
        /// In the file.
        recorded: u64,
        /// Of the re-run.
        computed: u64,
    },
}

impl From<ConfigError> for PlayError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl fmt::Display for PlayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Config(e) => write!(f, "{e}"),
            Self::Diverged {
                tick,
                recorded,
                computed,
            } => write!(
                f,
                "the re-run differs from the recording at tick {tick} (recorded hash \
                 {recorded:016x}, re-run {computed:016x})"
            ),
        }
    }
}

impl std::error::Error for PlayError {}

impl From<crate::bytes::Truncated> for ReplayError {
    fn from(t: crate::bytes::Truncated) -> Self {
        Self::Truncated { offset: t.offset }
    }
}
