//! The spectators' input log over real sockets (SPEC §4.6): a spectator that joins a running
//! match gets MatchLog chunks that join up from tick 0 (the config first), whose hashes are those
//! of its snapshots and whose keys are never ahead of the log; a player gets none. (That the log
//! re-simulates to the server's hashes is the sans-IO test in `src/game/livelog_tests.rs`.)

mod support;

use std::collections::BTreeMap;
use std::time::Duration;

use futures_util::SinkExt;
use kappa_proto::consts::TOKEN_BYTES;
use kappa_proto::msg::{Role, ServerMsg};
use support::{TestServer, Ws, join_bytes, next_binary, raw};
use tokio_tungstenite::tungstenite::Message;

/// What one connection received: MatchLog chunks `(from, to, has config)`, the log's hashes and
/// keys' ticks, and the snapshot hashes.
#[derive(Default)]
struct Seen {
    chunks: Vec<(u32, u32, bool)>,
    log_hashes: BTreeMap<u32, u64>,
    key_ticks: Vec<u32>,
    snapshot_hashes: BTreeMap<u32, u64>,
}

async fn open(server: &TestServer, id: &str, role: Role, name: &str) -> Ws {
    let r = if role == Role::Player {
        "player"
    } else {
        "spectator"
    };
    let mut ws = raw(server.addr, &format!("/ws/{id}?role={r}&name={name}")).await;
    ws.send(Message::Binary(
        join_bytes(role, name, [0; TOKEN_BYTES]).into(),
    ))
    .await
    .expect("send join");
    ws
}

/// Read what arrives within `dur`.
async fn read(ws: &mut Ws, seen: &mut Seen, dur: Duration) {
    let until = tokio::time::Instant::now() + dur;
    loop {
        let left = until.saturating_duration_since(tokio::time::Instant::now());
        if left.is_zero() {
            return;
        }
        let Ok(b) = next_binary(ws, left).await else {
            return;
        };
        match ServerMsg::decode(&b).expect("server messages decode") {
            ServerMsg::MatchLog(l) => {
                seen.chunks.push((l.from, l.to, l.config.is_some()));
                seen.log_hashes
                    .extend(l.hashes.iter().map(|h| (h.tick, h.hash)));
                seen.key_ticks.extend(l.keys.iter().map(|k| k.tick));
            }
            ServerMsg::Snapshot(s) => {
                if let Some(h) = s.header.hash {
                    seen.snapshot_hashes.insert(s.header.tick, h);
                }
            }
            _ => {}
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_spectator_gets_the_log_from_the_start_and_a_player_none() {
    let mut server = TestServer::start(|_| {}).await;
    let m = server
        .create(serde_json::json!({"surface": "elliptic", "options": {"bots": 3}}))
        .await;
    let mut player = open(&server, &m.id, Role::Player, "pat").await;
    let (mut ps, mut ss) = (Seen::default(), Seen::default());
    // The match runs a while before the spectator comes: it catches up from tick 0.
    read(&mut player, &mut ps, Duration::from_millis(1500)).await;
    let mut spectator = open(&server, &m.id, Role::Spectator, "sue").await;
    for _ in 0..30 {
        read(&mut player, &mut ps, Duration::from_millis(50)).await;
        read(&mut spectator, &mut ss, Duration::from_millis(50)).await;
    }
    assert!(
        ps.chunks.is_empty(),
        "a player got MatchLog: {:?}",
        ps.chunks
    );
    assert!(!ss.chunks.is_empty(), "the spectator got no MatchLog");
    assert_eq!(ss.chunks[0].0, 0, "the log starts at tick 0");
    assert!(ss.chunks[0].2, "with the config");
    for w in ss.chunks.windows(2) {
        assert_eq!(w[0].1, w[1].0, "chunks join up: {:?}", ss.chunks);
        assert!(!w[1].2, "the config comes once");
    }
    let end = ss.chunks.last().map_or(0, |c| c.1);
    assert!(
        end >= 120,
        "the log reaches past the spectator's join: {end}"
    );
    assert!(
        ss.key_ticks.iter().all(|&t| t < end),
        "no key ahead of the log"
    );
    assert!(!ss.key_ticks.is_empty(), "the first wave's key");
    let mut compared = 0;
    for (tick, h) in &ss.snapshot_hashes {
        if let Some(l) = ss.log_hashes.get(tick) {
            assert_eq!(l, h, "tick {tick}: the log's hash is the snapshot's");
            compared += 1;
        }
    }
    assert!(
        compared >= 1,
        "a hash in both: log {:?}",
        ss.log_hashes.keys()
    );
    drop((player, spectator));
    server.stop().await.expect("stops");
}
