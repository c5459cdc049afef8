//! The `Welcome` message (SPEC §4.1): [`Welcome`], its outlines ([`Shape`]) and the match's
//! [`SurfaceCode`], with their codec. The surface is an integer here: which geometry a code
//! names is `kappa-geom`'s (`SurfaceKind::from_code`), joined to this by `kappa-net`.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    MAX_PLAYERS_PER_MATCH, OPTIONS_MASK, PROTOCOL_VERSION, SPECTATOR_SLOT, SURFACE_ELLIPTIC,
    SURFACE_GENUS2, SURFACE_TORUS, TOKEN_BYTES,
};
use crate::error::{DecodeError, EncodeError};
use crate::fields::{Role, Token, check_slot, read_token};
use crate::list::{List, ListItem, read_list};

/// The wire code of a surface (`Welcome.surface`): 0 torus, 1 elliptic, 2 genus2; the decoder
/// rejects any other value, so a `SurfaceCode` always holds one of the three.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SurfaceCode(u8);

impl SurfaceCode {
    /// [`SURFACE_TORUS`].
    pub const TORUS: Self = Self(SURFACE_TORUS);
    /// [`SURFACE_ELLIPTIC`].
    pub const ELLIPTIC: Self = Self(SURFACE_ELLIPTIC);
    /// [`SURFACE_GENUS2`].
    pub const GENUS2: Self = Self(SURFACE_GENUS2);
    /// All three, ascending.
    pub const ALL: [Self; 3] = [Self::TORUS, Self::ELLIPTIC, Self::GENUS2];

    /// The code `v`; `None` for a value that names no surface (3 and above).
    #[inline]
    #[must_use]
    pub const fn new(v: u8) -> Option<Self> {
        match v {
            SURFACE_TORUS | SURFACE_ELLIPTIC | SURFACE_GENUS2 => Some(Self(v)),
            _ => None,
        }
    }

    /// The wire byte.
    #[inline]
    #[must_use]
    pub const fn get(self) -> u8 {
        self.0
    }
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
    pub surface: SurfaceCode,
    /// Simulation rate, Hz (60).
    pub tick_rate: u16,
    /// Snapshot rate, Hz (default 30).
    pub snapshot_rate: u16,
    /// 1..=16.
    pub max_players: u8,
    /// Bit 0 PvP, bit 1 friendly fire; the other bits zero.
    pub options: u8,
    /// The simulation constants in wire order (SPEC §4.1; the server sends
    /// `kappa_net::wire_constants()`); finite, ≤ 255.
    pub constants: List<'a, f64>,
    /// Outlines (ship, rock small/medium/large, bullet), ≤ 255 of ≤ 255 vertices each.
    pub shapes: List<'a, Shape<'a>>,
}

/// One outline: vertices `(x, y)` in body coordinates as a fraction ×127 of the body's radius.
pub type Shape<'a> = List<'a, [i8; 2]>;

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
pub(crate) fn read_welcome<'a>(r: &mut BitReader<'a>) -> Result<Welcome<'a>, DecodeError> {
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
    let surface = SurfaceCode::new(r.read_u8()?).ok_or(DecodeError::BadValue)?;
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

pub(crate) fn write_welcome(w: &mut BitWriter<'_>, m: &Welcome<'_>) -> Result<(), EncodeError> {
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
    w.write_u8(m.surface.get())?;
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
