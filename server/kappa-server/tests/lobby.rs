//! Getting in, over real sockets on 127.0.0.1: quick play hosts a match and then finds it, picks
//! the fullest open one, fills one match before hosting a second when requests arrive together;
//! private matches are unlisted and never quick-played but joinable by code; the host's round
//! limits reach the match; bad options are answered 400; the lobby's rows carry the round's
//! leaderboard.

mod support;

use std::time::{Duration, Instant};

use kappa_proto::msg::Role;
use kappa_server::edge::bucket::Rate;
use serde_json::{Value, json};
use support::{Client, TestServer};

/// `POST /api/quickplay` with `body` (`None`: no body): status and JSON answer.
async fn quickplay(server: &TestServer, body: Option<Value>) -> (u16, Value) {
    let req = reqwest::Client::new().post(server.url("/api/quickplay"));
    let req = match body {
        Some(b) => req.json(&b),
        None => req,
    };
    let resp = req.send().await.expect("POST");
    let status = resp.status().as_u16();
    (status, resp.json().await.expect("JSON"))
}

async fn post_matches(server: &TestServer, body: Value) -> (u16, Value) {
    let resp = reqwest::Client::new()
        .post(server.url("/api/matches"))
        .json(&body)
        .send()
        .await
        .expect("POST");
    let status = resp.status().as_u16();
    (status, resp.json().await.expect("JSON"))
}

async fn lobby(server: &TestServer) -> Vec<Value> {
    reqwest::get(server.url("/api/matches"))
        .await
        .expect("GET")
        .json()
        .await
        .expect("JSON")
}

