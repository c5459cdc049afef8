//! The table CRC (SPEC §6.4): CRC-32/ISO-HDLC of the canonical encoding of a reference table.

use crate::bits::BitWriter;
use crate::consts::MAX_PLAYERS_PER_MATCH;
use crate::error::{DecodeError, EncodeError};
use crate::list::List;
use crate::snapshot::{
    BulletRecord, RockRecord, ShipRecord, WRITE_BULLET, WRITE_ROCK, WRITE_SHIP, write_section,
};

/// The reflected polynomial of CRC-32/ISO-HDLC (zlib, PNG, Ethernet).
const POLY: u32 = 0xEDB8_8320;

const TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { POLY ^ (c >> 1) } else { c >> 1 };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// CRC-32/ISO-HDLC of `bytes` (check value: `crc32(b"123456789") == 0xCBF4_3926`).
#[must_use]
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c = TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

/// The canonical encoding of a reference table T (SPEC §6.4) into `scratch` (grown as needed and
/// reused, so a caller that keeps it allocates nothing after the first call): the keyframe bit
/// stream of sections 1–3, all records absolute with ages counted from T and ids ascending, and
/// sections 4–5 empty. Returns the length.
///
/// # Errors
/// [`EncodeError::Invalid`] for a residual record or any value a keyframe may not carry.
pub fn canonical_table(
    ships: List<'_, ShipRecord>,
    rocks: List<'_, RockRecord>,
    bullets: List<'_, BulletRecord>,
    scratch: &mut Vec<u8>,
) -> Result<usize, EncodeError> {
    if scratch.len() < 256 {
        scratch.resize(256, 0);
    }
    loop {
        let mut w = BitWriter::new(scratch.as_mut_slice());
        let r = (|| {
            write_section(
                &mut w,
                ships.iter(),
                Some(MAX_PLAYERS_PER_MATCH),
                true,
                WRITE_SHIP,
            )?;
            write_section(&mut w, rocks.iter(), None, true, WRITE_ROCK)?;
            write_section(&mut w, bullets.iter(), None, true, WRITE_BULLET)?;
            w.write_ue(0)?;
            w.write_ue(0)
        })();
        match r {
            Ok(()) => return Ok(w.finish()),
            Err(EncodeError::BufferTooSmall) => {
                let n = scratch.len() * 2;
                scratch.resize(n, 0);
            }
            Err(e) => return Err(e),
        }
    }
}

/// `table_crc` of the snapshot header: [`crc32`] of [`canonical_table`].
///
/// # Errors
/// As [`canonical_table`].
pub fn table_crc(
    ships: List<'_, ShipRecord>,
    rocks: List<'_, RockRecord>,
    bullets: List<'_, BulletRecord>,
    scratch: &mut Vec<u8>,
) -> Result<u32, EncodeError> {
    let n = canonical_table(ships, rocks, bullets, scratch)?;
    let bytes = scratch
        .get(..n)
        .ok_or(EncodeError::Invalid(DecodeError::Truncated))?;
    Ok(crc32(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn empty_table() {
        let mut scratch = Vec::new();
        let e = List::from_slice(&[]);
        let n = canonical_table(
            e,
            List::from_slice(&[]),
            List::from_slice(&[]),
            &mut scratch,
        )
        .unwrap();
        // Five ue(0) = five one bits.
        assert_eq!(&scratch[..n], &[0b1_1111]);
        let _ = e;
    }
}
