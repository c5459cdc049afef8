//! The match: [`World`], its state and its fixed-tick step, one code path for every surface.
//!
//! A [`World`] is split by concern; each file adds an `impl World` block (child modules see the
//! private fields):
//! - `world/mod.rs` (this file): the state ([`World`] and its per-match constants), creation,
//!   the plain accessors and [`World::step`], which runs motion, resolution, respawns, waves
//!   and the round rules in that order (in a results phase: motion and the results clock only).
//! - `world/players.rs`: join and leave, the player views, respawns and the area-uniform
//!   safe-place sampling that ships and rocks spawn by.
//! - `world/motion.rs`: moving rocks, bullets and ships (the exact flow in two passes), firing,
//!   and making bullets and rocks.
//! - `world/resolve.rs`: this step's contacts become kills, splits and points.
//! - `world/waves.rs`: a new wave of rocks when the field is clear.
//! - `world/rounds.rs`: the round rules: when a round ends, its standings, the results phase
//!   and the next round's fresh start.
//! - `world/views.rs`: read access to the entities.
//! - `world/setup.rs`: placing bodies for tests and scenarios (not recorded in replays).
//! - `world/hash.rs`: [`World::state_hash`].
//!
//! Contacts come from the crate's `collide` module, pose reduction from its `reduce` module.

use core::fmt;

use kappa_geom::{Complex, Isometry, Kappa, Surface, c};

use crate::collide::{CollisionMode, Scratch};
use crate::config::{
    MAX_PLAYERS, MUZZLE_OFFSET, MatchConfig, SHIP_TURN_RATE, SPLIT_ANGLE, SPLIT_SPEEDUP, TICK,
};
use crate::entity::{Bullet, EntityId, Rock, Ship};
use crate::event::Event;
use crate::input::{Buttons, Input, PlayerId};
use crate::integrate::TurnStep;
use crate::reduce::inner_chart_radius_sq;
use crate::rng::{DrawKey, KeyError, KeyId, KeyKind, KeySource, NeedsKey, RevealedKey, Rng};
use crate::round::{RoundPhase, RoundStats, RoundView};

mod hash;
mod motion;
mod players;
mod resolve;
mod rounds;
mod setup;
mod views;
mod waves;

/// Why a match could not be created.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// `lives` outside `1..=MAX_LIVES`.
    Lives(u8),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Lives(n) => write!(
                f,
                "lives must be in 1..={} (got {n})",
                crate::config::MAX_LIVES
            ),
        }
    }
}

impl std::error::Error for ConfigError {}

/// Why a join or leave was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlayerError {
    /// The slot is taken.
    AlreadyJoined(PlayerId),
    /// The slot is empty.
    NotJoined(PlayerId),
}

impl fmt::Display for PlayerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::AlreadyJoined(p) => write!(f, "{p} has already joined"),
            Self::NotJoined(p) => write!(f, "{p} is not in the match"),
        }
    }
}

impl std::error::Error for PlayerError {}

/// One player's slot.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Player {
    lives: u8,
    /// This round's statistics; `stats.score` is the player's score.
    stats: RoundStats,
    ship: Option<EntityId>,
    respawn_in: u16,
    /// This tick's buttons (input, not state: reset every step).
    buttons: Buttons,
}

/// Constants derived from the surface once per match (not state, not hashed).
#[derive(Clone, Copy, Debug)]
struct Derived {
    /// Turn factors for right, none, left (index `turn + 1`).
    turns: [TurnStep; 3],
    /// The muzzle offset `forward(MUZZLE_OFFSET)`.
    muzzle: Isometry,
    /// `SPLIT_SPEEDUP·e^{±i SPLIT_ANGLE}`.
    split: [Complex; 2],
    /// The largest conformal factor on D (sampling).
    lambda_max: f64,
    /// See [`inner_chart_radius_sq`].
    inner_sq: f64,
}

/// Reused per-step buffers (not state).
#[derive(Clone, Debug, Default)]
struct StepScratch {
    collide: Scratch,
    dead_ships: Vec<bool>,
    dead_rocks: Vec<bool>,
    dead_bullets: Vec<bool>,
    new_rocks: Vec<Rock>,
    /// `motion::exact_flow`'s bits: which moved bodies may have left the inscribed circle of D.
    outer: Vec<u64>,
}

