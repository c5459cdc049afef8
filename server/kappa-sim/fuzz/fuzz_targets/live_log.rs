//! Fuzz the live-log parser (`kappa_sim::livelog::parse`): any bytes must give `Ok` or a typed
//! error, never a panic; a parsed log must encode back to exactly its bytes, and re-simulating
//! a short one (keys and hashes from nowhere: almost surely a missing key or a divergence) must
//! be an error, not a panic.
//!
//! Run with `cargo +nightly fuzz run live_log` (from server/kappa-sim); the seed corpus is
//! `corpus/live_log` (the shared vector).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(log) = kappa_sim::livelog::parse(data) {
        assert_eq!(log.to_bytes(), data, "parse → encode is the identity");
        if log.to <= 600 {
            let _ = log.play();
        }
    }
});
