//! One match: a task that owns the `World`, steps it at exactly 60 Hz, applies the players'
//! inputs, publishes references and sends every client its snapshot.
//!
//! Clients talk to it through [`Command`]s; it talks to them through a [`ClientLink`]: an
//! [`Outbox`] that holds the newest snapshots (a player's one at a time, a spectator's in batches
//! of [`SPECTATOR_BATCH`]; a slow reader skips older ones instead of queueing them) and a small
//! bounded queue for events, rosters and pongs, and a [`Closer`].

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::task::Poll;
use std::time::Duration;

use bytes::Bytes;
use futures_util::task::AtomicWaker;
use kappa_net::Publisher;
use kappa_proto::consts::{
    KICK_MATCH_ENDED, KICK_REPLACED, KICK_SHUTTING_DOWN, MAX_PLAYERS_PER_MATCH,
    MAX_SPECTATORS_PER_MATCH, PROTOCOL_VERSION, REJOIN_GRACE_SECONDS, SPECTATOR_BATCH,
    SPECTATOR_SLOT, TOKEN_BYTES,
};
use kappa_proto::list::List;
use kappa_proto::msg::{Role, RosterEntry, ServerMsg, Token, Welcome};
use kappa_sim::config::TICKS_PER_SECOND;
use kappa_sim::{Buttons, Event, Input, MatchConfig, PlayerId, Recorder, World};
use tokio::sync::{mpsc, oneshot};
use tokio::time::Instant;
use tracing::{debug, info, warn};

use crate::config::{CONTROL_QUEUE_MESSAGES, MAX_INPUT_LEAD_TICKS};
use crate::metrics::Metrics;
use crate::registry::{Occupancy, random_bytes};

/// Events per `Events` message: the largest event is 13 bytes, so 80 of them stay well inside
/// `MAX_SERVER_MESSAGE_BYTES` (1200).
const MAX_EVENTS_PER_MESSAGE: usize = 80;

/// A connection's id, unique within the server.
pub type ConnId = u64;

/// One snapshot for one client.
#[derive(Clone, Debug, Default)]
pub struct SnapshotSlot {
    /// The snapshot's tick.
    pub tick: u64,
    /// The encoded parts (shared by every client with the same baseline).
    pub parts: Arc<Vec<Bytes>>,
}

/// One client's mailbox from the match, and what the match reads back about the client.
///
/// It holds the snapshots the writer has not taken yet (at most [`OUTBOX_BATCHES`] batches: a slow reader
/// skips older ones instead of queueing them) and a short queue of control messages (events,
/// rosters, pongs). The match fills it under one lock and wakes the writer when a batch is
/// complete (every interval for a player, every [`SPECTATOR_BATCH`] intervals for a spectator,
/// SPEC §4.2); the writer takes everything in one go and sends it in one write. With thousands
/// of spectators, each of them costs the match and the writer a few cache lines per interval,
/// not a channel per kind of message, and the kernel one send per batch.
#[derive(Debug)]
pub struct Outbox {
    pending: Mutex<Pending>,
    waker: AtomicWaker,
    /// Snapshots per write: 1 for a player, [`SPECTATOR_BATCH`] for a spectator.
    batch: usize,
    /// The tick of the newest snapshot the writer took (0: none yet), stored under the lock as
    /// it takes it. The writer sends what it takes in order, and the WebSocket runs over TCP,
    /// which delivers in order: a snapshot taken later arrives after it, so it is a valid delta
    /// baseline without waiting for the client's Ack (or the write's completion).
    pub sent: AtomicU64,
    /// The newest snapshot tick the client acknowledged (0: none yet), written by the session
    /// directly: acknowledgements need no trip through the match's command queue.
    pub acked: AtomicU64,
    /// The client asked for a keyframe (`Ack 0`, e.g. after a CRC mismatch).
    pub wants_keyframe: AtomicBool,
}

/// What waits in an [`Outbox`] for the writer.
#[derive(Debug, Default)]
pub struct Pending {
    /// Events, rosters, pongs, oldest first: at most [`CONTROL_QUEUE_MESSAGES`]; when full,
    /// new ones are dropped for this client.
    pub control: VecDeque<Bytes>,
    /// The snapshots not yet taken by the writer, oldest first, each with the number of
    /// `control` messages queued ahead of it (they are written before it: an interval's events
    /// just before its snapshot, SPEC §4.5). Each one's baseline is the one before it or one
    /// the writer took earlier.
    pub snapshots: VecDeque<(usize, SnapshotSlot)>,
    /// A batch is complete: the writer may take everything.
    ready: bool,
}

impl Pending {
    fn is_empty(&self) -> bool {
        self.control.is_empty() && self.snapshots.is_empty()
    }
}

/// Where the next snapshot for a client goes, decided before it is encoded (its baseline
/// depends on it): see [`Outbox::plan`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plan {
    /// Queue it after the untaken snapshot of this tick, and encode it against that one: it
    /// is written after it, in the same write or a later one.
    Chain(u64),
    /// Queue it: no snapshot waits. Encode it against what the client is known to have (the
    /// newest snapshot taken by the writer, or acknowledged).
    Append,
    /// [`OUTBOX_BATCHES`] whole batches wait untaken (the writer is stuck in a send: a client
    /// that stopped reading): replace them by this one, encoded against what the client is
    /// known to have — never against a snapshot that is dropped.
    Replace,
}

/// Batches an [`Outbox`] holds before the next snapshot replaces them. One batch more than the
/// write needs: a writer that runs late by less than a batch period (a burst of catch-up ticks
/// after the host stalled the process, a busy core) loses nothing; a writer stuck in a send
/// (a client that stopped reading) still costs at most this many.
pub const OUTBOX_BATCHES: usize = 2;