/// A match: the complete deterministic state and its step.
///
/// State = config, tick, the draw counters (one per [`KeyKind`]), next entity id, wave counters, the round (number,
/// phase, timer), player slots (with their round stats), and the ships, rocks and bullets, each kept in id order (ids only grow, removals keep order). No
/// hash-map order, clock or I/O anywhere: the same config, seed and inputs give the same
/// [`World::state_hash`] on every run. Randomness comes from one key per draw
/// ([`crate::rng`]): a world built from the seed derives them, a world built by
/// [`World::try_new_revealed`] is given them (and reproduces the seeded world's hashes).
#[derive(Clone, Debug)]
pub struct World {
    config: MatchConfig,
    surface: &'static Surface,
    keys: KeySource,
    tick: u64,
    /// Draws made so far, per [`KeyKind`] (index `kind.index()`): the next draw's `n`.
    draws: [u64; KeyKind::ALL.len()],
    /// The current draw's stream (scratch, reset by every draw).
    rng: Rng,
    /// The keys drawn since the last delivered step (cleared with the events).
    drawn: Vec<RevealedKey>,
    /// Set when a revealed-key world lacked a key: the world is frozen from then on.
    fault: Option<NeedsKey>,
    next_id: u32,
    wave: u32,
    wave_timer: u16,
    round: RoundView,
    players: [Option<Player>; MAX_PLAYERS as usize],
    ships: Vec<Ship>,
    rocks: Vec<Rock>,
    bullets: Vec<Bullet>,
    derived: Derived,
    events: Vec<Event>,
    /// Set when a step has returned the events: the next mutation starts a fresh list.
    events_delivered: bool,
    collision_mode: CollisionMode,
    scratch: StepScratch,
}

impl World {
    /// A new, empty match (no players yet; with waves on, the first wave spawns in the first
    /// step).
    ///
    /// # Errors
    /// [`ConfigError`] if an option is out of range.
    pub fn try_new(config: MatchConfig, seed: u64) -> Result<Self, ConfigError> {
        Self::with_keys(config, KeySource::Seeded(seed))
    }

    /// A new match that is given its draw keys instead of the seed (a spectator's local
    /// re-simulation): feed it the server's revealed keys with [`World::reveal`] before the
    /// ticks that draw them. A draw whose key is missing freezes the world ([`World::fault`]).
    ///
    /// # Errors
    /// [`ConfigError`] if an option is out of range.
    pub fn try_new_revealed(config: MatchConfig) -> Result<Self, ConfigError> {
        Self::with_keys(config, KeySource::Revealed(crate::rng::RevealedKeys::new()))
    }

    fn with_keys(config: MatchConfig, keys: KeySource) -> Result<Self, ConfigError> {
        if !config.is_valid() {
            return Err(ConfigError::Lives(config.lives));
        }
        let surface = config.surface.surface();
        let k = surface.kappa;
        let turn = |s: f64| TurnStep::new(s * SHIP_TURN_RATE, TICK);
        let lambda_max = k
            .lambda(Complex::ZERO)
            .max(k.lambda(c(surface.chart_circumradius, 0.0)));
        Ok(Self {
            config,
            surface,
            keys,
            tick: 0,
            draws: [0; KeyKind::ALL.len()],
            rng: Rng::from_key([0; 32]),
            drawn: Vec::new(),
            fault: None,
            next_id: 1,
            wave: 0,
            wave_timer: 0,
            round: RoundView {
                number: 1,
                phase: RoundPhase::Playing,
                timer: 0,
            },
            players: [None; MAX_PLAYERS as usize],
            ships: Vec::new(),
            rocks: Vec::new(),
            bullets: Vec::new(),
            derived: Derived {
                turns: [turn(-1.0), turn(0.0), turn(1.0)],
                muzzle: Isometry::forward(k, MUZZLE_OFFSET),
                split: [
                    Complex::from_polar(SPLIT_SPEEDUP, SPLIT_ANGLE),
                    Complex::from_polar(SPLIT_SPEEDUP, -SPLIT_ANGLE),
                ],
                lambda_max,
                inner_sq: inner_chart_radius_sq(surface),
            },
            events: Vec::new(),
            events_delivered: false,
            collision_mode: CollisionMode::BroadPhase,
            scratch: StepScratch::default(),
        })
    }

    /// [`World::try_new`] for a config known to be valid.
    ///
    /// # Panics
    /// If the config is invalid ([`MatchConfig::is_valid`]).
    #[must_use]
    pub fn new(config: MatchConfig, seed: u64) -> Self {
        Self::try_new(config, seed).expect("caller passes a valid MatchConfig")
    }

    /// The match options.
    #[must_use]
    pub const fn config(&self) -> &MatchConfig {
        &self.config
    }