/// Wait until the lobby shows `players` in match `id` (bots are counted once the match ticks).
async fn wait_players(server: &TestServer, id: &str, players: u64) {
    let until = Instant::now() + Duration::from_secs(5);
    loop {
        let m: Value = reqwest::get(server.url(&format!("/api/matches/{id}")))
            .await
            .expect("GET")
            .json()
            .await
            .expect("JSON");
        if m["players"] == players {
            return;
        }
        assert!(
            Instant::now() < until,
            "{id} never showed {players} players: {m}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn quickplay_hosts_then_finds_and_only_hosting_takes_a_creation() {
    // One creation allowed: every later quick play must find, not host.
    let server = TestServer::start(|c| c.edge.create_rate = Rate::new(1, 1)).await;
    let (status, first) = quickplay(&server, None).await;
    assert_eq!(status, 201, "hosted: {first}");
    assert_eq!(first["surface"], "torus", "the default surface");
    assert_eq!(first["private"], false);
    assert_eq!(
        first["join_url"],
        format!("/?match={}&role=player", first["id"].as_str().expect("id"))
    );
    let m = &lobby(&server).await[0];
    assert_eq!(m["id"], first["id"]);
    assert_eq!(
        (m["pvp"].as_bool(), m["max_players"].as_u64()),
        (Some(false), Some(8))
    );
    for _ in 0..3 {
        let (status, again) = quickplay(&server, Some(json!({}))).await;
        assert_eq!(status, 200, "found: {again}");
        assert_eq!(again["id"], first["id"]);
        assert_eq!(again["code"], first["code"]);
    }
    // A surface with no open match would need a creation: the bucket is empty.
    let (status, refused) = quickplay(&server, Some(json!({"surface": "genus2"}))).await;
    assert_eq!(status, 429, "{refused}");
    assert_eq!(refused["limit"], "match_creation");
    assert_eq!(lobby(&server).await.len(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn quickplay_picks_the_fullest_open_match_of_the_surface() {
    let server = TestServer::start(|c| c.edge = c.edge.clone().without_client_limits()).await;
    let body = |max: u8, bots: u8| json!({"surface": "torus", "max_players": max, "options": {"rocks": false, "bots": bots}});
    let (_, one) = post_matches(&server, body(8, 1)).await;
    let (_, three) = post_matches(&server, body(8, 3)).await;
    let (_, full) = post_matches(&server, body(4, 4)).await;
    let (_, other) = post_matches(
        &server,
        json!({"surface": "elliptic", "options": {"bots": 6}}),
    )
    .await;
    for (m, n) in [(&one, 1), (&three, 3), (&full, 4), (&other, 6)] {
        wait_players(&server, m["id"].as_str().expect("id"), n).await;
    }
    let (status, got) = quickplay(&server, Some(json!({"surface": "torus"}))).await;
    assert_eq!(status, 200, "{got}");
    assert_eq!(
        got["id"], three["id"],
        "3 of 8 beats 1 of 8; 4 of 4 is full"
    );
    let (_, any) = quickplay(&server, None).await;
    assert_eq!(
        any["id"], other["id"],
        "no surface asked: the fullest of all"
    );
    // The hand-outs hold their slots: 5 more to the 3-bot torus match fill it (3 + 1 + 4 = 8)…
    for _ in 0..4 {
        let (_, got) = quickplay(&server, Some(json!({"surface": "torus"}))).await;
        assert_eq!(got["id"], three["id"]);
    }
    // … then the 1-bot one is the fullest open torus match.
    let (_, next) = quickplay(&server, Some(json!({"surface": "torus"}))).await;
    assert_eq!(next["id"], one["id"]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_quickplays_fill_one_match_before_hosting_another() {
    let server = TestServer::start(|c| c.edge = c.edge.clone().without_client_limits()).await;
    let answers = futures_util::future::join_all(
        (0..9).map(|_| quickplay(&server, Some(json!({"surface": "genus2"})))),
    )
    .await;
    let hosted = answers.iter().filter(|(s, _)| *s == 201).count();
    assert_eq!(
        hosted, 2,
        "8 slots each: 9 at once make exactly two matches"
    );
    let mut ids: Vec<&str> = answers
        .iter()
        .map(|(_, a)| a["id"].as_str().expect("id"))
        .collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), 2);
    let first = ids
        .iter()
        .find(|id| answers.iter().filter(|(_, a)| a["id"] == **id).count() == 8)
        .expect("one match got eight");

    // A session opening on the match takes the place of a hand-out, not one more slot.
    let entry = server.state.registry.get(first).expect("live");
    assert_eq!(entry.claimed_slots(Instant::now()), 8);
    let mut c = Client::connect(server.addr, first, Role::Player, "ann", None)
        .await
        .expect("joins");
    c.pump(Duration::from_millis(200)).await;
    assert_eq!(
        entry.claimed_slots(Instant::now()),
        8,
        "1 connected + 7 held"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_private_match_is_unlisted_never_quickplayed_and_joinable_by_code() {
    let server = TestServer::start(|c| c.edge = c.edge.clone().without_client_limits()).await;
    let (status, private) = post_matches(
        &server,
        json!({"surface": "elliptic", "options": {"private": true, "rocks": false}}),
    )
    .await;
    assert_eq!(status, 201, "{private}");
    assert_eq!(private["private"], true);
    assert!(lobby(&server).await.is_empty(), "unlisted");
    let code = private["code"].as_str().expect("code");
    let by_code: Value = reqwest::get(server.url(&format!("/api/matches/{}", code.to_lowercase())))
        .await
        .expect("GET")
        .json()
        .await
        .expect("JSON");
    assert_eq!(by_code["id"], private["id"]);
    assert_eq!(by_code["private"], true);
    let (status, qp) = quickplay(&server, Some(json!({"surface": "elliptic"}))).await;
    assert_eq!(status, 201, "the private match is not offered: {qp}");
    assert_ne!(qp["id"], private["id"]);
    let listed = lobby(&server).await;
    assert_eq!(listed.len(), 1);
    assert_eq!(listed[0]["id"], qp["id"]);
    // Joined by its code, as a player.
    let mut c = Client::connect(server.addr, code, Role::Player, "ann", None)
        .await
        .expect("joins by code");
    c.pump(Duration::from_millis(300)).await;
    assert!(c.latest().is_some(), "snapshots arrive");
    wait_players(&server, private["id"].as_str().expect("id"), 1).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn round_limits_reach_the_match_and_bad_options_are_400() {
    let server = TestServer::start(|c| c.edge = c.edge.clone().without_client_limits()).await;
    let (status, m) = post_matches(
        &server,
        json!({"surface": "genus2", "options": {"pvp": true, "round_seconds": 90, "score_limit": 1500}}),
    )
    .await;
    assert_eq!(status, 201, "{m}");
    let entry = server
        .state
        .registry
        .get(m["id"].as_str().expect("id"))
        .expect("live");
    assert_eq!(
        (entry.config.round_ticks, entry.config.score_limit),
        (90 * 60, 1500)
    );
    let shown = &lobby(&server).await[0];
    assert_eq!(
        (
            shown["round_seconds"].as_u64(),
            shown["score_limit"].as_u64()
        ),
        (Some(90), Some(1500))
    );
    let (_, defaults) = post_matches(&server, json!({"surface": "torus"})).await;
    let entry = server
        .state
        .registry
        .get(defaults["id"].as_str().expect("id"))
        .expect("live");
    assert_eq!(
        entry.config,
        kappa_sim::MatchConfig::new(kappa_geom::SurfaceKind::Torus)
    );

    for (options, word) in [
        (json!({"round_seconds": 3601}), "round_seconds"),
        (json!({"round_seconds": -1}), "round_seconds"),
        (json!({"score_limit": 2_000_000}), "score_limit"),
        (json!({"private": "yes"}), "private"),
        (
            json!({"spectator_delay_seconds": 121}),
            "spectator_delay_seconds",
        ),
        (
            json!({"spectator_delay_seconds": -1}),
            "spectator_delay_seconds",
        ),
    ] {
        let (status, e) =
            post_matches(&server, json!({"surface": "torus", "options": options})).await;
        assert_eq!(status, 400, "{options}: {e}");
        let text = e["error"].as_str().expect("error text");
        assert!(text.contains(word), "{options}: {text}");
    }
    for (body, word) in [
        (json!({"surface": "sphere"}), "sphere"),
        (json!({"surface": "torus", "pvp": true}), "pvp"),
    ] {
        let (status, e) = quickplay(&server, Some(body.clone())).await;
        assert_eq!(status, 400, "{body}: {e}");
        let text = e["error"].as_str().expect("error text");
        assert!(text.contains(word), "{body}: {text}");
    }
    let resp = reqwest::Client::new()
        .post(server.url("/api/quickplay"))
        .body("not json")
        .send()
        .await
        .expect("POST");
    assert_eq!(resp.status(), 400);
    assert_eq!(
        lobby(&server).await.len(),
        2,
        "no refused request made a match"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_hosted_spectator_delay_is_shown_in_the_lobby_row() {
    let server = TestServer::start(|c| c.edge = c.edge.clone().without_client_limits()).await;
    let (status, m) = post_matches(
        &server,
        json!({"surface": "torus", "options": {"pvp": true, "spectator_delay_seconds": 30}}),
    )
    .await;
    assert_eq!(status, 201, "{m}");
    let (_, live) = post_matches(&server, json!({"surface": "torus"})).await;
    let rows = lobby(&server).await;
    let row = |id: &Value| {
        rows.iter()
            .find(|r| r["id"] == *id)
            .expect("listed")
            .clone()
    };
    let delayed = row(&m["id"]);
    assert_eq!(delayed["spectator_delay_seconds"].as_u64(), Some(30));
    let wait = delayed["spectator_starts_in_seconds"]
        .as_u64()
        .expect("a wait");
    assert!(
        (25..=30).contains(&wait),
        "starts for spectators in {wait} s"
    );
    let undelayed = row(&live["id"]);
    assert_eq!(undelayed["spectator_delay_seconds"].as_u64(), Some(0));
    assert_eq!(undelayed["spectator_starts_in_seconds"].as_u64(), Some(0));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_lobby_shows_each_matchs_round_leaders() {
    let server = TestServer::start(|c| c.edge = c.edge.clone().without_client_limits()).await;
    let (status, m) = post_matches(
        &server,
        json!({"surface": "torus", "max_players": 4, "options": {"bots": 3, "rocks": true}}),
    )
    .await;
    assert_eq!(status, 201, "{m}");
    let id = m["id"].as_str().expect("id").to_owned();
    let fresh = &lobby(&server).await[0];
    assert_eq!(fresh["leaders"], json!([]), "nobody scored yet: {fresh}");
    assert_eq!(fresh["top_score"], 0);
    // A spectator keeps the match alive while the bots shoot rocks.
    let mut watcher = Client::connect(server.addr, &id, Role::Spectator, "eve", None)
        .await
        .expect("spectator joins");
    let until = Instant::now() + Duration::from_secs(60);
    let row = loop {
        watcher.pump(Duration::from_millis(100)).await;
        let row = lobby(&server)
            .await
            .into_iter()
            .find(|r| r["id"] == id.as_str())
            .expect("listed");
        if row["top_score"].as_u64().unwrap_or(0) > 0 {
            break row;
        }
        assert!(Instant::now() < until, "no bot scored within 60 s: {row}");
    };
    let leaders = row["leaders"].as_array().expect("leaders array");
    assert!((1..=3).contains(&leaders.len()), "{row}");
    let scores: Vec<u64> = leaders
        .iter()
        .map(|l| l["score"].as_u64().expect("score"))
        .collect();
    assert!(scores.windows(2).all(|w| w[0] >= w[1]), "best first: {row}");
    assert!(scores.iter().all(|&s| s > 0), "scores above 0 only: {row}");
    assert_eq!(row["top_score"].as_u64(), Some(scores[0]), "{row}");
    for l in leaders {
        let name = l["name"].as_str().expect("name");
        assert!(
            ["bot 1", "bot 2", "bot 3"].contains(&name),
            "a bot's name: {row}"
        );
    }
    let one: Value = reqwest::get(server.url(&format!("/api/matches/{id}")))
        .await
        .expect("GET")
        .json()
        .await
        .expect("JSON");
    assert!(
        one["leaders"].is_array(),
        "the single-match answer too: {one}"
    );
}
