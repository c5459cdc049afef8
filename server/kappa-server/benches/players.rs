//! Players per core: how many players (8 a match) one server core keeps at 60 ticks/s with the
//! p99 of a match tick ≤ 2 ms and no overruns outside host stalls, over WebSocket and over
//! WebTransport datagrams.
//!
//! Run with `make bench-players` (= `cargo bench -p kappa-server --bench players`; options:
//! `-- --transport ws|wt|both` (default both, one table each in the same run) and levels in
//! players, e.g. `-- --transport ws 250 500`). The server is the one of the fan-out bench
//! (`common::server`): its connections' runtime and its match runtime (`--match-threads 1`)
//! pinned to CPU 0, so every match ticks on that one thread. A level of N players runs N/8
//! matches (no house bots) of 8 real-protocol players: raw clients on the main thread, pinned
//! to CPU 1, that behave on the wire as the browser does — they `Join`, send an `Input` at 60 Hz
//! for the estimated server tick plus a lead (`DEFAULT_LEAD_TICKS` and the longest recent ping
//! round trip, as kappa-bot's players), carrying every input not yet
//! acknowledged (`input_ack`, SPEC §3; kappa-bot's `InputQueue` and `TickClock`), press a
//! scripted pattern of turn, thrust and fire, put the parts of each snapshot together and
//! acknowledge them (over WebSocket one in `ACK_INTERVAL_SNAPSHOTS`, over WebTransport every
//! one; WebTransport sessions share client endpoints, `SESSIONS_PER_ENDPOINT` to a UDP socket),
//! and ping once a second. They do not decode the tables: the server's work is the same,
//! the clients' far less. The server allows `MAX_MATCHES` (256) matches: 2048 players at most.
//!
//! For each level it adds matches and players (64 handshakes in flight; a WebTransport handshake
//! the server dropped, having taken longer than its join timeout, is tried again up to 3 times),
//! lets them settle for 2 s, then measures 5 s (`PLAYERS_MEASURE_SECS`) in 1 s intervals and
//! prints: the tick rate of the slowest match, the p50/p99 and the largest bucket bound (`max≤`) of
//! one match's tick (`kappa_tick_seconds`: the wall time of one `Game::step` of one match, snapshot
//! encoding included, as the server's histogram holds it; `cpu p99` from `kappa_tick_cpu_seconds`,
//! its thread's CPU time), `tick/per`: the mean of all matches' tick time in one 16.7 ms period
//! (what the one match thread must fit), overruns (all, and those outside host stalls: an interval
//! in which kappa-bot's stall probe saw the machine stop for more than half a tick, and the next,
//! as kappa-soak counts them), inputs that came too late (`late`), the inputs one `Input` carried
//! (`in/msg`: the unacknowledged ones, repeated), the complete snapshots delivered against the
//! 30 Hz expected and those the server dropped (a client's outbox full), the server core's CPU
//! (both threads; `match`: the match thread), its run-queue wait, what other processes took of
//! CPU 0 (`other`) and the clients' CPU. A level is "kept" with 60 ticks/s, p99 ≤ 2 ms and 0
//! overruns outside host stalls; one not kept while the clients' thread used ≥ 95 % of its core
//! (and the server less) is "client-bound" (the clients were the limit; it says nothing of the
//! server's).
//!
//! `PLAYERS_ALL=1` goes on past the first level not kept.

#[allow(
    dead_code,
    reason = "shared with the fan-out bench; each bench uses a part"
)]
mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use common::clients::{Connector, Ends, UdpDrops, print_level_notes, spawn_client};
use common::server::BenchServer;
use common::wire::{
    Parts, SnapHead, WsReader, WtIn, WtSession, ack_msg, ping_msg, welcome_tick, ws_frame,
};
use common::{CLIENT_BOUND_SHARE, CLIENT_CPU, Probe, Transport};
use kappa_bot::client::RTT_WINDOW;
use kappa_bot::inputs::{InputQueue, TickClock};
use kappa_geom::SurfaceKind;
use kappa_proto::consts::{
    ACK_INTERVAL_SNAPSHOTS, BUTTON_FIRE, BUTTON_THRUST, BUTTON_TURN_LEFT, BUTTON_TURN_RIGHT,
    DATAGRAM_ACK_INTERVAL_SNAPSHOTS, MSG_PONG,
};
use kappa_proto::msg::{ClientMsg, Role};
use kappa_server::registry::MatchEntry;
use kappa_sim::MatchConfig;
use tokio::io::AsyncWriteExt;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;
use tokio::time::MissedTickBehavior;

