//! One headless session over the real protocol (SPEC §2), over WebSocket or WebTransport
//! ([`crate::conn`]): `Join`, then every message decoded, every snapshot applied (and one a
//! second acknowledged over WebSocket, every one over WebTransport), inputs sent at 60 Hz for
//! the estimated server tick plus a lead, a `Ping` a second, and the checks a watching person
//! would make.

use std::sync::Arc;
use std::time::Duration;

use kappa_net::{ApplyError, Assembler, RefBody, Reference, Table};
use kappa_proto::consts::{PROTOCOL_VERSION, SPECTATOR_SLOT, TOKEN_BYTES};
use kappa_proto::msg::{ClientMsg, Role, ServerMsg, Token};
use kappa_proto::snapshot::PlayerRecord;
use serde::Serialize;
use tokio::net::TcpStream;
use tokio::time::{Instant, MissedTickBehavior};
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};
use tokio_util::sync::CancellationToken;

use crate::checks::{DEFAULT_JUMP_BOUND, Jump, JumpCheck};
use crate::conn::{Conn, Transport};
use crate::inputs::{InputQueue, TickClock};
use crate::pilot::Pilot;

/// The client side of a WebSocket over TCP.
pub type Ws = WebSocketStream<MaybeTlsStream<TcpStream>>;

/// No complete snapshot for longer than this is a stalled stream (a person sees a frozen game).
pub const DEFAULT_STALL_AFTER: Duration = Duration::from_secs(1);
/// Inputs are sent for the estimated server tick plus this many ticks (50 ms at 60 Hz), plus the
/// longest of the last [`RTT_WINDOW`] ping round trips in ticks: the lead adapts to the link and
/// to a busy machine the way a real client's input delay does.
pub const DEFAULT_LEAD_TICKS: u32 = 3;
/// Round trips remembered for the adaptive lead.
pub const RTT_WINDOW: usize = 5;
/// The adaptive part of the lead is capped at this many ticks (0.5 s).
pub const MAX_EXTRA_LEAD_TICKS: u32 = 30;
/// How long connecting (TCP, upgrade, `Join` → `Welcome`) may take.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);
/// How long a polite close may take before the socket is simply dropped.
const CLOSE_TIMEOUT: Duration = Duration::from_secs(1);
/// Jumps kept as examples in [`BotStats::jump_samples`].
const JUMP_SAMPLES: usize = 8;

/// How to connect and play.
#[derive(Clone, Debug)]
pub struct BotConfig {
    /// The server's base URL, e.g. `http://127.0.0.1:8080`.
    pub server: String,
    /// Match id (or join code).
    pub match_id: String,
    /// Player or spectator.
    pub role: Role,
    /// Display name (SPEC §3 name rules).
    pub name: String,
    /// A rejoin token, or `None` for a new slot.
    pub token: Option<Token>,
    /// Inputs go for the estimated tick plus this many ticks.
    pub lead_ticks: u32,
    /// No complete snapshot for longer than this counts as a stall.
    pub stall_after: Duration,
    /// Jump bound, metric units.
    pub jump_bound: f64,
    /// Players: steer with the [`Pilot`] (false: send no buttons, only empty inputs).
    pub steer: bool,
    /// WebSocket or WebTransport.
    pub transport: Transport,
}

impl BotConfig {
    /// A player or spectator of `match_id` on `server` with the default settings.
    #[must_use]
    pub fn new(server: &str, match_id: &str, role: Role, name: &str) -> Self {
        Self {
            server: server.trim_end_matches('/').to_owned(),
            match_id: match_id.to_owned(),
            role,
            name: name.to_owned(),
            token: None,
            lead_ticks: DEFAULT_LEAD_TICKS,
            stall_after: DEFAULT_STALL_AFTER,
            jump_bound: DEFAULT_JUMP_BOUND,
            steer: true,
            transport: Transport::Ws,
        }
    }

    /// The same, over `transport`.
    #[must_use]
    pub fn over(mut self, transport: Transport) -> Self {
        self.transport = transport;
        self
    }

