//! Spectator fan-out: how many spectators one server core keeps at 30 Hz for one match on
//! loopback, over WebSocket and over WebTransport datagrams.
//!
//! Run with `make bench-fanout` (= `cargo bench -p kappa-server --bench fanout`; options: `--
//! --transport ws|wt|both` (default both, one table each in the same run) and levels, e.g. `--
//! --transport wt 500 1000 2000`). The server is two single-threaded runtimes as `kappa-server`
//! runs them (`--match-threads 1`): the connections' in a thread "server", the match's in a thread
//! "match", both pinned to CPU 0 (one core) (`common::server`). The spectators are raw clients on
//! the main thread, pinned to CPU 1, that behave as the browser does: over WebSocket they read
//! every byte and split it into frames, acknowledge a complete snapshot once in
//! `ACK_INTERVAL_SNAPSHOTS` (`Ack`, SPEC §3); over WebTransport they share client endpoints (UDP
//! sockets, `SESSIONS_PER_ENDPOINT` sessions each), read every datagram and the control stream, put the parts of each snapshot together
//! and acknowledge every complete one (`DATAGRAM_ACK_INTERVAL_SNAPSHOTS`); both ping once a second.
//! Each transport gets a fresh match with 8 house bots and waves of rocks. For each level it adds
//! spectators (64 handshakes in flight at a time; a WebTransport handshake the server dropped,
//! having taken longer than its join timeout on a loaded machine, is tried again up to 3 times),
//! lets them settle for 2 s, then counts the complete snapshots each one receives in 5 s, and reads
//! the server's tick rate, tick overruns (ticks started more than one period late, then caught up),
//! dropped snapshots, keyframes, the CPU time of the server's two threads together (`srv CPU`;
//! `match`: the match thread's share) and of the spectators' thread (`cli CPU`), the server
//! threads' run-queue wait (`srv wait`: time the other server thread or another process held the
//! core), what other processes took of CPU 0 (`other`), the server CPU time per delivered snapshot,
//! and the snapshots per spectator write (`SPECTATOR_BATCH`, SPEC §4.2: spectators get theirs in
//! batches).
//!
//! A level is "kept" when the slowest 1 % of spectators get at least 95 % of the 30 Hz and the
//! match keeps its 60 ticks per second with at most `MAX_LATE_TICKS` (2 %) of them started late
//! (overruns: the players of the match would feel those). A level not kept while the
//! spectators' thread used ≥ 95 % of its core and the server less is "client-bound": the
//! clients, not the server, were the limit, and the level says nothing of the server's. A spectator that gets a `Kick`
//! or an `Error` is counted and named.
//!
//! Server logs go to stderr with `RUST_LOG` (e.g. `RUST_LOG=kappa_server=info`); `FANOUT_ALL=1`
//! goes on past the first level not kept; `FANOUT_MEASURE_SECS` sets the window (e.g. to profile).

#[allow(
    dead_code,
    reason = "shared with the players bench; each bench uses a part"
)]
mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use common::clients::{Connector, Ends, UdpDrops, print_level_notes, spawn_client};
use common::server::BenchServer;
use common::wire::{Parts, SnapHead, WsReader, WtIn, WtSession, ack_msg, ping_msg, ws_frame};
use common::{CLIENT_BOUND_SHARE, CLIENT_CPU, Probe, Transport};
use kappa_geom::SurfaceKind;
use kappa_proto::msg::{ClientMsg, Role};
use kappa_server::metrics::RoleLabel;
use kappa_sim::MatchConfig;
use tokio::io::AsyncWriteExt;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;

const SETTLE: Duration = Duration::from_secs(2);
/// The measurement window (`FANOUT_MEASURE_SECS` overrides it, e.g. to profile one level).
fn measure() -> Duration {
    Duration::from_secs(common::env_or("FANOUT_MEASURE_SECS", 5))
}
const RATE: f64 = 30.0;
/// The share of the match's ticks that may start late (overruns) in a level kept.
const MAX_LATE_TICKS: f64 = 0.02;
/// The browser client pings once a second.
const PING_EVERY: Duration = Duration::from_secs(1);

/// Acknowledge every n-th complete snapshot over WebSocket (`FANOUT_ACK_EVERY`; default
/// `ACK_INTERVAL_SNAPSHOTS`, as the browser and the bots do, SPEC §3). `FANOUT_ACK_EVERY=1` is
/// the what-if of an `Ack` per snapshot. Over WebTransport every snapshot is acknowledged.
fn ack_every(transport: Transport) -> u64 {
    match transport {
        Transport::Ws => common::env_or(
            "FANOUT_ACK_EVERY",
            u64::from(kappa_proto::consts::ACK_INTERVAL_SNAPSHOTS),
        )
        .max(1),
        Transport::Wt => u64::from(kappa_proto::consts::DATAGRAM_ACK_INTERVAL_SNAPSHOTS),
    }
}

