//! The Agones lifecycle of the real `kappa-server` binary (built with `--features agones`),
//! against a stand-in Agones SDK server on 127.0.0.1 at a free port (never the default 9357):
//!
//!     cargo test -p kappa-server --features agones --test agones
//!
//! - `Ready` once the server listens, `Health` pings on a timer faster than the Fleet's period;
//! - labels as matches are hosted and joined; `Allocate` on the first player (default policy) or
//!   when a match fills (`KAPPA_AGONES_ALLOCATE=full`);
//! - `Shutdown` only after the drain, when the replay is already on disk: after SIGTERM, and when
//!   an allocated server's last match ends by itself (the server then exits 0 on its own);
//! - an allocation made by the lobby (`GameServerAllocation`) that never gets a match ends too;
//! - without the SDK's variables the same binary runs as before and never calls anything.

mod stub;

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use kappa_bot::{Bot, BotConfig};
use kappa_proto::msg::Role;
use stub::{Call, Recorded, SDK_PREFIX, Stub};
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// One test at a time: each runs a server, a stand-in sidecar and bots on a 2-core machine.
static SERIAL: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

/// The Fleet's health period (deploy/agones/fleet.yaml `health.periodSeconds`).
const HEALTH_PERIOD: Duration = Duration::from_secs(5);

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let mut b = [0u8; 8];
        getrandom::fill(&mut b).expect("random bytes");
        let dir = std::env::temp_dir().join(format!(
            "kappa-agones-{tag}-{}-{:016x}",
            std::process::id(),
            u64::from_le_bytes(b)
        ));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The server binary as a child process, its output collected line by line.
struct Server {
    child: Child,
    addr: SocketAddr,
    log: Arc<Mutex<Vec<String>>>,
}