impl Outbox {
    /// An outbox that hands the writer `batch` snapshots per write (at least 1).
    #[must_use]
    pub fn new(batch: usize) -> Self {
        Self {
            pending: Mutex::default(),
            waker: AtomicWaker::new(),
            batch: batch.max(1),
            sent: AtomicU64::new(0),
            acked: AtomicU64::new(0),
            wants_keyframe: AtomicBool::new(false),
        }
    }

    /// Snapshots per write.
    #[must_use]
    pub fn batch(&self) -> usize {
        self.batch
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Pending> {
        // Never poisoned: the lock guards queue pushes and swaps, which do not panic.
        self.pending.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Queue a control message; `false` (dropped) when the queue is full. A player's writer
    /// sends it at once; a spectator's with its next batch of snapshots.
    pub fn push_control(&self, msg: Bytes) -> bool {
        let mut p = self.lock();
        if p.control.len() >= CONTROL_QUEUE_MESSAGES {
            return false;
        }
        p.control.push_back(msg);
        let wake = self.batch == 1;
        p.ready |= wake;
        drop(p);
        if wake {
            self.waker.wake();
        }
        true
    }

    /// Queue `control` messages (as many as fit) and, when `release`, wake the writer for
    /// everything queued. Returns the bytes queued.
    pub fn push_controls(&self, control: &[Bytes], release: bool) -> u64 {
        let mut p = self.lock();
        let bytes = Self::queue_control(&mut p, control);
        p.ready |= release;
        drop(p);
        if release {
            self.waker.wake();
        }
        bytes
    }

    fn queue_control(p: &mut Pending, control: &[Bytes]) -> u64 {
        let room = CONTROL_QUEUE_MESSAGES.saturating_sub(p.control.len());
        let mut bytes = 0;
        for m in control.iter().take(room) {
            bytes += m.len() as u64;
            p.control.push_back(m.clone());
        }
        bytes
    }

    /// Where the next snapshot goes (and so which baseline it needs). Only the match offers
    /// snapshots, so until its [`Outbox::offer`] the queue can only lose its snapshots to the
    /// writer — and what the writer takes is written before anything taken later, so the plan
    /// stays valid: a `Chain` baseline that was taken meanwhile is in flight ahead of the new
    /// snapshot, and a `Replace` finds nothing left to replace.
    #[must_use]
    pub fn plan(&self) -> Plan {
        let p = self.lock();
        match p.snapshots.back() {
            None => Plan::Append,
            Some(_) if p.snapshots.len() >= OUTBOX_BATCHES * self.batch => Plan::Replace,
            Some((_, last)) => Plan::Chain(last.tick),
        }
    }

    /// Queue `control` messages (as many as fit) and `snapshot` after them, as `plan` (from
    /// [`Outbox::plan`], just before) said; wake the writer when `release` (the batch is
    /// complete) or the queue holds more than a batch (the writer is late). Returns the bytes of the control messages
    /// queued and how many untaken snapshots were replaced (dropped).
    pub fn offer(
        &self,
        control: &[Bytes],
        snapshot: SnapshotSlot,
        plan: Plan,
        release: bool,
    ) -> (u64, u64) {
        let mut p = self.lock();
        let bytes = Self::queue_control(&mut p, control);
        let mut dropped = 0;
        if plan == Plan::Replace {
            dropped = p.snapshots.len() as u64;
            p.snapshots.clear();
            // The replaced batch was complete; the new snapshot starts a new one.
            p.ready = false;
        }
        // `Chain` and `Append` found room, and only the writer removed snapshots since.
        let at = p.control.len();
        p.snapshots.push_back((at, snapshot));
        // More than a batch waiting: the writer is late, let it take what there is.
        let wake = release || p.snapshots.len() > self.batch;
        p.ready |= wake;
        drop(p);
        if wake {
            self.waker.wake();
        }
        (bytes, dropped)
    }

    /// The batch is complete: wake the writer for everything pending (a spectator whose write
    /// the match put off to a later tick of the interval, SPEC §4.2).
    pub fn release(&self) {
        let mut p = self.lock();
        let wake = !p.is_empty();
        p.ready |= wake;
        drop(p);
        if wake {
            self.waker.wake();
        }
    }

    /// Wait until a batch is complete, then move everything pending into `into` (which must
    /// be empty; its buffers are swapped in, so none are allocated per interval) and note the
    /// newest snapshot taken in [`Outbox::sent`]. One task may wait.
    pub async fn take(&self, into: &mut Pending) {
        std::future::poll_fn(|cx| {
            let mut p = self.lock();
            if !p.ready || p.is_empty() {
                // Registered under the lock: an offer after it wakes this registration.
                self.waker.register(cx.waker());
                return Poll::Pending;
            }
            if let Some((_, last)) = p.snapshots.back() {
                self.sent.store(last.tick, Ordering::Release);
            }
            std::mem::swap(&mut *p, into);
            p.ready = false;
            into.ready = false;
            Poll::Ready(())
        })
        .await;
    }
}

/// Ends a session with a last message (a `Kick` or an `Error`): the writer sends it, whatever
/// is queued before it, then a close frame.
///
/// The session's reader and writer each wait on it in every wake-up (30 or more a second per
/// client), so waiting is an atomic flag and one [`AtomicWaker`] per side — no lock.
#[derive(Clone, Debug, Default)]
pub struct Closer {
    inner: Arc<CloserInner>,
}

#[derive(Debug, Default)]
struct CloserInner {
    closed: AtomicBool,
    last: Mutex<Option<Bytes>>,
    wakers: [AtomicWaker; 2],
}

/// Which side of a session waits on a [`Closer`] (each has its own wake-up slot).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The task reading the client's messages.
    Reader,
    /// The task writing to the client.
    Writer,
}

impl Closer {
    /// Close after sending `msg` (the first last message wins).
    pub fn close_with(&self, msg: Bytes) {
        // Never poisoned: the lock guards one Option assignment.
        let mut last = self.inner.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.is_none() {
            *last = Some(msg);
        }
        drop(last);
        self.close();
    }