/// What every spectator adds to.
#[derive(Default)]
struct Totals {
    bytes: AtomicU64,
    keyframes: AtomicU64,
    /// Kicks and errors received (the spectator's session ended).
    ends: Ends,
}

/// One spectator's view of one server message: count a complete snapshot (and say whether
/// to acknowledge it: `Some(tick)`), note a kick or an error.
struct Counting {
    snaps: Arc<AtomicU64>,
    totals: Arc<Totals>,
    parts: Parts,
    complete: u64,
    ack_every: u64,
}

impl Counting {
    fn on_message(&mut self, msg: &[u8]) -> Option<u32> {
        self.totals
            .bytes
            .fetch_add(msg.len() as u64, Ordering::Relaxed);
        if let Some(h) = SnapHead::parse(msg) {
            if !self.parts.push(&h) {
                return None;
            }
            self.snaps.fetch_add(1, Ordering::Relaxed);
            if h.keyframe {
                self.totals.keyframes.fetch_add(1, Ordering::Relaxed);
            }
            self.complete += 1;
            return self
                .complete
                .is_multiple_of(self.ack_every)
                .then_some(h.tick);
        }
        self.totals.ends.note(msg);
        None
    }
}

/// A WebSocket spectator after its handshake: everything one read completed is answered in
/// one write, as a browser's socket coalesces.
async fn spectate_ws(tcp: tokio::net::TcpStream, mut count: Counting) {
    let (mut rx, mut tx) = tcp.into_split();
    let mut reader = WsReader::new();
    let mut out: Vec<u8> = Vec::with_capacity(256);
    let (mut nonce, mut next_ping) = (0u32, Instant::now());
    while reader.read(&mut rx).await.is_some() {
        reader.frames(|m| {
            if let Some(tick) = count.on_message(m) {
                ws_frame(&mut out, &ack_msg(tick));
            }
        });
        let now = Instant::now();
        if now >= next_ping {
            next_ping = now + PING_EVERY;
            nonce = nonce.wrapping_add(1);
            ws_frame(&mut out, &ping_msg(nonce));
        }
        if !out.is_empty() {
            if tx.write_all(&out).await.is_err() {
                return;
            }
            out.clear();
        }
    }
}

/// A WebTransport spectator: datagrams and control frames alike go through [`Counting`];
/// acks and pings go as datagrams.
async fn spectate_wt(mut s: WtSession, mut count: Counting) {
    let (mut nonce, mut next_ping) = (0u32, Instant::now());
    while let Some(got) = s.next().await {
        let mut acks = Vec::new();
        match got {
            WtIn::Datagram(d) => acks.extend(count.on_message(&d)),
            WtIn::Stream => {
                if !s.frames(|m| acks.extend(count.on_message(m))) {
                    return;
                }
            }
        }
        for tick in acks {
            let _ = s.conn.send_datagram(ack_msg(tick));
        }
        let now = Instant::now();
        if now >= next_ping {
            next_ping = now + PING_EVERY;
            nonce = nonce.wrapping_add(1);
            let _ = s.conn.send_datagram(ping_msg(nonce));
        }
    }
}

fn header() {
    println!(
        "{:>10} {:>8} {:>8} {:>8} {:>7} {:>8} {:>7} {:>9} {:>6} {:>7} {:>7} {:>8} {:>6} {:>6} {:>7} {:>7} {:>7}",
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
        "other",
        "µs/snap",
        "cli CPU",
        "snap/wr"
    );
}