    /// The WebSocket URL of the match.
    #[must_use]
    pub fn ws_url(&self) -> String {
        let base = if let Some(rest) = self.server.strip_prefix("https://") {
            format!("wss://{rest}")
        } else if let Some(rest) = self.server.strip_prefix("http://") {
            format!("ws://{rest}")
        } else {
            self.server.clone()
        };
        let role = match self.role {
            Role::Player => "player",
            Role::Spectator => "spectator",
        };
        format!("{base}/ws/{}?role={role}&name={}", self.match_id, self.name)
    }
}

/// Why connecting failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ConnectError {
    /// The upgrade was refused with an HTTP status (404 unknown match, 503 server full or
    /// shutting down) and its body.
    Http(u16, String),
    /// The server answered `Join` with an `Error` (SPEC §5 code).
    Refused(u16, String),
    /// TCP or WebSocket failure, or no `Welcome` in time.
    Transport(String),
}

impl std::fmt::Display for ConnectError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Http(s, b) => write!(f, "upgrade refused: HTTP {s} {b}"),
            Self::Refused(c, t) => write!(f, "join refused: error {c} ({t})"),
            Self::Transport(t) => write!(f, "transport: {t}"),
        }
    }
}

impl std::error::Error for ConnectError {}

/// How a session ended.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "end", rename_all = "snake_case")]
pub enum End {
    /// We stopped (cancellation) and closed politely.
    Stopped,
    /// The run's deadline passed.
    Deadline,
    /// The server sent `Kick` (SPEC §5 code).
    Kicked {
        /// `KICK_*` code.
        code: u16,
        /// Its text.
        text: String,
    },
    /// The server sent `Error` (SPEC §5 code): we broke the protocol.
    Error {
        /// `ERR_*` code.
        code: u16,
        /// Its text.
        text: String,
    },
    /// The connection closed or broke without a `Kick`.
    Closed,
}

/// What one session saw.
#[derive(Clone, Debug, Default, Serialize)]
pub struct BotStats {
    /// WebSocket binary messages received.
    pub messages: u64,
    /// Their bytes.
    pub bytes_in: u64,
    /// Snapshot parts received.
    pub parts: u64,
    /// Complete tables applied.
    pub tables: u64,
    /// Keyframes among them.
    pub keyframes: u64,
    /// Messages that did not decode (SPEC §9 errors).
    pub decode_errors: u64,
    /// Snapshots that did not apply for another reason than the CRC (missing baseline,
    /// residual without base, part out of order, bad age).
    pub apply_errors: u64,
    /// Tables whose CRC differed from the header's.
    pub crc_mismatches: u64,
    /// `Ack 0` sent to ask for a keyframe.
    pub keyframe_requests: u64,
    /// Times the stream stalled (no table for longer than the stall bound).
    pub stalls: u64,
    /// The longest time without a table after the first, ms.
    pub longest_gap_ms: f64,
    /// Entities that jumped.
    pub jumps: u64,
    /// The largest prediction-vs-new-reference distance seen, units.
    pub max_jump: f64,
    /// A few jumps, as `(id, tick, distance)`.
    pub jump_samples: Vec<(u32, u64, f64)>,
    /// References compared for jumps.
    pub references_compared: u64,
    /// `Input` messages sent.
    pub input_messages: u64,
    /// Distinct input ticks scheduled.
    pub input_ticks: u64,
    /// Inputs dropped unacknowledged (more than one message can carry).
    pub inputs_overflowed: u64,
    /// Ticks with FIRE held.
    pub fire_ticks: u64,
    /// `Events` messages.
    pub events: u64,
    /// `RoundEnded` events among them (round boundaries this session saw).
    pub rounds_ended: u64,
    /// `Roster` messages.
    pub rosters: u64,
    /// `Pong`s received.
    pub pongs: u64,
    /// The longest ping round trip, ms.
    pub max_rtt_ms: f64,
    /// The first error seen, for the report.
    pub first_error: Option<String>,
}