impl Server {
    /// Start `kappa-server --bind 127.0.0.1:0 --data-dir DIR ARGS` with `env` (and without any
    /// Agones variable of the test's own environment), and wait for its listening line.
    fn start(data_dir: &std::path::Path, args: &[&str], env: &[(&str, String)]) -> Self {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_kappa-server"));
        cmd.args(["--bind", "127.0.0.1:0", "--data-dir"])
            .arg(data_dir)
            .args(args)
            .env("RUST_LOG", "info,kappa_server=debug")
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        for var in [
            "AGONES_SDK_GRPC_HOST",
            "AGONES_SDK_GRPC_PORT",
            "AGONES_SDK_HTTP_PORT",
            "KAPPA_AGONES",
            "KAPPA_AGONES_ALLOCATE",
            "KAPPA_AGONES_MATCHES_PER_SERVER",
            "KAPPA_AGONES_ALLOCATED_IDLE_SECONDS",
        ] {
            cmd.env_remove(var);
        }
        for (k, v) in env {
            cmd.env(k, v);
        }
        let mut child = cmd.spawn().expect("start kappa-server");
        let out = child.stdout.take().expect("stdout");
        let log = Arc::new(Mutex::new(Vec::new()));
        let (tx, rx) = std::sync::mpsc::channel();
        let sink = log.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if let Some(rest) = line.split("listening: open http://").nth(1)
                    && let Some(addr) = rest.split('/').next()
                    && let Ok(addr) = addr.parse::<SocketAddr>()
                {
                    let _ = tx.send(addr);
                }
                sink.lock().unwrap_or_else(|e| e.into_inner()).push(line);
            }
        });
        let addr = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("kappa-server prints its listening line");
        Self { child, addr, log }
    }

    fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    fn log(&self) -> Vec<String> {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Index of the first log line containing `needle`.
    fn log_index(&self, needle: &str) -> Option<usize> {
        self.log().iter().position(|l| l.contains(needle))
    }

    fn terminate(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("run kill");
        assert!(status.success(), "kill -TERM");
    }

    /// Wait for the exit, at most `timeout` (then kill it and panic).
    async fn wait(&mut self, timeout: Duration) -> ExitStatus {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(s) = self.child.try_wait().expect("try_wait") {
                return s;
            }
            if Instant::now() >= deadline {
                let _ = self.child.kill();
                panic!(
                    "kappa-server did not exit within {timeout:?}; log:\n{}",
                    self.log().join("\n")
                );
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The variables the Agones sidecar injects, pointing at the stand-in.
fn sdk_env(stub: &Stub) -> Vec<(&'static str, String)> {
    vec![
        ("AGONES_SDK_GRPC_HOST", "http://127.0.0.1".into()),
        ("AGONES_SDK_GRPC_PORT", stub.port.to_string()),
    ]
}

async fn create_match(server: &Server, max_players: u8) -> String {
    let r = reqwest::Client::new()
        .post(format!("{}/api/matches", server.url()))
        .json(&serde_json::json!({ "surface": "torus", "max_players": max_players }))
        .send()
        .await
        .expect("POST /api/matches");
    assert_eq!(r.status(), 201);
    let v: serde_json::Value = r.json().await.expect("JSON");
    v["id"].as_str().expect("id").to_owned()
}

/// A player that plays until `stop`; the task hands the bot back.
async fn join(
    server: &Server,
    id: &str,
    name: &str,
    stop: &CancellationToken,
) -> tokio::task::JoinHandle<Bot> {
    let mut bot = Bot::connect(BotConfig::new(&server.url(), id, Role::Player, name))
        .await
        .unwrap_or_else(|e| panic!("{name} joins: {e}"));
    let stop = stop.clone();
    tokio::spawn(async move {
        bot.run(Instant::now() + Duration::from_secs(120), &stop)
            .await;
        bot
    })
}

fn position(calls: &[Recorded], pred: impl Fn(&Call) -> bool) -> Option<usize> {
    calls.iter().position(|r| pred(&r.call))
}

fn label(key: &'static str, value: &'static str) -> impl Fn(&Call) -> bool {
    move |c| matches!(c, Call::SetLabel(k, v) if k == key && v == value)
}

fn is_shutdown(c: &Call) -> bool {
    matches!(c, Call::Shutdown { .. })
}

/// The lifecycle calls (the SDK's own handshake and watch left out).
fn lifecycle(calls: &[Recorded]) -> Vec<Call> {
    calls
        .iter()
        .map(|r| r.call.clone())
        .filter(|c| !matches!(c, Call::GetGameServer | Call::WatchGameServer))
        .collect()
}

/// Checks every run shares: `Ready` is the first lifecycle call; pings keep to the timer; the
/// server sent nothing but `Health` after `Shutdown`, which came once, with the replays on disk.
fn common_checks(calls: &[Recorded], replays: usize) {
    let lc = lifecycle(calls);
    eprintln!("SDK calls in order: {lc:?}");
    assert_eq!(lc.first(), Some(&Call::Ready), "Ready first: {lc:?}");
    assert_eq!(lc.iter().filter(|c| **c == Call::Ready).count(), 1);
    let shutdowns: Vec<_> = lc.iter().filter(|c| is_shutdown(c)).collect();
    assert_eq!(
        shutdowns,
        [&Call::Shutdown {
            replays_on_disk: replays
        }],
        "one Shutdown, after the replays were flushed"
    );
    let s = position(calls, is_shutdown).expect("Shutdown");
    // A ping already in flight on its own HTTP/2 stream may land after Shutdown; nothing else.
    assert!(
        calls[s + 1..].iter().all(|r| r.call == Call::Health),
        "only Health after Shutdown: {:?}",
        &calls[s + 1..]
    );
    let pings: Vec<Instant> = calls
        .iter()
        .filter(|r| r.call == Call::Health)
        .map(|r| r.at)
        .collect();
    for w in pings.windows(2) {
        let gap = w[1] - w[0];
        assert!(
            gap < HEALTH_PERIOD,
            "a ping every period at least: gap {gap:?}"
        );
        assert!(
            gap > Duration::from_millis(500),
            "a timer, not a flood: gap {gap:?}"
        );
    }
    let r = position(calls, |c| *c == Call::Ready).expect("Ready");
    assert!(
        pings.first().is_some_and(|p| *p >= calls[r].at),
        "pings start after Ready"
    );
}

/// Default policy: Ready → Health… → labels for a hosted match → Allocate on its first player
/// → SIGTERM drains → Shutdown with the replay on disk; exit 0.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ready_health_allocate_on_first_player_then_sigterm() {
    let _serial = SERIAL.lock().await;
    let dir = TempDir::new("sigterm");
    let stub = Stub::start(dir.0.clone()).await;
    let mut server = Server::start(&dir.0, &[], &sdk_env(&stub));

    stub.wait_for("Ready", Duration::from_secs(20), |c| {
        position(c, |c| *c == Call::Ready).is_some()
    })
    .await;
    let listening = server.log_index("listening: open").expect("listening line");
    let ready = server.log_index("agones: Ready");
    assert!(
        ready.is_some_and(|r| r > listening),
        "Ready is sent once the socket listens"
    );
    assert_eq!(stub.state(), "Ready");
    // Two pings: the timer runs.
    stub.wait_for("two Health pings", HEALTH_PERIOD * 2, |c| {
        c.iter().filter(|r| r.call == Call::Health).count() >= 2
    })
    .await;

    let id = create_match(&server, 2).await;
    let calls = stub
        .wait_for("labels of one hosted match", Duration::from_secs(5), |c| {
            position(c, label("kappa-matches", "1")).is_some()
                && position(c, label("kappa-players", "0")).is_some()
                && position(c, label("kappa-open", "true")).is_some()
        })
        .await;
    assert!(
        position(&calls, |c| *c == Call::Allocate).is_none(),
        "no Allocate for a match nobody plays"
    );

    let stop = CancellationToken::new();
    let joined_at = Instant::now();
    let p1 = join(&server, &id, "ann", &stop).await;
    let calls = stub
        .wait_for(
            "Allocate on the first player",
            Duration::from_secs(5),
            |c| {
                position(c, |c| *c == Call::Allocate).is_some()
                    && position(c, label("kappa-players", "1")).is_some()
            },
        )
        .await;
    let a = position(&calls, |c| *c == Call::Allocate).expect("Allocate");
    assert!(calls[a].at >= joined_at, "Allocate follows the join");
    assert_eq!(stub.state(), "Allocated");
    let labels = stub.labels();
    assert_eq!(
        labels
            .get(&format!("{SDK_PREFIX}kappa-matches"))
            .map(String::as_str),
        Some("1")
    );
    assert_eq!(
        labels
            .get(&format!("{SDK_PREFIX}kappa-players"))
            .map(String::as_str),
        Some("1")
    );
    assert_eq!(
        labels
            .get(&format!("{SDK_PREFIX}kappa-open"))
            .map(String::as_str),
        Some("true")
    );

    // Agones deletes the pod: SIGTERM. The match ends, its replay is written, then Shutdown.
    server.terminate();
    let status = server.wait(Duration::from_secs(30)).await;
    assert!(status.success(), "exit 0 after the drain: {status:?}");
    stop.cancel();
    let _ = p1.await;
    let calls = stub.calls();
    common_checks(&calls, 1);
    let s = position(&calls, is_shutdown).expect("Shutdown");
    let a = position(&calls, |c| *c == Call::Allocate).expect("Allocate");
    assert!(a < s);
    assert_eq!(
        lifecycle(&calls)
            .iter()
            .filter(|c| **c == Call::Allocate)
            .count(),
        1,
        "Allocate once"
    );
    // Draining, the server told the lobby it takes no more matches, before Shutdown.
    let closed = position(&calls, label("kappa-open", "false")).expect("kappa-open=false");
    assert!(closed < s);
    let log = server.log();
    let written = log
        .iter()
        .position(|l| l.contains("match ended, replay written"))
        .expect("replay written");
    let shut = log
        .iter()
        .position(|l| l.contains("agones: Shutdown"))
        .expect("Shutdown logged");
    assert!(written < shut, "Shutdown after the replay was flushed");
}

/// `KAPPA_AGONES_ALLOCATE=full`: Allocate when the match fills, not before; once every match of
/// the allocated server has ended (replay written), it drains and exits 0 without a signal.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn allocate_on_fill_and_end_the_session_when_the_last_match_ends() {
    let _serial = SERIAL.lock().await;
    let dir = TempDir::new("fill");
    let stub = Stub::start(dir.0.clone()).await;
    let mut env = sdk_env(&stub);
    env.push(("KAPPA_AGONES_ALLOCATE", "full".into()));
    let mut server = Server::start(&dir.0, &["--empty-match-timeout", "1"], &env);
    stub.wait_for("Ready", Duration::from_secs(20), |c| {
        position(c, |c| *c == Call::Ready).is_some()
    })
    .await;

    let id = create_match(&server, 2).await;
    let stop = CancellationToken::new();
    let p1 = join(&server, &id, "ann", &stop).await;
    stub.wait_for("one player", Duration::from_secs(5), |c| {
        position(c, label("kappa-players", "1")).is_some()
    })
    .await;
    // Give the watcher a few rounds: half a match is no reason to allocate.
    tokio::time::sleep(Duration::from_secs(1)).await;
    assert!(
        position(&stub.calls(), |c| *c == Call::Allocate).is_none(),
        "no Allocate before the match fills"
    );
    assert_eq!(stub.state(), "Ready");

    let filled_at = Instant::now();
    let p2 = join(&server, &id, "bob", &stop).await;
    let calls = stub
        .wait_for("Allocate on fill", Duration::from_secs(5), |c| {
            position(c, |c| *c == Call::Allocate).is_some()
        })
        .await;
    let a = position(&calls, |c| *c == Call::Allocate).expect("Allocate");
    assert!(calls[a].at >= filled_at);
    let two = position(&calls, label("kappa-players", "2"));
    assert!(
        two.is_some_and(|t| t < a),
        "the labels say it is full first"
    );

    // Both leave; the match ends after its empty timeout and writes its replay; the session is
    // over: the server drains and exits by itself.
    stop.cancel();
    let _ = p1.await;
    let _ = p2.await;
    let status = server.wait(Duration::from_secs(30)).await;
    assert!(status.success(), "exit 0: {status:?}");
    let calls = stub.calls();
    common_checks(&calls, 1);
    assert!(
        server.log_index("agones: session over").is_some(),
        "the session ended itself"
    );
    assert!(
        server.log_index("shutdown requested").is_none(),
        "no signal was sent"
    );
}

/// The lobby allocates (a `GameServerAllocation` moves the record to `Allocated`) but never
/// creates a match: the server notices through the watch, waits the idle limit, and ends.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_allocation_without_a_match_ends_after_the_idle_limit() {
    let _serial = SERIAL.lock().await;
    let dir = TempDir::new("idle");
    let stub = Stub::start(dir.0.clone()).await;
    let mut env = sdk_env(&stub);
    env.push(("KAPPA_AGONES_ALLOCATE", "never".into()));
    env.push(("KAPPA_AGONES_ALLOCATED_IDLE_SECONDS", "2".into()));
    let mut server = Server::start(&dir.0, &[], &env);
    stub.wait_for("Ready and the watch", Duration::from_secs(20), |c| {
        position(c, |c| *c == Call::Ready).is_some()
            && position(c, |c| *c == Call::WatchGameServer).is_some()
    })
    .await;
    let allocated_at = Instant::now();
    stub.allocate_externally();
    let status = server.wait(Duration::from_secs(20)).await;
    assert!(status.success(), "exit 0: {status:?}");
    assert!(
        allocated_at.elapsed() >= Duration::from_secs(2),
        "not before the idle limit"
    );
    let calls = stub.calls();
    common_checks(&calls, 0);
    assert!(
        position(&calls, |c| *c == Call::Allocate).is_none(),
        "policy never: no self-Allocate"
    );
    assert!(server.log_index("the game server is Allocated").is_some());
}