/// Run every level over `transport` against a fresh match; the spectators are closed at the end.
async fn run_transport(
    server: &BenchServer,
    transport: Transport,
    levels: &[usize],
    client_probe: &Probe,
    seed: u64,
) {
    let state = &server.state;
    let entry = kappa_server::spawn_match(state, MatchConfig::new(SurfaceKind::Torus), 8, seed, 8)
        .expect("match");
    let occupancy = entry.occupancy.clone();
    let tick = move || occupancy.lock().map(|o| o.tick).unwrap_or(0);
    let join = ClientMsg::Join {
        version: kappa_proto::consts::PROTOCOL_VERSION,
        role: Role::Spectator,
        token: [0; 16],
        name: "fan",
    }
    .encode_vec()
    .expect("encodes");
    let url = match transport {
        Transport::Ws => format!("ws://{}/ws/{}", server.http, entry.id),
        Transport::Wt => format!(
            "https://127.0.0.1:{}/wt/{}?role=spectator&name=fan",
            server.wt.port(),
            entry.id
        ),
    };
    let mut clients = Connector::new(transport, server.cert_hash);
    let mut counters: Vec<Arc<AtomicU64>> = Vec::new();
    let mut tasks: Vec<JoinHandle<()>> = Vec::new();
    let totals = Arc::new(Totals::default());
    println!("\nspectators over {}:", transport.name());
    header();
    // Spectator writes and the snapshots they carried (SPECTATOR_BATCH per write).
    let written = || {
        let role = RoleLabel {
            role: "spectator",
            transport: transport.label(),
        };
        (
            state.metrics.snapshot_writes.get_or_create(&role).get(),
            state.metrics.snapshots_written.get_or_create(&role).get(),
        )
    };
    for &level in levels {
        let t_connect = Instant::now();
        let (done_tx, mut done_rx) = mpsc::unbounded_channel();
        for _ in counters.len()..level {
            let (url, join, totals) = (url.clone(), join.clone(), totals.clone());
            let index = tasks.len();
            let c = clients.client(index, &done_tx, url, join).await;
            let count = Counting {
                snaps: c.snaps.clone(),
                totals,
                parts: Parts::default(),
                complete: 0,
                ack_every: ack_every(transport),
            };
            tasks.push(spawn_client(c, count, spectate_ws, spectate_wt));
        }
        drop(done_tx);
        while let Some(n) = done_rx.recv().await {
            match n {
                Some(n) => counters.push(n),
                None => {
                    println!("connect failed at {} spectators", counters.len());
                    break;
                }
            }
        }
        if counters.len() < level {
            break;
        }
        let connect_secs = t_connect.elapsed().as_secs_f64();
        tokio::time::sleep(SETTLE).await;
        let before: Vec<u64> = counters.iter().map(|c| c.load(Ordering::Relaxed)).collect();
        let overruns0 = state.metrics.tick_overruns.get();
        let dropped0 = state.metrics.snapshots_dropped.get();
        let bytes0 = totals.bytes.load(Ordering::Relaxed);
        let keyframes0 = totals.keyframes.load(Ordering::Relaxed);
        let (core0, cli0) = (server.core(), client_probe.read());
        let tick0 = tick();
        let written0 = written();
        let drops = UdpDrops::start(server.wt.port(), &clients.endpoints);
        tokio::time::sleep(measure()).await;
        let secs = measure().as_secs_f64();
        let tick_rate = (tick() - tick0) as f64 / secs;
        let written1 = written();
        let per_write =
            (written1.1 - written0.1) as f64 / ((written1.0 - written0.0) as f64).max(1.0);
        let core = core0.until(&server.core(), secs);
        let cli = (client_probe.read().0 - cli0.0) / secs;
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
        let (ended, last_code) = totals.ends.read();
        let mbps = (totals.bytes.load(Ordering::Relaxed) - bytes0) as f64 / secs / 1e6;
        let p1 = rates[rates.len() / 100];
        println!(
            "{:>10} {:>8.1} {:>8.1} {:>8.1} {:>7.1} {:>8} {:>7} {:>9} {:>6} {:>7.1} {:>6.0}% {:>7.0}% {:>5.0}% {:>5.0}% {:>7.2} {:>6.0}% {:>7.2}",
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
            core.cpu * 100.0,
            core.wait * 100.0,
            core.matches * 100.0,
            core.others.unwrap_or(f64::NAN) * 100.0,
            core.cpu * 1e6 / (rates.iter().sum::<f64>()).max(1.0),
            cli * 100.0,
            per_write
        );
        let wt_drops = (transport == Transport::Wt).then(|| drops.since(&clients.endpoints));
        print_level_notes(11, "spectators", (ended, last_code), wt_drops, connect_secs);
        let late = overruns as f64 / (tick_rate * secs).max(1.0);
        if p1 < 0.95 * RATE || tick_rate < 0.99 * 60.0 || late > MAX_LATE_TICKS {
            if cli >= CLIENT_BOUND_SHARE && core.cpu >= CLIENT_BOUND_SHARE {
                println!(
                    "not kept at {level}: the server's core ({:.0} %) and the spectators' ({:.0} %) \
                     were both saturated",
                    core.cpu * 100.0,
                    cli * 100.0
                );
            } else if cli >= CLIENT_BOUND_SHARE {
                println!(
                    "client-bound at {level} (the spectators' thread used {:.0} % of CPU {CLIENT_CPU}; \
                     the server's core {:.0} %): the clients were the limit, not the server",
                    cli * 100.0,
                    core.cpu * 100.0
                );
            } else {
                println!(
                    "not kept at {level} ({:.1} % of ticks late): the largest level kept is the one before",
                    late * 100.0
                );
            }
            // `FANOUT_ALL=1` measures the remaining levels anyway (for a full table).
            if std::env::var_os("FANOUT_ALL").is_none() {
                break;
            }
        }
    }
    // Close every spectator (their sessions end at the server) before the next transport.
    for t in &tasks {
        t.abort();
    }
    drop(tasks);
    tokio::time::sleep(Duration::from_secs(3)).await;
}

fn main() {
    common::log_to_stderr();
    let (transports, levels) = common::args(&[500, 1000, 2000, 3000, 4000, 5000, 6000, 8000]);
    let server = BenchServer::start("fanout");
    let client_probe = Arc::new(Probe::default());
    let rt = common::pinned_runtime(CLIENT_CPU);
    rt.block_on(async move {
        tokio::spawn(client_probe.clone().run());
        for (i, &transport) in transports.iter().enumerate() {
            run_transport(&server, transport, &levels, &client_probe, 7 + i as u64).await;
        }
    });
}