    /// Close without a last message.
    pub fn close(&self) {
        self.inner.closed.store(true, Ordering::Release);
        for w in &self.inner.wakers {
            w.wake();
        }
    }

    /// Whether closing has started.
    pub fn is_closed(&self) -> bool {
        self.inner.closed.load(Ordering::Acquire)
    }

    /// Resolves once closing has started. One task per side may wait at a time.
    pub async fn closed(&self, side: Side) {
        let waker = &self.inner.wakers[side as usize];
        std::future::poll_fn(|cx| {
            if self.is_closed() {
                return Poll::Ready(());
            }
            waker.register(cx.waker());
            // Closed between the check and the registration: its wake may have missed us.
            if self.is_closed() {
                Poll::Ready(())
            } else {
                Poll::Pending
            }
        })
        .await;
    }

    /// The last message, taken.
    pub fn take_last(&self) -> Option<Bytes> {
        self.inner
            .last
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
    }
}

/// The match's handles on one client.
#[derive(Clone, Debug)]
pub struct ClientLink {
    /// Snapshots and control messages to the client, and its delivery state.
    pub outbox: Arc<Outbox>,
    /// Ends the session.
    pub closer: Closer,
}

/// What a successful join returns to the session.
#[derive(Debug)]
pub struct Joined {
    /// The encoded `Welcome`.
    pub welcome: Bytes,
    /// The player's slot (`None` for a spectator).
    pub slot: Option<u8>,
}

/// Why a join was refused: an SPEC §5 code and a text for the client.
#[derive(Clone, Debug)]
pub struct Refusal {
    /// `ERR_*` code.
    pub code: u16,
    /// Human-readable reason.
    pub text: String,
}

/// A request to join.
#[derive(Debug)]
pub struct JoinRequest {
    /// The connection.
    pub conn: ConnId,
    /// Player or spectator.
    pub role: Role,
    /// Display name (already validated).
    pub name: String,
    /// A rejoin token, or `None` for a new slot.
    pub token: Option<Token>,
    /// How the match reaches the client.
    pub link: ClientLink,
    /// The answer.
    pub reply: oneshot::Sender<Result<Joined, Refusal>>,
}

/// Messages to a match task.
#[derive(Debug)]
pub enum Command {
    /// A connection wants to join.
    Join(JoinRequest),
    /// A player's inputs for ticks `tick − buttons.len() + 1 ..= tick`.
    Input {
        /// From.
        conn: ConnId,
        /// The newest input's tick.
        tick: u32,
        /// Buttons, oldest first (validated: bits 4–7 zero).
        buttons: Vec<u8>,
    },
    /// A connection ended.
    Leave {
        /// Which.
        conn: ConnId,
    },
    /// The server is stopping: finish the tick, kick everyone, write the replay, end.
    Shutdown,
}

/// Settings of one match task.
#[derive(Clone, Debug)]
pub struct MatchSettings {
    /// Registry id (for logs and the replay file name).
    pub id: String,
    /// The simulation options.
    pub config: MatchConfig,
    /// Player slots (≤ 16).
    pub max_players: u8,
    /// Snapshots per second.
    pub snapshot_rate: u16,
    /// A match with nobody connected ends after this long.
    pub empty_timeout: Duration,
    /// Where the replay goes.
    pub data_dir: PathBuf,
    /// The world's seed.
    pub seed: u64,
    /// House bots (kappa-sim's built-in players) that take the first slots: practice opponents,
    /// and load for benchmarks. Their inputs are recorded like anyone's.
    pub bots: u8,
}

struct Client {
    role: Role,
    slot: Option<u8>,
    link: ClientLink,
    /// When the client's writes go, in ticks `0..batch × interval` of a batch period: the
    /// batch ends on the snapshot whose index plus `phase / interval` ends a batch, and is
    /// written `phase % interval` ticks after it. Spectators are spread evenly over the
    /// phases, so every tick carries `1/(SPECTATOR_BATCH × interval)` of their writes (SPEC
    /// §4.2); a player's phase is 0 (every snapshot, at once).
    phase: u64,
}

struct Slot {
    /// A house bot plays this slot (no connection, never expires).
    bot: Option<kappa_sim::bot::Bot>,
    token: Token,
    name: String,
    conn: Option<ConnId>,
    /// When the connection dropped (the grace period runs from here).
    dropped_at: Option<Instant>,
    /// Buffered inputs by tick.
    inputs: BTreeMap<u64, Buttons>,
    /// The buttons held now (repeated while no input arrives).
    held: Buttons,
    /// The newest input tick applied.
    input_ack: u64,
    /// The newest tick counted as a late input.
    late_counted: u64,
}

/// The match task's state.
struct Game {
    settings: MatchSettings,
    world: World,
    recorder: Recorder,
    publisher: Publisher,
    interval: u64,
    clients: HashMap<ConnId, Client>,
    /// How many of `clients` are spectators (counted per tick otherwise: thousands of them).
    spectators: usize,
    slots: [Option<Slot>; MAX_PLAYERS_PER_MATCH],
    occupancy: Arc<Mutex<Occupancy>>,
    metrics: Metrics,
    roster_dirty: bool,
    /// Events since the last snapshot, sent with the next one.
    pending_events: Vec<kappa_proto::msg::Event>,
    empty_since: Option<Instant>,
    wire_constants: Vec<f64>,
    /// The phase of the next spectator to join.
    next_phase: u64,
    /// The outboxes to release `k` ticks after a snapshot, `k` in `1..interval`: spectators
    /// whose batch ended on it and whose write the phase puts off (index `k`; 0 unused).
    deferred: Vec<Vec<Arc<Outbox>>>,
}

/// The match task: runs until the match ends (empty timeout or shutdown), then writes the replay.
/// Returns the replay's path, the final tick and the state hash there (what `kappa-sim replay`
/// of that file prints).
pub async fn run(
    settings: MatchSettings,
    mut rx: mpsc::Receiver<Command>,
    occupancy: Arc<Mutex<Occupancy>>,
    metrics: Metrics,
) -> Option<(PathBuf, u64, u64)> {
    let world = World::new(settings.config, settings.seed);
    // A fresh world has no players, entities or ticks yet.
    let recorder = Recorder::start(&world).expect("a fresh world can be recorded");
    let interval = u64::from(TICKS_PER_SECOND / u32::from(settings.snapshot_rate.max(1))).max(1);
    let mut game = Game {
        publisher: Publisher::new(settings.config.surface, interval),
        interval,
        settings,
        world,
        recorder,
        clients: HashMap::new(),
        spectators: 0,
        slots: Default::default(),
        occupancy,
        metrics,
        roster_dirty: false,
        pending_events: Vec::new(),
        empty_since: Some(Instant::now()),
        wire_constants: kappa_net::wire_constants(),
        next_phase: 0,
        deferred: vec![Vec::new(); usize::try_from(interval).unwrap_or(1)],
    };
    game.add_bots();
    info!(match_id = %game.settings.id, surface = %game.settings.config.surface, bots = game.settings.bots, "match started");
    let start = Instant::now();
    let mut overruns = 0u64;
    let mut last_overrun_log: Option<Instant> = None;
    let mut last_hash = (0, game.world.state_hash());
    let end_code = loop {
        let next = game.world.tick() + 1;
        let deadline = start + tick_offset(next);
        tokio::select! {
            biased;
            cmd = rx.recv() => match cmd {
                Some(Command::Shutdown) | None => break KICK_SHUTTING_DOWN,
                Some(cmd) => game.handle(cmd),
            },
            () = tokio::time::sleep_until(deadline) => {
                let late = Instant::now().saturating_duration_since(deadline);
                if late > tick_offset(1) {
                    game.metrics.tick_overruns.inc();
                    overruns += 1;
                    // One line per burst, not per late tick: a stall is followed by catch-up
                    // ticks that are all late.
                    if last_overrun_log.is_none_or(|t: Instant| t.elapsed() >= OVERRUN_LOG_EVERY) {
                        last_overrun_log = Some(Instant::now());
                        warn!(match_id = %game.settings.id, tick = next, late_ms = late.as_secs_f64() * 1e3,
                              overruns, "tick started more than a period late");
                    }
                }
                let t0 = std::time::Instant::now();
                let cpu0 = crate::metrics::thread_cpu_seconds();
                if let Some(h) = game.step() {
                    last_hash = h;
                }
                let cpu = cpu0.zip(crate::metrics::thread_cpu_seconds()).map(|(a, b)| (b - a).max(0.0));
                game.metrics.observe_tick(t0.elapsed().as_secs_f64(), cpu);
                if game.expired() {
                    break KICK_MATCH_ENDED;
                }
            }
        }
    };
    game.end(end_code, last_hash).await
}

/// At most one overrun warning per match per this long.
const OVERRUN_LOG_EVERY: Duration = Duration::from_secs(10);

/// The offset of tick `n` from the match start: exact integer nanoseconds, so that the schedule
/// never drifts (`n · 10⁹ / 60`).
fn tick_offset(n: u64) -> Duration {
    let nanos = u128::from(n) * 1_000_000_000 / u128::from(TICKS_PER_SECOND);
    Duration::from_nanos(u64::try_from(nanos).unwrap_or(u64::MAX))
}

impl Game {
    fn add_bots(&mut self) {
        let n = self.settings.bots.min(self.settings.max_players);
        for i in 0..n {
            // i < max_players ≤ 16 = MAX_PLAYERS.
            let pid = PlayerId::new(i).expect("bot slot below MAX_PLAYERS");
            if self.recorder.join(&mut self.world, pid).is_ok() {
                self.slots[usize::from(i)] = Some(Slot {
                    bot: Some(kappa_sim::bot::Bot::new(pid)),
                    token: random_bytes::<TOKEN_BYTES>(),
                    name: format!("bot {}", i + 1),
                    conn: None,
                    dropped_at: None,
                    inputs: BTreeMap::new(),
                    held: Buttons::NONE,
                    input_ack: 0,
                    late_counted: 0,
                });
            }
        }
        self.roster_dirty = n > 0;
    }

