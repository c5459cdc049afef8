//! The WebTransport control stream's framing (SPEC §1.1), as the server reads untrusted bytes:
//! arbitrary bytes fed in arbitrary chunks never panic, never yield a frame above the limit,
//! and whatever frames come out re-encode to the bytes they came from.
//!
//! Run with (from shared-proto/rust)
//! ```text
//! cargo +nightly fuzz run frames fuzz/work/frames fuzz/corpus/frames -- -runs=1000000
//! ```
#![no_main]

use kappa_proto::consts::MAX_CLIENT_MESSAGE_BYTES;
use kappa_proto::{FrameReader, encode_frame};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The first byte picks the chunk size, the rest is the stream.
    let Some((&chunk, stream)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(chunk).max(1);
    let mut r = FrameReader::new(MAX_CLIENT_MESSAGE_BYTES);
    let mut again = Vec::new();
    let mut consumed = 0;
    for piece in stream.chunks(chunk) {
        r.push(piece);
        consumed += piece.len();
        loop {
            match r.next_frame() {
                Ok(Some(f)) => {
                    assert!(!f.is_empty() && f.len() <= MAX_CLIENT_MESSAGE_BYTES);
                    encode_frame(f, &mut again).expect("a frame re-encodes");
                }
                Ok(None) => break,
                Err(_) => return,
            }
        }
        assert_eq!(again.len() + r.buffered(), consumed);
    }
    assert_eq!(&stream[..again.len()], &again[..]);
});
