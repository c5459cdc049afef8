//! Bit streams (SPEC §7) and, through them, every byte field: the one home of the wire's bit
//! order and endianness (STYLE.md 10).
//!
//! Bits go least significant first into consecutive bytes, starting at bit 0 of each byte, and an
//! `n`-bit field holds the low n bits of its value LSB first. So a byte-aligned 16-, 32- or
//! 64-bit field *is* a little-endian integer, and the byte-level messages use the same reader and
//! writer as the snapshot bit stream.
//!
//! `ue(u)`: with `v = u + 1` and `L = ⌊log₂ v⌋`, L zero bits, a one bit, then `v − 2^L` as an
//! L-bit field. `se(s)`: zigzag (`s ≥ 0 → 2s`, `s < 0 → −2s − 1`), then `ue`.

use crate::consts::MAX_GOLOMB_PREFIX;
use crate::error::{DecodeError, EncodeError};

/// The largest value `ue` can carry with `L ≤ 32`: `2³³ − 2`.
pub const MAX_UE: u64 = (1 << (MAX_GOLOMB_PREFIX + 1)) - 2;
/// The largest |s| that `se` can carry: `2³² − 1` (either sign).
pub const MAX_SE_ABS: i64 = (1 << MAX_GOLOMB_PREFIX) - 1;

/// Zigzag: `s ≥ 0 → 2s`, `s < 0 → −2s − 1`. Defined for |s| ≤ 2⁶² so it never overflows.
#[inline]
#[must_use]
pub const fn zigzag(s: i64) -> u64 {
    if s >= 0 {
        (s as u64) << 1
    } else {
        (((-(s + 1)) as u64) << 1) | 1
    }
}

/// The inverse of [`zigzag`].
#[inline]
#[must_use]
pub const fn unzigzag(u: u64) -> i64 {
    let half = (u >> 1) as i64;
    if u & 1 == 0 { half } else { -half - 1 }
}

/// Length in bits of `ue(u)`: `2L + 1`.
#[inline]
#[must_use]
pub const fn ue_len(u: u64) -> u32 {
    let v = u.saturating_add(1);
    let l = 63 - v.leading_zeros();
    2 * l + 1
}

/// Length in bits of `se(s)`.
#[inline]
#[must_use]
pub const fn se_len(s: i64) -> u32 {
    ue_len(zigzag(s))
}

/// Reads fields from a borrowed byte slice. Every read checks the length first and returns
/// [`DecodeError::Truncated`] past the end; nothing here can panic.
#[derive(Clone, Copy, Debug)]
pub struct BitReader<'a> {
    data: &'a [u8],
    /// Position in bits from the start of `data`.
    pos: usize,
}

impl<'a> BitReader<'a> {
    /// A reader at bit 0 of `data`.
    #[inline]
    #[must_use]
    pub const fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    /// The bits read so far.
    #[inline]
    #[must_use]
    pub const fn bit_position(&self) -> usize {
        self.pos
    }

    /// The bits left.
    #[inline]
    #[must_use]
    pub const fn remaining_bits(&self) -> usize {
        // `pos` never passes the end: every read checks first.
        self.data.len() * 8 - self.pos
    }

    /// The whole bytes left after the current (partly read) byte; at a byte boundary, the bytes left.
    #[inline]
    #[must_use]
    pub const fn remaining_bytes(&self) -> usize {
        self.remaining_bits() / 8
    }

    /// Read `n ≤ 64` bits as an unsigned value (LSB first).
    ///
    /// # Errors
    /// [`DecodeError::Truncated`] if fewer than `n` bits are left.
    #[inline]
    pub fn read_bits(&mut self, n: u32) -> Result<u64, DecodeError> {
        debug_assert!(n <= 64);
        let n = n.min(64) as usize;
        if n > self.remaining_bits() {
            return Err(DecodeError::Truncated);
        }
        let mut value = 0u64;
        let mut got = 0usize;
        while got < n {
            let Some(&byte) = self.data.get(self.pos / 8) else {
                return Err(DecodeError::Truncated);
            };
            let offset = self.pos % 8;
            let take = (8 - offset).min(n - got);
            let bits = (u64::from(byte) >> offset) & ((1u64 << take) - 1);
            value |= bits << got;
            got += take;
            self.pos += take;
        }
        Ok(value)
    }