    fn handle(&mut self, cmd: Command) {
        match cmd {
            Command::Join(req) => {
                let conn = req.conn;
                let role = req.role;
                match self.join(req) {
                    Ok(()) => {}
                    Err(r) => {
                        debug!(match_id = %self.settings.id, conn, ?role, code = r.code, "join refused")
                    }
                }
            }
            Command::Input {
                conn,
                tick,
                buttons,
            } => self.input(conn, tick, &buttons),
            Command::Leave { conn } => self.leave(conn),
            Command::Shutdown => {}
        }
    }

    fn join(&mut self, req: JoinRequest) -> Result<(), Refusal> {
        let result = match req.role {
            Role::Spectator => self.join_spectator(),
            Role::Player => self.join_player(req.conn, &req.name, req.token),
        };
        match result {
            Ok((slot, token)) => {
                let welcome = self.welcome(req.role, slot, token);
                let mut phase = 0;
                if req.role == Role::Spectator {
                    self.spectators += 1;
                    phase = self.next_phase;
                    self.next_phase =
                        (self.next_phase + 1) % (SPECTATOR_BATCH as u64 * self.interval);
                }
                self.clients.insert(
                    req.conn,
                    Client {
                        role: req.role,
                        slot,
                        link: req.link,
                        phase,
                    },
                );
                self.roster_dirty = true;
                self.empty_since = None;
                self.publish_occupancy();
                info!(match_id = %self.settings.id, conn = req.conn, role = ?req.role, ?slot, "joined");
                // The session may have gone meanwhile; then its Leave follows.
                let _ = req.reply.send(Ok(Joined { welcome, slot }));
                Ok(())
            }
            Err(r) => {
                let _ = req.reply.send(Err(r.clone()));
                Err(r)
            }
        }
    }

