//! Frames on the WebTransport control stream (SPEC §1.1): a reliable byte stream carries whole
//! protocol messages, each as a `u16` little-endian length then that many bytes.
//!
//! - [`encode_frame`]: one message → its frame, appended to the caller's buffer.
//! - [`FrameReader`]: bytes as the stream delivers them (any split) → whole messages, with the
//!   direction's size limit checked on the length prefix, before any body byte is buffered.
//!
//! Datagrams need no framing: one datagram is one message.

use crate::consts::STREAM_FRAME_HEADER_BYTES;
use crate::error::{DecodeError, EncodeError};

/// Append the frame of `msg` to `out`.
///
/// # Errors
/// [`EncodeError::Invalid`] (`Truncated`) for an empty message, (`Oversize`) for one longer than `u16::MAX` bytes (every
/// protocol message is at most `MAX_SERVER_MESSAGE_BYTES`).
pub fn encode_frame(msg: &[u8], out: &mut Vec<u8>) -> Result<(), EncodeError> {
    let len = u16::try_from(msg.len()).map_err(|_| EncodeError::Invalid(DecodeError::Oversize))?;
    if len == 0 {
        return Err(EncodeError::Invalid(DecodeError::Truncated));
    }
    out.reserve(STREAM_FRAME_HEADER_BYTES + msg.len());
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(msg);
    Ok(())
}

/// The frame of `msg` as a fresh vector.
///
/// # Errors
/// As [`encode_frame`].
pub fn frame_vec(msg: &[u8]) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::with_capacity(STREAM_FRAME_HEADER_BYTES + msg.len());
    encode_frame(msg, &mut out)?;
    Ok(out)
}

/// Reassembles frames from the chunks a stream delivers. Holds at most one partial frame
/// (`max` + 2 bytes): a length prefix above `max` is refused before its body is read.
#[derive(Debug)]
pub struct FrameReader {
    buf: Vec<u8>,
    /// Bytes of `buf` already handed out as frames.
    start: usize,
    max: usize,
    failed: bool,
}

impl FrameReader {
    /// A reader whose frames are at most `max` bytes (the direction's maximum message size).
    #[must_use]
    pub fn new(max: usize) -> Self {
        Self {
            buf: Vec::new(),
            start: 0,
            max,
            failed: false,
        }
    }

    /// Add bytes read from the stream. Call [`FrameReader::next_frame`] until it returns
    /// `Ok(None)` before pushing more.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > 0 {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// The next whole frame, `Ok(None)` when more bytes are needed.
    ///
    /// # Errors
    /// [`DecodeError::Oversize`] for a length prefix above the maximum, [`DecodeError::Truncated`]
    /// for a zero length (an empty message); after an error the stream is unusable and every
    /// later call fails the same way.
    pub fn next_frame(&mut self) -> Result<Option<&[u8]>, DecodeError> {
        if self.failed {
            return Err(DecodeError::Oversize);
        }
        let rest = &self.buf[self.start..];
        let Some(head) = rest.get(..STREAM_FRAME_HEADER_BYTES) else {
            return Ok(None);
        };
        let len = usize::from(u16::from_le_bytes([head[0], head[1]]));
        if len > self.max {
            self.failed = true;
            return Err(DecodeError::Oversize);
        }
        if len == 0 {
            self.failed = true;
            return Err(DecodeError::Truncated);
        }
        let end = STREAM_FRAME_HEADER_BYTES + len;
        if rest.len() < end {
            return Ok(None);
        }
        let from = self.start + STREAM_FRAME_HEADER_BYTES;
        self.start += end;
        Ok(Some(&self.buf[from..from + len]))
    }

    /// Bytes held for a frame not yet complete.
    #[must_use]
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.start
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn all(r: &mut FrameReader) -> Result<Vec<Vec<u8>>, DecodeError> {
        let mut out = Vec::new();
        while let Some(f) = r.next_frame()? {
            out.push(f.to_vec());
        }
        Ok(out)
    }

    #[test]
    fn a_frame_is_its_length_then_its_bytes() {
        assert_eq!(frame_vec(&[7, 8, 9]), Ok(vec![3, 0, 7, 8, 9]));
        assert_eq!(
            frame_vec(&[]),
            Err(EncodeError::Invalid(DecodeError::Truncated))
        );
        assert_eq!(
            frame_vec(&vec![0; 70_000]),
            Err(EncodeError::Invalid(DecodeError::Oversize))
        );
    }

    #[test]
    fn an_oversize_prefix_is_refused_before_its_body() {
        let mut r = FrameReader::new(1024);
        r.push(&1025u16.to_le_bytes());
        assert_eq!(r.next_frame(), Err(DecodeError::Oversize));
        // And stays refused: the stream is out of step.
        r.push(&[1, 0, 9]);
        assert_eq!(r.next_frame(), Err(DecodeError::Oversize));
    }

    #[test]
    fn an_empty_frame_is_truncated() {
        let mut r = FrameReader::new(1024);
        r.push(&[0, 0, 1]);
        assert_eq!(r.next_frame(), Err(DecodeError::Truncated));
    }

    proptest! {
        /// Frames come out whole and in order however the stream splits the bytes.
        #[test]
        fn any_split_gives_the_same_frames(
            msgs in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 1..300), 0..8),
            cuts in proptest::collection::vec(1usize..64, 0..40),
        ) {
            let mut wire = Vec::new();
            for m in &msgs {
                encode_frame(m, &mut wire).unwrap();
            }
            let mut r = FrameReader::new(1024);
            let mut got = Vec::new();
            let mut at: usize = 0;
            for c in cuts.iter().chain(std::iter::once(&usize::MAX)) {
                let end = at.saturating_add(*c).min(wire.len());
                r.push(&wire[at..end]);
                got.extend(all(&mut r).unwrap());
                at = end;
            }
            prop_assert_eq!(got, msgs);
            prop_assert_eq!(r.buffered(), 0);
        }
    }
}