    /// Read one bit.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`] at the end.
    #[inline]
    pub fn read_bit(&mut self) -> Result<bool, DecodeError> {
        let Some(&byte) = self.data.get(self.pos / 8) else {
            return Err(DecodeError::Truncated);
        };
        let bit = (byte >> (self.pos % 8)) & 1;
        self.pos += 1;
        Ok(bit == 1)
    }

    /// Read an `n`-bit two's complement field (1 ≤ n ≤ 64), sign-extended.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn read_signed(&mut self, n: u32) -> Result<i64, DecodeError> {
        let v = self.read_bits(n)?;
        let n = n.clamp(1, 64);
        let shift = 64 - n;
        Ok(((v << shift) as i64) >> shift)
    }

    /// Read `ue`.
    ///
    /// # Errors
    /// [`DecodeError::GolombTooLong`] at the 33rd leading zero, [`DecodeError::Truncated`] before.
    #[inline]
    pub fn read_ue(&mut self) -> Result<u64, DecodeError> {
        let mut l = 0u32;
        while !self.read_bit()? {
            l += 1;
            if l > MAX_GOLOMB_PREFIX {
                return Err(DecodeError::GolombTooLong);
            }
        }
        let rest = self.read_bits(l)?;
        Ok((1u64 << l) - 1 + rest)
    }

    /// Read `se`.
    ///
    /// # Errors
    /// As [`BitReader::read_ue`].
    #[inline]
    pub fn read_se(&mut self) -> Result<i64, DecodeError> {
        self.read_ue().map(unzigzag)
    }

    /// Read a byte.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn read_u8(&mut self) -> Result<u8, DecodeError> {
        // A value of 8 bits always fits.
        self.read_bits(8).map(|v| v as u8)
    }

    /// Read a little-endian `u16`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn read_u16(&mut self) -> Result<u16, DecodeError> {
        self.read_bits(16).map(|v| v as u16)
    }

    /// Read a little-endian `u32`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn read_u32(&mut self) -> Result<u32, DecodeError> {
        self.read_bits(32).map(|v| v as u32)
    }

    /// Read a little-endian `u64`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn read_u64(&mut self) -> Result<u64, DecodeError> {
        self.read_bits(64)
    }

    /// Read a little-endian IEEE 754 `f64`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn read_f64(&mut self) -> Result<f64, DecodeError> {
        self.read_u64().map(f64::from_bits)
    }

    /// Read a `bool` byte.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`], [`DecodeError::BadBool`] for a byte other than 0 or 1.
    #[inline]
    pub fn read_bool(&mut self) -> Result<bool, DecodeError> {
        match self.read_u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(DecodeError::BadBool),
        }
    }

    /// Borrow the next `n` bytes (the reader must be at a byte boundary).
    ///
    /// # Errors
    /// [`DecodeError::Truncated`]; [`DecodeError::BadValue`] off a byte boundary (a codec bug:
    /// byte fields never follow a bit field).
    #[inline]
    pub fn read_bytes(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        if !self.pos.is_multiple_of(8) {
            return Err(DecodeError::BadValue);
        }
        let start = self.pos / 8;
        let end = start.checked_add(n).ok_or(DecodeError::Truncated)?;
        let bytes = self.data.get(start..end).ok_or(DecodeError::Truncated)?;
        self.pos = end * 8;
        Ok(bytes)
    }

    /// Read a `str`: a `u8` length, then that many bytes of UTF-8.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`], [`DecodeError::BadUtf8`].
    #[inline]
    pub fn read_str(&mut self) -> Result<&'a str, DecodeError> {
        let len = self.read_u8()?;
        let bytes = self.read_bytes(usize::from(len))?;
        core::str::from_utf8(bytes).map_err(|_| DecodeError::BadUtf8)
    }

    /// Skip `n` bits.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    #[inline]
    pub fn skip_bits(&mut self, n: usize) -> Result<(), DecodeError> {
        if n > self.remaining_bits() {
            return Err(DecodeError::Truncated);
        }
        self.pos += n;
        Ok(())
    }

    /// End of a byte message: nothing may be left.
    ///
    /// # Errors
    /// [`DecodeError::TrailingBytes`].
    #[inline]
    pub fn finish_bytes(&self) -> Result<(), DecodeError> {
        if self.remaining_bits() == 0 {
            Ok(())
        } else {
            Err(DecodeError::TrailingBytes)
        }
    }

    /// End of a bit stream that ends the message: the rest of the current byte must be zero
    /// padding, and no whole byte may follow.
    ///
    /// # Errors
    /// [`DecodeError::NonzeroPadding`], then [`DecodeError::TrailingBytes`].
    pub fn finish_bits(&mut self) -> Result<(), DecodeError> {
        let pad = (8 - self.pos % 8) % 8;
        if pad > 0 {
            // `pad` bits are left in the current byte: `pos` is inside a byte that exists.
            let p = u32::try_from(pad).unwrap_or(8);
            if self.read_bits(p)? != 0 {
                return Err(DecodeError::NonzeroPadding);
            }
        }
        if self.remaining_bits() > 0 {
            return Err(DecodeError::TrailingBytes);
        }
        Ok(())
    }
}

