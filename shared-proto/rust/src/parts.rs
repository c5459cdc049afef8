//! Splitting a snapshot into parts at item boundaries (SPEC §4.4).
//!
//! Two passes, allocation-free: the first measures every item (by encoding it into a scratch
//! buffer, so the measure and the real encoding cannot disagree) and plans the part boundaries
//! greedily; the second encodes each part into a stack buffer and hands it to the caller. Nothing
//! is emitted unless the whole snapshot is valid.

use crate::bits::{BitWriter, ue_len};
use crate::consts::{MAX_PLAYERS_PER_MATCH, MAX_SERVER_MESSAGE_BYTES, MSG_SNAPSHOT};
use crate::error::{DecodeError, EncodeError};
use crate::list::List;
use crate::snapshot::{
    Snapshot, SnapshotHeader, WRITE_BULLET, WRITE_PLAYER, WRITE_REMOVED, WRITE_ROCK, WRITE_SHIP,
    WriteFn, write_header, write_section,
};

/// The most parts a snapshot may have (`part` is a `u8`).
pub const MAX_PARTS: usize = 256;

/// Scratch size for measuring one record: the largest possible record is about 40 bytes.
const ITEM_SCRATCH_BYTES: usize = 96;

/// Part boundaries: part k holds the items `starts[k] .. starts[k + 1]` of the global sequence
/// ships, rocks, bullets, removed, players.
struct Plan {
    starts: [usize; MAX_PARTS],
    parts: usize,
    /// Items in the current (last) part, per section.
    counts: [u64; 5],
    /// Previous id (slot) in the current part, per section.
    prevs: [i64; 5],
    /// Bits of the items in the current part.
    item_bits: usize,
    /// Items planned so far.
    global: usize,
    max_bytes: usize,
    keyframe: bool,
    header_no_hash: usize,
    header_first: usize,
}

impl Plan {
    fn part_bits(&self, section: usize, extra_bits: usize) -> usize {
        let header = if self.parts == 1 {
            self.header_first
        } else {
            self.header_no_hash
        };
        let counts: usize = (0..5)
            .map(|k| ue_len(self.counts[k] + u64::from(k == section)) as usize)
            .sum();
        header * 8 + counts + self.item_bits + extra_bits
    }

    fn add<'a, T: crate::list::ListItem<'a>>(
        &mut self,
        section: usize,
        items: List<'a, T>,
        write: WriteFn<T>,
    ) -> Result<(), EncodeError> {
        for item in &items {
            let mut prev = self.prevs[section];
            let mut bits = measure(write, &item, &mut prev, self.keyframe)?;
            if self.part_bits(section, bits).div_ceil(8) > self.max_bytes {
                if self.global == self.starts[self.parts - 1] {
                    // Alone in a part and still too big: cannot happen at 1200 bytes.
                    return Err(EncodeError::TooLarge);
                }
                if self.parts == MAX_PARTS {
                    return Err(EncodeError::TooManyParts);
                }
                self.starts[self.parts] = self.global;
                self.parts += 1;
                self.counts = [0; 5];
                self.prevs = [-1; 5];
                self.item_bits = 0;
                prev = -1;
                bits = measure(write, &item, &mut prev, self.keyframe)?;
                if self.part_bits(section, bits).div_ceil(8) > self.max_bytes {
                    return Err(EncodeError::TooLarge);
                }
            }
            self.prevs[section] = prev;
            self.counts[section] += 1;
            self.item_bits += bits;
            self.global += 1;
        }
        Ok(())
    }
}

fn measure<T>(
    write: WriteFn<T>,
    item: &T,
    prev: &mut i64,
    keyframe: bool,
) -> Result<usize, EncodeError> {
    let mut scratch = [0u8; ITEM_SCRATCH_BYTES];
    let mut w = BitWriter::new(&mut scratch);
    write(&mut w, item, prev, keyframe)?;
    Ok(w.bit_position())
}

/// Encode `snapshot` as parts of at most [`MAX_SERVER_MESSAGE_BYTES`] bytes, calling `emit` with
/// each part in order; returns the number of parts. `header.part` and `header.more_parts` are
/// set per part; the hash (if any) goes into part 0 only.
///
/// # Errors
/// [`EncodeError::Invalid`] for a value the decoder would reject (nothing is emitted then),
/// [`EncodeError::TooManyParts`].
pub fn encode_snapshot_parts(
    snapshot: &Snapshot<'_>,
    emit: impl FnMut(&[u8]),
) -> Result<usize, EncodeError> {
    encode_snapshot_parts_within(snapshot, MAX_SERVER_MESSAGE_BYTES, emit)
}