    fn join_spectator(&mut self) -> Result<(Option<u8>, Token), Refusal> {
        let spectators = self.spectators;
        if spectators >= MAX_SPECTATORS_PER_MATCH as usize {
            return Err(Refusal {
                code: kappa_proto::consts::ERR_MATCH_FULL,
                text: "the match has no room for more spectators".into(),
            });
        }
        Ok((None, [0; TOKEN_BYTES]))
    }

    fn join_player(
        &mut self,
        conn: ConnId,
        name: &str,
        token: Option<Token>,
    ) -> Result<(Option<u8>, Token), Refusal> {
        if let Some(token) = token {
            let found = self
                .slots
                .iter()
                .position(|s| s.as_ref().is_some_and(|s| s.token == token));
            let Some(i) = found else {
                return Err(Refusal {
                    code: kappa_proto::consts::ERR_BAD_TOKEN,
                    text: "unknown or expired rejoin token".into(),
                });
            };
            // `found` indexes a slot that is Some.
            let slot = self.slots[i].as_mut().expect("found slot is occupied");
            if let Some(old) = slot.conn.replace(conn)
                && let Some(c) = self.clients.remove(&old)
            {
                kick(
                    &c.link,
                    KICK_REPLACED,
                    "your slot was rejoined from another connection",
                );
            }
            slot.dropped_at = None;
            slot.name = name.to_owned();
            let token = slot.token;
            return Ok((Some(i as u8), token));
        }
        let free = (0..usize::from(self.settings.max_players)).find(|&i| self.slots[i].is_none());
        let Some(i) = free else {
            return Err(Refusal {
                code: kappa_proto::consts::ERR_MATCH_FULL,
                text: "no free player slot".into(),
            });
        };
        // i < max_players ≤ 16 = MAX_PLAYERS.
        let pid = PlayerId::new(i as u8).expect("slot index below MAX_PLAYERS");
        if let Err(e) = self.recorder.join(&mut self.world, pid) {
            warn!(match_id = %self.settings.id, slot = i, error = %e, "world refused a free slot");
            return Err(Refusal {
                code: kappa_proto::consts::ERR_MATCH_FULL,
                text: "no free player slot".into(),
            });
        }
        let token = random_bytes::<TOKEN_BYTES>();
        self.slots[i] = Some(Slot {
            bot: None,
            token,
            name: name.to_owned(),
            conn: Some(conn),
            dropped_at: None,
            inputs: BTreeMap::new(),
            held: Buttons::NONE,
            input_ack: 0,
            late_counted: 0,
        });
        Ok((Some(i as u8), token))
    }

    fn welcome(&self, role: Role, slot: Option<u8>, token: Token) -> Bytes {
        let shapes = kappa_net::shapes();
        let shape_lists: Vec<List<'_, [i8; 2]>> = shapes
            .iter()
            .map(|s| List::from_slice(s.as_slice()))
            .collect();
        let mut options = 0;
        if self.settings.config.pvp {
            options |= kappa_proto::consts::OPTION_PVP;
        }
        if self.settings.config.friendly_fire {
            options |= kappa_proto::consts::OPTION_FRIENDLY_FIRE;
        }
        let msg = ServerMsg::Welcome(Welcome {
            version: PROTOCOL_VERSION,
            role,
            slot: slot.unwrap_or(SPECTATOR_SLOT),
            token,
            tick: wire_tick(self.world.tick()),
            surface: kappa_net::surface_code(self.settings.config.surface),
            tick_rate: TICKS_PER_SECOND as u16,
            snapshot_rate: self.settings.snapshot_rate,
            max_players: self.settings.max_players,
            options,
            constants: List::from_slice(&self.wire_constants),
            shapes: List::from_slice(&shape_lists),
        });
        // Built from in-range values: the constants are finite and the lists short.
        Bytes::from(msg.encode_vec().expect("welcome is encodable"))
    }

    fn input(&mut self, conn: ConnId, tick: u32, buttons: &[u8]) {
        let Some(slot) = self.clients.get(&conn).and_then(|c| c.slot) else {
            return;
        };
        let Some(s) = self.slots[usize::from(slot)].as_mut() else {
            return;
        };
        let now = self.world.tick();
        let newest = u64::from(tick);
        let n = buttons.len() as u64;
        for (i, &b) in buttons.iter().enumerate() {
            let Some(t) = (newest + 1 + i as u64).checked_sub(n) else {
                continue;
            };
            if t <= now {
                // Already stepped. Repeats of applied inputs are expected; an input never
                // applied arrived too late: counted once.
                if t > s.input_ack && t > s.late_counted {
                    s.late_counted = t;
                    self.metrics.inputs_late.inc();
                }
                continue;
            }
            if t > now + MAX_INPUT_LEAD_TICKS {
                continue;
            }
            s.inputs.insert(t, Buttons::from_bits_truncate(b));
        }
    }

    fn leave(&mut self, conn: ConnId) {
        let Some(c) = self.clients.remove(&conn) else {
            return;
        };
        if c.role == Role::Spectator {
            self.spectators = self.spectators.saturating_sub(1);
        }
        if let Some(slot) = c.slot
            && let Some(s) = self.slots[usize::from(slot)].as_mut()
            && s.conn == Some(conn)
        {
            s.conn = None;
            s.dropped_at = Some(Instant::now());
            s.inputs.clear();
            s.held = Buttons::NONE;
        }
        info!(match_id = %self.settings.id, conn, role = ?c.role, slot = ?c.slot, "left");
        self.roster_dirty = true;
        if self.clients.is_empty() {
            self.empty_since = Some(Instant::now());
        }
        self.publish_occupancy();
    }

