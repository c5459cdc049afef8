//! [`Engine`]: one opened replay. At open it re-runs the whole match once (the scan): a
//! [`Playback`] checkpoint every [`CHECKPOINT_TICKS`], the timeline's [`Marker`]s and the check
//! of every hash the replay recorded. Afterwards it steps and seeks (from the checkpoint at or
//! before the target: at most one interval re-simulated) and queues what a spectator of the
//! live match would have received: a `Welcome`, a `Roster` and a keyframe after an open or a
//! seek, then per snapshot interval the `Events` of its ticks (and a `Roster` when players
//! joined or left) and a `Snapshot` delta, encoded by
//! `kappa_net::messages` and `kappa_net::Publisher` as the server encodes them.
//!
//! A spectator's live log ("KLIVELOG", [`kappa_sim::livelog`]) opens the same way
//! ([`Engine::open_live`]): a seedless world that reveals each logged key before the tick that
//! drew it, the logged hashes checked. [`Engine::extend`] takes the log again with more ticks
//! (it must extend the one held) and scans on from where the last scan stopped, so the
//! checkpoints, markers and checks grow with the match and the playback can run on into the
//! new ticks.

use kappa_net::Publisher;
use kappa_net::messages::{WelcomeFor, events_messages, welcome, wire_event};
use kappa_proto::consts::DEFAULT_SNAPSHOT_RATE;
use kappa_proto::list::List;
use kappa_proto::msg::{self, Role, RosterEntry, ServerMsg};
use kappa_sim::config::{MAX_PLAYERS, TICKS_PER_SECOND};
use kappa_sim::livelog::{self, LiveLog};
use kappa_sim::replay::parse;
use kappa_sim::{Buttons, Event, Playback, Replay, RevealedKey};

/// A checkpoint every 5 s of match time: a seek re-simulates at most this many ticks.
pub const CHECKPOINT_TICKS: u64 = 5 * TICKS_PER_SECOND as u64;

/// What a timeline marker marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerKind {
    /// A ship was destroyed (`a`: its player's slot, `b`: the shooter's slot or 255).
    Kill,
    /// A wave began (`a`: its number).
    Wave,
    /// A round began (`a`: its number).
    RoundStart,
    /// A round ended (`a`: its number, `b`: the winner's slot or 255).
    RoundEnd,
}

impl MarkerKind {
    /// The name in the info JSON.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Kill => "kill",
            Self::Wave => "wave",
            Self::RoundStart => "round-start",
            Self::RoundEnd => "round-end",
        }
    }
}

/// One point of interest on the timeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Marker {
    /// The tick after whose step it happened.
    pub tick: u64,
    /// What happened.
    pub kind: MarkerKind,
    /// See [`MarkerKind`].
    pub a: u32,
    /// See [`MarkerKind`].
    pub b: u32,
}

/// The check of the replay's recorded hashes against this re-run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Verification {
    /// Recorded hashes compared.
    pub checks: u32,
    /// The first tick whose hash differs (`None`: all equal).
    pub first_mismatch: Option<u64>,
}

/// One opened replay (see the module map).
#[derive(Debug)]
pub struct Engine {
    replay: Replay,
    /// A live log's keys (tick order), revealed by the playbacks; empty for a replay.
    keys: Vec<RevealedKey>,
    /// The live log as opened or last extended (`None`: a replay file).
    live: Option<LiveLog>,
    /// Where the scan stopped (the end of the log so far) and its next recorded hash: a live
    /// log's scan goes on from here when it is extended.
    scanned: Option<(Playback, usize)>,
    playback: Playback,
    /// `checkpoints[k]`: the playback at tick `k × CHECKPOINT_TICKS`.
    checkpoints: Vec<Playback>,
    markers: Vec<Marker>,
    verification: Verification,
    /// `(tick, hash after that many steps)` as the server recorded them, tick order, without
    /// a complete replay's final hash (checked after the records past the last step).
    recorded: Vec<(u64, u64)>,
    /// A complete replay's final hash.
    final_hash: Option<u64>,
    publisher: Publisher,
    interval: u64,
    /// The snapshot tick last encoded since the open or seek (`None`: the next is a keyframe).
    baseline: Option<u64>,
    /// Wire events since the last snapshot.
    pending: Vec<msg::Event>,
    /// Encoded messages not yet taken, in order.
    queue: Vec<Vec<u8>>,
    /// The players changed since the last `Roster` (sent with the next snapshot).
    roster_dirty: bool,
}