    /// The surface.
    #[must_use]
    pub const fn surface(&self) -> &'static Surface {
        self.surface
    }

    /// The seed; 0 for a revealed-key world, which is never given it (see
    /// [`World::key_source`]).
    #[must_use]
    pub const fn seed(&self) -> u64 {
        match self.keys {
            KeySource::Seeded(seed) => seed,
            KeySource::Revealed(_) => 0,
        }
    }

    /// Where the draws take their keys from.
    #[must_use]
    pub const fn key_source(&self) -> &KeySource {
        &self.keys
    }

    /// The keys drawn by the last step (as [`World::events`]: or, before the next step, by the
    /// joins since), each with its tick: what the server reveals to spectators.
    #[must_use]
    pub fn drawn_keys(&self) -> &[RevealedKey] {
        &self.drawn
    }

    /// How many draws of a kind the match has made (the next draw's `n`).
    #[must_use]
    pub const fn draws(&self, kind: KeyKind) -> u64 {
        self.draws[kind.index()]
    }

    /// Give a revealed-key world a key.
    ///
    /// # Errors
    /// [`KeyError::Seeded`] for a seeded world, [`KeyError::Conflict`] if another key is
    /// known for that draw.
    pub fn reveal(&mut self, id: KeyId, key: DrawKey) -> Result<(), KeyError> {
        match &mut self.keys {
            KeySource::Seeded(_) => Err(KeyError::Seeded),
            KeySource::Revealed(keys) => keys.insert(id, key),
        }
    }

    /// The draw a revealed-key world lacked: from then on the world is frozen (its steps do
    /// nothing) and its state is not the match's.
    #[must_use]
    pub const fn fault(&self) -> Option<NeedsKey> {
        self.fault
    }

    /// The tick the next [`World::step`] simulates (0 for a new match).
    #[must_use]
    pub const fn tick(&self) -> u64 {
        self.tick
    }

    /// The current wave number (0 before the first).
    #[must_use]
    pub const fn wave(&self) -> u32 {
        self.wave
    }

    /// The round: its number, phase and timer.
    #[must_use]
    pub const fn round(&self) -> RoundView {
        self.round
    }

    /// The events of the last step (as [`World::step`] returned them), or, before the next
    /// step, the joins and leaves since.
    #[must_use]
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Choose the collision detection (not state: both give identical results; the naive one
    /// exists for benchmarks and tests).
    pub fn set_collision_mode(&mut self, mode: CollisionMode) {
        self.collision_mode = mode;
    }

    fn kappa(&self) -> Kappa {
        self.surface.kappa
    }

    fn alloc_id(&mut self) -> EntityId {
        let id = EntityId(self.next_id);
        self.next_id += 1;
        id
    }

    fn begin_mutation(&mut self) {
        if self.events_delivered {
            self.events.clear();
            self.drawn.clear();
            self.events_delivered = false;
        }
    }

    /// Start a draw of `kind`: the next key of that kind becomes the stream [`Self::rng`]. A
    /// revealed-key world without that key records the fault (and finishes the step on an
    /// all-zero stream that nothing may trust; the world is frozen after it).
    fn begin_draw(&mut self, kind: KeyKind) {
        let id = KeyId {
            kind,
            n: self.draws[kind.index()],
        };
        self.draws[kind.index()] += 1;
        let key = if self.fault.is_some() {
            None
        } else {
            self.keys.key(id)
        };
        match key {
            Some(key) => {
                self.drawn.push(RevealedKey {
                    tick: self.tick,
                    id,
                    key,
                });
                self.rng = Rng::from_key(key);
            }
            None => {
                self.fault.get_or_insert(NeedsKey {
                    id,
                    tick: self.tick,
                });
                self.rng = Rng::from_key([0; 32]);
            }
        }
    }

    /// [`World::step`], or the missing key if this world cannot step (now or before).
    ///
    /// # Errors
    /// [`NeedsKey`]: a revealed-key world lacked a draw's key (the world is frozen).
    pub fn try_step(&mut self, inputs: &[Input]) -> Result<&[Event], NeedsKey> {
        if let Some(f) = self.fault {
            return Err(f);
        }
        self.step(inputs);
        match self.fault {
            Some(f) => Err(f),
            None => Ok(&self.events),
        }
    }

    /// Advance one tick (h = 1/60 s). `inputs` are this tick's buttons (`Input::tick` must equal
    /// [`World::tick`]; others, and inputs of absent players, are ignored; a later input of the
    /// same player wins; in a results phase all are ignored). Returns the events since the
    /// previous step: joins and leaves, then this step's in order of occurrence.
    ///
    /// A frozen world ([`World::fault`]) does not step: it returns no events.
    pub fn step(&mut self, inputs: &[Input]) -> &[Event] {
        self.begin_mutation();
        if self.fault.is_some() {
            self.events.clear();
            self.drawn.clear();
            return &self.events;
        }
        for p in self.players.iter_mut().flatten() {
            p.buttons = Buttons::NONE;
        }
        let playing = self.round.phase == RoundPhase::Playing;
        for input in inputs {
            if playing
                && input.tick == self.tick
                && let Some(p) = self.players[input.player.index()].as_mut()
            {
                p.buttons = input.buttons;
            }
        }
        if self.tick == 0 {
            self.events.push(Event::RoundStarted {
                round: self.round.number,
            });
        }
        self.move_rocks();
        self.move_bullets();
        self.move_ships();
        if playing {
            self.collide();
            self.respawn();
            self.waves();
            self.round_rules();
        } else {
            self.results_clock();
        }
        self.tick += 1;
        self.events_delivered = true;
        &self.events
    }
}
