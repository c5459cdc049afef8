//! One match's rules, sans IO: a [`Game`] owns the `World`, its recorder and the reference
//! publisher, and is driven from outside. It reads no clock, opens no socket, spawns no task
//! and writes no file: the time is an argument (`now`), inputs are method calls, and what it
//! sends goes into each client's [`Outbox`] (in-memory mailboxes that tests read directly); at
//! the end it returns the replay for the caller to store. The tokio loop that steps it at
//! 60 Hz is the match task (`match_task`, above this module).
//!
//! - this file: [`MatchSettings`], the [`Game`] state, its tick ([`Game::step`]), the
//!   empty-match timeout ([`Game::expired`]), the lobby counts, the replay's bytes as they
//!   are made ([`Game::take_replay_bytes`]) and the end ([`Game::finish`]).
//! - `players.rs`: joins (players, spectators, rejoin by token), inputs (late, early), leaves,
//!   the rejoin grace, house bots.
//! - `fanout.rs`: every client's snapshot of an interval: baselines, spectator batches and
//!   their write phases (SPEC §4.2).
//! - `wire.rs`: the messages the match builds (Welcome, Roster, Events).
//! - `leaders.rs`: the lobby's leaderboard of the match (top round scores and names).
//! - `livelog.rs`: the spectators' input log with the draw keys and hashes (MatchLog, SPEC
//!   §4.6), so that a browser can re-simulate the live match.
//! - `mirror.rs`: the host's spectator delay: the lagged copy of the world that delayed
//!   spectators watch (SPEC §4.7), and its tick ([`Game::step_mirror`]).

mod fanout;
mod leaders;
mod livelog;
#[cfg(test)]
mod livelog_tests;
mod mirror;
#[cfg(test)]
mod mirror_tests;
mod players;
#[cfg(test)]
mod tests;
mod wire;

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use kappa_net::Publisher;
use kappa_proto::consts::{KICK_SHUTTING_DOWN, MAX_PLAYERS_PER_MATCH};
use kappa_proto::msg::{Role, Token};
use kappa_sim::config::TICKS_PER_SECOND;
use kappa_sim::{Buttons, Input, MatchConfig, PlayerId, Recorder, World};

use crate::command::ConnId;
use crate::mailbox::{ClientLink, Outbox, kick};
use crate::metrics::Metrics;
pub use leaders::{LEADERS, Leader};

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
    /// How far behind the live match spectators watch it, seconds (0: live; the host's
    /// option, at most [`crate::options::MAX_SPECTATOR_DELAY_SECONDS`]).
    pub spectator_delay_seconds: u32,
}

/// One connected client as the match knows it.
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
    /// Messages for this client alone, sent once ahead of the next interval's events: the
    /// results of the round that ended, for a client that joined during the results phase.
    catch_up: Vec<bytes::Bytes>,
}

/// One player slot: a connected player, a dropped one within its rejoin grace, or a bot.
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

impl Slot {
    /// A fresh slot with no inputs yet.
    fn new(
        token: Token,
        name: String,
        conn: Option<ConnId>,
        bot: Option<kappa_sim::bot::Bot>,
    ) -> Self {
        Self {
            bot,
            token,
            name,
            conn,
            dropped_at: None,
            inputs: BTreeMap::new(),
            held: Buttons::NONE,
            input_ack: 0,
            late_counted: 0,
        }
    }
}

/// What a match publishes for the lobby (see [`Game::occupancy`]): counts, the tick and the
/// leaderboard. Cloning it copies integers and one `Arc`.
#[derive(Clone, Debug, Default)]
pub struct Occupancy {
    /// Connected players.
    pub players: u32,
    /// Connected spectators.
    pub spectators: u32,
    /// The match's current tick.
    pub tick: u64,
    /// The tick spectators watch (`tick` less the spectator delay; `tick` without one): their
    /// Pong's.
    pub spectator_tick: u64,
    /// Ticks until a delayed match starts for its spectators (0 once it has, or undelayed).
    pub spectator_wait_ticks: u64,
    /// The round's best scores, best first (at most [`LEADERS`]; scores above 0 only).
    pub leaders: Arc<[Leader]>,
}

/// What a finished match leaves: the last bytes of its replay and the state it ended in.
#[derive(Debug)]
pub struct Ending {
    /// Where the replay belongs (`<data_dir>/<id>.kreplay`).
    pub path: PathBuf,
    /// The replay's bytes not yet taken with [`Game::take_replay_bytes`]: its last frames and
    /// its end frame (the whole file if none were taken).
    pub replay: Vec<u8>,
    /// The last tick.
    pub tick: u64,
    /// `World::state_hash()` at that tick (what `kappa-sim replay` of the file prints).
    pub hash: u64,
    /// The players at the end, by slot: name and score.
    pub players: Vec<(String, u32)>,
    /// The round in progress at the end (rounds started).
    pub rounds: u32,
}