    /// One tick. Returns `(tick, hash)` when a snapshot carried the state hash.
    fn step(&mut self) -> Option<(u64, u64)> {
        let tick = self.world.tick();
        self.expire_slots();
        let mut inputs = Vec::with_capacity(MAX_PLAYERS_PER_MATCH);
        let mut held = [Buttons::NONE; 16];
        for (i, s) in self.slots.iter_mut().enumerate() {
            let Some(s) = s else { continue };
            if let Some(bot) = s.bot.as_mut() {
                s.held = bot.input(&self.world).buttons;
            }
            // Entries for ticks already stepped cannot exist (input() refuses them).
            if let Some(b) = s.inputs.remove(&(tick + 1)) {
                s.held = b;
                s.input_ack = tick + 1;
            }
            held[i] = s.held;
            // i < 16 = MAX_PLAYERS.
            let player = PlayerId::new(i as u8).expect("slot index below MAX_PLAYERS");
            inputs.push(Input {
                tick,
                player,
                buttons: s.held,
            });
        }
        let events = self.recorder.step(&mut self.world, &inputs);
        self.pending_events
            .extend(events.iter().filter_map(wire_event));
        let now = self.world.tick();
        let mut hashed = None;
        // Spectators' writes put off to this tick of the interval.
        if let Some(due) = self.deferred.get_mut((now % self.interval) as usize) {
            for o in due.drain(..) {
                o.release();
            }
        }
        if now.is_multiple_of(self.interval) {
            // Events go out once per snapshot interval, just before the snapshot: one message
            // per client per interval, however busy the tick (SPEC §4.5). The roster too, when
            // it changed: while thousands of spectators join, a roster per join (or per tick)
            // to every client would be one more message and write per client each time. Both
            // travel with the snapshot, in the same write.
            let mut before = Vec::new();
            for chunk in self.pending_events.chunks(MAX_EVENTS_PER_MESSAGE) {
                let msg = ServerMsg::Events {
                    tick: wire_tick(now),
                    events: List::from_slice(chunk),
                };
                if let Ok(bytes) = msg.encode_vec() {
                    before.push(Bytes::from(bytes));
                }
            }
            self.pending_events.clear();
            if self.roster_dirty {
                self.roster_dirty = false;
                before.extend(self.roster());
            }
            self.publisher.publish(now, &self.world, &held);
            let hash = now
                .is_multiple_of(u64::from(TICKS_PER_SECOND))
                .then(|| self.world.state_hash());
            if let Some(h) = hash {
                hashed = Some((now, h));
            }
            self.send_snapshots(hash, &before);
        }
        self.publish_occupancy();
        hashed
    }

    fn send_snapshots(&mut self, hash: Option<u64>, before: &[Bytes]) {
        let mut cache: HashMap<(Option<u64>, u32), Arc<Vec<Bytes>>> = HashMap::new();
        let latest = self.publisher.latest().map(|t| t.tick);
        // The snapshot's index: a batched client completes its batch when the index plus its
        // phase ends a batch. Whatever their phase, the spectators that keep up have the same
        // baseline, the previous snapshot (queued ahead in their batch, or the last of the
        // batch they wrote), so each delta is encoded once for all of them (SPEC §4.2).
        let index = latest.unwrap_or(0) / self.interval;
        for c in self.clients.values_mut() {
            let input_ack = c
                .slot
                .and_then(|s| self.slots[usize::from(s)].as_ref())
                .map_or(0, |s| wire_tick(s.input_ack));
            let outbox = &c.link.outbox;
            let batch = outbox.batch() as u64;
            let ends = (index + c.phase / self.interval) % batch == batch - 1;
            let later = c.phase % self.interval;
            let release = ends && later == 0;
            if ends
                && later > 0
                && let Some(due) = self.deferred.get_mut(later as usize)
            {
                due.push(outbox.clone());
            }
            // The baseline: the newest snapshot known to reach the client before this one —
            // the one queued just ahead of it, else the last one the writer took (TCP delivers
            // in order) or the last acknowledged; a keyframe when it asked for one or the
            // baseline left the history.
            let plan = outbox.plan();
            let known = match plan {
                Plan::Chain(t) => t,
                Plan::Append | Plan::Replace => outbox
                    .sent
                    .load(Ordering::Acquire)
                    .max(outbox.acked.load(Ordering::Acquire)),
            };
            let wants_keyframe = outbox.wants_keyframe.swap(false, Ordering::AcqRel);
            let baseline = (known != 0).then_some(known).filter(|b| {
                !wants_keyframe && Some(*b) != latest && self.publisher.table_at(*b).is_some()
            });
            let parts = cache.entry((baseline, input_ack)).or_insert_with(|| {
                match self.publisher.encode(baseline, hash, input_ack) {
                    Ok(parts) => Arc::new(parts.into_iter().map(Bytes::from).collect()),
                    Err(e) => {
                        warn!(error = %e, "snapshot encoding failed");
                        Arc::new(Vec::new())
                    }
                }
            });
            if parts.is_empty() {
                let queued = outbox.push_controls(before, release);
                self.metrics.bytes_out.inc_by(queued);
                continue;
            }
            let bytes: u64 = parts.iter().map(|p| p.len() as u64).sum();
            let (queued, dropped) = outbox.offer(
                before,
                SnapshotSlot {
                    tick: latest.unwrap_or(0),
                    parts: parts.clone(),
                },
                plan,
                release,
            );
            self.metrics.bytes_out.inc_by(bytes + queued);
            // A whole batch was never taken: the writer is stuck in a send (a client that
            // stopped reading), and the newer snapshot replaces the older ones.
            if dropped > 0 {
                self.metrics.snapshots_dropped.inc_by(dropped);
            }
        }
    }

