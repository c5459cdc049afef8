//! The two per-message error types (STYLE.md 6): small `Copy` enums with a hand-written `Display`.

use core::fmt;

use crate::consts::{
    ERR_BAD_MESSAGE, ERR_BAD_NAME, ERR_OVERSIZE, ERR_UNKNOWN_TYPE, ERR_VERSION_MISMATCH,
};

/// Why a message did not decode. Each defect has its own variant (tests and the golden vectors
/// name it); [`DecodeError::error_code`] maps it to the SPEC §5 code the server sends back.
///
/// Decoders check fields in wire order and report the first defect (SPEC §9), so the Rust and
/// the TypeScript codec give the same variant for the same bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DecodeError {
    /// The message ends before a field does (also: an empty message).
    Truncated,
    /// Bytes left after the last field (a bit stream: a whole unused byte).
    TrailingBytes,
    /// Longer than the direction's maximum (`MAX_CLIENT_MESSAGE_BYTES` / `MAX_SERVER_MESSAGE_BYTES`).
    Oversize,
    /// Byte 0 is not a message type of this direction.
    UnknownType,
    /// `Join.version` or `Welcome.version` is not `PROTOCOL_VERSION`; the rest is not parsed.
    VersionMismatch,
    /// A `bool` byte other than 0 or 1.
    BadBool,
    /// A reserved bit is set (buttons bits 4–7, flags, options).
    ReservedBits,
    /// A field value outside its range (role, slot, surface, rock size, an id past `u32`, …).
    BadValue,
    /// A count outside its limit (`Input` 1..=32, `Roster` ≤ 16, ships/players ≤ 16, …).
    BadCount,
    /// Slots not strictly ascending (snapshot players, roster).
    BadOrder,
    /// An Exp-Golomb code with more than `MAX_GOLOMB_PREFIX` leading zeros.
    GolombTooLong,
    /// The padding bits of a bit stream's last byte are not zero.
    NonzeroPadding,
    /// A `str` that is not UTF-8.
    BadUtf8,
    /// A name that is empty, too long or has a forbidden character (SPEC §3).
    BadName,
}

impl DecodeError {
    /// Every variant, in declaration order.
    pub const ALL: [Self; 14] = [
        Self::Truncated,
        Self::TrailingBytes,
        Self::Oversize,
        Self::UnknownType,
        Self::VersionMismatch,
        Self::BadBool,
        Self::ReservedBits,
        Self::BadValue,
        Self::BadCount,
        Self::BadOrder,
        Self::GolombTooLong,
        Self::NonzeroPadding,
        Self::BadUtf8,
        Self::BadName,
    ];

    /// The SPEC §5 code to send in `Error` (e.g. `BAD_MESSAGE` = 1 for most defects).
    #[must_use]
    pub const fn error_code(self) -> u16 {
        match self {
            Self::Oversize => ERR_OVERSIZE,
            Self::UnknownType => ERR_UNKNOWN_TYPE,
            Self::VersionMismatch => ERR_VERSION_MISMATCH,
            Self::BadName => ERR_BAD_NAME,
            _ => ERR_BAD_MESSAGE,
        }
    }

    /// The name used by the golden vectors, e.g. `"TRAILING_BYTES"`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Truncated => "TRUNCATED",
            Self::TrailingBytes => "TRAILING_BYTES",
            Self::Oversize => "OVERSIZE",
            Self::UnknownType => "UNKNOWN_TYPE",
            Self::VersionMismatch => "VERSION_MISMATCH",
            Self::BadBool => "BAD_BOOL",
            Self::ReservedBits => "RESERVED_BITS",
            Self::BadValue => "BAD_VALUE",
            Self::BadCount => "BAD_COUNT",
            Self::BadOrder => "BAD_ORDER",
            Self::GolombTooLong => "GOLOMB_TOO_LONG",
            Self::NonzeroPadding => "NONZERO_PADDING",
            Self::BadUtf8 => "BAD_UTF8",
            Self::BadName => "BAD_NAME",
        }
    }

    /// The inverse of [`DecodeError::name`].
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self {
            Self::Truncated => "message truncated",
            Self::TrailingBytes => "trailing bytes after the message",
            Self::Oversize => "message larger than the protocol maximum",
            Self::UnknownType => "unknown message type",
            Self::VersionMismatch => "protocol version mismatch",
            Self::BadBool => "bool byte not 0 or 1",
            Self::ReservedBits => "reserved bits set",
            Self::BadValue => "field value out of range",
            Self::BadCount => "count out of range",
            Self::BadOrder => "items not in ascending order",
            Self::GolombTooLong => "Exp-Golomb code longer than 32 prefix bits",
            Self::NonzeroPadding => "nonzero padding bits",
            Self::BadUtf8 => "string is not UTF-8",
            Self::BadName => "name empty, too long or with a forbidden character",
        };
        write!(f, "{what} ({})", self.name())
    }
}

impl core::error::Error for DecodeError {}

/// Why a message could not be encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EncodeError {
    /// The caller's buffer is too small; `MAX_SERVER_MESSAGE_BYTES` (or
    /// `MAX_CLIENT_MESSAGE_BYTES`) bytes always suffice for a message that encodes.
    BufferTooSmall,
    /// The message would exceed its direction's maximum size (a snapshot: use
    /// [`crate::parts::encode_snapshot_parts`]).
    TooLarge,
    /// A field that the decoder would reject, named by the error it would give.
    Invalid(DecodeError),
    /// A snapshot that needs more than 256 parts.
    TooManyParts,
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BufferTooSmall => f.write_str("output buffer too small"),
            Self::TooLarge => f.write_str("message larger than the protocol maximum"),
            Self::Invalid(e) => write!(f, "invalid message: {e}"),
            Self::TooManyParts => f.write_str("snapshot needs more than 256 parts"),
        }
    }
}

impl core::error::Error for EncodeError {}

impl From<DecodeError> for EncodeError {
    fn from(e: DecodeError) -> Self {
        Self::Invalid(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_codes() {
        for e in DecodeError::ALL {
            assert_eq!(DecodeError::from_name(e.name()), Some(e));
            assert!(e.to_string().contains(e.name()));
        }
        assert_eq!(DecodeError::BadName.error_code(), 10);
        assert_eq!(DecodeError::Truncated.error_code(), 1);
        assert_eq!(DecodeError::Oversize.error_code(), 4);
        assert_eq!(DecodeError::UnknownType.error_code(), 2);
        assert_eq!(DecodeError::VersionMismatch.error_code(), 3);
        assert_eq!(DecodeError::from_name("NOPE"), None);
    }
}
