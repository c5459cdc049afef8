//! Fuzz the replay parser: any bytes must give `Ok` or a typed error, never a panic; a parsed
//! replay (complete or interrupted, names included) must encode back to exactly the bytes it
//! covers (a version 3 file: to the same bytes as version 4, which parse to the same replay),
//! and re-running it must never panic.
//!
//! Run with `cargo +nightly fuzz run parse` (from server/kappa-sim). The corpus holds version
//! 3 files and version 4 ones with name records.
#![no_main]

use kappa_sim::replay::{FORMAT_VERSION, parse, parse_prefix};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((replay, covered)) = parse_prefix(data) {
        assert!(covered <= data.len());
        let bytes = replay.to_bytes();
        if data[8..10] == FORMAT_VERSION.to_le_bytes() {
            assert_eq!(
                bytes,
                &data[..covered],
                "parse → encode is the identity on the complete frames"
            );
        } else {
            assert_eq!(bytes.len(), covered, "an older version encodes to as many bytes");
            assert_eq!(parse(&bytes).as_ref(), Ok(&replay), "and parses back the same");
        }
        // Bounded work: a short replay is re-run (its hashes will almost surely differ,
        // which must be an error, not a panic).
        if replay.ticks <= 600 {
            let _ = replay.play();
        }
        // Names are looked up without panicking.
        let _ = replay.roster();
    }
});
