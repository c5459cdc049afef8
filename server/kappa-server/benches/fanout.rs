//! Spectator fan-out: how many spectators one server core keeps at 30 Hz for one match on
//! loopback.
//!
//! Run with `make bench-fanout` (= `cargo bench -p kappa-server --bench fanout`; optional levels:
//! `-- 1000 2000 4000 8000`). The server is two single-threaded runtimes as `kappa-server` runs
//! them (`--match-threads 1`): the connections' in a thread "server", the match's in a thread
//! "match", both pinned to CPU 0 (one core), with the listening socket set up as `kappa-server`
//! sets it up (64 KiB send buffer). The spectators are raw WebSocket clients on the main thread,
//! pinned to CPU 1, that behave as the browser does: they read every byte and split it into
//! frames, acknowledge a complete snapshot once in `ACK_INTERVAL_SNAPSHOTS` (`Ack`, SPEC §3)
//! and ping once a second. The match has 8 house bots and waves of rocks. For each level it
//! adds spectators (64 handshakes in flight at a time), lets them settle for 2 s, then counts
//! the complete snapshots each one receives in 5 s, and reads the server's tick rate, tick
//! overruns (ticks started more than one period late, then caught up), dropped snapshots,
//! keyframes, the CPU time of the server's two threads together (`srv CPU`; `match`: the
//! match thread's share) and of the spectators' thread, the server threads' run-queue wait
//! (`srv wait`: time the other server thread or another process held the core), the server CPU
//! time per delivered snapshot, and the snapshots per spectator write (`SPECTATOR_BATCH`, SPEC
//! §4.2: spectators get theirs in batches). A level is "kept" when the slowest 1 % of
//! spectators get at least 95 % of the 30 Hz and the match keeps its 60 ticks per second with
//! at most `MAX_LATE_TICKS` (2 %) of them started late (overruns: the players of the match
//! would feel those). A spectator that gets a `Kick` or an `Error` is counted and named.
//!
//! Server logs go to stderr with `RUST_LOG` (e.g. `RUST_LOG=kappa_server=info`); `FANOUT_ALL=1`
//! goes on past the first level not kept; `FANOUT_MEASURE_SECS` sets the window (e.g. to profile).

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use futures_util::SinkExt;
use kappa_geom::SurfaceKind;
use kappa_proto::consts::{MSG_ERROR, MSG_KICK, MSG_SNAPSHOT};
use kappa_proto::msg::{ClientMsg, Role};
use kappa_server::config::{DEFAULT_SOCKET_SEND_BUFFER_BYTES, ServerConfig};
use kappa_server::metrics::{RoleLabel, thread_cpu_seconds};
use kappa_sim::MatchConfig;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::sync::{Semaphore, mpsc};
use tokio_tungstenite::MaybeTlsStream;
use tokio_tungstenite::tungstenite::Message;