/// One headless client.
pub struct Bot {
    conn: Conn,
    config: BotConfig,
    /// Our slot (`None` for a spectator).
    pub slot: Option<u8>,
    /// The rejoin token (zero for a spectator).
    pub token: Token,
    asm: Assembler,
    clock: TickClock,
    queue: InputQueue,
    pilot: Pilot,
    buttons: u8,
    jump: JumpCheck,
    jumps: Vec<Jump>,
    /// The table before the newest (for the jump check).
    previous: Option<Arc<Table>>,
    /// Tables completed since the last `Ack`: the first table is acknowledged, then one in
    /// `ack_interval` (as the browser does).
    unacked_tables: u32,
    /// `ACK_INTERVAL_SNAPSHOTS` over WebSocket, `DATAGRAM_ACK_INTERVAL_SNAPSHOTS` over
    /// WebTransport (deltas there need an acknowledged baseline, SPEC §4.2).
    ack_interval: u32,
    last_table_at: Option<Instant>,
    stalled: bool,
    ping_nonce: u32,
    ping_sent: Option<(u32, Instant)>,
    /// The last round trips, s (newest last).
    rtts: std::collections::VecDeque<f64>,
    /// The `(tick, hash)` pairs the snapshots carried (SPEC §4.3: once a second).
    pub hashes: Vec<(u64, u64)>,
    /// What the session counted: messages, bytes, snapshot tables, decode and apply errors.
    pub stats: BotStats,
    /// When the session ended and how (`None` while it runs).
    pub ended: Option<(End, Instant)>,
    /// The figures a player feels (gaps, held frames, corrections, input to effect).
    pub feel: crate::feel::Feel,
}

fn transport(e: impl std::fmt::Display) -> ConnectError {
    ConnectError::Transport(e.to_string())
}

impl Bot {
    /// Connect, `Join` and wait for the `Welcome`.
    ///
    /// # Errors
    /// [`ConnectError`]: the upgrade refused over HTTP, the join refused with an `Error`, or a
    /// transport failure (within [`CONNECT_TIMEOUT`]).
    pub async fn connect(config: BotConfig) -> Result<Self, ConnectError> {
        tokio::time::timeout(CONNECT_TIMEOUT, Self::connect_inner(config))
            .await
            .unwrap_or_else(|_| Err(ConnectError::Transport("connect timed out".into())))
    }

    async fn connect_inner(config: BotConfig) -> Result<Self, ConnectError> {
        let mut conn = Conn::open(&config).await?;
        let join = ClientMsg::Join {
            version: PROTOCOL_VERSION,
            role: config.role,
            token: config.token.unwrap_or([0; TOKEN_BYTES]),
            name: &config.name,
        }
        .encode_vec()
        .map_err(transport)?;
        if !conn.send(join, true).await {
            return Err(ConnectError::Transport("Join not sent".into()));
        }
        let ack_interval = match config.transport {
            Transport::Ws => kappa_proto::consts::ACK_INTERVAL_SNAPSHOTS,
            Transport::Wt => kappa_proto::consts::DATAGRAM_ACK_INTERVAL_SNAPSHOTS,
        };
        let msg = loop {
            let Some(msg) = conn.next().await else {
                return Err(ConnectError::Transport("closed before Welcome".into()));
            };
            // Over WebTransport a snapshot datagram can overtake the Welcome on the stream (a
            // lost stream packet waits for its retransmission, a datagram does not): it belongs
            // to the session about to start and is skipped, as the browser's session does.
            if config.transport == Transport::Wt
                && msg.first() == Some(&kappa_proto::consts::MSG_SNAPSHOT)
            {
                continue;
            }
            break msg;
        };
        match ServerMsg::decode(&msg) {
            Ok(ServerMsg::Welcome(w)) => {
                let interval = u64::from(60 / w.snapshot_rate.max(1)).max(1);
                Ok(Self {
                    slot: (w.slot != SPECTATOR_SLOT).then_some(w.slot),
                    token: w.token,
                    asm: Assembler::new(kappa_net::surface_kind(w.surface), interval),
                    clock: TickClock::new(u64::from(w.tick), std::time::Instant::now()),
                    queue: InputQueue::new(),
                    pilot: Pilot::new(),
                    buttons: 0,
                    jump: JumpCheck::new(config.jump_bound),
                    jumps: Vec::new(),
                    previous: None,
                    unacked_tables: ack_interval - 1,
                    ack_interval,
                    last_table_at: None,
                    stalled: false,
                    ping_nonce: 0,
                    ping_sent: None,
                    rtts: std::collections::VecDeque::with_capacity(RTT_WINDOW),
                    hashes: Vec::new(),
                    stats: BotStats {
                        messages: 1,
                        bytes_in: msg.len() as u64,
                        ..BotStats::default()
                    },
                    ended: None,
                    feel: crate::feel::Feel::new(w.slot == SPECTATOR_SLOT, interval),
                    config,
                    conn,
                })
            }
            Ok(ServerMsg::Error { code, text }) => {
                Err(ConnectError::Refused(code, text.to_owned()))
            }
            Ok(other) => Err(ConnectError::Transport(format!(
                "first message is {:#04x}, not Welcome",
                other.type_byte()
            ))),
            Err(e) => Err(ConnectError::Transport(format!("Welcome: {e}"))),
        }
    }