const PER_MATCH: usize = 8;
/// The most players the server takes in 8-player matches (`MAX_MATCHES` of them).
const MAX_PLAYERS: usize = kappa_server::config::MAX_MATCHES * PER_MATCH;
const SETTLE: Duration = Duration::from_secs(2);
const INTERVAL: Duration = Duration::from_secs(1);
const SNAPSHOT_RATE: f64 = 30.0;
/// The p99 of one match's tick in a level kept, seconds (a bucket bound of the histogram).
const P99_LIMIT: f64 = 2e-3;
/// A wake-up of the stall probe later than this is a host stall (half a tick, as kappa-soak).
const STALL_THRESHOLD: Duration = Duration::from_micros(8_333);

/// What every player adds to.
#[derive(Default)]
struct Totals {
    inputs: AtomicU64,
    /// Inputs carried by all `Input` messages (repeats included).
    carried: AtomicU64,
    ends: Ends,
}

/// One player's protocol state, whichever the transport.
struct Player {
    index: usize,
    clock: Option<TickClock>,
    queue: InputQueue,
    parts: Parts,
    complete: u64,
    ack_every: u64,
    snaps: Arc<AtomicU64>,
    totals: Arc<Totals>,
    nonce: u32,
    /// The ping in flight: its nonce and when it went.
    ping_sent: Option<(u32, std::time::Instant)>,
    /// The last round trips, s (newest last), for the lead.
    rtts: std::collections::VecDeque<f64>,
}

/// What a player presses at `tick`: a pattern a person might play, changing every half second,
/// different for each player (turning, thrusting three times in four, firing one in three).
fn buttons(index: usize, tick: u64) -> u8 {
    let mut h = (index as u64 ^ (tick / 30).wrapping_mul(0x9e37_79b9_7f4a_7c15))
        .wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^= h >> 31;
    let turn = [0, BUTTON_TURN_LEFT, BUTTON_TURN_RIGHT][(h % 3) as usize];
    let thrust = if !(h >> 8).is_multiple_of(4) {
        BUTTON_THRUST
    } else {
        0
    };
    let fire = if (h >> 16).is_multiple_of(3) {
        BUTTON_FIRE
    } else {
        0
    };
    turn | thrust | fire
}

impl Player {
    /// A server message; `Some(tick)` when a snapshot completed that is to be acknowledged.
    fn on_message(&mut self, msg: &[u8]) -> Option<u32> {
        if let Some(t) = welcome_tick(msg) {
            self.clock = Some(TickClock::new(u64::from(t), std::time::Instant::now()));
            return None;
        }
        if let Some(h) = SnapHead::parse(msg) {
            self.queue.ack(h.input_ack);
            if !self.parts.push(&h) {
                return None;
            }
            if let Some(c) = &mut self.clock {
                c.observe(u64::from(h.tick), std::time::Instant::now());
            }
            self.snaps.fetch_add(1, Ordering::Relaxed);
            self.complete += 1;
            // The first snapshot is acknowledged, then one in `ack_every`.
            return (self.complete % self.ack_every == 1 % self.ack_every).then_some(h.tick);
        }
        if msg.first() == Some(&MSG_PONG) && msg.len() >= 5 {
            let nonce = u32::from_le_bytes([msg[1], msg[2], msg[3], msg[4]]);
            if let Some((n, at)) = self.ping_sent
                && n == nonce
            {
                if self.rtts.len() == RTT_WINDOW {
                    self.rtts.pop_front();
                }
                self.rtts.push_back(at.elapsed().as_secs_f64());
            }
            return None;
        }
        self.totals.ends.note(msg);
        None
    }

