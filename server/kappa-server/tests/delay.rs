//! The host's spectator delay over real sockets (SPEC §4.7): in a match hosted with a 2-s delay,
//! a spectator is welcomed at tick 0, and its snapshots and its Pong's tick are at least 120
//! ticks behind the live match the player gets. (Everything else — events, the MatchLog, the
//! mirror's hashes, late joins, the lobby's board — is the sans-IO test in
//! `src/game/mirror_tests.rs`.)

mod support;

use std::time::Duration;

use kappa_proto::msg::{ClientMsg, Role};
use support::{Client, TestServer};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_delayed_spectator_watches_and_is_ponged_two_seconds_late() {
    let server = TestServer::start(|_| {}).await;
    let m = server
        .create(serde_json::json!({"surface": "torus",
            "options": {"bots": 2, "pvp": true, "spectator_delay_seconds": 2}}))
        .await;
    let mut s = Client::connect(server.addr, &m.id, Role::Spectator, "sue", None)
        .await
        .expect("spectator joins");
    let mut p = Client::connect(server.addr, &m.id, Role::Player, "pat", None)
        .await
        .expect("player joins");
    assert!(s.tick < 60, "welcomed at the mirror's tick: {}", s.tick);
    for _ in 0..40 {
        p.pump(Duration::from_millis(50)).await;
        s.pump(Duration::from_millis(50)).await;
    }
    s.send(ClientMsg::Ping { nonce: 7 }).await;
    // Both read up to the same moment, so the player's newest table is about live.
    for _ in 0..6 {
        s.pump(Duration::from_millis(25)).await;
        p.pump(Duration::from_millis(25)).await;
    }
    let live = server
        .state
        .registry
        .get(&m.id)
        .expect("live")
        .occupancy
        .lock()
        .expect("not poisoned")
        .tick;
    assert!(s.ended.is_none() && p.ended.is_none());
    let pong = *s.pongs.last().expect("a pong");
    assert!(
        u64::from(pong) + 120 <= live && u64::from(pong) + 120 + 60 >= live,
        "the pong's tick {pong} is the mirror's, 120 behind the live {live}"
    );
    let watched = *s.tables.keys().next_back().expect("snapshots");
    let played = *p.tables.keys().next_back().expect("snapshots");
    assert!(
        watched + 120 <= live,
        "the spectator's newest snapshot {watched}, live {live}"
    );
    assert!(played > watched + 100, "the player's {played} is live");
}
