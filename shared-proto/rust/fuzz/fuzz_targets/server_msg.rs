//! Every server → client message through the decoder the bots (and, mirrored, the client) use,
//! iterating every lazily decoded list.
//!
//! Run with (from shared-proto/rust)
//! ```text
//! cargo +nightly fuzz run server_msg fuzz/work/server_msg fuzz/corpus/server_msg -- -runs=1000000
//! ```
#![no_main]

use kappa_proto::ServerMsg;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(m) = ServerMsg::decode(data) else {
        return;
    };
    let mut items = 0usize;
    match &m {
        ServerMsg::Snapshot(s) => {
            items += s.ships.iter().count() + s.rocks.iter().count() + s.bullets.iter().count();
            items += s.removed.iter().count() + s.players.iter().count();
            assert_eq!(
                items,
                s.ships.len() + s.rocks.len() + s.bullets.len() + s.removed.len() + s.players.len()
            );
        }
        ServerMsg::Welcome(w) => {
            items += w.constants.iter().filter(|c| c.is_finite()).count();
            assert_eq!(items, w.constants.len());
            for s in &w.shapes {
                assert_eq!(s.iter().count(), s.len());
            }
        }
        ServerMsg::Events { events, .. } => assert_eq!(events.iter().count(), events.len()),
        ServerMsg::Roster { players, .. } => assert_eq!(players.iter().count(), players.len()),
        ServerMsg::MatchLog(l) => {
            assert_eq!(l.records.iter().count(), l.records.len());
            assert_eq!(l.keys.iter().count(), l.keys.len());
            assert_eq!(l.hashes.iter().count(), l.hashes.len());
        }
        ServerMsg::Pong { .. } | ServerMsg::Error { .. } | ServerMsg::Kick { .. } => {}
    }
});