    /// The configuration it connected with.
    #[must_use]
    pub fn config(&self) -> &BotConfig {
        &self.config
    }

    /// The newest complete table.
    #[must_use]
    pub fn latest(&self) -> Option<&Arc<Table>> {
        self.asm.latest()
    }

    /// Our ship in the newest table: `(entity id, reference)`.
    #[must_use]
    pub fn my_ship(&self) -> Option<(u32, Reference)> {
        let slot = self.slot?;
        self.latest()?
            .entities
            .iter()
            .find_map(|(&id, r)| match r.body {
                RefBody::Ship { slot: s, .. } if s == slot => Some((id, *r)),
                _ => None,
            })
    }

    /// Our player record (lives, score) in the newest table.
    #[must_use]
    pub fn my_record(&self) -> Option<PlayerRecord> {
        let slot = self.slot?;
        self.latest()?.players.get(&slot).copied()
    }

    /// The input lead now, ticks: the configured lead plus the longest recent round trip.
    #[must_use]
    pub fn lead(&self) -> u32 {
        let rtt = self.rtts.iter().copied().fold(0.0, f64::max);
        // Whole ticks, rounded up; a round trip is seconds, far below u32::MAX ticks.
        let extra = (rtt * crate::inputs::TICK_RATE as f64).ceil() as u32;
        self.config.lead_ticks + extra.min(MAX_EXTRA_LEAD_TICKS)
    }

    /// The estimated server tick now.
    #[must_use]
    pub fn estimated_tick(&self) -> u64 {
        self.clock.tick_at(std::time::Instant::now())
    }

    async fn send(&mut self, msg: ClientMsg<'_>) -> bool {
        match msg.encode_vec() {
            Ok(b) => self.conn.send(b, false).await,
            Err(_) => false,
        }
    }

    /// Snapshot parts that came as datagrams (WebTransport).
    #[must_use]
    pub fn datagrams_in(&self) -> u64 {
        self.conn.datagrams_in()
    }

    fn end(&mut self, end: End) -> End {
        if self.ended.is_none() {
            self.ended = Some((end.clone(), Instant::now()));
        }
        end
    }

    fn note_error(&mut self, text: String) {
        if self.stats.first_error.is_none() {
            self.stats.first_error = Some(text);
        }
    }

    /// Play until `until`, `stop` is cancelled, or the server ends the session. A stop or the
    /// deadline closes politely; what the server said otherwise is returned (and kept in
    /// [`Bot::ended`]).
    pub async fn run(&mut self, until: Instant, stop: &CancellationToken) -> End {
        if let Some(end) = self.play_until(until, stop).await {
            return end;
        }
        self.close().await;
        self.end(if stop.is_cancelled() {
            End::Stopped
        } else {
            End::Deadline
        })
    }

    /// Play for `dur` and stay connected: `None` while the session goes on, else how it ended.
    pub async fn play_for(&mut self, dur: Duration) -> Option<End> {
        self.play_until(Instant::now() + dur, &CancellationToken::new())
            .await
    }