const SETTLE: Duration = Duration::from_secs(2);
/// The measurement window (`FANOUT_MEASURE_SECS` overrides it, e.g. to profile one level).
fn measure() -> Duration {
    let secs = std::env::var("FANOUT_MEASURE_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    Duration::from_secs(secs)
}
const RATE: f64 = 30.0;
/// The share of the match's ticks that may start late (overruns) in a level kept.
const MAX_LATE_TICKS: f64 = 0.02;
/// WebSocket handshakes in flight at once while a level connects.
const CONNECTING: usize = 64;
/// The browser client pings once a second.
const PING_EVERY: Duration = Duration::from_secs(1);
/// Any fixed mask: the server unmasks whatever key it is given.
const MASK: [u8; 4] = [0x5a, 0xc3, 0x19, 0x7e];

/// Acknowledge every n-th complete snapshot (`FANOUT_ACK_EVERY`; default
/// `ACK_INTERVAL_SNAPSHOTS`, as the browser and the bots do, SPEC §3). `FANOUT_ACK_EVERY=1` is
/// the what-if of an `Ack` per snapshot.
fn ack_every() -> u64 {
    std::env::var("FANOUT_ACK_EVERY")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(u64::from(kappa_proto::consts::ACK_INTERVAL_SNAPSHOTS))
}

/// The server's threads (connections and match) share this CPU; the spectators run on
/// [`CLIENT_CPU`].
const SERVER_CPU: usize = 0;
const CLIENT_CPU: usize = 1;

/// A single-threaded runtime for the calling thread, which stays on `cpu`.
fn pinned_runtime(cpu: usize) -> tokio::runtime::Runtime {
    pin_to_cpu(cpu);
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime")
}

/// Keep the calling thread on `cpu` (when the machine has it), so that "one core" is one core.
fn pin_to_cpu(cpu: usize) {
    let cpus = std::thread::available_parallelism().map_or(1, usize::from);
    if cpu >= cpus {
        return;
    }
    let mut set = rustix::thread::CpuSet::new();
    set.set(cpu);
    if let Err(e) = rustix::thread::sched_setaffinity(None, &set) {
        eprintln!("cannot pin a thread to CPU {cpu}: {e}");
    }
}

/// What every spectator adds to.
#[derive(Default)]
struct Totals {
    bytes: AtomicU64,
    keyframes: AtomicU64,
    /// Kicks and errors received (the spectator's session ended).
    ended: AtomicU64,
    /// The last kick/error code received (0: none).
    last_code: AtomicU64,
}

/// A masked client frame holding one client message (≤ 125 bytes).
fn client_frame(out: &mut Vec<u8>, msg: &[u8]) {
    out.push(0x82);
    out.push(0x80 | msg.len() as u8);
    out.extend_from_slice(&MASK);
    out.extend(msg.iter().enumerate().map(|(i, b)| b ^ MASK[i % 4]));
}

/// A thread's CPU time and run-queue wait, seconds, readable from another thread: the thread
/// stores its readings here every 50 ms (f64 bits). The wait (time runnable but not running,
/// from `/proc/thread-self/schedstat`) shows when other processes take the core.
#[derive(Default)]
struct Probe {
    cpu: AtomicU64,
    wait: AtomicU64,
}

impl Probe {
    fn read(&self) -> (f64, f64) {
        (
            f64::from_bits(self.cpu.load(Ordering::Relaxed)),
            f64::from_bits(self.wait.load(Ordering::Relaxed)),
        )
    }

    async fn run(self: Arc<Self>) {
        loop {
            if let Some(s) = thread_cpu_seconds() {
                self.cpu.store(s.to_bits(), Ordering::Relaxed);
            }
            let wait = std::fs::read_to_string("/proc/thread-self/schedstat")
                .ok()
                .and_then(|t| t.split_whitespace().nth(1)?.parse::<u64>().ok());
            if let Some(ns) = wait {
                self.wait
                    .store((ns as f64 * 1e-9).to_bits(), Ordering::Relaxed);
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

/// One spectator after its handshake: read every byte, split it into frames, count complete
/// snapshots, acknowledge one in [`ack_every`] and ping once a second, as the browser does.
async fn spectate(tcp: tokio::net::TcpStream, snaps: Arc<AtomicU64>, totals: Arc<Totals>) {
    let (mut rx, mut tx) = tcp.into_split();
    let mut buf = vec![0u8; 64 * 1024];
    let mut out: Vec<u8> = Vec::with_capacity(256);
    let mut have = 0usize;
    let mut nonce = 0u32;
    let mut next_ping = Instant::now();
    let mut complete = 0u64;
    let ack_every = ack_every();
    while let Ok(r) = rx.read(&mut buf[have..]).await {
        if r == 0 {
            break;
        }
        have += r;
        totals.bytes.fetch_add(r as u64, Ordering::Relaxed);
        let mut at = 0;
        // Server frames are unmasked: [FIN|op] [len] ([ext len]) payload.
        while have - at >= 2 {
            let opcode = buf[at] & 0x0f;
            let len7 = usize::from(buf[at + 1] & 0x7f);
            let (hdr, len) = match len7 {
                126 if have - at >= 4 => (
                    4,
                    usize::from(u16::from_be_bytes([buf[at + 2], buf[at + 3]])),
                ),
                126 => break,
                127 => (10, usize::MAX),
                n => (2, n),
            };
            if len == usize::MAX || have - at < hdr + len {
                break;
            }
            let payload = &buf[at + hdr..at + hdr + len];
            match (opcode, payload.first().copied()) {
                // A snapshot's last part: flags bit 1 ("more parts") clear.
                (2, Some(MSG_SNAPSHOT)) if payload.len() >= 10 && payload[9] & 2 == 0 => {
                    snaps.fetch_add(1, Ordering::Relaxed);
                    if payload[5..9] == [0xff; 4] {
                        totals.keyframes.fetch_add(1, Ordering::Relaxed);
                    }
                    complete += 1;
                    if complete.is_multiple_of(ack_every) {
                        let mut ack = [kappa_proto::consts::MSG_ACK, 0, 0, 0, 0];
                        ack[1..5].copy_from_slice(&payload[1..5]);
                        client_frame(&mut out, &ack);
                    }
                }
                (2, Some(MSG_KICK | MSG_ERROR)) if payload.len() >= 3 => {
                    totals.ended.fetch_add(1, Ordering::Relaxed);
                    let code = u16::from_le_bytes([payload[1], payload[2]]);
                    totals.last_code.store(u64::from(code), Ordering::Relaxed);
                }
                _ => {}
            }
            at += hdr + len;
        }
        buf.copy_within(at..have, 0);
        have -= at;
        if !out.is_empty() || Instant::now() >= next_ping {
            let now = Instant::now();
            if now >= next_ping {
                next_ping = now + PING_EVERY;
                nonce = nonce.wrapping_add(1);
                let mut ping = [kappa_proto::consts::MSG_PING, 0, 0, 0, 0];
                ping[1..5].copy_from_slice(&nonce.to_le_bytes());
                client_frame(&mut out, &ping);
            }
            // Everything this read completed in one write, as a browser's socket coalesces.
            if tx.write_all(&out).await.is_err() {
                return;
            }
            out.clear();
        }
    }
}

fn main() {
    if std::env::var_os("RUST_LOG").is_some() {
        tracing_subscriber::fmt()
            .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
            .with_writer(std::io::stderr)
            .init();
    }
    let levels: Vec<usize> = {
        let args: Vec<usize> = std::env::args().filter_map(|a| a.parse().ok()).collect();
        if args.is_empty() {
            vec![500, 1000, 2000, 3000, 4000, 5000, 6000, 8000]
        } else {
            args
        }
    };
    let server_probe = Arc::new(Probe::default());
    let match_probe = Arc::new(Probe::default());
    // The match runs on a runtime of its own, as in kappa-server (`--match-threads 1`): one
    // thread, on the server's core.
    let (mtx, mrx) = std::sync::mpsc::channel();
    let probe = match_probe.clone();
    std::thread::Builder::new()
        .name("match".into())
        .spawn(move || {
            let rt = pinned_runtime(SERVER_CPU);
            mtx.send(rt.handle().clone()).expect("main thread waits");
            // The probe keeps the runtime turning: the match task is spawned onto it.
            rt.block_on(probe.run());
        })
        .expect("match thread");
    let match_runtime = mrx.recv().expect("match runtime");
    let client_probe = Arc::new(Probe::default());
    let (tx, rx) = std::sync::mpsc::channel();
    let probe = server_probe.clone();
    // Named, so that `perf report --comm server` shows the server's core alone.
    let server = std::thread::Builder::new().name("server".into());
    server
        .spawn(move || {
            let rt = pinned_runtime(SERVER_CPU);
            rt.block_on(async move {
                // As kappa-server's `listen`: the send buffer is inherited by every accepted socket.
                let socket = tokio::net::TcpSocket::new_v4().expect("socket");
                socket
                    .set_send_buffer_size(DEFAULT_SOCKET_SEND_BUFFER_BYTES)
                    .expect("SO_SNDBUF");
                socket
                    .bind(std::net::SocketAddr::from(([127, 0, 0, 1], 0)))
                    .expect("bind");
                let listener = socket.listen(1024).expect("listen");
                let addr = listener.local_addr().expect("addr");
                let config = ServerConfig {
                    data_dir: std::env::temp_dir()
                        .join(format!("kappa-fanout-{}", std::process::id())),
                    max_connections: 16_384,
                    ..ServerConfig::default()
                };
                let state = kappa_server::Shared::with_match_runtime(config, Some(match_runtime));
                let entry = kappa_server::spawn_match(
                    &state,
                    MatchConfig::new(SurfaceKind::Torus),
                    8,
                    7,
                    8,
                )
                .expect("match");
                tokio::spawn(probe.run());
                tx.send((
                    addr,
                    entry.id.clone(),
                    state.clone(),
                    entry.occupancy.clone(),
                ))
                .expect("main thread waits");
                let _ = kappa_server::run(listener, state, std::future::pending()).await;
            });
        })
        .expect("server thread");
    let (addr, id, state, occupancy) = rx.recv().expect("server started");
    let tick = move || occupancy.lock().map(|o| o.tick).unwrap_or(0);
    let rt = pinned_runtime(CLIENT_CPU);
    rt.block_on(async move {
        tokio::spawn(client_probe.clone().run());
        let join = ClientMsg::Join {
            version: kappa_proto::consts::PROTOCOL_VERSION,
            role: Role::Spectator,
            token: [0; 16],
            name: "fan",
        }
        .encode_vec()
        .expect("encodes");
        let url = format!("ws://{addr}/ws/{id}");
        let mut counters: Vec<Arc<AtomicU64>> = Vec::new();
        let totals = Arc::new(Totals::default());
        let connecting = Arc::new(Semaphore::new(CONNECTING));
        println!(
            "{:>10} {:>8} {:>8} {:>8} {:>7} {:>8} {:>7} {:>9} {:>6} {:>7} {:>7} {:>8} {:>6} {:>7} {:>7} {:>7}",
            "spectators",
            "median/s",
            "p1/s",
            "min/s",
            "ticks/s",
            "overruns",
            "dropped",
            "keyframes",
            "kicked",
            "MB/s",
            "srv CPU",
            "srv wait",
            "match",
            "µs/snap",
            "cli CPU",
            "snap/wr"
        );
        // Spectator writes and the snapshots they carried (SPECTATOR_BATCH per write).
        let written = || {
            let role = RoleLabel { role: "spectator", transport: "ws" };
            (
                state.metrics.snapshot_writes.get_or_create(&role).get(),
                state.metrics.snapshots_written.get_or_create(&role).get(),
            )
        };
        for &level in &levels {
            let t_connect = Instant::now();
            let (done_tx, mut done_rx) = mpsc::unbounded_channel();
            for _ in counters.len()..level {
                let (url, join, totals, done) = (
                    url.clone(),
                    join.clone(),
                    totals.clone(),
                    done_tx.clone(),
                );
                let permit = connecting.clone().acquire_owned().await.expect("open");
                tokio::spawn(async move {
                    let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url).await else {
                        let _ = done.send(None);
                        return;
                    };
                    if ws.send(Message::Binary(join.into())).await.is_err() {
                        let _ = done.send(None);
                        return;
                    }
                    drop(permit);
                    let n = Arc::new(AtomicU64::new(0));
                    let _ = done.send(Some(n.clone()));
                    drop(done);
                    // Read the raw TCP stream and count frames by their headers: the harness
                    // must cost far less than the server it measures.
                    let MaybeTlsStream::Plain(tcp) = ws.into_inner() else {
                        unreachable!("ws:// is plain TCP")
                    };
                    spectate(tcp, n, totals).await;
                });
            }
            drop(done_tx);
            while let Some(n) = done_rx.recv().await {
                match n {
                    Some(n) => counters.push(n),
                    None => {
                        println!("connect failed at {} spectators", counters.len());
                        return;
                    }
                }
            }
            let connect_secs = t_connect.elapsed().as_secs_f64();
            tokio::time::sleep(SETTLE).await;
            let before: Vec<u64> = counters.iter().map(|c| c.load(Ordering::Relaxed)).collect();
            let overruns0 = state.metrics.tick_overruns.get();
            let dropped0 = state.metrics.snapshots_dropped.get();
            let bytes0 = totals.bytes.load(Ordering::Relaxed);
            let keyframes0 = totals.keyframes.load(Ordering::Relaxed);
            let (srv0, cli0) = (server_probe.read(), client_probe.read());
            let m0 = match_probe.read();
            let tick0 = tick();
            let written0 = written();
            tokio::time::sleep(measure()).await;
            let secs = measure().as_secs_f64();
            let tick_rate = (tick() - tick0) as f64 / secs;
            let written1 = written();
            let per_write =
                (written1.1 - written0.1) as f64 / ((written1.0 - written0.0) as f64).max(1.0);
            let (srv1, cli1) = (server_probe.read(), client_probe.read());
            let m1 = match_probe.read();
            // The server's core: the connections' thread and the match's.
            let matched = (m1.0 - m0.0) / secs;
            let srv = (srv1.0 - srv0.0) / secs + matched;
            let srv_wait = (srv1.1 - srv0.1 + m1.1 - m0.1) / secs;
            let cli = (cli1.0 - cli0.0) / secs;
            let starved: Vec<usize> = counters
                .iter()
                .zip(&before)
                .enumerate()
                .filter(|(_, (c, b))| c.load(Ordering::Relaxed) == **b)
                .map(|(i, _)| i)
                .collect();
            if !starved.is_empty() {
                println!(
                    "           {} spectators received nothing; first indices {:?}",
                    starved.len(),
                    &starved[..starved.len().min(8)]
                );
            }
            let mut rates: Vec<f64> = counters
                .iter()
                .zip(&before)
                .map(|(c, b)| (c.load(Ordering::Relaxed) - b) as f64 / secs)
                .collect();
            rates.sort_by(f64::total_cmp);
            let overruns = state.metrics.tick_overruns.get() - overruns0;
            let dropped = state.metrics.snapshots_dropped.get() - dropped0;
            let keyframes = totals.keyframes.load(Ordering::Relaxed) - keyframes0;
            let ended = totals.ended.load(Ordering::Relaxed);
            let mbps = (totals.bytes.load(Ordering::Relaxed) - bytes0) as f64 / secs / 1e6;
            let p1 = rates[rates.len() / 100];
            println!(
                "{:>10} {:>8.1} {:>8.1} {:>8.1} {:>7.1} {:>8} {:>7} {:>9} {:>6} {:>7.1} {:>6.0}% {:>7.0}% {:>5.0}% {:>7.2} {:>6.0}% {:>7.2}",
                level,
                rates[rates.len() / 2],
                p1,
                rates[0],
                tick_rate,
                overruns,
                dropped,
                keyframes,
                ended,
                mbps,
                srv * 100.0,
                srv_wait * 100.0,
                matched * 100.0,
                srv * 1e6 / (rates.iter().sum::<f64>()).max(1.0),
                cli * 100.0,
                per_write
            );
            if ended > 0 {
                println!(
                    "           {ended} sessions ended by the server so far (last code {})",
                    totals.last_code.load(Ordering::Relaxed)
                );
            }
            println!("           (connecting this level took {connect_secs:.1} s)");
            let late = overruns as f64 / (tick_rate * secs).max(1.0);
            if p1 < 0.95 * RATE || tick_rate < 0.99 * 60.0 || late > MAX_LATE_TICKS {
                println!(
                    "not kept at {level} ({:.1} % of ticks late): the largest level kept is the one before",
                    late * 100.0
                );
                // `FANOUT_ALL=1` measures the remaining levels anyway (for a full table).
                if std::env::var_os("FANOUT_ALL").is_none() {
                    break;
                }
            }
        }
    });
}
