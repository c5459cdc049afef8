//! decode → encode → decode: the bytes come back identical (the encoding is canonical) and the
//! second decode equals the first. Snapshots also go through the part splitter and back.
//!
//! Run with (from shared-proto/rust)
//! ```text
//! cargo +nightly fuzz run roundtrip fuzz/work/roundtrip fuzz/corpus/roundtrip -- -runs=1000000
//! ```
#![no_main]

use kappa_proto::parts::encode_snapshot_parts_within;
use kappa_proto::{ClientMsg, ServerMsg};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = ClientMsg::decode(data) {
        let bytes = m.encode_vec().expect("a decoded message encodes");
        assert_eq!(bytes, data);
        assert_eq!(ClientMsg::decode(&bytes), Ok(m));
    }
    if let Ok(m) = ServerMsg::decode(data) {
        let bytes = m.encode_vec().expect("a decoded message encodes");
        assert_eq!(bytes, data);
        assert_eq!(ServerMsg::decode(&bytes), Ok(m));
        if let ServerMsg::Snapshot(s) = m {
            // Split into small parts and reassemble the sections.
            let mut ships = Vec::new();
            let mut removed = Vec::new();
            let mut players = Vec::new();
            let mut parts = 0usize;
            let r = encode_snapshot_parts_within(&s, 64, |p| {
                let Ok(ServerMsg::Snapshot(d)) = ServerMsg::decode(p) else {
                    panic!("a part does not decode");
                };
                assert_eq!(usize::from(d.header.part), parts);
                parts += 1;
                ships.extend(d.ships.iter());
                removed.extend(d.removed.iter());
                players.extend(d.players.iter());
            });
            if r.is_ok() {
                assert_eq!(ships, s.ships.iter().collect::<Vec<_>>());
                assert_eq!(removed, s.removed.iter().collect::<Vec<_>>());
                assert_eq!(players, s.players.iter().collect::<Vec<_>>());
            }
        }
    }
});
