//! The spectators' `MatchLog` decoder (SPEC §4.6) on any body: the fuzzer's bytes follow the
//! type byte. What decodes iterates fully, every tick lies in its chunk's range in order, and
//! re-encodes to the same bytes (the encoding is canonical).
//!
//! Run with (from shared-proto/rust)
//! ```text
//! cargo +nightly fuzz run match_log fuzz/work/match_log fuzz/corpus/match_log -- -runs=1000000
//! ```
#![no_main]

use kappa_proto::ServerMsg;
use kappa_proto::consts::MSG_MATCH_LOG;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut bytes = Vec::with_capacity(data.len() + 1);
    bytes.push(MSG_MATCH_LOG);
    bytes.extend_from_slice(data);
    let Ok(m) = ServerMsg::decode(&bytes) else {
        return;
    };
    let ServerMsg::MatchLog(l) = m else {
        panic!("a MatchLog type byte decoded to another message");
    };
    let mut prev = 0;
    for r in &l.records {
        assert!(r.tick >= prev && r.tick >= l.from && r.tick < l.to);
        prev = r.tick;
    }
    assert_eq!(l.keys.iter().count(), l.keys.len());
    for h in &l.hashes {
        assert!(h.tick > l.from && h.tick <= l.to);
    }
    assert_eq!(m.encode_vec().as_deref(), Ok(&bytes[..]));
});