/// [`encode_snapshot_parts`] with a smaller part size (`max_bytes` is clamped to
/// [`MAX_SERVER_MESSAGE_BYTES`]); tests use it to force many parts.
///
/// # Errors
/// As [`encode_snapshot_parts`]; [`EncodeError::TooLarge`] when one item does not fit a part.
pub fn encode_snapshot_parts_within(
    snapshot: &Snapshot<'_>,
    max_bytes: usize,
    mut emit: impl FnMut(&[u8]),
) -> Result<usize, EncodeError> {
    let s = snapshot;
    let kf = s.header.is_keyframe();
    if s.ships.len() > MAX_PLAYERS_PER_MATCH || s.players.len() > MAX_PLAYERS_PER_MATCH {
        return Err(DecodeError::BadCount.into());
    }
    if kf && !s.removed.is_empty() {
        return Err(DecodeError::BadCount.into());
    }
    let max_bytes = max_bytes.min(MAX_SERVER_MESSAGE_BYTES);
    let first = SnapshotHeader {
        part: 0,
        ..s.header
    };
    let rest = SnapshotHeader {
        hash: None,
        ..first
    };
    let mut plan = Plan {
        starts: [0; MAX_PARTS],
        parts: 1,
        counts: [0; 5],
        prevs: [-1; 5],
        item_bits: 0,
        global: 0,
        max_bytes,
        keyframe: kf,
        header_no_hash: rest.encoded_len(),
        header_first: first.encoded_len(),
    };
    if plan.part_bits(5, 0).div_ceil(8) > max_bytes {
        return Err(EncodeError::TooLarge);
    }
    plan.add(0, s.ships, WRITE_SHIP)?;
    plan.add(1, s.rocks, WRITE_ROCK)?;
    plan.add(2, s.bullets, WRITE_BULLET)?;
    plan.add(3, s.removed, WRITE_REMOVED)?;
    plan.add(4, s.players, WRITE_PLAYER)?;

    let lens = [
        s.ships.len(),
        s.rocks.len(),
        s.bullets.len(),
        s.removed.len(),
        s.players.len(),
    ];
    let mut bases = [0usize; 6];
    for k in 0..5 {
        bases[k + 1] = bases[k] + lens[k];
    }
    let mut buf = [0u8; MAX_SERVER_MESSAGE_BYTES];
    for k in 0..plan.parts {
        let start = plan.starts[k];
        let end = if k + 1 < plan.parts {
            plan.starts[k + 1]
        } else {
            plan.global
        };
        // Local range of section j in this part: [lo, hi).
        let range = |j: usize| {
            let lo = start.clamp(bases[j], bases[j + 1]) - bases[j];
            let hi = end.clamp(bases[j], bases[j + 1]) - bases[j];
            (lo, hi - lo)
        };
        let header = SnapshotHeader {
            // k < 256.
            part: k as u8,
            more_parts: k + 1 < plan.parts,
            ..if k == 0 { first } else { rest }
        };
        let cap = buf
            .get_mut(..max_bytes)
            .ok_or(EncodeError::BufferTooSmall)?;
        let mut w = BitWriter::new(cap);
        let written = (|| {
            w.write_u8(MSG_SNAPSHOT)?;
            write_header(&mut w, &header)?;
            let (a, n) = range(0);
            write_section(&mut w, s.ships.iter().skip(a).take(n), None, kf, WRITE_SHIP)?;
            let (a, n) = range(1);
            write_section(&mut w, s.rocks.iter().skip(a).take(n), None, kf, WRITE_ROCK)?;
            let (a, n) = range(2);
            write_section(
                &mut w,
                s.bullets.iter().skip(a).take(n),
                None,
                kf,
                WRITE_BULLET,
            )?;
            let (a, n) = range(3);
            write_section(
                &mut w,
                s.removed.iter().skip(a).take(n),
                None,
                kf,
                WRITE_REMOVED,
            )?;
            let (a, n) = range(4);
            write_section(
                &mut w,
                s.players.iter().skip(a).take(n),
                None,
                kf,
                WRITE_PLAYER,
            )
        })();
        match written {
            Ok(()) => {}
            // The plan measured every item: a part that does not fit is a splitter bug.
            Err(EncodeError::BufferTooSmall) => return Err(EncodeError::TooLarge),
            Err(e) => return Err(e),
        }
        let n = w.finish();
        emit(buf.get(..n).unwrap_or_default());
    }
    Ok(plan.parts)
}

/// The length in bytes of `snapshot` encoded as one message (type byte included), whether or not
/// it fits [`MAX_SERVER_MESSAGE_BYTES`]: the server's "one part or several?" test, and the size
/// figures.
///
/// # Errors
/// [`EncodeError::Invalid`] for a value the decoder would reject.
pub fn snapshot_encoded_len(snapshot: &Snapshot<'_>) -> Result<usize, EncodeError> {
    fn section<'a, T: crate::list::ListItem<'a>>(
        items: List<'a, T>,
        write: WriteFn<T>,
        keyframe: bool,
    ) -> Result<usize, EncodeError> {
        let mut prev = -1;
        let mut bits = ue_len(items.len() as u64) as usize;
        for item in &items {
            bits += measure(write, &item, &mut prev, keyframe)?;
        }
        Ok(bits)
    }
    let s = snapshot;
    let kf = s.header.is_keyframe();
    if s.header.hash.is_some() && s.header.part != 0 {
        return Err(DecodeError::BadValue.into());
    }
    if s.ships.len() > MAX_PLAYERS_PER_MATCH
        || s.players.len() > MAX_PLAYERS_PER_MATCH
        || (kf && !s.removed.is_empty())
    {
        return Err(DecodeError::BadCount.into());
    }
    let bits = section(s.ships, WRITE_SHIP, kf)?
        + section(s.rocks, WRITE_ROCK, kf)?
        + section(s.bullets, WRITE_BULLET, kf)?
        + section(s.removed, WRITE_REMOVED, kf)?
        + section(s.players, WRITE_PLAYER, kf)?;
    Ok(s.header.encoded_len() + bits.div_ceil(8))
}

/// [`encode_snapshot_parts`] into new `Vec`s.
///
/// # Errors
/// As [`encode_snapshot_parts`].
pub fn encode_snapshot_parts_vec(snapshot: &Snapshot<'_>) -> Result<Vec<Vec<u8>>, EncodeError> {
    let mut out = Vec::new();
    encode_snapshot_parts(snapshot, |p| out.push(p.to_vec()))?;
    Ok(out)
}
