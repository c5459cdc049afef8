//! A crash loses at most about a second of any replay: the real `kappa-server` binary runs a
//! few matches with bot players for ~3 s and is killed with SIGKILL; every file it left parses
//! as interrupted, re-runs to every hash it recorded, and stops within ~90 ticks of where its
//! match was; a server restarted on the same data directory lists them as interrupted.

use std::path::PathBuf;
use std::time::Duration;

use kappa_bot::process::{ServerOptions, ServerProcess};
use kappa_bot::{Bot, BotConfig};
use kappa_proto::msg::Role;
use kappa_sim::replay::parse;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

async fn start(data_dir: &std::path::Path) -> ServerProcess {
    let mut opts = ServerOptions::new(PathBuf::from(env!("CARGO_BIN_EXE_kappa-server")));
    opts.data_dir = Some(data_dir.to_owned());
    opts.log = Some(data_dir.with_extension("log"));
    ServerProcess::start(opts)
        .await
        .expect("kappa-server starts")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_leaves_interrupted_replays_that_lose_at_most_a_second() {
    let dir = std::env::temp_dir().join(format!("kappa-crash-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut server = start(&dir).await;
    let http = reqwest::Client::new();
    let mut ids = Vec::new();
    let mut created = Vec::new();
    for surface in ["torus", "elliptic", "genus2"] {
        created.push(Instant::now());
        let r = http
            .post(format!("{}/api/matches", server.url()))
            .json(&serde_json::json!({"surface": surface, "options": {"bots": 1}}))
            .send()
            .await
            .expect("POST /api/matches");
        assert_eq!(r.status(), 201);
        let v: serde_json::Value = r.json().await.expect("JSON");
        ids.push(v["id"].as_str().expect("id").to_owned());
    }
    let stop = CancellationToken::new();
    let mut tasks = Vec::new();
    for (m, id) in ids.iter().enumerate() {
        for i in 0..2 {
            let cfg = BotConfig::new(&server.url(), id, Role::Player, &format!("m{m}p{i}"));
            let mut b = Bot::connect(cfg).await.expect("a bot joins");
            let stop = stop.clone();
            tasks.push(tokio::spawn(async move {
                b.run(Instant::now() + Duration::from_secs(30), &stop).await;
                (m, b)
            }));
        }
    }
    tokio::time::sleep(Duration::from_secs(3)).await;
    // The crash: the bots are still playing.
    let killed = Instant::now();
    server.kill().await.expect("SIGKILL");
    stop.cancel();
    // The newest tick each match's bots saw a hash for (snapshots carry one a second).
    let mut seen = vec![0u64; ids.len()];
    for t in tasks {
        let (m, b) = t.await.expect("bot task");
        let last = b.hashes.last().map_or(0, |h| h.0);
        seen[m] = seen[m].max(last);
    }
    for (m, id) in ids.iter().enumerate() {
        let path = dir.join(format!("{id}.kreplay"));
        let bytes = std::fs::read(&path).expect("the match's file survived the crash");
        let replay = parse(&bytes).expect("an interrupted file parses");
        assert!(!replay.complete, "{id}: no end frame after a crash");
        let world = replay
            .play()
            .unwrap_or_else(|e| panic!("{id}: re-run differs: {e}"));
        let last = replay.hashes.last().expect("at least a frame").0;
        assert_eq!(world.tick(), last);
        assert_eq!(world.state_hash(), replay.hashes.last().expect("a frame").1);
        // How far the match had run: at most the time since it was created (its ticks are
        // due on an exact schedule from its start), and under a second past the last hash
        // its bots saw (one a second). The file lost at most ~1.5 s of that.
        let by_clock = (killed - created[m]).as_secs_f64() * 60.0;
        let ran = by_clock.min((seen[m] + 60) as f64);
        assert!(seen[m] >= 120, "{id}: the bots saw tick {}", seen[m]);
        assert!(
            last as f64 + 90.0 >= ran,
            "{id}: last recorded tick {last}, the match had run to ~{ran:.0} (bots' last hash \
             tick {}, clock {by_clock:.0})",
            seen[m]
        );
        eprintln!(
            "{id}: {} bytes, {} hashes, last tick {last}, ran ~{ran:.0}: lost ~{:.0} ticks",
            bytes.len(),
            replay.hashes.len(),
            ran - last as f64
        );
    }
    // Restarted on the same directory: listed as interrupted, files not rewritten.
    let before: Vec<Vec<u8>> = ids
        .iter()
        .map(|id| std::fs::read(dir.join(format!("{id}.kreplay"))).expect("read"))
        .collect();
    let mut again = start(&dir).await;
    let page: serde_json::Value = http
        .get(format!("{}/api/replays?limit=100", again.url()))
        .send()
        .await
        .expect("GET /api/replays")
        .json()
        .await
        .expect("JSON");
    let listed = page["replays"].as_array().expect("replays");
    assert_eq!(listed.len(), ids.len(), "{page}");
    for (m, (id, bytes)) in ids.iter().zip(&before).enumerate() {
        let e = listed
            .iter()
            .find(|e| e["id"] == id.as_str())
            .unwrap_or_else(|| panic!("{id} listed"));
        assert_eq!(e["status"], "interrupted");
        // The names come from the file (recorded with the joins), the scores and rounds from
        // a re-run to its last frame.
        let players = e["players"].as_array().expect("players");
        let mut names: Vec<&str> = players
            .iter()
            .map(|p| p["name"].as_str().expect("a name"))
            .collect();
        names.sort_unstable();
        let (p0, p1) = (format!("m{m}p0"), format!("m{m}p1"));
        assert_eq!(names, ["bot 1", p0.as_str(), p1.as_str()], "{e}");
        assert!(players.iter().all(|p| p["score"].is_u64()), "{e}");
        assert!(e["rounds"].is_u64(), "{e}");
        let r = parse(bytes).expect("parses");
        assert_eq!(e["ticks"], r.ticks);
        assert_eq!(
            e["hash"],
            format!("{:016x}", r.hashes.last().expect("a frame").1)
        );
        let served = http
            .get(format!("{}/api/replays/{id}", again.url()))
            .send()
            .await
            .expect("GET")
            .bytes()
            .await
            .expect("body");
        assert_eq!(&served[..], &bytes[..], "served as left");
        assert_eq!(
            &std::fs::read(dir.join(format!("{id}.kreplay"))).expect("read")[..],
            &bytes[..],
            "not rewritten"
        );
    }
    again.terminate().expect("SIGTERM");
    again.wait(Duration::from_secs(20)).await.expect("exits");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(dir.with_extension("log"));
}