    /// The `Input` of this frame (every unacknowledged input), encoded into `out`.
    fn input(&mut self, out: &mut [u8]) -> Option<usize> {
        let clock = self.clock.as_ref()?;
        let tick = clock.tick_at(std::time::Instant::now()) + u64::from(self.lead());
        let target = u32::try_from(tick).ok()?;
        self.queue.schedule(target, buttons(self.index, tick));
        let (seq, tick, buttons) = self.queue.message()?;
        self.totals.inputs.fetch_add(1, Ordering::Relaxed);
        self.totals
            .carried
            .fetch_add(buttons.len() as u64, Ordering::Relaxed);
        ClientMsg::Input { seq, tick, buttons }.encode(out).ok()
    }

    /// The input lead, ticks: kappa-bot's (and the browser's) fixed lead plus the longest of the
    /// last round trips, capped.
    fn lead(&self) -> u32 {
        let rtt = self.rtts.iter().copied().fold(0.0, f64::max);
        // Whole ticks, rounded up; a round trip is seconds, far below u32::MAX ticks.
        let extra = (rtt * 60.0).ceil() as u32;
        kappa_bot::client::DEFAULT_LEAD_TICKS + extra.min(kappa_bot::client::MAX_EXTRA_LEAD_TICKS)
    }

    /// A `Ping`, once joined (`None` before the `Welcome`: over WebTransport a datagram could
    /// overtake the `Join` on its stream, and anything before the `Join` is `JOIN_EXPECTED`).
    fn ping(&mut self) -> Option<[u8; 5]> {
        self.clock.as_ref()?;
        self.nonce = self.nonce.wrapping_add(1);
        self.ping_sent = Some((self.nonce, std::time::Instant::now()));
        Some(ping_msg(self.nonce))
    }
}

/// Frames at 60 Hz from a phase of the player's own (players do not all press at once).
fn frames(index: usize) -> tokio::time::Interval {
    let period = TickClock::period();
    let phase = period.mul_f64((index as f64 * 0.618_034).fract());
    let mut i = tokio::time::interval_at(tokio::time::Instant::now() + phase, period);
    i.set_missed_tick_behavior(MissedTickBehavior::Skip);
    i
}

async fn play_ws(tcp: tokio::net::TcpStream, mut p: Player) {
    let (mut rx, mut tx) = tcp.into_split();
    let mut reader = WsReader::new();
    let mut out: Vec<u8> = Vec::with_capacity(256);
    let mut msg = [0u8; 64];
    let mut ticks = frames(p.index);
    let mut pings = tokio::time::interval(Duration::from_secs(1));
    loop {
        tokio::select! {
            r = reader.read(&mut rx) => {
                if r.is_none() {
                    return;
                }
                reader.frames(|m| {
                    if let Some(t) = p.on_message(m) {
                        ws_frame(&mut out, &ack_msg(t));
                    }
                });
            }
            _ = ticks.tick() => {
                if let Some(n) = p.input(&mut msg) {
                    ws_frame(&mut out, &msg[..n]);
                }
            }
            _ = pings.tick() => {
                if let Some(m) = p.ping() {
                    ws_frame(&mut out, &m);
                }
            }
        }
        if !out.is_empty() {
            if tx.write_all(&out).await.is_err() {
                return;
            }
            out.clear();
        }
    }
}

async fn play_wt(mut s: WtSession, mut p: Player) {
    let mut msg = [0u8; 64];
    let mut ticks = frames(p.index);
    let mut pings = tokio::time::interval(Duration::from_secs(1));
    let mut acks = Vec::new();
    loop {
        tokio::select! {
            got = s.next() => {
                match got {
                    None => return,
                    Some(WtIn::Datagram(d)) => acks.extend(p.on_message(&d)),
                    Some(WtIn::Stream) => {
                        if !s.frames(|m| acks.extend(p.on_message(m))) {
                            return;
                        }
                    }
                }
                for t in acks.drain(..) {
                    let _ = s.conn.send_datagram(ack_msg(t));
                }
            }
            _ = ticks.tick() => {
                if let Some(n) = p.input(&mut msg) {
                    let _ = s.conn.send_datagram(&msg[..n]);
                }
            }
            _ = pings.tick() => {
                if let Some(m) = p.ping() {
                    let _ = s.conn.send_datagram(m);
                }
            }
        }
    }
}

