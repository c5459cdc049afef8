//! Fault tests against the real `kappa-server` binary as a child process on 127.0.0.1 (real
//! sockets, real RSS, real SIGTERM), driven by `kappa-bot`'s headless clients:
//! - bots killed mid-match rejoin with their tokens and keep their ship and score;
//! - clients that stop reading cost the server one snapshot slot each, are counted in
//!   `kappa_snapshots_dropped_total`, and do not disturb the others;
//! - SIGTERM under load drains: every client is kicked, every replay is flushed and re-runs to
//!   the hashes the clients saw, exit status 0;
//! - a flood of connections beyond `--max-connections` gets HTTP 503 while the match keeps its
//!   tick rate;
//! - a short `kappa-soak` run carries out every step and finds no desync.

use std::path::PathBuf;
use std::time::Duration;

use clap::Parser;
use futures_util::{SinkExt, StreamExt};
use kappa_bot::process::{ServerOptions, ServerProcess};
use kappa_bot::prom::Scrape;
use kappa_bot::soak::SoakArgs;
use kappa_bot::verify::{SeenHashes, verify};
use kappa_bot::{Bot, BotConfig, ConnectError, End};
use kappa_proto::consts::{KICK_SHUTTING_DOWN, PROTOCOL_VERSION, SPECTATOR_BATCH};
use kappa_proto::msg::{ClientMsg, Role, ServerMsg};
use kappa_server::mailbox::OUTBOX_BATCHES;
use kappa_sim::Replay;
use tokio::time::Instant;
use tokio_tungstenite::tungstenite::Message;
use tokio_util::sync::CancellationToken;

/// One fault test at a time: each starts a server and a dozen clients, and their timing checks
/// mean something only when they do not compete with each other for the two cores.
static SERIAL: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

fn server_binary() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_kappa-server"))
}

async fn start(args: &[&str]) -> ServerProcess {
    let mut opts = ServerOptions::new(server_binary());
    opts.args = args.iter().map(|s| (*s).to_owned()).collect();
    ServerProcess::start(opts)
        .await
        .expect("kappa-server starts")
}

async fn create(server: &ServerProcess, body: serde_json::Value) -> String {
    let r = reqwest::Client::new()
        .post(format!("{}/api/matches", server.url()))
        .json(&body)
        .send()
        .await
        .expect("POST /api/matches");
    assert_eq!(r.status(), 201);
    let v: serde_json::Value = r.json().await.expect("JSON");
    v["id"].as_str().expect("id").to_owned()
}

async fn metrics(server: &ServerProcess) -> Scrape {
    let text = reqwest::get(format!("{}/metrics", server.url()))
        .await
        .expect("GET /metrics")
        .text()
        .await
        .expect("body");
    Scrape::parse(&text)
}

async fn connect(server: &ServerProcess, id: &str, role: Role, name: &str) -> Bot {
    Bot::connect(BotConfig::new(&server.url(), id, role, name))
        .await
        .unwrap_or_else(|e| panic!("{name} connects: {e}"))
}

/// Let every bot play for `dur` concurrently (each in its own task), then hand them back.
async fn play_all(bots: Vec<Bot>, dur: Duration) -> Vec<Bot> {
    let tasks: Vec<_> = bots
        .into_iter()
        .map(|mut b| {
            tokio::spawn(async move {
                b.play_for(dur).await;
                b
            })
        })
        .collect();
    let mut out = Vec::new();
    for t in tasks {
        out.push(t.await.expect("bot task"));
    }
    out
}