    /// The play loop: messages, inputs at 60 Hz, a ping a second. `None` at `until` or on
    /// `stop` (still connected).
    async fn play_until(&mut self, until: Instant, stop: &CancellationToken) -> Option<End> {
        if let Some((e, _)) = &self.ended {
            return Some(e.clone());
        }
        let mut ticks = tokio::time::interval(TickClock::period());
        ticks.set_missed_tick_behavior(MissedTickBehavior::Skip);
        let mut pings = tokio::time::interval(Duration::from_secs(1));
        pings.set_missed_tick_behavior(MissedTickBehavior::Skip);
        loop {
            tokio::select! {
                biased;
                () = stop.cancelled() => return None,
                () = tokio::time::sleep_until(until) => return None,
                m = self.conn.next() => {
                    if let Some(end) = self.on_transport(m).await {
                        return Some(end);
                    }
                }
                _ = ticks.tick() => self.on_tick().await,
                _ = pings.tick() => {
                    self.ping_nonce = self.ping_nonce.wrapping_add(1);
                    self.ping_sent = Some((self.ping_nonce, Instant::now()));
                    let nonce = self.ping_nonce;
                    self.send(ClientMsg::Ping { nonce }).await;
                }
            }
        }
    }

    /// Read and process messages (no inputs, no pings) for `dur`, or until the session ends.
    pub async fn pump(&mut self, dur: Duration) -> Option<End> {
        let until = Instant::now() + dur;
        while self.ended.is_none() {
            let m = match tokio::time::timeout_at(until, self.conn.next()).await {
                Err(_) => return None,
                Ok(m) => m,
            };
            if let Some(end) = self.on_transport(m).await {
                return Some(end);
            }
        }
        self.ended.as_ref().map(|(e, _)| e.clone())
    }

    /// One message from the transport (`None`: it closed); `Some` once the session is over (a
    /// close, an error, or what the message said).
    async fn on_transport(&mut self, m: Option<bytes::Bytes>) -> Option<End> {
        let Some(bytes) = m else {
            return Some(self.end(End::Closed));
        };
        let end = self.on_message(&bytes).await?;
        Some(self.end(end))
    }

    /// Close politely (a close frame, bounded in time).
    pub async fn close(&mut self) {
        self.conn.close(CLOSE_TIMEOUT).await;
    }

    /// Drop the connection without a close frame, as a crashed client would.
    pub fn kill(self) {
        drop(self);
    }

    async fn on_tick(&mut self) {
        let now = Instant::now();
        self.feel.on_frame(now.into_std());
        if let Some(at) = self.last_table_at {
            let gap = now.saturating_duration_since(at);
            if gap > self.config.stall_after && !self.stalled {
                self.stalled = true;
                self.stats.stalls += 1;
                self.note_error(format!("stream stalled: no table for {gap:?}"));
            }
        }
        if self.slot.is_none() || self.last_table_at.is_none() {
            return;
        }
        let target = self.clock.tick_at(now.into_std()) + u64::from(self.lead());
        let target = u32::try_from(target).unwrap_or(u32::MAX);
        let added = self.queue.schedule(target, self.buttons);
        self.feel
            .on_input(u64::from(target), self.buttons, now.into_std());
        self.stats.input_ticks += u64::from(added);
        if self.buttons & kappa_proto::consts::BUTTON_FIRE != 0 {
            self.stats.fire_ticks += u64::from(added);
        }
        self.stats.inputs_overflowed = self.queue.overflowed;
        if let Some((seq, tick, buttons)) = self.queue.message() {
            let msg = ClientMsg::Input { seq, tick, buttons };
            if let Ok(b) = msg.encode_vec() {
                self.stats.input_messages += 1;
                let _ = self.conn.send(b, false).await;
            }
        }
    }

