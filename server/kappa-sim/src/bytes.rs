//! The byte reader of the simulation's file formats — the replay (`replay/codec.rs`) and a
//! spectator's live log (`livelog.rs`): little-endian integers over a slice, every read
//! bounds-checked, failing with [`Truncated`] (the offset where the input ran out), which each
//! format's error type takes in with `From`, so `?` reports it in that format's terms.

/// The input ended at `offset` before a read was complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Truncated {
    pub(crate) offset: usize,
}

/// A cursor over `data`; `pos` is the next byte to read.
pub(crate) struct Reader<'a> {
    pub(crate) data: &'a [u8],
    pub(crate) pos: usize,
}

impl<'a> Reader<'a> {
    /// The next `n` bytes.
    pub(crate) fn bytes(&mut self, n: usize) -> Result<&'a [u8], Truncated> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or(Truncated { offset: self.pos })?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    pub(crate) fn u8(&mut self) -> Result<u8, Truncated> {
        Ok(self.bytes(1)?[0])
    }

    pub(crate) fn u16(&mut self) -> Result<u16, Truncated> {
        let b = self.bytes(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    pub(crate) fn u32(&mut self) -> Result<u32, Truncated> {
        let b = self.bytes(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub(crate) fn u64(&mut self) -> Result<u64, Truncated> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.bytes(8)?);
        Ok(u64::from_le_bytes(a))
    }

    /// Bytes left to read.
    pub(crate) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
}

#[cfg(test)]
mod tests {
    use super::{Reader, Truncated};

    #[test]
    fn reads_little_endian_and_reports_where_the_input_ran_out() {
        let data = [1, 2, 0, 3, 0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 9];
        let mut r = Reader {
            data: &data,
            pos: 0,
        };
        assert_eq!(r.u8(), Ok(1));
        assert_eq!(r.u16(), Ok(2));
        assert_eq!(r.u32(), Ok(3));
        assert_eq!(r.u64(), Ok(4));
        assert_eq!(r.remaining(), 1);
        assert_eq!(r.u16(), Err(Truncated { offset: 15 }));
        assert_eq!(r.pos, 15, "a failed read consumes nothing");
        assert_eq!(r.u8(), Ok(9));
        assert_eq!(r.bytes(usize::MAX), Err(Truncated { offset: 16 }));
    }
}
