//! WebTransport sessions against a real server on 127.0.0.1 (UDP): a player and a spectator
//! join, play (their snapshots as datagrams), rejoin with the token and are kicked on drain;
//! deltas go only against acknowledged baselines; and every bad input of the WebSocket path
//! (bad_input.rs) has its WebTransport twin.

mod support;

use std::net::SocketAddr;
use std::time::Duration;

use bytes::Bytes;
use kappa_bot::conn::Transport;
use kappa_bot::{Bot, BotConfig, End};
use kappa_geom::SurfaceKind;
use kappa_proto::consts::*;
use kappa_proto::framing::{FrameReader, encode_frame};
use kappa_proto::msg::{ClientMsg, Role, ServerMsg};
use kappa_server::metrics::RoleLabel;
use kappa_sim::MatchConfig;
use support::{TestServer, join_bytes};
use tokio_util::sync::CancellationToken;
use wtransport::tls::Sha256Digest;
use wtransport::{ClientConfig, Connection, Endpoint, RecvStream, SendStream};

const WAIT: Duration = Duration::from_secs(10);

/// A protocol-level WebTransport client: raw stream frames and datagrams.
struct Raw {
    conn: Connection,
    send: SendStream,
    recv: RecvStream,
    reader: FrameReader,
    _endpoint: Endpoint<wtransport::endpoint::endpoint_side::Client>,
}

/// What the server said last, or that it closed.
#[derive(Debug, PartialEq, Eq)]
enum Ended {
    Error(u16),
    Kick(u16),
    Closed,
}

fn pinned(server: &TestServer) -> Sha256Digest {
    let info = server
        .state
        .webtransport
        .get()
        .expect("WebTransport listens");
    let hex = &info.certificate_hashes[0];
    let mut out = [0u8; 32];
    for (i, o) in out.iter_mut().enumerate() {
        *o = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).expect("hex");
    }
    Sha256Digest::new(out)
}

async fn connect_raw(server: &TestServer, path: &str) -> Result<Raw, String> {
    let wt: SocketAddr = server.wt.expect("wt");
    let config = ClientConfig::builder()
        .with_bind_address(SocketAddr::from(([127, 0, 0, 1], 0)))
        .with_server_certificate_hashes([pinned(server)])
        .build();
    let endpoint = Endpoint::client(config).map_err(|e| e.to_string())?;
    let conn = endpoint
        .connect(format!("https://127.0.0.1:{}{path}", wt.port()))
        .await
        .map_err(|e| e.to_string())?;
    let (send, recv) = conn
        .open_bi()
        .await
        .map_err(|e| e.to_string())?
        .await
        .map_err(|e| e.to_string())?;
    Ok(Raw {
        conn,
        send,
        recv,
        reader: FrameReader::new(MAX_SERVER_MESSAGE_BYTES),
        _endpoint: endpoint,
    })
}

impl Raw {
    async fn stream(&mut self, msg: &[u8]) {
        let mut framed = Vec::new();
        encode_frame(msg, &mut framed).expect("frame");
        self.send.write_all(&framed).await.expect("write");
    }

    async fn stream_bytes(&mut self, bytes: &[u8]) {
        self.send.write_all(bytes).await.expect("write");
    }

    fn datagram(&self, msg: Vec<u8>) -> bool {
        self.conn.send_datagram(msg).is_ok()
    }

    /// The next server message from the stream or a datagram, `None` when closed; the flag
    /// says whether it came as a datagram.
    async fn next(&mut self) -> Option<(Bytes, bool)> {
        let mut buf = [0u8; 4096];
        loop {
            if let Some(f) = self.reader.next_frame().expect("server frames") {
                return Some((Bytes::copy_from_slice(f), false));
            }
            tokio::select! {
                d = self.conn.receive_datagram() => return d.ok().map(|d| (d.payload(), true)),
                r = self.recv.read(&mut buf) => match r {
                    Ok(Some(n)) => self.reader.push(&buf[..n]),
                    _ => return None,
                },
            }
        }
    }

    /// Read until the session ends.
    async fn end(&mut self) -> Ended {
        let read = async {
            while let Some((m, _)) = self.next().await {
                match ServerMsg::decode(&m) {
                    Ok(ServerMsg::Error { code, .. }) => return Ended::Error(code),
                    Ok(ServerMsg::Kick { code, .. }) => return Ended::Kick(code),
                    _ => {}
                }
            }
            Ended::Closed
        };
        tokio::time::timeout(WAIT, read)
            .await
            .expect("ends in time")
    }

    /// Join and read up to the Welcome.
    async fn join(server: &TestServer, id: &str, role: Role, name: &str) -> Self {
        let mut c = connect_raw(server, &format!("/wt/{id}"))
            .await
            .expect("session");
        c.stream(&join_bytes(role, name, [0; 16])).await;
        let (m, dgram) = tokio::time::timeout(WAIT, c.next())
            .await
            .expect("in time")
            .expect("a message");
        assert!(!dgram, "the Welcome comes on the stream");
        assert!(matches!(ServerMsg::decode(&m), Ok(ServerMsg::Welcome(_))));
        c
    }
}

