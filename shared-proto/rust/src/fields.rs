//! Fields shared by messages of both directions (SPEC §3–4): the rejoin [`Token`], the
//! [`Role`], player names ([`check_name`]) and slots.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    MAX_NAME_BYTES, MAX_PLAYERS_PER_MATCH, ROLE_PLAYER, ROLE_SPECTATOR, TOKEN_BYTES,
};
use crate::error::{DecodeError, EncodeError};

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

/// Read a length-prefixed name and check it ([`check_name`]).
pub(crate) fn read_name<'a>(r: &mut BitReader<'a>) -> Result<&'a str, DecodeError> {
    let len = usize::from(r.read_u8()?);
    if len == 0 || len > MAX_NAME_BYTES {
        return Err(DecodeError::BadName);
    }
    let bytes = r.read_bytes(len)?;
    let name = core::str::from_utf8(bytes).map_err(|_| DecodeError::BadUtf8)?;
    check_name(name)?;
    Ok(name)
}

/// Write a name after checking it ([`check_name`]).
pub(crate) fn write_name(w: &mut BitWriter<'_>, name: &str) -> Result<(), EncodeError> {
    check_name(name)?;
    w.write_str(name)
}

/// `slot` if it is a player's slot (0..=15), else [`DecodeError::BadValue`].
pub(crate) fn check_slot(slot: u8) -> Result<u8, DecodeError> {
    if usize::from(slot) < MAX_PLAYERS_PER_MATCH {
        Ok(slot)
    } else {
        Err(DecodeError::BadValue)
    }
}

/// Read the 16 bytes of a token.
pub(crate) fn read_token(r: &mut BitReader<'_>) -> Result<Token, DecodeError> {
    let bytes = r.read_bytes(TOKEN_BYTES)?;
    let mut token = [0u8; TOKEN_BYTES];
    token.copy_from_slice(bytes);
    Ok(token)
}