    /// The encoded `Roster`.
    fn roster(&self) -> Option<Bytes> {
        let spectators = self.spectators;
        let entries: Vec<RosterEntry<'_>> = self
            .slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                s.as_ref().map(|s| RosterEntry {
                    slot: i as u8,
                    connected: s.conn.is_some() || s.bot.is_some(),
                    name: &s.name,
                })
            })
            .collect();
        let msg = ServerMsg::Roster {
            spectators: u16::try_from(spectators).unwrap_or(u16::MAX),
            players: List::from_slice(&entries),
        };
        match msg.encode_vec() {
            Ok(b) => Some(Bytes::from(b)),
            Err(e) => {
                warn!(error = %e, "roster encoding failed");
                None
            }
        }
    }

    /// Free the slots whose grace period is over (their ship leaves the world).
    fn expire_slots(&mut self) {
        let grace = Duration::from_secs(u64::from(REJOIN_GRACE_SECONDS));
        for i in 0..self.slots.len() {
            let expired = self.slots[i]
                .as_ref()
                .and_then(|s| s.dropped_at)
                .is_some_and(|t| t.elapsed() >= grace);
            if expired {
                self.slots[i] = None;
                // i < 16.
                let pid = PlayerId::new(i as u8).expect("slot index below MAX_PLAYERS");
                if let Err(e) = self.recorder.leave(&mut self.world, pid) {
                    warn!(match_id = %self.settings.id, slot = i, error = %e, "leave failed");
                }
                self.roster_dirty = true;
                info!(match_id = %self.settings.id, slot = i, "slot freed after the rejoin grace");
            }
        }
    }

    fn expired(&self) -> bool {
        self.empty_since
            .is_some_and(|t| t.elapsed() >= self.settings.empty_timeout)
    }

    fn publish_occupancy(&self) {
        let players = self
            .slots
            .iter()
            .flatten()
            .filter(|s| s.conn.is_some() || s.bot.is_some())
            .count();
        let spectators = self.spectators;
        // Never poisoned: writers only store three integers.
        let mut o = self.occupancy.lock().unwrap_or_else(|e| e.into_inner());
        *o = Occupancy {
            players: u32::try_from(players).unwrap_or(u32::MAX),
            spectators: u32::try_from(spectators).unwrap_or(u32::MAX),
            tick: self.world.tick(),
        };
    }

    async fn end(self, code: u16, last_hash: (u64, u64)) -> Option<(PathBuf, u64, u64)> {
        let text = if code == KICK_SHUTTING_DOWN {
            "the server is shutting down"
        } else {
            "the match is over"
        };
        for c in self.clients.values() {
            kick(&c.link, code, text);
        }
        let final_tick = self.world.tick();
        let final_hash = self.world.state_hash();
        let replay = self.recorder.finish();
        let path = self.settings.data_dir.join(format!(
            "{}-{}-{}.kreplay",
            self.settings.id, self.settings.config.surface, self.settings.seed
        ));
        let bytes = replay.to_bytes();
        let write = async {
            tokio::fs::create_dir_all(&self.settings.data_dir).await?;
            tokio::fs::write(&path, &bytes).await
        };
        match write.await {
            Ok(()) => {
                self.metrics.replays_written.inc();
                info!(match_id = %self.settings.id, path = %path.display(), ticks = final_tick,
                      hash = format!("{final_hash:016x}"), last_snapshot_hash = format!("{:016x}", last_hash.1),
                      last_snapshot_hash_tick = last_hash.0, "match ended, replay written");
                Some((path, final_tick, final_hash))
            }
            Err(e) => {
                warn!(match_id = %self.settings.id, path = %path.display(), error = %e, "replay not written");
                None
            }
        }
    }
}

/// Kick a client: its writer sends the `Kick`, then closes.
pub fn kick(link: &ClientLink, code: u16, text: &str) {
    match (ServerMsg::Kick { code, text }).encode_vec() {
        Ok(b) => link.closer.close_with(Bytes::from(b)),
        Err(_) => link.closer.close(),
    }
}

/// Ticks on the wire are u32 (2.2 years at 60 Hz).
fn wire_tick(t: u64) -> u32 {
    u32::try_from(t).unwrap_or(u32::MAX)
}