fn open_sessions(server: &TestServer, role: &'static str) -> i64 {
    let label = RoleLabel {
        role,
        transport: "wt",
    };
    server.state.metrics.connections.get_or_create(&label).get()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_webtransport_session_joins_plays_rejoins_and_is_kicked_on_drain() {
    let mut server = TestServer::start_with_wt(|_| {}).await;
    // No rocks: a rock that hits the ship would leave it out of the table when it is checked.
    let config = MatchConfig {
        waves: false,
        ..MatchConfig::new(SurfaceKind::Torus)
    };
    let entry = kappa_server::spawn_match(&server.state, config, 4, 7, 0).expect("match");
    let url = server.url("");
    let cfg = |role, name: &str| BotConfig::new(&url, &entry.id, role, name).over(Transport::Wt);

    let mut player = Bot::connect(cfg(Role::Player, "ada"))
        .await
        .expect("player");
    let mut spectator = Bot::connect(cfg(Role::Spectator, "bob"))
        .await
        .expect("spectator");
    assert_eq!(open_sessions(&server, "player"), 1);
    assert_eq!(open_sessions(&server, "spectator"), 1);
    let three = Duration::from_secs(3);
    let (p, s) = tokio::join!(player.play_for(three), spectator.play_for(three));
    assert!(p.is_none() && s.is_none(), "still connected: {p:?} {s:?}");
    for (who, b) in [("player", &player), ("spectator", &spectator)] {
        let s = &b.stats;
        assert!(s.tables >= 45, "{who}: {} tables in 3 s", s.tables);
        assert_eq!(
            s.decode_errors + s.apply_errors + s.crc_mismatches,
            0,
            "{who}: {s:?}"
        );
        assert!(b.datagrams_in() > 0, "{who}: snapshots come as datagrams");
        assert!(s.tables > s.keyframes, "{who}: deltas after the first ack");
    }
    assert!(
        player.stats.input_messages > 100,
        "the player sent its inputs"
    );
    assert!(
        player.my_ship().is_some(),
        "the player's ship is in the table"
    );

    // Rejoin with the token after the connection drops.
    let slot = player.slot;
    let token = player.token;
    player.kill();
    let mut again = cfg(Role::Player, "ada");
    again.token = Some(token);
    let mut player = Bot::connect(again).await.expect("rejoin with the token");
    assert_eq!(player.slot, slot, "the same slot");
    assert!(player.play_for(Duration::from_millis(500)).await.is_none());
    assert!(player.stats.tables > 0);

    // Drain: both are kicked with SHUTTING_DOWN, then the server returns.
    let stop = CancellationToken::new();
    let until = tokio::time::Instant::now() + WAIT;
    let (p, s, stopped) = tokio::join!(
        player.run(until, &stop),
        spectator.run(until, &stop),
        server.stop()
    );
    stopped.expect("stops");
    for end in [p, s] {
        assert!(
            matches!(
                end,
                End::Kicked {
                    code: KICK_SHUTTING_DOWN,
                    ..
                }
            ),
            "kicked on drain: {end:?}"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deltas_over_datagrams_use_only_acknowledged_baselines() {
    let server = TestServer::start_with_wt(|_| {}).await;
    let config = MatchConfig::new(SurfaceKind::Torus);
    let entry = kappa_server::spawn_match(&server.state, config, 2, 9, 0).expect("match");
    let mut c = Raw::join(&server, &entry.id, Role::Spectator, "eve").await;
    // No Ack yet: every snapshot is a keyframe.
    let mut snapshots = Vec::new();
    while snapshots.len() < 6 {
        let (m, _) = c.next().await.expect("open");
        if let Ok(ServerMsg::Snapshot(s)) = ServerMsg::decode(&m) {
            snapshots.push((s.header.tick, s.header.baseline, s.header.more_parts));
        }
    }
    assert!(
        snapshots.iter().all(|s| s.1 == KEYFRAME_BASELINE),
        "keyframes until an ack: {snapshots:?}"
    );
    // Acknowledge one complete snapshot: later deltas use it (or a later acknowledged one).
    let acked = snapshots
        .iter()
        .rev()
        .find(|s| !s.2)
        .expect("a whole one")
        .0;
    assert!(c.datagram(ClientMsg::Ack { tick: acked }.encode_vec().unwrap()));
    let mut deltas = 0;
    let deadline = tokio::time::Instant::now() + WAIT;
    while deltas < 5 && tokio::time::Instant::now() < deadline {
        let (m, _) = c.next().await.expect("open");
        if let Ok(ServerMsg::Snapshot(s)) = ServerMsg::decode(&m)
            && s.header.baseline != KEYFRAME_BASELINE
        {
            assert_eq!(s.header.baseline, acked, "the only acknowledged snapshot");
            deltas += 1;
        }
    }
    assert_eq!(deltas, 5, "deltas against the acknowledged snapshot");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_over_webtransport_gets_the_websocket_answers() {
    let server = TestServer::start_with_wt(|_| {}).await;
    let config = MatchConfig::new(SurfaceKind::Genus2);
    let entry = kappa_server::spawn_match(&server.state, config, 2, 3, 0).expect("match");
    let id = entry.id.clone();
    let path = format!("/wt/{id}");

    // Unknown message type as the first frame.
    let mut c = connect_raw(&server, &path).await.unwrap();
    c.stream(&[0x7F, 1, 2]).await;
    assert_eq!(
        c.end().await,
        Ended::Error(ERR_UNKNOWN_TYPE),
        "unknown type"
    );
    // Garbage: an empty frame is truncated.
    let mut c = connect_raw(&server, &path).await.unwrap();
    c.stream_bytes(&[0, 0, 9, 9]).await;
    assert_eq!(c.end().await, Ended::Error(ERR_BAD_MESSAGE), "empty frame");
    // A frame whose length is above the limit: refused before its body arrives.
    let mut c = connect_raw(&server, &path).await.unwrap();
    let len = u16::try_from(MAX_CLIENT_MESSAGE_BYTES + 1).unwrap();
    c.stream_bytes(&len.to_le_bytes()).await;
    assert_eq!(c.end().await, Ended::Error(ERR_OVERSIZE), "oversize frame");
    // An oversize datagram.
    let mut c = connect_raw(&server, &path).await.unwrap();
    let max = c.conn.max_datagram_size().expect("datagrams");
    assert!(
        max > MAX_CLIENT_MESSAGE_BYTES,
        "the path carries {max}-byte datagrams"
    );
    assert!(c.datagram(vec![MSG_PING; MAX_CLIENT_MESSAGE_BYTES + 1]));
    assert_eq!(
        c.end().await,
        Ended::Error(ERR_OVERSIZE),
        "oversize datagram"
    );
    // Input (as a datagram) before Join.
    let input = ClientMsg::Input {
        seq: 1,
        tick: 10,
        buttons: &[4],
    }
    .encode_vec()
    .unwrap();
    let mut c = connect_raw(&server, &path).await.unwrap();
    assert!(c.datagram(input.clone()));
    assert_eq!(
        c.end().await,
        Ended::Error(ERR_JOIN_EXPECTED),
        "input before join"
    );
    // URL role and Join role disagree.
    let mut c = connect_raw(&server, &format!("{path}?role=spectator"))
        .await
        .unwrap();
    c.stream(&join_bytes(Role::Player, "eve", [0; 16])).await;
    assert_eq!(
        c.end().await,
        Ended::Error(ERR_BAD_MESSAGE),
        "role mismatch"
    );
    // Input from a spectator.
    let mut spy = Raw::join(&server, &id, Role::Spectator, "spy").await;
    assert!(spy.datagram(input));
    assert_eq!(
        spy.end().await,
        Ended::Error(ERR_NOT_ALLOWED),
        "spectator input"
    );
    // Join twice.
    let mut twice = Raw::join(&server, &id, Role::Spectator, "twice").await;
    twice
        .stream(&join_bytes(Role::Spectator, "twice", [0; 16]))
        .await;
    assert_eq!(
        twice.end().await,
        Ended::Error(ERR_JOIN_EXPECTED),
        "join twice"
    );
    // A flood of datagrams.
    let mut flood = Raw::join(&server, &id, Role::Spectator, "flood").await;
    let ping = ClientMsg::Ping { nonce: 1 }.encode_vec().unwrap();
    for _ in 0..(MESSAGE_BURST + 50) {
        flood.datagram(ping.clone());
    }
    assert_eq!(flood.end().await, Ended::Error(ERR_FLOOD), "flood");
    // An unknown match is refused before the session opens.
    let refused = connect_raw(&server, "/wt/nosuchmatch").await;
    assert!(refused.is_err(), "unknown match refused");
    // Every one was counted, and the match lives on.
    let errors = |e: &'static str| {
        server
            .state
            .metrics
            .protocol_errors
            .get_or_create(&kappa_server::metrics::ErrorLabel { error: e })
            .get()
    };
    assert!(errors("OVERSIZE") >= 2 && errors("FLOOD") >= 1 && errors("NOT_ALLOWED") >= 1);
    let mut ok = Raw::join(&server, &id, Role::Player, "fine").await;
    let got = tokio::time::timeout(WAIT, async {
        loop {
            let (m, dgram) = ok.next().await.expect("open");
            if dgram && matches!(ServerMsg::decode(&m), Ok(ServerMsg::Snapshot(_))) {
                return true;
            }
        }
    })
    .await;
    assert_eq!(got, Ok(true), "a snapshot datagram after all that");
}