/// One level's figures.
struct Row {
    players: usize,
    matches: usize,
    min_tick_rate: f64,
    /// Matches whose tick did not move in the window.
    still_matches: usize,
    p50_us: f64,
    p99_us: f64,
    max_bound_us: f64,
    cpu_p99_us: f64,
    per_period_ms: f64,
    overruns: u64,
    overruns_outside: u64,
    late_inputs: u64,
    /// Inputs per `Input` message: the unacknowledged ones repeated (`input_ack` at work).
    per_input: f64,
    delivered: f64,
    /// Snapshots the server dropped (a client's outbox full).
    dropped: u64,
    core: common::server::CoreShare,
    cli: f64,
}

fn header() {
    println!(
        "{:>7} {:>7} {:>7} {:>6} {:>6} {:>7} {:>7} {:>8} {:>8} {:>8} {:>6} {:>6} {:>9} {:>7} {:>7} {:>8} {:>6} {:>6} {:>7}  status",
        "players",
        "matches",
        "ticks/s",
        "p50µs",
        "p99µs",
        "max≤µs",
        "cpu p99",
        "tick/per",
        "overruns",
        "outside",
        "late",
        "in/msg",
        "delivered",
        "dropped",
        "srv CPU",
        "srv wait",
        "match",
        "other",
        "cli CPU"
    );
}

fn print(r: &Row, status: &str) {
    println!(
        "{:>7} {:>7} {:>7.1} {:>6.0} {:>6.0} {:>7.0} {:>7.0} {:>6.2}ms {:>8} {:>8} {:>6} {:>6.1} {:>8.1}% {:>7} {:>6.0}% {:>7.0}% {:>5.0}% {:>5.0}% {:>6.0}%  {status}",
        r.players,
        r.matches,
        r.min_tick_rate,
        r.p50_us,
        r.p99_us,
        r.max_bound_us,
        r.cpu_p99_us,
        r.per_period_ms,
        r.overruns,
        r.overruns_outside,
        r.late_inputs,
        r.per_input,
        r.delivered * 100.0,
        r.dropped,
        r.core.cpu * 100.0,
        r.core.wait * 100.0,
        r.core.matches * 100.0,
        r.core.others.unwrap_or(f64::NAN) * 100.0,
        r.cli * 100.0
    );
}

