//! The replay API over real sockets: a match's file exists while it runs but is not listed
//! (nor served) until it ends; then `GET /api/replays` lists it (newest first, paged) and
//! `GET /api/replays/{id}` serves its bytes as an attachment; bad ids and traversal attempts
//! are 404; retention keeps `--replay-keep` files and `--replay-max-bytes`, oldest removed
//! first, never a file still being written.

mod support;

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use kappa_geom::SurfaceKind;
use kappa_sim::{MatchConfig, PlayerId, Recorder, World};
use serde_json::Value;
use support::TestServer;

fn get(url: &str) -> reqwest::RequestBuilder {
    reqwest::Client::new().get(url)
}

async fn list(server: &TestServer, query: &str) -> Value {
    let r = get(&server.url(&format!("/api/replays{query}")))
        .send()
        .await
        .expect("GET /api/replays");
    assert_eq!(r.status(), 200);
    r.json().await.expect("JSON")
}

fn ids(page: &Value) -> Vec<String> {
    page["replays"]
        .as_array()
        .expect("an array")
        .iter()
        .map(|r| r["id"].as_str().expect("id").to_owned())
        .collect()
}

/// Poll until `id` is listed (at most 20 s).
async fn listed(server: &TestServer, id: &str) -> Value {
    for _ in 0..200 {
        let page = list(server, "?limit=100").await;
        if let Some(r) = page["replays"]
            .as_array()
            .and_then(|a| a.iter().find(|r| r["id"] == id))
        {
            return r.clone();
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("{id} never listed");
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kappa-replays-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A complete replay file `<id>.kreplay` in `dir` of `ticks` ticks, last modified `age` ago,
/// without a sidecar; its one player is called `name` (none: a join without a name, as in a
/// version 3 file).
fn seed_file(dir: &Path, id: &str, ticks: u64, age: Duration, name: Option<&str>) -> u64 {
    let mut world = World::new(MatchConfig::new(SurfaceKind::Elliptic), 3);
    let mut rec = Recorder::start(&world).expect("fresh");
    let p0 = PlayerId::new(0).expect("0");
    match name {
        Some(n) => rec.join_named(&mut world, p0, n),
        None => rec.join(&mut world, p0),
    }
    .expect("free");
    for _ in 0..ticks {
        rec.step(&mut world, &[]);
    }
    let bytes = rec.finish(&world).to_bytes();
    let path = dir.join(format!("{id}.kreplay"));
    std::fs::write(&path, &bytes).expect("write");
    let f = std::fs::File::options()
        .write(true)
        .open(&path)
        .expect("open");
    f.set_modified(SystemTime::now() - age).expect("set mtime");
    bytes.len() as u64
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_match_is_listed_when_it_ends_and_served_as_an_attachment() {
    let server = TestServer::start(|c| c.empty_match_timeout = Duration::from_secs(2)).await;
    let created = server
        .create(serde_json::json!({"surface": "genus2", "options": {"bots": 2}}))
        .await;
    let id = created.id;
    // Running: the file is there and growing, but neither listed nor served.
    tokio::time::sleep(Duration::from_millis(1300)).await;
    let path = server.data_dir.join(format!("{id}.kreplay"));
    let partial = std::fs::read(&path).expect("the file is written as the match runs");
    let open = kappa_sim::replay::parse(&partial).expect("a valid prefix");
    assert!(!open.complete && open.ticks >= 60, "{open:?}");
    let p = |i| PlayerId::new(i).expect("a slot");
    assert_eq!(
        open.roster(),
        [(p(0), Some("bot 1")), (p(1), Some("bot 2"))],
        "the names are in the file from the first frame"
    );
    assert!(
        ids(&list(&server, "").await).is_empty(),
        "listed while written"
    );
    let r = get(&server.url(&format!("/api/replays/{id}")))
        .send()
        .await
        .expect("GET");
    assert_eq!(r.status(), 404, "served while written");
    // Ended (2 s with nobody connected): listed, complete.
    let entry = listed(&server, &id).await;
    assert_eq!(entry["status"], "complete");
    assert_eq!(entry["surface"], "genus2");
    assert_eq!(entry["rounds"], 1);
    let players = entry["players"].as_array().expect("players");
    assert_eq!(players.len(), 2, "{entry}");
    assert!(
        players
            .iter()
            .all(|p| p["score"].is_u64() && p["name"].is_string())
    );
    let ticks = entry["ticks"].as_u64().expect("ticks");
    assert!((120..=130).contains(&ticks), "{entry}");
    assert!(entry["date"].as_str().expect("date").ends_with('Z'));
    let r = get(&server.url(&format!("/api/replays/{id}")))
        .send()
        .await
        .expect("GET");
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["content-type"], "application/octet-stream");
    let day = &entry["date"].as_str().expect("date")[..10];
    assert_eq!(
        r.headers()["content-disposition"],
        format!("attachment; filename=\"kappa-genus2-{day}-{id}.kreplay\"").as_str()
    );
    let bytes = r.bytes().await.expect("body");
    assert_eq!(bytes.len() as u64, entry["size"].as_u64().expect("size"));
    let replay = kappa_sim::replay::parse(&bytes).expect("parses");
    assert!(replay.complete);
    // The sidecar's names are the file's.
    let in_file: Vec<Option<&str>> = replay.roster().into_iter().map(|(_, n)| n).collect();
    let listed_names: Vec<Option<&str>> = players.iter().map(|p| p["name"].as_str()).collect();
    assert_eq!(in_file, listed_names);
    assert_eq!(replay.ticks, ticks);
    let world = replay.play().expect("re-runs to every recorded hash");
    assert_eq!(entry["hash"], format!("{:016x}", world.state_hash()));
    assert!(server.data_dir.join(format!("{id}.meta.json")).exists());
}

#[tokio::test]
async fn bad_ids_and_traversal_attempts_are_404() {
    let dir = temp_dir("bad-ids");
    seed_file(&dir, "known", 10, Duration::from_secs(5), None);
    std::fs::write(dir.join("secret.txt"), "no").expect("write");
    std::fs::write(dir.join("foreign.kreplay"), "not a replay").expect("write");
    let d = dir.clone();
    let server = TestServer::start(move |c| c.data_dir = d).await;
    assert_eq!(
        ids(&list(&server, "").await),
        ["known"],
        "the foreign file is skipped"
    );
    for bad in [
        "unknown",
        "foreign",
        "secret.txt",
        "known.kreplay",
        "..",
        "%2e%2e",
        "..%2fsecret.txt",
        "..%2F..%2Fetc%2Fpasswd",
        "%2Fetc%2Fpasswd",
        "known%00",
        "a%5C..%5Csecret.txt",
        &"a".repeat(65),
        "../secret.txt",
        "known/..",
    ] {
        let r = get(&server.url(&format!("/api/replays/{bad}")))
            .send()
            .await
            .expect("GET");
        assert_eq!(r.status(), 404, "{bad}");
    }
    let r = get(&server.url("/api/replays/known"))
        .send()
        .await
        .expect("GET");
    assert_eq!(r.status(), 200);
    for q in ["?limit=0", "?limit=101", "?page=-1", "?limit=x"] {
        let r = get(&server.url(&format!("/api/replays{q}")))
            .send()
            .await
            .expect("GET");
        assert_eq!(r.status(), 400, "{q}");
    }
    drop(server);
    let _ = std::fs::remove_dir_all(&dir);
}

#[tokio::test]
async fn paged_newest_first_and_retention_on_start() {
    let dir = temp_dir("retention");
    let mut size = 0;
    for (i, id) in ["r0", "r1", "r2", "r3", "r4"].into_iter().enumerate() {
        // r0 is the oldest.
        size = seed_file(
            &dir,
            id,
            30,
            Duration::from_secs(600 - 100 * i as u64),
            None,
        );
    }
    // An interrupted one, newest: cut inside its end frame.
    seed_file(&dir, "cut", 130, Duration::from_secs(10), Some("Ann"));
    let cut = dir.join("cut.kreplay");
    let b = std::fs::read(&cut).expect("read");
    std::fs::write(&cut, &b[..b.len() - 3]).expect("write");
    let d = dir.clone();
    let server = TestServer::start(move |c| {
        c.data_dir = d;
        c.replay_retention.keep = 4;
    })
    .await;
    let page = list(&server, "?limit=2").await;
    assert_eq!(page["total"], 4);
    assert_eq!(ids(&page), ["cut", "r4"]);
    assert_eq!(page["replays"][0]["status"], "interrupted");
    assert_eq!(
        page["replays"][0]["ticks"], 120,
        "up to its last complete frame"
    );
    // Its player's name from the file, the score and rounds from a re-run to its last frame.
    let cut_world = kappa_sim::replay::parse(&b[..b.len() - 3])
        .expect("parses")
        .play()
        .expect("re-runs");
    let p0 = cut_world
        .player(PlayerId::new(0).expect("0"))
        .expect("present");
    assert_eq!(page["replays"][0]["players"][0]["name"], "Ann");
    assert_eq!(page["replays"][0]["players"][0]["score"], p0.score);
    assert_eq!(page["replays"][0]["rounds"], 1);
    // A complete file without its sidecar, whose join has no name: `player N`, re-run scores.
    assert_eq!(page["replays"][1]["players"][0]["name"], "player 1");
    assert!(page["replays"][1]["players"][0]["score"].is_u64());
    assert_eq!(ids(&list(&server, "?limit=2&page=1").await), ["r3", "r2"]);
    assert!(ids(&list(&server, "?limit=2&page=2").await).is_empty());
    assert!(!dir.join("r0.kreplay").exists() && !dir.join("r1.kreplay").exists());
    assert!(dir.join("r2.kreplay").exists());
    // The interrupted file was not rewritten.
    assert_eq!(std::fs::read(&cut).expect("read"), b[..b.len() - 3]);
    drop(server);
    // By bytes: room for two small files; the newest (interrupted) one is bigger than a small
    // one, so oldest first, r2, r3 and r4 go and it alone stays.
    let d = dir.clone();
    let server = TestServer::start(move |c| {
        c.data_dir = d;
        c.replay_retention.max_bytes = 2 * size;
    })
    .await;
    assert_eq!(ids(&list(&server, "").await), ["cut"]);
    assert!(!dir.join("r4.kreplay").exists());
    drop(server);
    let _ = std::fs::remove_dir_all(&dir);
}

/// With room for one file: a match that ends removes the older listed one, never the one a
/// running match is writing.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn retention_never_removes_a_file_being_written() {
    let server = TestServer::start(|c| {
        c.empty_match_timeout = Duration::from_secs(2);
        c.replay_retention.keep = 1;
    })
    .await;
    let a = server
        .create(serde_json::json!({"surface": "torus"}))
        .await
        .id;
    tokio::time::sleep(Duration::from_millis(1000)).await;
    let b = server
        .create(serde_json::json!({"surface": "torus"}))
        .await
        .id;
    listed(&server, &a).await;
    // A ended and was listed (retention ran); B is being written and untouched.
    let b_path = server.data_dir.join(format!("{b}.kreplay"));
    assert!(b_path.exists(), "the running match's file is kept");
    assert!(!ids(&list(&server, "").await).contains(&b));
    listed(&server, &b).await;
    assert_eq!(ids(&list(&server, "").await), std::slice::from_ref(&b));
    assert!(!server.data_dir.join(format!("{a}.kreplay")).exists());
    assert!(
        kappa_sim::replay::parse(&std::fs::read(&b_path).expect("read"))
            .expect("valid")
            .complete
    );
}
