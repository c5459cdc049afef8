//! Fuzz the replay parser: any bytes must give `Ok` or a typed error, never a panic, and a
//! parsed replay must encode back to the same bytes.
//!
//! Run with `cargo +nightly fuzz run parse` (from server/kappa-sim).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(replay) = kappa_sim::replay::parse(data) {
        assert_eq!(replay.to_bytes(), data, "parse → encode is the identity on valid files");
    }
});