/// One match's state (see the module map).
pub struct Game {
    settings: MatchSettings,
    world: World,
    recorder: Recorder,
    publisher: Publisher,
    /// Ticks per snapshot (2 at 30 Hz).
    interval: u64,
    clients: HashMap<ConnId, Client>,
    /// How many of `clients` are spectators (counted per tick otherwise: thousands of them).
    spectators: usize,
    slots: [Option<Slot>; MAX_PLAYERS_PER_MATCH],
    metrics: Metrics,
    roster_dirty: bool,
    /// Events since the last snapshot, sent with the next one.
    pending_events: Vec<kappa_proto::msg::Event>,
    /// The wire events of the last round's results (`RoundEnded`, then its `Standing`s) while
    /// its results phase lasts, for clients joining during it; empty while a round is played.
    results: Vec<kappa_proto::msg::Event>,
    /// Since when nobody is connected (`None`: someone is).
    empty_since: Option<Instant>,
    /// The phase of the next spectator to join.
    next_phase: u64,
    /// The outboxes to release `k` ticks after a snapshot, `k` in `1..interval`: spectators
    /// whose batch ended on it and whose write the phase puts off (index `k`; 0 unused).
    deferred: Vec<Vec<Arc<Outbox>>>,
    /// The leaderboard, updated every tick (see `leaders.rs`).
    board: leaders::Board,
    /// Its lines as last built.
    leaders: Arc<[Leader]>,
    /// The spectators' input log (of the mirror's world in a delayed match).
    live_log: livelog::LiveLog,
    /// The world delayed spectators watch (`None`: no spectator delay).
    mirror: Option<mirror::Mirror>,
}

impl Game {
    /// A new match at tick 0, created at `now` (the empty-match timeout runs from here until
    /// someone joins), with its house bots in the first slots.
    #[must_use]
    pub fn new(settings: MatchSettings, metrics: Metrics, now: Instant) -> Self {
        let world = World::new(settings.config, settings.seed);
        let settings_config = settings.config;
        // A fresh world has no players, entities or ticks yet.
        let recorder = Recorder::start(&world).expect("a fresh world can be recorded");
        let interval =
            u64::from(TICKS_PER_SECOND / u32::from(settings.snapshot_rate.max(1))).max(1);
        let delay = mirror::delay_ticks(settings.spectator_delay_seconds);
        let mirror = (delay > 0)
            .then(|| mirror::Mirror::new(settings.config, settings.seed, delay, interval));
        let mut game = Self {
            publisher: Publisher::new(settings.config.surface, interval),
            interval,
            settings,
            world,
            recorder,
            clients: HashMap::new(),
            spectators: 0,
            slots: Default::default(),
            metrics,
            roster_dirty: false,
            pending_events: Vec::new(),
            results: Vec::new(),
            empty_since: Some(now),
            next_phase: 0,
            deferred: vec![Vec::new(); usize::try_from(interval).unwrap_or(1)],
            board: leaders::Board::default(),
            leaders: Arc::from([]),
            live_log: livelog::LiveLog::new(&settings_config),
            mirror,
        };
        game.add_bots();
        game
    }

    /// The settings it was created with.
    #[must_use]
    pub fn settings(&self) -> &MatchSettings {
        &self.settings
    }

    /// The world's current tick.
    #[must_use]
    pub fn tick(&self) -> u64 {
        self.world.tick()
    }

    /// The world's state hash now.
    #[must_use]
    pub fn state_hash(&self) -> u64 {
        self.world.state_hash()
    }

