//! Every kind of bad input gets its documented error and a close, is counted in the metrics, and
//! leaves the match exactly as a control run without the attacker: the state hashes the match
//! publishes equal those of an offline world with the same seed.

mod support;

use std::time::Duration;

use futures_util::SinkExt;
use kappa_geom::SurfaceKind;
use kappa_proto::consts::*;
use kappa_proto::msg::{ClientMsg, Role};
use kappa_sim::{MatchConfig, World};
use support::{Client, Ended, TestServer, expect_end, join_bytes, raw};
use tokio_tungstenite::tungstenite::Message;

const SEED: u64 = 0x0bad_5eed;

async fn expect_error(ws: &mut support::Ws, code: u16, what: &str) {
    match expect_end(ws).await {
        Ended::Error(c, text) => assert_eq!(c, code, "{what}: got {c} ({text})"),
        other => panic!("{what}: expected error {code}, got {other:?}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_is_refused_and_harmless() {
    let mut server = TestServer::start(|_| {}).await;
    let config = MatchConfig::new(SurfaceKind::Genus2);
    let entry = kappa_server::spawn_match(&server.state, config, 1, SEED, 0).expect("match");
    let id = entry.id.clone();
    let path = format!("/ws/{id}");

    // A spectator that records the published hashes.
    let mut watcher = Client::connect(server.addr, &id, Role::Spectator, "watcher", None)
        .await
        .expect("spectator");

    // Text frame.
    let mut ws = raw(server.addr, &path).await;
    ws.send(Message::Text("hello".into())).await.unwrap();
    expect_error(&mut ws, ERR_BAD_MESSAGE, "text frame").await;
    // Unknown message type.
    let mut ws = raw(server.addr, &path).await;
    ws.send(Message::Binary(vec![0x7F, 1, 2].into()))
        .await
        .unwrap();
    expect_error(&mut ws, ERR_UNKNOWN_TYPE, "unknown type").await;
    // Truncated Join.
    let mut ws = raw(server.addr, &path).await;
    let mut j = join_bytes(Role::Player, "eve", [0; 16]);
    j.truncate(5);
    ws.send(Message::Binary(j.into())).await.unwrap();
    expect_error(&mut ws, ERR_BAD_MESSAGE, "truncated join").await;
    // Wrong version.
    let mut ws = raw(server.addr, &path).await;
    let j = ClientMsg::Join {
        version: PROTOCOL_VERSION + 1,
        role: Role::Player,
        token: [0; 16],
        name: "eve",
    }
    .encode_vec()
    .unwrap();
    ws.send(Message::Binary(j.into())).await.unwrap();
    expect_error(&mut ws, ERR_VERSION_MISMATCH, "version").await;
    // Oversize frame (above the protocol limit, below the transport's).
    let mut ws = raw(server.addr, &path).await;
    ws.send(Message::Binary(
        vec![0x01; MAX_CLIENT_MESSAGE_BYTES + 1].into(),
    ))
    .await
    .unwrap();
    expect_error(&mut ws, ERR_OVERSIZE, "oversize").await;
    // Absurd frame (far above the transport limit): refused without buffering; the session ends.
    let mut ws = raw(server.addr, &path).await;
    let _ = ws.send(Message::Binary(vec![0x01; 1 << 20].into())).await;
    let end = expect_end(&mut ws).await;
    assert!(
        matches!(end, Ended::Error(ERR_OVERSIZE, _) | Ended::Closed),
        "absurd frame: {end:?}"
    );
    // Input before Join.
    let mut ws = raw(server.addr, &path).await;
    let input = ClientMsg::Input {
        seq: 1,
        tick: 10,
        buttons: &[4],
    }
    .encode_vec()
    .unwrap();
    ws.send(Message::Binary(input.clone().into()))
        .await
        .unwrap();
    expect_error(&mut ws, ERR_JOIN_EXPECTED, "input before join").await;
    // Bad name.
    let mut ws = raw(server.addr, &path).await;
    // (Built by hand: the encoder refuses such a name.)
    let mut j = vec![MSG_JOIN];
    j.extend_from_slice(&PROTOCOL_VERSION.to_le_bytes());
    j.push(ROLE_PLAYER);
    j.extend_from_slice(&[0; 16]);
    j.push(4);
    j.extend_from_slice(b"e\x07ve");
    ws.send(Message::Binary(j.into())).await.unwrap();
    expect_error(&mut ws, ERR_BAD_NAME, "control character in name").await;
    // Forged token.
    let forged = Client::connect(server.addr, &id, Role::Player, "eve", Some([7; 16])).await;
    assert!(
        matches!(forged, Err(Ended::Error(ERR_BAD_TOKEN, _))),
        "forged token: {:?}",
        forged.err()
    );
    // Input from a spectator.
    let mut spy = Client::connect(server.addr, &id, Role::Spectator, "spy", None)
        .await
        .expect("spectator");
    spy.ws.send(Message::Binary(input.into())).await.unwrap();
    expect_error(&mut spy.ws, ERR_NOT_ALLOWED, "spectator input").await;
    // Join twice.
    let mut twice = Client::connect(server.addr, &id, Role::Spectator, "twice", None)
        .await
        .expect("spectator");
    twice
        .ws
        .send(Message::Binary(
            join_bytes(Role::Spectator, "twice", [0; 16]).into(),
        ))
        .await
        .unwrap();
    expect_error(&mut twice.ws, ERR_JOIN_EXPECTED, "join twice").await;
    // Flood.
    let mut flood = Client::connect(server.addr, &id, Role::Spectator, "flood", None)
        .await
        .expect("spectator");
    let ping = ClientMsg::Ping { nonce: 1 }.encode_vec().unwrap();
    for _ in 0..(MESSAGE_BURST + 50) {
        if flood
            .ws
            .send(Message::Binary(ping.clone().into()))
            .await
            .is_err()
        {
            break;
        }
    }
    expect_error(&mut flood.ws, ERR_FLOOD, "flood").await;
    // URL role and Join role disagree.
    let mut ws = raw(server.addr, &format!("{path}?role=spectator")).await;
    ws.send(Message::Binary(
        join_bytes(Role::Player, "eve", [0; 16]).into(),
    ))
    .await
    .unwrap();
    expect_error(&mut ws, ERR_BAD_MESSAGE, "role mismatch").await;
    // A full match refuses another player (on a second match, so that no player ever joins the
    // watched one).
    let small =
        kappa_server::spawn_match(&server.state, MatchConfig::new(SurfaceKind::Torus), 1, 1, 0)
            .expect("match");
    let _p = Client::connect(server.addr, &small.id, Role::Player, "first", None)
        .await
        .expect("first player");
    let second = Client::connect(server.addr, &small.id, Role::Player, "second", None).await;
    assert!(
        matches!(second, Err(Ended::Error(ERR_MATCH_FULL, _))),
        "full: {:?}",
        second.err()
    );
    // Unknown match: refused at the upgrade.
    let err = tokio_tungstenite::connect_async(format!("ws://{}/ws/nope", server.addr)).await;
    assert!(err.is_err(), "unknown match upgrades");
    let resp = reqwest::get(server.url("/api/matches/nope")).await.unwrap();
    assert_eq!(resp.status(), 404);
    // Bad HTTP bodies.
    let c = reqwest::Client::new();
    for body in [
        r#"{"surface":"klein"}"#,
        r#"{"surface":"torus","max_players":99}"#,
        "not json",
        r#"{"surface":"torus","x":1}"#,
    ] {
        let r = c
            .post(server.url("/api/matches"))
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 400, "{body}");
    }

    // The metrics counted the errors.
    let metrics = reqwest::get(server.url("/metrics"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    for name in [
        "BAD_MESSAGE",
        "UNKNOWN_TYPE",
        "VERSION_MISMATCH",
        "OVERSIZE",
        "JOIN_EXPECTED",
        "BAD_NAME",
        "BAD_TOKEN",
        "NOT_ALLOWED",
        "FLOOD",
        "MATCH_FULL",
    ] {
        assert!(
            metrics.contains(&format!("error=\"{name}\"")),
            "metric for {name} missing:\n{metrics}"
        );
    }

    // The watcher saw the match go on, and every hash it published equals the control run: an
    // offline world with the same seed and no players (no attacker got in).
    watcher.pump(Duration::from_millis(2300)).await;
    assert!(
        watcher.ended.is_none(),
        "the watcher is unaffected: {:?}",
        watcher.ended
    );
    assert!(
        watcher.hashes.len() >= 2,
        "hashes received: {:?}",
        watcher.hashes
    );
    let mut world = World::new(config, SEED);
    for &(tick, hash) in &watcher.hashes {
        while world.tick() < tick {
            world.step(&[]);
        }
        assert_eq!(
            world.state_hash(),
            hash,
            "tick {tick}: the match differs from the control run"
        );
    }
    server.stop().await.expect("clean stop");
}
