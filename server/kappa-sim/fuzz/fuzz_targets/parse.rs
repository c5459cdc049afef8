//! Fuzz the replay parser: any bytes must give `Ok` or a typed error, never a panic; a parsed
//! replay (complete or interrupted) must encode back to exactly the bytes it covers, and
//! re-running it must never panic.
//!
//! Run with `cargo +nightly fuzz run parse` (from server/kappa-sim).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((replay, covered)) = kappa_sim::replay::parse_prefix(data) {
        assert!(covered <= data.len());
        assert_eq!(
            replay.to_bytes(),
            &data[..covered],
            "parse → encode is the identity on the complete frames"
        );
        // Bounded work: a short replay is re-run (its hashes will almost surely differ,
        // which must be an error, not a panic).
        if replay.ticks <= 600 {
            let _ = replay.play();
        }
    }
});