    /// One tick at `now`: free the slots whose rejoin grace is over, apply each slot's input
    /// for the tick, step the world and, on a snapshot tick, queue every client's snapshot
    /// after the interval's events and roster (spectators' put-off batches are released on
    /// their tick). Returns `(tick, hash)` when a snapshot carried the state hash (once a
    /// second).
    pub fn step(&mut self, now: Instant) -> Option<(u64, u64)> {
        let tick = self.world.tick();
        self.expire_slots(now);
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
        self.recorder.step(&mut self.world, &inputs);
        let events = self.world.events();
        let delayed = self.mirror.is_some();
        if !delayed {
            self.live_log
                .note_step(tick, events, &inputs, self.world.drawn_keys());
        }
        for e in events.iter().filter_map(wire::wire_event) {
            wire::note_results(&mut self.results, &e);
            self.pending_events.push(e);
        }
        let now_tick = self.world.tick();
        let mut hashed = None;
        if !delayed {
            // A delayed match's board comes from the mirror (the lobby shows no live score).
            self.update_leaders();
            self.release_deferred(now_tick);
        }
        if now_tick.is_multiple_of(self.interval) {
            // Events go out once per snapshot interval, just before the snapshot: one message
            // per client per interval, however busy the tick (SPEC §4.5). The roster too, when
            // it changed: while thousands of spectators join, a roster per join (or per tick)
            // to every client would be one more message and write per client each time. Both
            // travel with the snapshot, in the same write.
            let mut before = self.events_messages(now_tick);
            self.pending_events.clear();
            if self.roster_dirty {
                self.roster_dirty = false;
                before.extend(self.roster());
                if let Some(m) = self.mirror.as_mut() {
                    m.roster_dirty = true;
                }
            }
            self.publisher.publish(now_tick, &self.world, &held);
            let hash = now_tick
                .is_multiple_of(u64::from(TICKS_PER_SECOND))
                .then(|| self.world.state_hash());
            if let Some(h) = hash {
                hashed = Some((now_tick, h));
                match self.mirror.as_mut() {
                    Some(m) => m.note_live_hash(now_tick, h),
                    None => self.live_log.note_hash(now_tick, h),
                }
            }
            let audience = if delayed {
                fanout::Audience::Players
            } else {
                fanout::Audience::All
            };
            self.send_snapshots(audience, hash, &before);
        }
        if delayed {
            self.step_mirror(&inputs);
        } else if now_tick.is_multiple_of(livelog::LOG_INTERVAL_TICKS) && self.spectators > 0 {
            self.send_match_log();
        }
        hashed
    }

    /// Release the spectators' writes put off to this tick (`tick`, the tick they watch) of
    /// the interval.
    fn release_deferred(&mut self, tick: u64) {
        if let Some(due) = self.deferred.get_mut((tick % self.interval) as usize) {
            for o in due.drain(..) {
                o.release();
            }
        }
    }

    /// The replay's bytes made since the last call (the header, then a frame a second): the
    /// caller appends them to the file.
    pub fn take_replay_bytes(&mut self) -> Vec<u8> {
        self.recorder.take_bytes()
    }

    /// Whether the match is over at `now`: nobody has been connected for the settings'
    /// `empty_timeout` (house bots do not count).
    #[must_use]
    pub fn expired(&self, now: Instant) -> bool {
        self.empty_since
            .is_some_and(|t| now.saturating_duration_since(t) >= self.settings.empty_timeout)
    }

    /// The leaderboard from the world's round scores and the slots' names.
    fn update_leaders(&mut self) {
        let key = leaders::top(self.world.players().map(|p| (p.id.index(), p.score)));
        let slots = &self.slots;
        self.leaders = self.board.update(key, |i| {
            slots
                .get(i)
                .and_then(Option::as_ref)
                .map_or("player", |s| s.name.as_str())
        });
    }

    /// What the lobby shows: connected players (and bots), spectators, the tick, the
    /// leaderboard.
    #[must_use]
    pub fn occupancy(&self) -> Occupancy {
        let players = self
            .slots
            .iter()
            .flatten()
            .filter(|s| s.conn.is_some() || s.bot.is_some())
            .count();
        Occupancy {
            players: u32::try_from(players).unwrap_or(u32::MAX),
            spectators: u32::try_from(self.spectators).unwrap_or(u32::MAX),
            tick: self.world.tick(),
            spectator_tick: self.mirror.as_ref().map_or(self.world.tick(), |m| m.tick()),
            spectator_wait_ticks: self.mirror.as_ref().map_or(0, |m| m.ticks_to_start()),
            leaders: self.leaders.clone(),
        }
    }

    /// End the match: kick every client with `code` (`KICK_SHUTTING_DOWN` or
    /// `KICK_MATCH_ENDED`) and return the replay and the final state.
    #[must_use]
    pub fn finish(self, code: u16) -> Ending {
        let text = if code == KICK_SHUTTING_DOWN {
            "the server is shutting down"
        } else {
            "the match is over"
        };
        for c in self.clients.values() {
            kick(&c.link, code, text);
        }
        let tick = self.world.tick();
        let hash = self.world.state_hash();
        let path = crate::replays::replay_path(&self.settings.data_dir, &self.settings.id);
        let players = self
            .world
            .players()
            .map(|p| {
                let name = self.slots[p.id.index()]
                    .as_ref()
                    .map_or_else(|| format!("player {}", p.id.get() + 1), |s| s.name.clone());
                (name, p.score)
            })
            .collect();
        let rounds = self.world.round().number;
        let mut recorder = self.recorder;
        recorder.end(&self.world);
        Ending {
            path,
            replay: recorder.take_bytes(),
            tick,
            hash,
            players,
            rounds,
        }
    }
}