/// Why a replay cannot be opened.
#[derive(Debug)]
pub struct OpenError(pub String);

impl Engine {
    /// Parse `bytes`, scan the whole match (checkpoints, markers, hash checks) and stand at
    /// tick 0 with its `Welcome` and first keyframe queued.
    ///
    /// # Errors
    /// An unreadable replay, with the parser's reason.
    pub fn open(bytes: &[u8]) -> Result<Self, OpenError> {
        let replay = parse(bytes).map_err(|e| OpenError(e.to_string()))?;
        let start = Playback::start(&replay).map_err(|e| OpenError(e.to_string()))?;
        Ok(Self::begin(replay, Vec::new(), None, start))
    }

    /// [`Engine::open`] for a spectator's live log (the client's "KLIVELOG" bytes): re-run
    /// from its revealed keys alone, its logged hashes checked.
    ///
    /// # Errors
    /// An unreadable log, with the parser's reason, or a config that makes no world.
    pub fn open_live(bytes: &[u8]) -> Result<Self, OpenError> {
        let log = livelog::parse(bytes).map_err(|e| OpenError(e.to_string()))?;
        let start = Playback::start_revealed(log.config).map_err(|e| OpenError(e.to_string()))?;
        Ok(Self::begin(
            log.replay(),
            log.keys.clone(),
            Some(log),
            start,
        ))
    }

    /// Take a live log again with more ticks (the client's whole "KLIVELOG" bytes so far):
    /// the scan goes on from the old end; the playback stays where it is. Returns the ticks
    /// now covered.
    ///
    /// # Errors
    /// Not a live engine, unreadable bytes, or a log that does not extend the one held.
    pub fn extend(&mut self, bytes: &[u8]) -> Result<u64, OpenError> {
        let Some(old) = &self.live else {
            return Err(OpenError(
                "not a live log: a replay file cannot grow".into(),
            ));
        };
        let log = livelog::parse(bytes).map_err(|e| OpenError(e.to_string()))?;
        if !log.extends(old) {
            return Err(OpenError(
                "this live log does not extend the one open (another match?)".into(),
            ));
        }
        self.replay.ticks = log.to;
        self.replay.records.clone_from(&log.records);
        self.replay.hashes.clone_from(&log.hashes);
        self.recorded.clone_from(&log.hashes);
        self.keys.clone_from(&log.keys);
        self.live = Some(log);
        if let Some((p, next)) = self.scanned.take() {
            self.scan(p, next);
        }
        Ok(self.replay.ticks)
    }

    /// Whether this engine re-runs a live log.
    #[must_use]
    pub fn is_live(&self) -> bool {
        self.live.is_some()
    }

    fn begin(
        replay: Replay,
        keys: Vec<RevealedKey>,
        live: Option<LiveLog>,
        start: Playback,
    ) -> Self {
        let (recorded, final_hash) = match (replay.complete, replay.hashes.split_last()) {
            (true, Some((last, rest))) => (rest.to_vec(), Some(last.1)),
            _ => (replay.hashes.clone(), None),
        };
        let interval = u64::from(TICKS_PER_SECOND / u32::from(DEFAULT_SNAPSHOT_RATE));
        let mut engine = Self {
            publisher: Publisher::new(replay.config.surface, interval),
            keys,
            live,
            scanned: None,
            playback: start.clone(),
            checkpoints: Vec::new(),
            markers: Vec::new(),
            verification: Verification::default(),
            recorded,
            final_hash,
            interval,
            baseline: None,
            pending: Vec::new(),
            queue: Vec::new(),
            roster_dirty: false,
            replay,
        };
        engine.scan(start, 0);
        engine.restart();
        engine
    }