fn assert_healthy(bot: &Bot, what: &str) {
    let s = &bot.stats;
    assert!(s.tables > 0, "{what}: no tables");
    assert_eq!(
        (
            s.decode_errors,
            s.apply_errors,
            s.crc_mismatches,
            s.stalls,
            s.jumps
        ),
        (0, 0, 0, 0, 0),
        "{what}: {s:?}"
    );
    assert!(
        bot.ended.is_none(),
        "{what} is still connected: {:?}",
        bot.ended
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_bots_rejoin_with_their_tokens_and_keep_ship_and_score() {
    let _serial = SERIAL.lock().await;
    let server = start(&[]).await;
    let id = create(
        &server,
        serde_json::json!({"surface": "genus2", "max_players": 4, "options": {"lives": 9}}),
    )
    .await;
    let mut bots = Vec::new();
    for i in 0..4 {
        bots.push(connect(&server, &id, Role::Player, &format!("p{i}")).await);
    }
    bots.push(connect(&server, &id, Role::Spectator, "watcher").await);
    // Play until two players have scored (bounded: 30 s).
    let until = Instant::now() + Duration::from_secs(30);
    loop {
        bots = play_all(bots, Duration::from_secs(1)).await;
        let scored = bots[..4]
            .iter()
            .filter(|b| b.my_record().is_some_and(|r| r.score > 0))
            .count();
        if scored >= 2 || Instant::now() >= until {
            break;
        }
    }
    let watcher = bots.pop().expect("watcher");
    // The victims: the two best scorers.
    bots.sort_by_key(|b| std::cmp::Reverse(b.my_record().map_or(0, |r| r.score)));
    let mut survivors = bots.split_off(2);
    survivors.push(watcher);
    let mut before = Vec::new();
    for v in bots {
        let record = v.my_record().expect("a record");
        let ship = v.my_ship().map(|(id, _)| id);
        before.push((
            v.slot.expect("a slot"),
            v.token,
            record,
            ship,
            v.config().name.clone(),
        ));
        // Killed: the socket is dropped without a close frame.
        v.kill();
    }
    assert!(
        before.iter().any(|(_, _, r, _, _)| r.score > 0),
        "a victim scored before it was killed: {before:?}"
    );
    // The others play on while the victims are away (well within the 30 s grace).
    let mut survivors = play_all(survivors, Duration::from_secs(1)).await;
    let lobby: serde_json::Value = reqwest::get(format!("{}/api/matches/{id}", server.url()))
        .await
        .expect("lobby")
        .json()
        .await
        .expect("JSON");
    assert_eq!(
        lobby["players"], 2,
        "the victims' slots are held, not connected"
    );
    let mut rejoined = Vec::new();
    for (slot, token, _, _, name) in &before {
        let mut cfg = BotConfig::new(&server.url(), &id, Role::Player, name);
        cfg.token = Some(*token);
        let b = Bot::connect(cfg).await.expect("rejoin with the token");
        assert_eq!(b.slot, Some(*slot), "{name}: the same slot");
        assert_eq!(b.token, *token, "{name}: the same token");
        rejoined.push(b);
    }
    let n = rejoined.len();
    let mut all = rejoined;
    all.append(&mut survivors);
    let all = play_all(all, Duration::from_millis(800)).await;
    for (b, (slot, _, r0, ship0, name)) in all[..n].iter().zip(&before) {
        let r1 = b.my_record().expect("record after the rejoin");
        assert_eq!(r1.slot, *slot);
        assert!(r1.score >= r0.score, "{name}: score kept: {r0:?} → {r1:?}");
        if r1.lives == r0.lives {
            // Nothing killed it while it was away: the very same ship (or it is respawning).
            let ship1 = b.my_ship().map(|(id, _)| id);
            assert!(
                ship1 == *ship0 || ship0.is_none() || ship1.is_none() || r1.lives < r0.lives,
                "{name}: the same ship: {ship0:?} → {ship1:?}"
            );
            if ship0.is_some() && ship1.is_some() {
                assert_eq!(ship1, *ship0, "{name}: the same ship");
            }
        } else {
            // A rock got it while it was away: one life less, never a fresh slot.
            assert!(
                r1.lives < r0.lives && r1.lives > 0,
                "{name}: {r0:?} → {r1:?}"
            );
        }
    }
    for b in &all {
        assert!(b.ended.is_none(), "{}: {:?}", b.config().name, b.ended);
    }
    let watcher = all.last().expect("watcher");
    assert_healthy(watcher, "watcher");
    drop(all);
    drop(server);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clients_that_stop_reading_are_bounded_and_harmless() {
    let _serial = SERIAL.lock().await;
    const STUCK: usize = 16;
    // The smallest kernel send buffer, so that TCP pushes back within a second or two.
    let server = start(&["--socket-send-buffer", "4096"]).await;
    let id = create(&server, serde_json::json!({"surface": "genus2"})).await;
    let mut bots = Vec::new();
    for i in 0..4 {
        bots.push(connect(&server, &id, Role::Player, &format!("p{i}")).await);
    }
    bots.push(connect(&server, &id, Role::Spectator, "watcher").await);
    bots = play_all(bots, Duration::from_secs(2)).await;
    let rss0 = server.rss_bytes().expect("RSS");
    // Clients that join and then never read again (with a small receive buffer too).
    let mut stuck = Vec::new();
    for i in 0..STUCK {
        let sock = tokio::net::TcpSocket::new_v4().expect("socket");
        sock.set_recv_buffer_size(4096).expect("SO_RCVBUF");
        let stream = sock.connect(server.addr).await.expect("connect");
        let url = format!("ws://{}/ws/{id}", server.addr);
        let (mut ws, _) = tokio_tungstenite::client_async(url, stream)
            .await
            .expect("upgrade");
        let join = ClientMsg::Join {
            version: PROTOCOL_VERSION,
            role: Role::Spectator,
            token: [0; 16],
            name: &format!("stuck{i}"),
        }
        .encode_vec()
        .expect("join");
        ws.send(Message::Binary(join.into()))
            .await
            .expect("send join");
        let first = ws.next().await.expect("a message").expect("ok");
        assert!(matches!(
            ServerMsg::decode(&first.into_data()),
            Ok(ServerMsg::Welcome(_))
        ));
        stuck.push(ws);
    }
    let t0 = Instant::now();
    let tick0 = bots[4].latest().expect("table").tick;
    // Their buffers fill: the kernel's receive and send buffers hold several seconds of their
    // stream. They ping now and then (without reading), so the idle kick leaves them in.
    let before = metrics(&server).await.sum("kappa_snapshots_dropped_total");
    // A stuck client's first loss is all its outbox holds.
    let full = (STUCK * OUTBOX_BATCHES * SPECTATOR_BATCH) as f64;
    for step in 0.. {
        bots = play_all(bots, Duration::from_millis(500)).await;
        if step % 4 == 0 {
            let ping = ClientMsg::Ping { nonce: step }.encode_vec().expect("ping");
            for ws in &mut stuck {
                ws.send(Message::Binary(ping.clone().into()))
                    .await
                    .expect("a stuck client still sends");
            }
        }
        let dropped = metrics(&server).await.sum("kappa_snapshots_dropped_total") - before;
        if dropped >= full {
            // The slowest to fill too (they fill at about the same time).
            bots = play_all(bots, Duration::from_secs(1)).await;
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "the stuck clients' buffers never filled: {dropped} snapshots dropped"
        );
    }
    let ma = metrics(&server).await;
    let ta = Instant::now();
    // … and from then on the server drops what they cannot take.
    bots = play_all(bots, Duration::from_secs(4)).await;
    let mb = metrics(&server).await;
    let window = ta.elapsed().as_secs_f64();
    let elapsed = t0.elapsed().as_secs_f64();
    let rss1 = server.rss_bytes().expect("RSS");
    let dropped = mb.sum("kappa_snapshots_dropped_total") - ma.sum("kappa_snapshots_dropped_total");
    let offered = 30.0 * window * STUCK as f64;
    // Once full, a stuck client's whole batch is replaced by each next snapshot: it loses
    // (almost) everything offered to it, and nothing piles up.
    assert!(
        dropped > 0.8 * offered,
        "dropped {dropped} of {offered} snapshots offered to the stuck clients"
    );
    // At most a batch of snapshots per client: the server's memory did not grow with the backlog.
    let growth = rss1.saturating_sub(rss0);
    assert!(
        growth < 4 << 20,
        "RSS grew {growth} bytes ({rss0} → {rss1}) with {STUCK} stuck clients"
    );
    // The others saw every snapshot on time (no stall) and the match kept its rate.
    for b in &bots {
        assert_healthy(b, &b.config().name.clone());
    }
    let live = bots[4].latest().expect("table").tick;
    assert!(
        (live - tick0) as f64 >= 0.8 * 60.0 * elapsed,
        "{} ticks in {elapsed:.1} s",
        live - tick0
    );
    // A stuck client that reads again gets the little that was buffered, then the newest
    // snapshots: no backlog of old ones.
    let ws = &mut stuck[0];
    let mut ticks = Vec::new();
    let until = Instant::now() + Duration::from_secs(1);
    while let Ok(Some(Ok(m))) = tokio::time::timeout_at(until, ws.next()).await {
        if let Ok(ServerMsg::Snapshot(s)) = ServerMsg::decode(&m.into_data()) {
            ticks.push(u64::from(s.header.tick));
        }
    }
    let newest = *ticks.last().expect("snapshots after resuming");
    assert!(
        newest + 60 >= live,
        "resumed at tick {newest}, live {live}: {ticks:?}"
    );
    assert!(
        ticks.windows(2).any(|w| w[1] - w[0] > 2 * 2),
        "older snapshots were skipped: {ticks:?}"
    );
    drop(stuck);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_under_load_drains_flushes_replays_and_exits_0() {
    let _serial = SERIAL.lock().await;
    let mut server = start(&[]).await;
    let mut ids = Vec::new();
    for surface in ["torus", "elliptic", "genus2"] {
        ids.push(create(&server, serde_json::json!({"surface": surface})).await);
    }
    let stop = CancellationToken::new();
    let mut tasks = Vec::new();
    for (m, id) in ids.iter().enumerate() {
        for (i, role) in [Role::Player, Role::Player, Role::Player, Role::Spectator]
            .into_iter()
            .enumerate()
        {
            let mut b = connect(&server, id, role, &format!("m{m}b{i}")).await;
            let stop = stop.clone();
            tasks.push(tokio::spawn(async move {
                let end = b.run(Instant::now() + Duration::from_secs(30), &stop).await;
                (m, end, b)
            }));
        }
    }
    tokio::time::sleep(Duration::from_secs(3)).await;
    server.terminate().expect("SIGTERM");
    let status = server
        .wait(Duration::from_secs(20))
        .await
        .expect("exits after SIGTERM");
    assert!(status.success(), "exit status {status}");
    let mut seen = vec![SeenHashes::default(); ids.len()];
    for t in tasks {
        let (m, end, b) = t.await.expect("bot task");
        assert!(
            matches!(
                end,
                End::Kicked {
                    code: KICK_SHUTTING_DOWN,
                    ..
                }
            ),
            "{}: {end:?}",
            b.config().name
        );
        let s = &b.stats;
        assert_eq!(
            (s.decode_errors, s.apply_errors, s.crc_mismatches),
            (0, 0, 0)
        );
        seen[m].add(&b.hashes);
    }
    stop.cancel();
    let log = server.log_text();
    assert!(
        log.contains("every match ended and wrote its replay"),
        "drain logged:\n{log}"
    );
    assert!(kappa_bot::process::panics_in(&log).is_empty(), "{log}");
    let files = server.replays();
    assert_eq!(files.len(), ids.len(), "one replay per match: {files:?}");
    for (m, id) in ids.iter().enumerate() {
        let f = files
            .iter()
            .find(|f| {
                f.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(id.as_str()))
            })
            .expect("the match's replay");
        let replay = Replay::from_bytes(&std::fs::read(f).expect("read")).expect("parses");
        let v = verify(&replay, &seen[m]);
        assert!(v.checked >= 2, "{id}: {v:?}");
        assert_eq!(v.desyncs, 0, "{id}: {v:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_connection_flood_beyond_the_limit_gets_503_and_the_tick_rate_holds() {
    let _serial = SERIAL.lock().await;
    const LIMIT: usize = 16;
    const FLOOD: usize = 200;
    // The global cap, from one address: the per-client limits (tests/abuse.rs) are off.
    let server = start(&[
        "--max-connections",
        &LIMIT.to_string(),
        "--no-client-limits",
    ])
    .await;
    let id = create(&server, serde_json::json!({"surface": "elliptic"})).await;
    let mut bots = vec![
        connect(&server, &id, Role::Player, "p0").await,
        connect(&server, &id, Role::Spectator, "watcher").await,
    ];
    bots = play_all(bots, Duration::from_secs(1)).await;
    let m0 = metrics(&server).await;
    let t0 = Instant::now();
    let tick0 = bots[1].latest().expect("table").tick;
    // The flood: every attempt at once, while the two clients play.
    let url = server.url();
    let attempts: Vec<_> = (0..FLOOD)
        .map(|i| {
            let cfg = BotConfig::new(&url, &id, Role::Spectator, &format!("f{i}"));
            tokio::spawn(Bot::connect(cfg))
        })
        .collect();
    let players = tokio::spawn(play_all(bots, Duration::from_secs(3)));
    let mut admitted = Vec::new();
    let mut refused = 0usize;
    for a in attempts {
        match a.await.expect("task") {
            Ok(b) => admitted.push(b),
            Err(ConnectError::Http(503, body)) => {
                assert!(body.contains("full"), "{body}");
                refused += 1;
            }
            Err(e) => panic!("unexpected: {e}"),
        }
    }
    let bots = players.await.expect("players");
    let elapsed = t0.elapsed().as_secs_f64();
    assert_eq!(admitted.len(), LIMIT - 2, "the free places were taken");
    assert_eq!(refused, FLOOD - (LIMIT - 2));
    let m1 = metrics(&server).await;
    let counted =
        m1.sum("kappa_connections_refused_total") - m0.sum("kappa_connections_refused_total");
    assert_eq!(counted as usize, refused, "refusals counted");
    for b in &bots {
        assert_healthy(b, &b.config().name.clone());
    }
    let ticks = bots[1].latest().expect("table").tick - tick0;
    assert!(
        ticks as f64 >= 0.8 * 60.0 * elapsed,
        "{ticks} ticks in {elapsed:.1} s during the flood"
    );
    // The places come back when the flood's connections go.
    drop(admitted);
    let deadline = Instant::now() + Duration::from_secs(10);
    let again = loop {
        match Bot::connect(BotConfig::new(&url, &id, Role::Spectator, "after")).await {
            Ok(b) => break b,
            Err(ConnectError::Http(503, _)) if Instant::now() < deadline => {
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            Err(e) => panic!("after the flood: {e}"),
        }
    };
    drop(again);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_short_soak_carries_out_every_step() {
    let _serial = SERIAL.lock().await;
    let out = std::env::temp_dir().join(format!("kappa-soak-test-{}", std::process::id()));
    let bin = server_binary();
    let args = SoakArgs::try_parse_from([
        "kappa-soak",
        "--matches",
        "2",
        "--bots-per-match",
        "3",
        "--spectators",
        "2",
        "--duration",
        "6s",
        // Every other bot over WebTransport (the child listens with --wt-listen).
        "--transport",
        "both",
        "--warmup",
        "2s",
        "--server-bin",
        bin.to_str().expect("UTF-8 path"),
        "--out",
        out.to_str().expect("UTF-8 path"),
        // Figures of a debug build on a shared machine are not what this test is about.
        "--max-tick-p99",
        "1s",
        "--max-overruns",
        "1000000",
        "--max-rss-growth",
        "1000",
    ])
    .expect("arguments");
    let report = kappa_bot::soak::run(&args).await.expect("the soak runs");
    assert_eq!(report.server_exit_code, Some(0));
    assert_eq!(report.replays.verified, 2);
    assert!(report.hashes_checked >= 4, "{}", report.summary());
    assert_eq!(report.desyncs, 0, "{}", report.summary());
    assert_eq!(report.disconnects, 0, "{:?}", report.disconnect_examples);
    assert_eq!(report.snapshot_errors, 0);
    assert_eq!(report.panics, 0);
    assert!(report.tick.count > 0 && report.tick.p99_us.is_some());
    assert!(report.rss.end_bytes.is_some());
    assert!(report.pass, "{}", report.summary());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).expect("json"))
            .expect("parses");
    for key in [
        "tick",
        "overruns",
        "snapshots_dropped",
        "bytes_per_second_per_client",
        "rss",
        "disconnects",
        "protocol_errors",
        "desyncs",
        "panics",
    ] {
        assert!(json.get(key).is_some(), "report.json has {key}");
    }
    assert!(
        std::fs::read_to_string(out.join("chart.svg"))
            .expect("svg")
            .starts_with("<svg")
    );
    let _ = std::fs::remove_dir_all(&out);
}