/// Built with the feature but started without the sidecar's variables (docker compose, `make
/// run`): the server runs as always and exits 0 on SIGTERM.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn off_without_the_sdk_variables() {
    let _serial = SERIAL.lock().await;
    let dir = TempDir::new("off");
    let mut server = Server::start(&dir.0, &[], &[]);
    let r = reqwest::get(format!("{}/healthz", server.url()))
        .await
        .expect("GET /healthz");
    assert_eq!(r.status(), 200);
    create_match(&server, 2).await;
    server.terminate();
    let status = server.wait(Duration::from_secs(30)).await;
    assert!(status.success(), "exit 0: {status:?}");
    let log = server.log();
    assert!(log.iter().any(|l| l.contains("agones: off")), "{log:#?}");
    assert!(
        log.iter()
            .all(|l| !l.contains("agones:") || l.contains("agones: off")),
        "no Agones activity: {log:#?}"
    );
    assert_eq!(
        std::fs::read_dir(&dir.0)
            .expect("data dir")
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "kreplay"))
            .count(),
        1,
        "the replay is written as always"
    );
}

/// The stand-in rejects what Kubernetes would: the label keys the server uses are valid with the
/// sidecar's prefix, and a key with a `/` of its own (e.g. `kappa.arcade/matches`) is not.
#[test]
fn label_keys_are_valid_kubernetes_label_keys() {
    for key in ["kappa-matches", "kappa-players", "kappa-open"] {
        assert!(
            stub::valid_label_key(&format!("{SDK_PREFIX}{key}")),
            "{key}"
        );
    }
    assert!(!stub::valid_label_key(&format!(
        "{SDK_PREFIX}kappa.arcade/matches"
    )));
    assert!(stub::valid_label_key("agones.dev/fleet"));
    assert!(stub::valid_label_value("true") && stub::valid_label_value("16"));
    assert!(!stub::valid_label_value("-x"));
}