    /// The re-run at open (and on from the old end after [`Engine::extend`]): checkpoints,
    /// markers and the check of every recorded hash from `next_hash` on.
    fn scan(&mut self, mut p: Playback, mut next_hash: usize) {
        loop {
            let tick = p.world().tick();
            if tick.is_multiple_of(CHECKPOINT_TICKS)
                && self.checkpoints.len() as u64 * CHECKPOINT_TICKS == tick
            {
                self.checkpoints.push(p.clone());
            }
            while let Some(&(t, h)) = self.recorded.get(next_hash).filter(|r| r.0 <= tick) {
                next_hash += 1;
                if t == tick {
                    self.verification.checks += 1;
                    if h != p.world().state_hash() && self.verification.first_mismatch.is_none() {
                        self.verification.first_mismatch = Some(t);
                    }
                }
            }
            let Some(events) = p.step_keyed(&self.replay, &self.keys) else {
                break;
            };
            let at = tick + 1;
            self.markers
                .extend(events.iter().filter_map(|e| marker(at, e)));
        }
        if let Some(h) = self.final_hash {
            self.verification.checks += 1;
            if h != p.world().state_hash() && self.verification.first_mismatch.is_none() {
                self.verification.first_mismatch = Some(p.world().tick());
            }
        }
        // A world that lacked a key cannot go on: its state is not the match's.
        if let Some(f) = p.world().fault() {
            self.verification.first_mismatch.get_or_insert(f.tick);
        } else if self.live.is_some() {
            self.scanned = Some((p, next_hash));
        }
    }

    /// Queue the `Welcome` and a keyframe of the current state, as a spectator who joins now
    /// gets them (after an open or a seek).
    fn restart(&mut self) {
        let tick = self.playback.world().tick();
        self.publisher = Publisher::new(self.replay.config.surface, self.interval);
        self.baseline = None;
        self.pending.clear();
        self.queue.clear();
        let w = WelcomeFor {
            role: Role::Spectator,
            slot: None,
            token: [0; 16],
            tick,
            snapshot_rate: DEFAULT_SNAPSHOT_RATE,
            max_players: MAX_PLAYERS,
        };
        // Encodable by construction: the config parsed, the constants are finite.
        if let Ok(m) = welcome(&self.replay.config, &w) {
            self.queue.push(m);
        }
        self.roster_dirty = true;
        self.snapshot();
    }

    /// Publish the current tick and queue the interval's events and its snapshot.
    fn snapshot(&mut self) {
        let tick = self.playback.world().tick();
        if let Ok(parts) = events_messages(&self.pending, tick) {
            self.queue.extend(parts);
        }
        self.pending.clear();
        if std::mem::take(&mut self.roster_dirty) {
            self.queue.extend(self.roster());
        }
        let held: [Buttons; MAX_PLAYERS as usize] = *self.playback.held();
        self.publisher.publish(tick, self.playback.world(), &held);
        // The state hash rides on one snapshot a second, as on the server.
        let hash = tick
            .is_multiple_of(u64::from(TICKS_PER_SECOND))
            .then(|| self.playback.world().state_hash());
        if let Ok(parts) = self.publisher.encode(self.baseline, hash, 0) {
            self.queue.extend(parts);
        }
        self.baseline = Some(tick);
    }

    /// The `Roster` of the players in the world now, every one connected, no spectators: each
    /// under the name the replay recorded for them ("player N" without one, as in a version 3
    /// file or a live log, or for a name the wire's rules refuse).
    fn roster(&self) -> Option<Vec<u8>> {
        let world = self.playback.world();
        let names: Vec<(u8, String)> = world
            .players()
            .map(|p| {
                let name = self
                    .replay
                    .name_at(p.id, world.tick())
                    .filter(|n| msg::check_name(n).is_ok())
                    .map_or_else(|| format!("player {}", p.id.get() + 1), str::to_owned);
                (p.id.get(), name)
            })
            .collect();
        let entries: Vec<RosterEntry<'_>> = names
            .iter()
            .map(|(slot, name)| RosterEntry {
                slot: *slot,
                connected: true,
                name,
            })
            .collect();
        ServerMsg::Roster {
            spectators: 0,
            players: List::from_slice(&entries),
        }
        .encode_vec()
        .ok()
    }