    /// Handle one server message; `Some` when it ends the session.
    async fn on_message(&mut self, bytes: &[u8]) -> Option<End> {
        self.stats.messages += 1;
        self.stats.bytes_in += bytes.len() as u64;
        let msg = match ServerMsg::decode(bytes) {
            Ok(m) => m,
            Err(e) => {
                self.stats.decode_errors += 1;
                self.note_error(format!("message did not decode: {e}"));
                return None;
            }
        };
        match msg {
            ServerMsg::Snapshot(snap) => {
                self.stats.parts += 1;
                let h = snap.header;
                if let Some(hash) = h.hash {
                    self.hashes.push((u64::from(h.tick), hash));
                }
                if self.slot.is_some() {
                    self.queue.ack(h.input_ack);
                }
                match self.asm.push(&snap) {
                    Ok(Some(table)) => self.on_table(table, h.is_keyframe()).await,
                    Ok(None) => {}
                    Err(e) => {
                        if e == ApplyError::CrcMismatch {
                            self.stats.crc_mismatches += 1;
                        } else {
                            self.stats.apply_errors += 1;
                        }
                        self.note_error(format!("snapshot {} did not apply: {e}", h.tick));
                        self.stats.keyframe_requests += 1;
                        self.send(ClientMsg::Ack { tick: 0 }).await;
                        // The keyframe that answers is acknowledged.
                        self.unacked_tables = self.ack_interval - 1;
                    }
                }
                None
            }
            ServerMsg::Events { events, .. } => {
                self.stats.events += 1;
                let ended = events
                    .iter()
                    .filter(|e| matches!(e, kappa_proto::msg::Event::RoundEnded { .. }))
                    .count();
                self.stats.rounds_ended += ended as u64;
                None
            }
            ServerMsg::Roster { .. } => {
                self.stats.rosters += 1;
                None
            }
            // A spectator's input log (SPEC §4.6): bots re-simulate nothing.
            ServerMsg::MatchLog(_) => None,
            ServerMsg::Pong { nonce, .. } => {
                self.stats.pongs += 1;
                if let Some((n, at)) = self.ping_sent
                    && n == nonce
                {
                    let rtt = at.elapsed().as_secs_f64();
                    self.stats.max_rtt_ms = self.stats.max_rtt_ms.max(rtt * 1e3);
                    if self.rtts.len() == RTT_WINDOW {
                        self.rtts.pop_front();
                    }
                    self.rtts.push_back(rtt);
                }
                None
            }
            ServerMsg::Kick { code, text } => Some(End::Kicked {
                code,
                text: text.to_owned(),
            }),
            ServerMsg::Error { code, text } => Some(End::Error {
                code,
                text: text.to_owned(),
            }),
            ServerMsg::Welcome(_) => {
                self.stats.decode_errors += 1;
                self.note_error("a second Welcome".into());
                None
            }
        }
    }

    async fn on_table(&mut self, table: Arc<Table>, keyframe: bool) {
        let now = Instant::now();
        self.stats.tables += 1;
        if keyframe {
            self.stats.keyframes += 1;
        }
        if let Some(at) = self.last_table_at {
            let gap = now.saturating_duration_since(at).as_secs_f64() * 1e3;
            self.stats.longest_gap_ms = self.stats.longest_gap_ms.max(gap);
        }
        self.last_table_at = Some(now);
        self.stalled = false;
        self.clock.observe(table.tick, now.into_std());
        // The table before this one (the assembler keeps them in order).
        let prev = self.previous_of(table.tick);
        if let Some(prev) = prev {
            self.jumps.clear();
            self.jump
                .compare(self.asm.predictor(), &prev, &table, &mut self.jumps);
            self.stats.references_compared = self.jump.compared;
            self.stats.max_jump = self.jump.max_seen;
            for j in &self.jumps {
                self.stats.jumps += 1;
                if self.stats.jump_samples.len() < JUMP_SAMPLES {
                    self.stats.jump_samples.push((j.id, j.tick, j.distance));
                }
            }
            if let Some(j) = self.jumps.first() {
                let text = format!(
                    "entity {} jumped {:.4} units at tick {}",
                    j.id, j.distance, j.tick
                );
                self.note_error(text);
            }
        }
        self.previous = Some(table.clone());
        let client_tick = self.clock.tick_at(now.into_std()) + u64::from(self.lead());
        self.feel.on_table(
            &table,
            self.asm.predictor(),
            self.slot,
            client_tick,
            now.into_std(),
        );
        if let Some(slot) = self.slot
            && self.config.steer
        {
            let tick = self.clock.tick_at(now.into_std()) + u64::from(self.lead());
            self.buttons = self.pilot.decide(self.asm.predictor(), &table, slot, tick);
        }
        // As the browser does (SPEC §3): an `Ack` once in `ack_interval` tables.
        self.unacked_tables += 1;
        if self.unacked_tables >= self.ack_interval {
            self.unacked_tables = 0;
            let tick = u32::try_from(table.tick).unwrap_or(u32::MAX);
            self.send(ClientMsg::Ack { tick }).await;
        }
    }

    fn previous_of(&self, tick: u64) -> Option<Arc<Table>> {
        self.previous.clone().filter(|t| t.tick < tick)
    }
}