/// Measure the running level in 1 s intervals.
async fn measure(
    server: &BenchServer,
    entries: &[Arc<MatchEntry>],
    counters: &[Arc<AtomicU64>],
    client_probe: &Probe,
    stalls: &kappa_bot::process::StallProbe,
    totals: &Totals,
) -> Row {
    let intervals: u32 = common::env_or("PLAYERS_MEASURE_SECS", 5u32).max(1);
    let ticks = || -> Vec<u64> {
        entries
            .iter()
            .map(|e| e.occupancy.lock().map(|o| o.tick).unwrap_or(0))
            .collect()
    };
    let delivered = || {
        counters
            .iter()
            .map(|c| c.load(Ordering::Relaxed))
            .sum::<u64>()
    };
    let m = &server.state.metrics;
    let (scrape0, core0, cli0) = (server.scrape(), server.core(), client_probe.read());
    let (ticks0, delivered0, late0) = (ticks(), delivered(), m.inputs_late.get());
    let dropped0 = m.snapshots_dropped.get();
    let inputs = || {
        (
            totals.inputs.load(Ordering::Relaxed),
            totals.carried.load(Ordering::Relaxed),
        )
    };
    let inputs0 = inputs();
    let t0 = Instant::now();
    // Overruns per interval, and whether the stall probe saw a stall end in it.
    let mut per_interval: Vec<(u64, bool)> = Vec::new();
    let mut overruns_at = m.tick_overruns.get();
    for i in 1..=intervals {
        let from = Instant::now();
        tokio::time::sleep_until((t0 + INTERVAL * i).into()).await;
        let now = m.tick_overruns.get();
        let stalled = stalls.stalls().iter().any(|&(at, gap)| {
            let end = at + gap;
            end >= from && end <= Instant::now()
        });
        per_interval.push((now - overruns_at, stalled));
        overruns_at = now;
    }
    let secs = t0.elapsed().as_secs_f64();
    let inputs1 = inputs();
    let (scrape1, core1, cli1) = (server.scrape(), server.core(), client_probe.read());
    let rates: Vec<f64> = ticks()
        .iter()
        .zip(&ticks0)
        .map(|(a, b)| (a - b) as f64 / secs)
        .collect();
    let min_tick_rate = rates.iter().copied().fold(f64::INFINITY, f64::min);
    let still_matches = rates.iter().filter(|&&r| r == 0.0).count();
    let wall = scrape1
        .histogram("kappa_tick_seconds")
        .since(&scrape0.histogram("kappa_tick_seconds"));
    let cpu = scrape1
        .histogram("kappa_tick_cpu_seconds")
        .since(&scrape0.histogram("kappa_tick_cpu_seconds"));
    // An interval with a stall, and the next (catch-up ticks), count as the host's.
    let overruns_outside: u64 = (0..per_interval.len())
        .filter(|&i| !(per_interval[i].1 || i > 0 && per_interval[i - 1].1))
        .map(|i| per_interval[i].0)
        .sum();
    let us = |v: Option<f64>| v.map_or(f64::NAN, |s| s * 1e6);
    let expected = counters.len() as f64 * SNAPSHOT_RATE * secs;
    Row {
        players: counters.len(),
        matches: entries.len(),
        min_tick_rate,
        still_matches,
        p50_us: us(wall.quantile(0.5)),
        p99_us: us(wall.quantile(0.99)),
        max_bound_us: us(wall.max_bound()),
        cpu_p99_us: us(cpu.quantile(0.99)),
        per_period_ms: wall.sum / (secs * 60.0) * 1e3,
        overruns: per_interval.iter().map(|p| p.0).sum(),
        overruns_outside,
        late_inputs: m.inputs_late.get() - late0,
        per_input: (inputs1.1 - inputs0.1) as f64 / ((inputs1.0 - inputs0.0) as f64).max(1.0),
        delivered: (delivered() - delivered0) as f64 / expected.max(1.0),
        dropped: m.snapshots_dropped.get() - dropped0,
        core: core0.until(&core1, secs),
        cli: (cli1.0 - cli0.0) / secs,
    }
}