    /// Step up to `n` ticks (fewer at the end of the replay), queueing the messages of every
    /// snapshot tick passed. Returns the ticks stepped.
    pub fn step(&mut self, n: u64) -> u64 {
        let mut done = 0;
        while done < n {
            let tick = self.playback.world().tick();
            let Some(events) = self.playback.step_keyed(&self.replay, &self.keys) else {
                break;
            };
            // A join, a leave or a new name (applied before this step) changes the roster.
            let names = &self.replay.names;
            let renamed = names
                .get(names.partition_point(|x| x.tick < tick))
                .is_some_and(|x| x.tick == tick);
            let joins = renamed
                || events
                    .iter()
                    .any(|e| matches!(e, Event::PlayerJoined { .. } | Event::PlayerLeft { .. }));
            let wire: Vec<msg::Event> = events.iter().filter_map(wire_event).collect();
            self.pending.extend(wire);
            self.roster_dirty |= joins;
            done += 1;
            if self.playback.world().tick().is_multiple_of(self.interval) {
                self.snapshot();
            }
        }
        done
    }

    /// Step up to `n` ticks without building messages (re-simulation alone: checks and
    /// benchmarks); the next snapshot is a keyframe. Returns the ticks stepped.
    pub fn run(&mut self, n: u64) -> u64 {
        let mut done = 0;
        while done < n && self.playback.step_keyed(&self.replay, &self.keys).is_some() {
            done += 1;
        }
        if done > 0 {
            self.publisher = Publisher::new(self.replay.config.surface, self.interval);
            self.baseline = None;
            self.pending.clear();
        }
        done
    }

    /// Stand at `tick` (clamped to the replay's length): from the checkpoint at or before it,
    /// re-simulating at most [`CHECKPOINT_TICKS`] − 1 ticks; queues a fresh `Welcome` and
    /// keyframe.
    pub fn seek(&mut self, tick: u64) {
        let tick = tick.min(self.replay.ticks);
        let k = usize::try_from(tick / CHECKPOINT_TICKS).unwrap_or(usize::MAX);
        let from = self
            .checkpoints
            .get(k)
            .or_else(|| self.checkpoints.last())
            .cloned();
        if let Some(p) = from {
            self.playback = p;
        }
        while self.playback.world().tick() < tick {
            if self.playback.step_keyed(&self.replay, &self.keys).is_none() {
                break;
            }
        }
        self.restart();
    }

    /// The messages queued since the last call, in order.
    pub fn take_messages(&mut self) -> Vec<Vec<u8>> {
        std::mem::take(&mut self.queue)
    }

    /// The current tick (steps taken).
    #[must_use]
    pub fn tick(&self) -> u64 {
        self.playback.world().tick()
    }

    /// The replay's length, ticks.
    #[must_use]
    pub fn ticks(&self) -> u64 {
        self.replay.ticks
    }

    /// The state hash now (what `kappa-sim replay` prints at the end).
    #[must_use]
    pub fn state_hash(&self) -> u64 {
        self.playback.world().state_hash()
    }

    /// The replay as parsed.
    #[must_use]
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The timeline's markers, tick order.
    #[must_use]
    pub fn markers(&self) -> &[Marker] {
        &self.markers
    }

    /// The result of the recorded-hash check.
    #[must_use]
    pub fn verification(&self) -> Verification {
        self.verification
    }

    /// Checkpoints held.
    #[must_use]
    pub fn checkpoints(&self) -> usize {
        self.checkpoints.len()
    }
}

fn marker(tick: u64, e: &Event) -> Option<Marker> {
    let none = u32::from(kappa_proto::consts::DEATH_BY_ROCK);
    let (kind, a, b) = match *e {
        Event::Died { player, killer, .. } => (
            MarkerKind::Kill,
            u32::from(player.get()),
            match killer {
                kappa_sim::Killer::Bullet { owner, .. } => u32::from(owner.get()),
                _ => none,
            },
        ),
        Event::WaveStarted { wave } => (MarkerKind::Wave, wave, 0),
        Event::RoundStarted { round } => (MarkerKind::RoundStart, round, 0),
        Event::RoundEnded { round, winner, .. } => (
            MarkerKind::RoundEnd,
            round,
            winner.map_or(none, |p| u32::from(p.get())),
        ),
        _ => return None,
    };
    Some(Marker { tick, kind, a, b })
}
