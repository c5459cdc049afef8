//! The server end to end over real sockets on 127.0.0.1: host over HTTP, two players join and
//! move, a spectator sees the same state, a late joiner gets a keyframe, a dropped player rejoins
//! with its token, and the replay of the live match re-runs to the hash the match ended with.

mod support;

use std::time::Duration;

use kappa_net::RefBody;
use kappa_proto::msg::{ClientMsg, Role};
use kappa_sim::Replay;
use support::{Client, TestServer};

const THRUST: u8 = 0x04;

/// Send inputs for the next `ahead` ticks (the server applies each at its tick).
async fn hold(c: &mut Client, buttons: u8, ahead: u32) {
    let n = ahead.min(32);
    let tick = c.tick + n;
    let buttons = vec![buttons; n as usize];
    c.send(ClientMsg::Input {
        seq: tick,
        tick,
        buttons: &buttons,
    })
    .await;
}

fn ship_of(c: &Client, slot: u8) -> Option<(u32, kappa_net::Reference)> {
    c.latest()?
        .entities
        .iter()
        .find_map(|(&id, r)| match r.body {
            RefBody::Ship { slot: s, .. } if s == slot => Some((id, *r)),
            _ => None,
        })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn host_play_spectate_rejoin_and_replay() {
    let mut server =
        TestServer::start(|c| c.empty_match_timeout = Duration::from_millis(800)).await;
    let created = server
        .create(
            serde_json::json!({"surface": "torus", "max_players": 4, "options": {"rocks": false}}),
        )
        .await;
    assert_eq!(created.code.len(), 6);
    // The lobby lists it, by id and by code.
    let lobby: serde_json::Value = reqwest::get(server.url("/api/matches"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(lobby[0]["id"], created.id.as_str());
    assert_eq!(lobby[0]["surface"], "torus");
    let by_code =
        reqwest::get(server.url(&format!("/api/matches/{}", created.code.to_lowercase())))
            .await
            .unwrap();
    assert_eq!(by_code.status(), 200);

    let mut a = Client::connect(server.addr, &created.id, Role::Player, "ada", None)
        .await
        .expect("a joins");
    let mut b = Client::connect(server.addr, &created.id, Role::Player, "bob", None)
        .await
        .expect("b joins");
    let mut s = Client::connect(server.addr, &created.id, Role::Spectator, "sam", None)
        .await
        .expect("spectator joins");
    assert_ne!(a.slot, b.slot);
    assert_eq!(s.slot, 0xFF);

    // Let everyone get a keyframe and the ships spawn.
    for _ in 0..5 {
        a.pump(Duration::from_millis(100)).await;
        b.pump(Duration::from_millis(100)).await;
        s.pump(Duration::from_millis(100)).await;
    }
    let (a_ship, a0) = ship_of(&a, a.slot).expect("a's ship is in a's table");
    let (_, b0) = ship_of(&a, b.slot).expect("b's ship is in a's table");
    // a thrusts for a second; b does nothing.
    for _ in 0..10 {
        hold(&mut a, THRUST, 30).await;
        a.pump(Duration::from_millis(100)).await;
        b.pump(Duration::from_millis(20)).await;
        s.pump(Duration::from_millis(20)).await;
    }
    assert!(a.input_ack > 0, "the server acknowledges a's inputs");
    let (_, a1) = ship_of(&a, a.slot).expect("a's ship");
    let (_, b1) = ship_of(&a, b.slot).expect("b's ship");
    let speed = |r: &kappa_net::Reference| match r.body {
        RefBody::Ship { ux, uy, .. } => (f64::from(ux).powi(2) + f64::from(uy).powi(2)).sqrt(),
        _ => 0.0,
    };
    assert!(
        speed(&a1) > speed(&a0) + 100.0,
        "a's thrust sped its ship up: {a0:?} → {a1:?}"
    );
    assert!(
        speed(&b1) <= speed(&b0),
        "b did not thrust: {b0:?} → {b1:?}"
    );
    assert!(a1.pose != a0.pose, "a's ship moved");

    // The spectator holds the same tables as the players for the same ticks.
    s.pump(Duration::from_millis(300)).await;
    a.pump(Duration::from_millis(300)).await;
    let common: Vec<u64> = s
        .tables
        .keys()
        .filter(|t| a.tables.contains_key(t))
        .copied()
        .collect();
    assert!(common.len() > 5, "common ticks: {common:?}");
    for t in &common {
        assert_eq!(s.tables[t].entities, a.tables[t].entities, "tick {t}");
    }
    // The spectator sees a's ship where a sees it.
    let (sa, _) = ship_of(&s, a.slot).expect("the spectator sees a's ship");
    assert_eq!(sa, a_ship);
    assert!(
        !s.hashes.is_empty(),
        "snapshots carry the state hash once a second"
    );

    // A late joiner starts from a keyframe and reaches the same table.
    let mut late = Client::connect(server.addr, &created.id, Role::Spectator, "late", None)
        .await
        .expect("late joins");
    late.pump(Duration::from_millis(400)).await;
    assert!(late.keyframes >= 1);
    s.pump(Duration::from_millis(100)).await;
    let t = *late
        .tables
        .keys()
        .find(|t| s.tables.contains_key(t))
        .expect("a common tick");
    assert_eq!(late.tables[&t].entities, s.tables[&t].entities);

    // a drops and rejoins with its token: same slot, same ship, same score.
    let score_before = a
        .latest()
        .and_then(|t| t.players.get(&a.slot).copied())
        .expect("a's record");
    let token = a.token;
    let slot = a.slot;
    drop(a);
    tokio::time::sleep(Duration::from_millis(300)).await;
    let mut a2 = Client::connect(server.addr, &created.id, Role::Player, "ada", Some(token))
        .await
        .expect("rejoin");
    assert_eq!(a2.slot, slot);
    a2.pump(Duration::from_millis(300)).await;
    let (ship_after, _) = ship_of(&a2, slot).expect("ship kept");
    assert_eq!(
        ship_after, a_ship,
        "the rejoined player drives the same ship"
    );
    let record = a2
        .latest()
        .and_then(|t| t.players.get(&slot).copied())
        .expect("record");
    assert_eq!(record.score, score_before.score);
    assert_eq!(record.lives, score_before.lives);

    // Everybody leaves; the empty match ends and writes its replay.
    drop((a2, b, s, late));
    for _ in 0..50 {
        if !server.state.finished.lock().unwrap().is_empty() {
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let finished = server.state.finished.lock().unwrap().clone();
    let f = finished.first().expect("the match finished");
    assert_eq!(f.id, created.id);
    let replay =
        Replay::from_bytes(&std::fs::read(&f.replay).expect("replay file")).expect("replay parses");
    let world = replay.play().expect("replays");
    assert_eq!(world.tick(), f.tick);
    assert_eq!(
        world.state_hash(),
        f.hash,
        "the replay re-runs to the live match's final hash"
    );
    server.stop().await.expect("clean stop");
}

/// Shutdown (as on SIGTERM): joins are refused, every client is told, every match writes its
/// replay, and `run` returns cleanly.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn graceful_shutdown_kicks_and_flushes_replays() {
    let mut server = TestServer::start(|_| {}).await;
    let m1 = server
        .create(serde_json::json!({"surface": "elliptic"}))
        .await;
    let m2 = server
        .create(serde_json::json!({"surface": "genus2", "options": {"pvp": true}}))
        .await;
    let mut p = Client::connect(server.addr, &m1.id, Role::Player, "p", None)
        .await
        .expect("join");
    let mut s = Client::connect(server.addr, &m2.id, Role::Spectator, "s", None)
        .await
        .expect("join");
    p.pump(Duration::from_millis(300)).await;
    s.pump(Duration::from_millis(300)).await;
    let ready = reqwest::get(server.url("/readyz")).await.unwrap();
    assert_eq!(ready.status(), 200);
    let addr = server.addr;
    let stop = tokio::spawn(async move {
        let r = server.stop().await;
        (server, r)
    });
    p.pump(Duration::from_secs(3)).await;
    s.pump(Duration::from_secs(1)).await;
    assert_eq!(
        p.ended,
        Some(support::Ended::Kick(
            kappa_proto::consts::KICK_SHUTTING_DOWN,
            "the server is shutting down".into()
        ))
    );
    assert!(matches!(
        s.ended,
        Some(support::Ended::Kick(
            kappa_proto::consts::KICK_SHUTTING_DOWN,
            _
        ))
    ));
    let (server, result) = stop.await.expect("joins");
    result.expect("run returns Ok");
    let finished = server.state.finished.lock().unwrap().clone();
    assert_eq!(finished.len(), 2);
    for f in &finished {
        let bytes = std::fs::read(&f.replay).expect("replay flushed");
        let world = Replay::from_bytes(&bytes)
            .expect("parses")
            .play()
            .expect("plays");
        assert_eq!(world.state_hash(), f.hash);
    }
    assert!(
        tokio_tungstenite::connect_async(format!("ws://{addr}/ws/{}", m1.id))
            .await
            .is_err(),
        "no joins after shutdown"
    );
}

/// House bots take the first slots and play: their ships move and fire; a human takes the next slot.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn house_bots_play() {
    let mut server = TestServer::start(|_| {}).await;
    let m = server
        .create(serde_json::json!({"surface": "genus2", "options": {"bots": 2}}))
        .await;
    let mut human = Client::connect(server.addr, &m.id, Role::Player, "human", None)
        .await
        .expect("join");
    assert_eq!(human.slot, 2, "the bots hold slots 0 and 1");
    human.pump(Duration::from_secs(3)).await;
    let t = human.latest().expect("tables");
    let bullets = t
        .entities
        .values()
        .filter(|r| matches!(r.body, RefBody::Bullet { owner, .. } if owner < 2))
        .count();
    assert!(bullets > 0, "the bots fire");
    let lobby: serde_json::Value = reqwest::get(server.url(&format!("/api/matches/{}", m.id)))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(lobby["players"], 3);
    let bad = reqwest::Client::new()
        .post(server.url("/api/matches"))
        .json(&serde_json::json!({"surface": "torus", "max_players": 2, "options": {"bots": 3}}))
        .send()
        .await
        .unwrap();
    assert_eq!(bad.status(), 400);
    drop(human);
    server.stop().await.expect("stops");
}

/// Spectators get their snapshots in batches, one write per `SPECTATOR_BATCH` (SPEC §4.2): every
/// snapshot tick, each a delta against the one before (so one keyframe only, and no missing
/// baseline); players still get one snapshot per write, every interval.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn spectators_get_every_snapshot_in_batches_and_players_one_per_write() {
    use kappa_proto::consts::SPECTATOR_BATCH;
    use kappa_server::metrics::RoleLabel;
    let mut server = TestServer::start(|_| {}).await;
    let m = server
        .create(serde_json::json!({"surface": "torus", "options": {"bots": 4}}))
        .await;
    let mut p = Client::connect(server.addr, &m.id, Role::Player, "pat", None)
        .await
        .expect("player joins");
    // One spectator of each phase (the server spreads them over the phases in turn: a batch
    // period's ticks, SPECTATOR_BATCH snapshot intervals).
    let interval = 60 / u64::from(kappa_proto::consts::DEFAULT_SNAPSHOT_RATE);
    let phases = SPECTATOR_BATCH * interval as usize;
    let mut watchers = Vec::new();
    for i in 0..phases {
        let name = format!("sue{i}");
        let c = Client::connect(server.addr, &m.id, Role::Spectator, &name, None)
            .await
            .expect("spectator joins");
        watchers.push((c, format!("spectator {name}")));
    }
    for _ in 0..25 {
        p.pump(Duration::from_millis(40)).await;
        for (c, _) in &mut watchers {
            c.pump(Duration::from_millis(40)).await;
        }
    }
    let everyone = std::iter::once((&p, "player".to_owned()))
        .chain(watchers.iter().map(|(c, who)| (c, who.clone())));
    for (c, who) in everyone {
        assert!(c.ended.is_none(), "{who}: {:?}", c.ended);
        let ticks: Vec<u64> = c.tables.keys().copied().collect();
        let (first, last) = (ticks[0], ticks[ticks.len() - 1]);
        // Two seconds of snapshots at least: 30 distinct ticks a second, none missing.
        assert!(last - first >= 2 * 60, "{who}: ticks {first}..={last}");
        assert!(
            ticks.windows(2).all(|w| w[1] - w[0] == interval),
            "{who}: a snapshot is missing: {ticks:?}"
        );
        assert_eq!(c.keyframes, 1, "{who}: keyframes after the first");
        assert_eq!(c.baselines[0].1, None, "{who}: the first is a keyframe");
        for &(tick, baseline) in &c.baselines[1..] {
            assert_eq!(
                baseline,
                Some(tick - interval),
                "{who}: each delta is against the snapshot before it"
            );
        }
    }
    // Once both sessions have ended (their writers too), count snapshots per write.
    drop((p, watchers));
    let metrics = &server.state.metrics;
    let open = |role| {
        metrics
            .connections
            .get_or_create(&RoleLabel {
                role,
                transport: "ws",
            })
            .get()
    };
    for _ in 0..100 {
        if open("player") == 0 && open("spectator") == 0 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!((open("player"), open("spectator")), (0, 0));
    let count = |role| {
        let writes = metrics
            .snapshot_writes
            .get_or_create(&RoleLabel {
                role,
                transport: "ws",
            })
            .get();
        let snapshots = metrics
            .snapshots_written
            .get_or_create(&RoleLabel {
                role,
                transport: "ws",
            })
            .get();
        (writes, snapshots)
    };
    let (writes, snapshots) = count("player");
    assert!(snapshots >= 60, "player: {snapshots} snapshots");
    assert_eq!(writes, snapshots, "a player's snapshots go one per write");
    let (writes, snapshots) = count("spectator");
    assert!(snapshots >= 120, "spectators: {snapshots} snapshots");
    // In whole batches; only each spectator's first write (its keyframe, from a join in the
    // middle of a batch) may be short.
    let (batch, watchers) = (SPECTATOR_BATCH as u64, phases as u64);
    assert!(
        snapshots <= batch * writes && batch * writes <= snapshots + (batch - 1) * watchers,
        "spectators: {snapshots} snapshots in {writes} writes"
    );
    server.stop().await.expect("stops");
}