/// Run every level over `transport` on fresh matches; at the end the players close and the
/// matches are shut down.
async fn run_transport(
    server: &BenchServer,
    transport: Transport,
    levels: &[usize],
    client_probe: &Probe,
    stalls: &kappa_bot::process::StallProbe,
) {
    let state = &server.state;
    let mut clients = Connector::new(transport, server.cert_hash);
    let ack_every = u64::from(match transport {
        Transport::Ws => ACK_INTERVAL_SNAPSHOTS,
        Transport::Wt => DATAGRAM_ACK_INTERVAL_SNAPSHOTS,
    });
    let totals = Arc::new(Totals::default());
    let mut entries: Vec<Arc<MatchEntry>> = Vec::new();
    let mut counters: Vec<Arc<AtomicU64>> = Vec::new();
    let mut tasks: Vec<JoinHandle<()>> = Vec::new();
    println!("\nplayers over {} (8 a match):", transport.name());
    header();
    for &level in levels {
        let level = level.div_ceil(PER_MATCH) * PER_MATCH;
        let t_connect = Instant::now();
        while entries.len() * PER_MATCH < level {
            let seed = 1000 + entries.len() as u64;
            let config = MatchConfig::new(SurfaceKind::Torus);
            let Some(e) = kappa_server::spawn_match(state, config, PER_MATCH as u8, seed, 0) else {
                println!(
                    "the server refused match {} (MAX_MATCHES = {})",
                    entries.len() + 1,
                    kappa_server::config::MAX_MATCHES
                );
                break;
            };
            entries.push(e);
        }
        let (done_tx, mut done_rx) = mpsc::unbounded_channel();
        for index in counters.len()..level.min(entries.len() * PER_MATCH) {
            let id = entries[index / PER_MATCH].id.clone();
            let name = format!("p{index}");
            let join = ClientMsg::Join {
                version: kappa_proto::consts::PROTOCOL_VERSION,
                role: Role::Player,
                token: [0; 16],
                name: &name,
            }
            .encode_vec()
            .expect("encodes");
            let url = match transport {
                Transport::Ws => format!("ws://{}/ws/{id}?role=player&name={name}", server.http),
                Transport::Wt => format!(
                    "https://127.0.0.1:{}/wt/{id}?role=player&name={name}",
                    server.wt.port()
                ),
            };
            let c = clients.client(index, &done_tx, url, join).await;
            let p = Player {
                index,
                clock: None,
                queue: InputQueue::new(),
                parts: Parts::default(),
                complete: 0,
                ack_every,
                snaps: c.snaps.clone(),
                totals: totals.clone(),
                nonce: 0,
                ping_sent: None,
                rtts: std::collections::VecDeque::with_capacity(RTT_WINDOW),
            };
            tasks.push(spawn_client(c, p, play_ws, play_wt));
        }
        drop(done_tx);
        let mut failed = false;
        while let Some(n) = done_rx.recv().await {
            match n {
                Some(n) => counters.push(n),
                None => failed = true,
            }
        }
        if failed || counters.len() < level {
            println!("only {} of {level} players connected", counters.len());
            break;
        }
        let connect_secs = t_connect.elapsed().as_secs_f64();
        tokio::time::sleep(SETTLE).await;
        let drops = UdpDrops::start(server.wt.port(), &clients.endpoints);
        let row = measure(server, &entries, &counters, client_probe, stalls, &totals).await;
        let kept = row.min_tick_rate >= 0.99 * 60.0
            && row.p99_us <= P99_LIMIT * 1e6
            && row.overruns_outside == 0;
        let status = if kept && row.delivered < 0.95 {
            "kept; < 95 % of snapshots delivered"
        } else if kept {
            "kept"
        } else if row.cli >= CLIENT_BOUND_SHARE && row.core.cpu >= CLIENT_BOUND_SHARE {
            "not kept (server and clients saturated)"
        } else if row.cli >= CLIENT_BOUND_SHARE {
            "client-bound"
        } else {
            "not kept"
        };
        print(&row, status);
        if row.still_matches > 0 {
            let ended = entries
                .iter()
                .filter(|e| state.registry.get(&e.id).is_none())
                .count();
            println!(
                "        {} matches did not tick in the window ({ended} of all have ended)",
                row.still_matches
            );
        }
        if kept && row.players < MAX_PLAYERS {
            let at_max = row.core.cpu * MAX_PLAYERS as f64 / row.players as f64;
            println!(
                "        server core {:.0} % at {} players: linearly extrapolated, {:.0} % at {MAX_PLAYERS} \
                 (an extrapolation, not a measurement)",
                row.core.cpu * 100.0,
                row.players,
                at_max * 100.0
            );
        }
        let wt_drops = (transport == Transport::Wt).then(|| drops.since(&clients.endpoints));
        print_level_notes(8, "players", totals.ends.read(), wt_drops, connect_secs);
        if !kept && std::env::var_os("PLAYERS_ALL").is_none() {
            break;
        }
    }
    for t in &tasks {
        t.abort();
    }
    for e in &entries {
        let _ = e.tx.send(kappa_server::command::Command::Shutdown).await;
    }
    // Until every match has ended (the next transport needs their places), at most 30 s.
    let until = Instant::now() + Duration::from_secs(30);
    while state.metrics.matches.get() > 0 && Instant::now() < until {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

fn main() {
    common::log_to_stderr();
    let (transports, levels) = common::args(&[256, 512, 1024, 1536, 2048]);
    let stalls = kappa_bot::process::StallProbe::start(STALL_THRESHOLD);
    let server = BenchServer::start("players");
    let client_probe = Arc::new(Probe::default());
    let rt = common::pinned_runtime(CLIENT_CPU);
    rt.block_on(async move {
        tokio::spawn(client_probe.clone().run());
        for &transport in &transports {
            run_transport(&server, transport, &levels, &client_probe, &stalls).await;
        }
    });
}