/// Writes fields into a caller-owned buffer. Bytes are zeroed as they are first touched, so the
/// buffer may hold anything before. Every write checks the capacity first.
#[derive(Debug)]
pub struct BitWriter<'a> {
    buf: &'a mut [u8],
    /// Position in bits.
    pos: usize,
}

impl<'a> BitWriter<'a> {
    /// A writer at bit 0 of `buf`.
    #[inline]
    #[must_use]
    pub const fn new(buf: &'a mut [u8]) -> Self {
        Self { buf, pos: 0 }
    }

    /// The bits written so far.
    #[inline]
    #[must_use]
    pub const fn bit_position(&self) -> usize {
        self.pos
    }

    /// The bytes written so far, the last one padded: `⌈bits/8⌉`.
    #[inline]
    #[must_use]
    pub const fn byte_len(&self) -> usize {
        self.pos.div_ceil(8)
    }

    /// Write the low `n ≤ 64` bits of `value`, LSB first.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_bits(&mut self, value: u64, n: u32) -> Result<(), EncodeError> {
        debug_assert!(n <= 64);
        let n = n.min(64) as usize;
        if self.pos + n > self.buf.len() * 8 {
            return Err(EncodeError::BufferTooSmall);
        }
        let mut done = 0usize;
        while done < n {
            let offset = self.pos % 8;
            let take = (8 - offset).min(n - done);
            let bits = ((value >> done) & ((1u64 << take) - 1)) as u8;
            let Some(byte) = self.buf.get_mut(self.pos / 8) else {
                return Err(EncodeError::BufferTooSmall);
            };
            if offset == 0 {
                *byte = 0;
            }
            *byte |= bits << offset;
            done += take;
            self.pos += take;
        }
        Ok(())
    }

    /// Write one bit.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_bit(&mut self, bit: bool) -> Result<(), EncodeError> {
        self.write_bits(u64::from(bit), 1)
    }

    /// Write an `n`-bit two's complement field.
    ///
    /// # Errors
    /// [`EncodeError::Invalid`]`(BadValue)` if `value` does not fit n bits;
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_signed(&mut self, value: i64, n: u32) -> Result<(), EncodeError> {
        let n = n.clamp(1, 64);
        if n < 64 {
            let half = 1i64 << (n - 1);
            if value < -half || value >= half {
                return Err(EncodeError::Invalid(DecodeError::BadValue));
            }
        }
        self.write_bits(value as u64, n)
    }

    /// Write `ue(u)`.
    ///
    /// # Errors
    /// [`EncodeError::Invalid`]`(GolombTooLong)` for `u > MAX_UE`; [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_ue(&mut self, u: u64) -> Result<(), EncodeError> {
        if u > MAX_UE {
            return Err(EncodeError::Invalid(DecodeError::GolombTooLong));
        }
        let v = u + 1;
        let l = 63 - v.leading_zeros();
        if self.pos + (2 * l + 1) as usize > self.buf.len() * 8 {
            return Err(EncodeError::BufferTooSmall);
        }
        self.write_bits(0, l)?;
        self.write_bit(true)?;
        self.write_bits(v - (1u64 << l), l)
    }

    /// Write `se(s)`.
    ///
    /// # Errors
    /// [`EncodeError::Invalid`]`(GolombTooLong)` for `|s| > MAX_SE_ABS`; [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_se(&mut self, s: i64) -> Result<(), EncodeError> {
        if s.unsigned_abs() > MAX_SE_ABS.unsigned_abs() {
            return Err(EncodeError::Invalid(DecodeError::GolombTooLong));
        }
        self.write_ue(zigzag(s))
    }

    /// Write a byte.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_u8(&mut self, v: u8) -> Result<(), EncodeError> {
        self.write_bits(u64::from(v), 8)
    }

    /// Write a little-endian `u16`.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_u16(&mut self, v: u16) -> Result<(), EncodeError> {
        self.write_bits(u64::from(v), 16)
    }

    /// Write a little-endian `u32`.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_u32(&mut self, v: u32) -> Result<(), EncodeError> {
        self.write_bits(u64::from(v), 32)
    }

    /// Write a little-endian `u64`.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_u64(&mut self, v: u64) -> Result<(), EncodeError> {
        self.write_bits(v, 64)
    }

    /// Write a little-endian IEEE 754 `f64` (its bits exactly).
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_f64(&mut self, v: f64) -> Result<(), EncodeError> {
        self.write_u64(v.to_bits())
    }

    /// Write a `bool` byte.
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_bool(&mut self, v: bool) -> Result<(), EncodeError> {
        self.write_u8(u8::from(v))
    }

    /// Copy bytes (the writer must be at a byte boundary).
    ///
    /// # Errors
    /// [`EncodeError::BufferTooSmall`]; [`EncodeError::Invalid`]`(BadValue)` off a byte boundary.
    #[inline]
    pub fn write_bytes(&mut self, bytes: &[u8]) -> Result<(), EncodeError> {
        if !self.pos.is_multiple_of(8) {
            return Err(EncodeError::Invalid(DecodeError::BadValue));
        }
        let start = self.pos / 8;
        let dst = self
            .buf
            .get_mut(start..start + bytes.len())
            .ok_or(EncodeError::BufferTooSmall)?;
        dst.copy_from_slice(bytes);
        self.pos += bytes.len() * 8;
        Ok(())
    }

    /// Write a `str` (`u8` length, then the bytes).
    ///
    /// # Errors
    /// [`EncodeError::Invalid`]`(BadValue)` for a string over 255 bytes;
    /// [`EncodeError::BufferTooSmall`].
    #[inline]
    pub fn write_str(&mut self, s: &str) -> Result<(), EncodeError> {
        let len = u8::try_from(s.len()).map_err(|_| EncodeError::Invalid(DecodeError::BadValue))?;
        self.write_u8(len)?;
        self.write_bytes(s.as_bytes())
    }

    /// The bytes written (the last one zero-padded).
    #[inline]
    #[must_use]
    pub fn finish(self) -> usize {
        self.byte_len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn written(f: impl FnOnce(&mut BitWriter<'_>)) -> Vec<u8> {
        let mut buf = [0xAAu8; 64];
        let mut w = BitWriter::new(&mut buf);
        f(&mut w);
        let n = w.finish();
        buf[..n].to_vec()
    }

    #[test]
    fn lsb_first_layout() {
        // 3 bits 0b101, then 5 bits 0b11000: byte = 0b11000_101.
        assert_eq!(
            written(|w| {
                w.write_bits(0b101, 3).unwrap();
                w.write_bits(0b11000, 5).unwrap();
            }),
            [0b1100_0101]
        );
        // A byte-aligned u16/u32 is little-endian.
        assert_eq!(written(|w| w.write_u16(0x1234).unwrap()), [0x34, 0x12]);
        assert_eq!(
            written(|w| {
                w.write_bit(true).unwrap();
                w.write_u32(0x8000_0001).unwrap();
            }),
            [0x03, 0x00, 0x00, 0x00, 0x01]
        );
    }

    #[test]
    fn exp_golomb_exact_bits() {
        // ue(0) = "1"; ue(1) = 0,1, then (2−2)=0 in 1 bit → bits 0,1,0 → 0b010; ue(2) → 0b110.
        assert_eq!(written(|w| w.write_ue(0).unwrap()), [0b1]);
        assert_eq!(written(|w| w.write_ue(1).unwrap()), [0b010]);
        assert_eq!(written(|w| w.write_ue(2).unwrap()), [0b110]);
        // ue(6): v = 7, L = 2: 0,0,1 then 3 (=7−4) LSB first: 1,1 → 0b11100.
        assert_eq!(written(|w| w.write_ue(6).unwrap()), [0b1_1100]);
        assert_eq!(ue_len(0), 1);
        assert_eq!(ue_len(6), 5);
        assert_eq!(ue_len(MAX_UE), 65);
        // se: 0 → 0, 1 → 2, −1 → 1.
        assert_eq!(zigzag(0), 0);
        assert_eq!(zigzag(1), 2);
        assert_eq!(zigzag(-1), 1);
        assert_eq!(unzigzag(zigzag(-MAX_SE_ABS)), -MAX_SE_ABS);
        assert_eq!(zigzag(-MAX_SE_ABS), MAX_UE - 1);
        assert_eq!(zigzag(MAX_SE_ABS), MAX_UE);
    }

    #[test]
    fn round_trip_edges() {
        let values = [
            0,
            1,
            2,
            3,
            1000,
            u64::from(u32::MAX) - 1,
            u64::from(u32::MAX),
            MAX_UE,
        ];
        let mut buf = [0u8; 128];
        let mut w = BitWriter::new(&mut buf);
        for v in values {
            w.write_ue(v).unwrap();
            w.write_se(-(v.min(MAX_SE_ABS as u64) as i64)).unwrap();
            w.write_signed(-3, 3).unwrap();
        }
        let n = w.finish();
        let mut r = BitReader::new(&buf[..n]);
        for v in values {
            assert_eq!(r.read_ue().unwrap(), v);
            assert_eq!(r.read_se().unwrap(), -(v.min(MAX_SE_ABS as u64) as i64));
            assert_eq!(r.read_signed(3).unwrap(), -3);
        }
        r.finish_bits().unwrap();
    }

    #[test]
    fn writer_rejects_what_the_reader_would() {
        let mut buf = [0u8; 16];
        let mut w = BitWriter::new(&mut buf);
        assert_eq!(
            w.write_ue(MAX_UE + 1),
            Err(EncodeError::Invalid(DecodeError::GolombTooLong))
        );
        assert_eq!(
            w.write_se(MAX_SE_ABS + 1),
            Err(EncodeError::Invalid(DecodeError::GolombTooLong))
        );
        assert_eq!(
            w.write_signed(4, 3),
            Err(EncodeError::Invalid(DecodeError::BadValue))
        );
        assert_eq!(
            w.write_signed(-5, 3),
            Err(EncodeError::Invalid(DecodeError::BadValue))
        );
        let mut small = [0u8; 1];
        let mut w = BitWriter::new(&mut small);
        w.write_bits(0, 7).unwrap();
        assert_eq!(w.write_bits(0, 2), Err(EncodeError::BufferTooSmall));
        assert_eq!(w.write_ue(1), Err(EncodeError::BufferTooSmall));
    }

    #[test]
    fn reader_errors() {
        // 33 zeros → GolombTooLong; 32 zeros then a one then 32 bits → fine (L = 32).
        let zeros = [0u8; 5];
        assert_eq!(
            BitReader::new(&zeros).read_ue(),
            Err(DecodeError::GolombTooLong)
        );
        let mut l32 = [0u8; 9];
        l32[4] = 1; // bit 32 is the one
        let mut r = BitReader::new(&l32);
        assert_eq!(r.read_ue(), Ok((1u64 << 32) - 1));
        assert_eq!(r.remaining_bits(), 72 - 65);
        // Truncated inside the prefix.
        assert_eq!(
            BitReader::new(&[0u8; 2]).read_ue(),
            Err(DecodeError::Truncated)
        );
        assert_eq!(BitReader::new(&[]).read_bit(), Err(DecodeError::Truncated));
        assert_eq!(
            BitReader::new(&[1]).read_bits(9),
            Err(DecodeError::Truncated)
        );
        // Padding.
        let mut r = BitReader::new(&[0b1000_0001]);
        assert!(r.read_bit().unwrap());
        assert_eq!(r.finish_bits(), Err(DecodeError::NonzeroPadding));
        let mut r = BitReader::new(&[0b0000_0001, 0]);
        assert!(r.read_bit().unwrap());
        assert_eq!(r.finish_bits(), Err(DecodeError::TrailingBytes));
        assert_eq!(BitReader::new(&[2]).read_bool(), Err(DecodeError::BadBool));
        assert_eq!(
            BitReader::new(&[1, 0xFF]).read_str(),
            Err(DecodeError::BadUtf8)
        );
        assert_eq!(
            BitReader::new(&[2, b'a']).read_str(),
            Err(DecodeError::Truncated)
        );
        assert_eq!(BitReader::new(&[0x80]).read_signed(8), Ok(-128));
    }
}