fn wire_event(e: &Event) -> Option<kappa_proto::msg::Event> {
    use kappa_proto::msg::{EntityKind as K, Event as W};
    Some(match *e {
        Event::Spawned { id, kind, .. } => W::Spawn {
            id: id.0,
            kind: match kind {
                kappa_sim::EntityKind::Ship => K::Ship,
                kappa_sim::EntityKind::Rock(_) => K::Rock,
                kappa_sim::EntityKind::Bullet => K::Bullet,
            },
        },
        Event::Destroyed { id, .. } => W::Destroy { id: id.0 },
        Event::Split { parent, children } => W::Split {
            parent: parent.0,
            a: children[0].0,
            b: children[1].0,
        },
        Event::Died { player, killer, .. } => W::Death {
            slot: player.get(),
            by: match killer {
                kappa_sim::Killer::Bullet { owner, .. } => owner.get(),
                // Rammed a rock or a ship: no shooter to credit.
                kappa_sim::Killer::Rock(_) | kappa_sim::Killer::Ship(_) => {
                    kappa_proto::consts::DEATH_BY_ROCK
                }
            },
        },
        Event::Scored { player, total, .. } => W::Score {
            slot: player.get(),
            score: total,
        },
        Event::WaveStarted { wave } => W::Wave {
            number: u16::try_from(wave).unwrap_or(u16::MAX),
        },
        Event::PlayerJoined { .. } | Event::PlayerLeft { .. } => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use futures_util::FutureExt;

    fn snap(tick: u64) -> SnapshotSlot {
        SnapshotSlot {
            tick,
            parts: Arc::new(vec![Bytes::from(vec![tick as u8])]),
        }
    }

    /// (control messages ahead, tick) per snapshot of a take.
    type Taken = Vec<(usize, u64)>;

    /// What one take hands the writer: the snapshots and the control messages; `None` when
    /// nothing is ready.
    fn take_now(o: &Outbox) -> Option<(Taken, Vec<Bytes>)> {
        let mut p = Pending::default();
        o.take(&mut p).now_or_never()?;
        let snaps = p.snapshots.iter().map(|(a, s)| (*a, s.tick)).collect();
        Some((snaps, p.control.drain(..).collect()))
    }

    /// Offer as the match does: plan, then offer; returns the plan and the drops.
    fn offer(o: &Outbox, tick: u64, control: &[Bytes], release: bool) -> (Plan, u64) {
        let plan = o.plan();
        let (_, dropped) = o.offer(control, snap(tick), plan, release);
        (plan, dropped)
    }

    #[test]
    fn a_spectator_gets_pairs_each_snapshot_after_its_events() {
        let o = Outbox::new(2);
        let ev = |t: u8| Bytes::from(vec![0x83, t]);
        assert_eq!(offer(&o, 2, &[ev(2)], false), (Plan::Append, 0));
        assert!(take_now(&o).is_none(), "half a batch waits");
        // A pong between the two rides with the pair, and does not wake the writer.
        assert!(o.push_control(Bytes::from_static(&[0x84])));
        assert!(take_now(&o).is_none());
        assert_eq!(offer(&o, 4, &[ev(4)], true), (Plan::Chain(2), 0));
        let (snaps, control) = take_now(&o).expect("a whole batch");
        assert_eq!(snaps, vec![(1, 2), (3, 4)]);
        assert_eq!(control.len(), 3);
        assert_eq!(o.sent.load(Ordering::Acquire), 4);
        // The next pair starts from what was taken.
        assert_eq!(offer(&o, 6, &[], false), (Plan::Append, 0));
        assert!(take_now(&o).is_none());
    }

    #[test]
    fn a_late_writer_loses_nothing_a_stuck_one_whole_batches_never_a_baseline() {
        let o = Outbox::new(2);
        offer(&o, 2, &[], false);
        offer(&o, 4, &[], true);
        // Not taken before the next snapshots: up to OUTBOX_BATCHES batches wait, each chained
        // on the one before, and a writer that comes late takes them all.
        assert_eq!(OUTBOX_BATCHES, 2, "this test counts two batches");
        assert_eq!(offer(&o, 6, &[], false), (Plan::Chain(4), 0));
        assert_eq!(offer(&o, 8, &[], true), (Plan::Chain(6), 0));
        // Still not taken: the next snapshot replaces them (encoded against `sent`, 0 here).
        assert_eq!(offer(&o, 10, &[], false), (Plan::Replace, 4));
        assert!(
            take_now(&o).is_none(),
            "the new snapshot starts a new batch"
        );
        assert_eq!(offer(&o, 12, &[], true), (Plan::Chain(10), 0));
        assert_eq!(take_now(&o).expect("batch").0, vec![(0, 10), (0, 12)]);
        // Late by less than a batch: everything arrives, in one write.
        offer(&o, 14, &[], false);
        offer(&o, 16, &[], true);
        assert_eq!(offer(&o, 18, &[], false), (Plan::Chain(16), 0));
        assert_eq!(
            take_now(&o).expect("late batch").0,
            vec![(0, 14), (0, 16), (0, 18)]
        );
    }

    #[test]
    fn a_plan_stays_valid_when_the_writer_takes_meanwhile() {
        // A lone keyframe completed a batch (a spectator that joined on a batch's last
        // snapshot); the next snapshot chains on it, and the writer takes the keyframe before
        // the offer: the chained one goes alone after it.
        let o = Outbox::new(2);
        offer(&o, 4, &[], true);
        let plan = o.plan();
        assert_eq!(plan, Plan::Chain(4));
        assert_eq!(take_now(&o).expect("keyframe").0, vec![(0, 4)]);
        assert_eq!(o.offer(&[], snap(6), plan, false), (0, 0));
        assert!(take_now(&o).is_none());
        assert_eq!(offer(&o, 8, &[], true), (Plan::Chain(6), 0));
        assert_eq!(take_now(&o).expect("pair").0, vec![(0, 6), (0, 8)]);
        // A Replace whose batches were taken meanwhile drops nothing.
        for (tick, release) in [(10, false), (12, true), (14, false), (16, true)] {
            offer(&o, tick, &[], release);
        }
        let plan = o.plan();
        assert_eq!(plan, Plan::Replace);
        assert_eq!(
            take_now(&o).expect("two batches").0,
            vec![(0, 10), (0, 12), (0, 14), (0, 16)]
        );
        assert_eq!(o.offer(&[], snap(18), plan, false), (0, 0));
        assert_eq!(o.sent.load(Ordering::Acquire), 16);
    }

    #[test]
    fn a_put_off_batch_waits_for_its_release() {
        let o = Outbox::new(3);
        for tick in [2, 4, 6] {
            offer(&o, tick, &[], false);
        }
        assert!(take_now(&o).is_none(), "a whole batch waits for its tick");
        o.release();
        assert_eq!(
            take_now(&o).expect("released").0,
            vec![(0, 2), (0, 4), (0, 6)]
        );
        o.release();
        assert!(take_now(&o).is_none(), "nothing pending, nothing to take");
    }

    #[test]
    fn a_player_gets_every_snapshot_and_pong_at_once() {
        let o = Outbox::new(1);
        assert_eq!(offer(&o, 2, &[], true), (Plan::Append, 0));
        assert_eq!(take_now(&o).expect("snapshot").0, vec![(0, 2)]);
        assert!(o.push_control(Bytes::from_static(&[0x84])));
        assert_eq!(take_now(&o).expect("pong").1.len(), 1);
        offer(&o, 4, &[], true);
        // Not taken in time: the next one waits with it, the one after replaces both.
        assert_eq!(offer(&o, 6, &[], true), (Plan::Chain(4), 0));
        assert_eq!(offer(&o, 8, &[], true), (Plan::Replace, 2));
        assert_eq!(take_now(&o).expect("snapshot").0, vec![(0, 8)]);
    }
}
