//! The match state and its fixed-tick step: one code path for every surface.

use core::f64::consts::PI;
use core::fmt;

use kappa_geom::surface::REDUCE_TOLERANCE;
use kappa_geom::{Complex, Isometry, Kappa, Parity, Surface, Twist, c};
use xxhash_rust::xxh3::Xxh3;

use crate::collide::{Bodies, CollisionMode, Hit, Scratch};
use crate::config::{
    BULLET_RADIUS, BULLET_RANGE, BULLET_SPEED, FIRE_COOLDOWN_TICKS, INVULNERABLE_TICKS,
    KILL_POINTS, MAX_BULLETS_PER_SHIP, MAX_PLAYERS, MUZZLE_OFFSET, MatchConfig, RESPAWN_TICKS,
    ROCK_POINTS, ROCK_SPAWN_CLEARANCE, ROCK_SPEED, SAFE_RESPAWN_CLEARANCE, SHIP_MAX_SPEED,
    SHIP_RADIUS, SHIP_THRUST, SHIP_TURN_RATE, SPAWN_CANDIDATES, SPLIT_ANGLE, SPLIT_SPEEDUP, TICK,
    WAVE_BASE_ROCKS, WAVE_DELAY_TICKS, WAVE_EXTRA_ROCKS, WAVE_MAX_ROCKS,
};
use crate::entity::{Bullet, EntityId, EntityKind, EntityView, PlayerView, Rock, RockSize, Ship};
use crate::event::{DestroyCause, Event, Killer};
use crate::input::{Buttons, Input, PlayerId};
use crate::integrate::{
    Integrator, TurnStep, free_step, free_step_element, renormalize, ship_step,
};
use crate::rng::Rng;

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
    score: u32,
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
    /// Half-width of D's chart bounding box and the largest conformal factor on D (sampling).
    sample_half: f64,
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
    /// [`exact_flow`]'s bits: which moved bodies may have left the inscribed circle of D.
    outer: Vec<u64>,
}

/// A match: the complete deterministic state and its step.
///
/// State = config, seed, tick, PRNG position, next entity id, wave counters, player slots, and
/// the ships, rocks and bullets, each kept in id order (ids only grow, removals keep order). No
/// hash-map order, clock or I/O anywhere: the same config, seed and inputs give the same
/// [`World::state_hash`] on every run.
#[derive(Clone, Debug)]
pub struct World {
    config: MatchConfig,
    surface: &'static Surface,
    seed: u64,
    tick: u64,
    rng: Rng,
    next_id: u32,
    wave: u32,
    wave_timer: u16,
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
        if !config.is_valid() {
            return Err(ConfigError::Lives(config.lives));
        }
        let surface = config.surface.surface();
        let k = surface.kappa;
        let turn = |s: f64| TurnStep::new(s * SHIP_TURN_RATE, TICK);
        let sample_half = match config.surface {
            kappa_geom::SurfaceKind::Torus => kappa_geom::surface::TORUS_HALF_SIDE,
            _ => surface.chart_circumradius,
        };
        let lambda_max = k
            .lambda(Complex::ZERO)
            .max(k.lambda(c(surface.chart_circumradius, 0.0)));
        Ok(Self {
            config,
            surface,
            seed,
            tick: 0,
            rng: Rng::new(seed),
            next_id: 1,
            wave: 0,
            wave_timer: 0,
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
                sample_half,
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

    /// The seed.
    #[must_use]
    pub const fn seed(&self) -> u64 {
        self.seed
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
            self.events_delivered = false;
        }
    }

    // ---------------------------------------------------------------- players

    /// A player joins; their ship spawns at once at a safe place, invulnerable for a while.
    ///
    /// # Errors
    /// [`PlayerError::AlreadyJoined`] if the slot is taken.
    pub fn join(&mut self, player: PlayerId) -> Result<EntityId, PlayerError> {
        self.begin_mutation();
        if self.players[player.index()].is_some() {
            return Err(PlayerError::AlreadyJoined(player));
        }
        self.players[player.index()] = Some(Player {
            lives: self.config.lives,
            score: 0,
            ship: None,
            respawn_in: 0,
            buttons: Buttons::NONE,
        });
        self.events.push(Event::PlayerJoined { player });
        Ok(self.spawn_ship(player))
    }

    /// A player leaves; their ship and bullets are removed.
    ///
    /// # Errors
    /// [`PlayerError::NotJoined`] if the slot is empty.
    pub fn leave(&mut self, player: PlayerId) -> Result<(), PlayerError> {
        self.begin_mutation();
        if self.players[player.index()].take().is_none() {
            return Err(PlayerError::NotJoined(player));
        }
        let events = &mut self.events;
        self.ships.retain(|s| {
            let keep = s.owner != player;
            if !keep {
                events.push(Event::Destroyed {
                    id: s.id,
                    cause: DestroyCause::Left,
                });
            }
            keep
        });
        self.bullets.retain(|b| {
            let keep = b.owner != player;
            if !keep {
                events.push(Event::Destroyed {
                    id: b.id,
                    cause: DestroyCause::Left,
                });
            }
            keep
        });
        self.events.push(Event::PlayerLeft { player });
        Ok(())
    }

    /// Whether the slot is taken.
    #[must_use]
    pub fn has_player(&self, player: PlayerId) -> bool {
        self.players[player.index()].is_some()
    }

    /// The players, in id order.
    pub fn players(&self) -> impl Iterator<Item = PlayerView> + '_ {
        self.players.iter().enumerate().filter_map(|(i, p)| {
            let p = p.as_ref()?;
            Some(PlayerView {
                id: PlayerId::new(i as u8)?,
                lives: p.lives,
                score: p.score,
                ship: p.ship,
                respawn_in: p.respawn_in,
            })
        })
    }

    /// One player.
    #[must_use]
    pub fn player(&self, player: PlayerId) -> Option<PlayerView> {
        self.players().find(|p| p.id == player)
    }

    // ---------------------------------------------------------------- read access

    /// Every entity, in id order.
    pub fn entities(&self) -> impl Iterator<Item = EntityView> + '_ {
        let (mut i, mut j, mut l) = (0, 0, 0);
        core::iter::from_fn(move || {
            let ids = [
                self.ships.get(i).map(|s| s.id),
                self.rocks.get(j).map(|r| r.id),
                self.bullets.get(l).map(|b| b.id),
            ];
            let (which, _) = ids
                .iter()
                .enumerate()
                .filter_map(|(w, id)| id.map(|id| (w, id)))
                .min_by_key(|(_, id)| *id)?;
            Some(match which {
                0 => {
                    i += 1;
                    self.ship_view(&self.ships[i - 1])
                }
                1 => {
                    j += 1;
                    rock_view(&self.rocks[j - 1])
                }
                _ => {
                    l += 1;
                    bullet_view(&self.bullets[l - 1])
                }
            })
        })
    }

    /// One entity by id (binary search).
    #[must_use]
    pub fn entity(&self, id: EntityId) -> Option<EntityView> {
        if let Ok(i) = self.ships.binary_search_by_key(&id, |s| s.id) {
            return Some(self.ship_view(&self.ships[i]));
        }
        if let Ok(i) = self.rocks.binary_search_by_key(&id, |r| r.id) {
            return Some(rock_view(&self.rocks[i]));
        }
        self.bullets
            .binary_search_by_key(&id, |b| b.id)
            .ok()
            .map(|i| bullet_view(&self.bullets[i]))
    }

    /// The rocks, in id order.
    pub fn rocks(&self) -> impl Iterator<Item = EntityView> + '_ {
        self.rocks.iter().map(rock_view)
    }

    /// The ships, in id order.
    pub fn ships(&self) -> impl Iterator<Item = EntityView> + '_ {
        self.ships.iter().map(|s| self.ship_view(s))
    }

    /// The bullets, in id order.
    pub fn bullets(&self) -> impl Iterator<Item = EntityView> + '_ {
        self.bullets.iter().map(bullet_view)
    }

    /// A player's ship, if alive.
    #[must_use]
    pub fn ship_of(&self, player: PlayerId) -> Option<EntityView> {
        self.ships
            .iter()
            .find(|s| s.owner == player)
            .map(|s| self.ship_view(s))
    }

    /// `(ships, rocks, bullets)` counts.
    #[must_use]
    pub fn counts(&self) -> (usize, usize, usize) {
        (self.ships.len(), self.rocks.len(), self.bullets.len())
    }

    fn ship_view(&self, s: &Ship) -> EntityView {
        let p = self.players[s.owner.index()];
        EntityView {
            id: s.id,
            kind: EntityKind::Ship,
            pose: s.pose,
            velocity: Twist::new(s.turn_rate, s.vel),
            radius: SHIP_RADIUS,
            owner: Some(s.owner),
            lives: p.map_or(0, |p| p.lives),
            score: p.map_or(0, |p| p.score),
            invulnerable_ticks: s.invulnerable,
        }
    }

    // ---------------------------------------------------------------- scenario set-up

    /// Put a player's ship at `pose` (reduced first) with body velocity `velocity` and
    /// `invulnerable_ticks`. For tests and scripted scenarios: not recorded in replays.
    /// Returns the ship's id, or `None` if the player has no ship.
    pub fn set_ship_state(
        &mut self,
        player: PlayerId,
        pose: Isometry,
        velocity: Complex,
        invulnerable_ticks: u16,
    ) -> Option<EntityId> {
        let pose = self.reduce(pose, pose);
        let ship = self.ships.iter_mut().find(|s| s.owner == player)?;
        ship.pose = pose;
        ship.vel = velocity;
        ship.invulnerable = invulnerable_ticks;
        Some(ship.id)
    }

    /// Add a rock (reduced first). For tests, benchmarks and scenarios: not recorded in replays.
    pub fn spawn_rock(&mut self, size: RockSize, pose: Isometry, velocity: Complex) -> EntityId {
        self.begin_mutation();
        let pose = self.reduce(pose, pose);
        let rock = self.make_rock(size, pose, velocity);
        self.rocks.push(rock);
        rock.id
    }

    /// Add a bullet of `owner` that may still travel `range` (reduced first); `None` if the
    /// owner is not in the match. For tests, benchmarks and scenarios: not recorded in replays.
    pub fn spawn_bullet(
        &mut self,
        owner: PlayerId,
        pose: Isometry,
        velocity: Complex,
        range: f64,
    ) -> Option<EntityId> {
        self.begin_mutation();
        if !self.has_player(owner) {
            return None;
        }
        let pose = self.reduce(pose, pose);
        let b = self.make_bullet(owner, pose, velocity, range);
        self.bullets.push(b);
        Some(b.id)
    }

    // ---------------------------------------------------------------- the step

    /// Advance one tick (h = 1/60 s). `inputs` are this tick's buttons (`Input::tick` must equal
    /// [`World::tick`]; others, and inputs of absent players, are ignored; a later input of the
    /// same player wins). Returns the events since the previous step: joins and leaves, then
    /// this step's in order of occurrence.
    pub fn step(&mut self, inputs: &[Input]) -> &[Event] {
        self.begin_mutation();
        for p in self.players.iter_mut().flatten() {
            p.buttons = Buttons::NONE;
        }
        for input in inputs {
            if input.tick == self.tick
                && let Some(p) = self.players[input.player.index()].as_mut()
            {
                p.buttons = input.buttons;
            }
        }
        self.move_rocks();
        self.move_bullets();
        self.move_ships();
        self.collide();
        self.respawn();
        self.waves();
        self.tick += 1;
        self.events_delivered = true;
        &self.events
    }

    /// Reduce a moved pose; on the (impossible for bounded speeds) failure keep `previous`.
    fn reduce(&self, pose: Isometry, previous: Isometry) -> Isometry {
        reduce_on(self.surface, self.derived.inner_sq, pose, previous)
    }

    fn move_rocks(&mut self) {
        let (s, integ, inner) = (self.surface, self.config.free_motion, self.derived.inner_sq);
        if integ == Integrator::Exact {
            exact_flow(s, inner, &mut self.rocks, &mut self.scratch.outer);
            return;
        }
        for r in &mut self.rocks {
            let (pose, vel) = free_step(s.kappa, integ, r.pose, r.vel, r.step, TICK);
            r.pose = reduce_on(s, inner, pose, r.pose);
            r.vel = vel;
        }
    }

    fn move_bullets(&mut self) {
        let (s, integ, inner) = (self.surface, self.config.free_motion, self.derived.inner_sq);
        if integ == Integrator::Exact {
            exact_flow(s, inner, &mut self.bullets, &mut self.scratch.outer);
            for b in &mut self.bullets {
                b.range_left -= b.step_len;
            }
        } else {
            for b in &mut self.bullets {
                let (pose, vel) = free_step(s.kappa, integ, b.pose, b.vel, b.step, TICK);
                b.pose = reduce_on(s, inner, pose, b.pose);
                b.vel = vel;
                b.range_left -= b.step_len;
            }
        }
        if self.bullets.iter().any(|b| b.range_left < 0.0) {
            let events = &mut self.events;
            self.bullets.retain(|b| {
                let keep = b.range_left >= 0.0;
                if !keep {
                    events.push(Event::Destroyed {
                        id: b.id,
                        cause: DestroyCause::Expired,
                    });
                }
                keep
            });
        }
    }

    fn move_ships(&mut self) {
        let k = self.kappa();
        let mut alive = [0usize; MAX_PLAYERS as usize];
        for b in &self.bullets {
            alive[b.owner.index()] += 1;
        }
        for i in 0..self.ships.len() {
            let s = self.ships[i];
            let buttons = self.players[s.owner.index()].map_or(Buttons::NONE, |p| p.buttons);
            let turn = buttons.turn();
            let thrust = if buttons.contains(Buttons::THRUST) {
                SHIP_THRUST
            } else {
                0.0
            };
            let step = self.derived.turns[(turn + 1) as usize];
            let (pose, vel) = ship_step(k, s.pose, s.vel, step, thrust, SHIP_MAX_SPEED, TICK);
            let pose = self.reduce(pose, s.pose);
            let fire = buttons.contains(Buttons::FIRE)
                && s.cooldown == 0
                && alive[s.owner.index()] < MAX_BULLETS_PER_SHIP;
            {
                let s = &mut self.ships[i];
                s.pose = pose;
                s.vel = vel;
                s.turn_rate = f64::from(turn) * SHIP_TURN_RATE;
                s.cooldown = s.cooldown.saturating_sub(1);
                s.invulnerable = s.invulnerable.saturating_sub(1);
                if fire {
                    // Counted down from the next tick: the next shot leaves exactly
                    // FIRE_COOLDOWN_TICKS ticks after this one.
                    s.cooldown = FIRE_COOLDOWN_TICKS - 1;
                }
            }
            if fire {
                let muzzle = pose.compose(k, self.derived.muzzle);
                let muzzle = self.reduce(muzzle, pose);
                let b = self.make_bullet(s.owner, muzzle, vel + c(BULLET_SPEED, 0.0), BULLET_RANGE);
                self.bullets.push(b);
            }
        }
    }

    fn make_bullet(&mut self, owner: PlayerId, pose: Isometry, vel: Complex, range: f64) -> Bullet {
        let id = self.alloc_id();
        self.events.push(Event::Spawned {
            id,
            kind: EntityKind::Bullet,
            owner: Some(owner),
        });
        Bullet {
            id,
            owner,
            pose,
            vel,
            range_left: range,
            step: free_step_element(self.kappa(), vel, TICK),
            step_len: vel.abs() * TICK,
        }
    }

    fn make_rock(&mut self, size: RockSize, pose: Isometry, vel: Complex) -> Rock {
        let id = self.alloc_id();
        self.events.push(Event::Spawned {
            id,
            kind: EntityKind::Rock(size),
            owner: None,
        });
        Rock {
            id,
            size,
            pose,
            vel,
            step: free_step_element(self.kappa(), vel, TICK),
        }
    }

    fn collide(&mut self) {
        let mut sc = core::mem::take(&mut self.scratch);
        sc.collide.detect(
            self.collision_mode,
            self.surface,
            &Bodies {
                ships: &self.ships,
                rocks: &self.rocks,
                bullets: &self.bullets,
            },
        );
        if sc.collide.hits.is_empty() {
            self.scratch = sc;
            return;
        }
        sc.dead_ships.clear();
        sc.dead_ships.resize(self.ships.len(), false);
        sc.dead_rocks.clear();
        sc.dead_rocks.resize(self.rocks.len(), false);
        sc.dead_bullets.clear();
        sc.dead_bullets.resize(self.bullets.len(), false);
        sc.new_rocks.clear();
        for hit in &sc.collide.hits {
            match *hit {
                Hit::BulletRock { bullet, rock } => {
                    let (bi, ri) = (bullet as usize, rock as usize);
                    if sc.dead_bullets[bi] || sc.dead_rocks[ri] {
                        continue;
                    }
                    sc.dead_bullets[bi] = true;
                    sc.dead_rocks[ri] = true;
                    let b = self.bullets[bi];
                    self.events.push(Event::Destroyed {
                        id: b.id,
                        cause: DestroyCause::Hit,
                    });
                    self.split_rock(ri, &mut sc.new_rocks);
                    let points = ROCK_POINTS[self.rocks[ri].size.index()];
                    self.award(b.owner, points);
                }
                Hit::BulletShip { bullet, ship } => {
                    let (bi, si) = (bullet as usize, ship as usize);
                    let (b, s) = (self.bullets[bi], self.ships[si]);
                    let allowed = if b.owner == s.owner {
                        self.config.friendly_fire
                    } else {
                        self.config.pvp
                    };
                    if sc.dead_bullets[bi] || sc.dead_ships[si] || s.invulnerable > 0 || !allowed {
                        continue;
                    }
                    sc.dead_bullets[bi] = true;
                    sc.dead_ships[si] = true;
                    self.events.push(Event::Destroyed {
                        id: b.id,
                        cause: DestroyCause::Hit,
                    });
                    self.kill_ship(
                        si,
                        Killer::Bullet {
                            bullet: b.id,
                            owner: b.owner,
                        },
                    );
                    if b.owner != s.owner {
                        self.award(b.owner, KILL_POINTS);
                    }
                }
                Hit::ShipRock { ship, rock } => {
                    let (si, ri) = (ship as usize, rock as usize);
                    if sc.dead_ships[si] || sc.dead_rocks[ri] || self.ships[si].invulnerable > 0 {
                        continue;
                    }
                    sc.dead_ships[si] = true;
                    sc.dead_rocks[ri] = true;
                    self.kill_ship(si, Killer::Rock(self.rocks[ri].id));
                    self.split_rock(ri, &mut sc.new_rocks);
                }
                Hit::ShipShip { a, b } => {
                    let (ai, bi) = (a as usize, b as usize);
                    let (sa, sb) = (self.ships[ai], self.ships[bi]);
                    if !self.config.pvp
                        || sc.dead_ships[ai]
                        || sc.dead_ships[bi]
                        || sa.invulnerable > 0
                        || sb.invulnerable > 0
                    {
                        continue;
                    }
                    sc.dead_ships[ai] = true;
                    sc.dead_ships[bi] = true;
                    self.kill_ship(ai, Killer::Ship(sb.id));
                    self.kill_ship(bi, Killer::Ship(sa.id));
                }
            }
        }
        retain_alive(&mut self.ships, &sc.dead_ships);
        retain_alive(&mut self.rocks, &sc.dead_rocks);
        retain_alive(&mut self.bullets, &sc.dead_bullets);
        self.rocks.append(&mut sc.new_rocks);
        self.scratch = sc;
    }

    fn award(&mut self, player: PlayerId, points: u32) {
        if let Some(p) = self.players[player.index()].as_mut() {
            p.score = p.score.saturating_add(points);
            self.events.push(Event::Scored {
                player,
                points,
                total: p.score,
            });
        }
    }

    fn kill_ship(&mut self, index: usize, killer: Killer) {
        let s = self.ships[index];
        self.events.push(Event::Destroyed {
            id: s.id,
            cause: DestroyCause::Hit,
        });
        let lives_left = match self.players[s.owner.index()].as_mut() {
            Some(p) => {
                p.lives = p.lives.saturating_sub(1);
                p.ship = None;
                p.respawn_in = if p.lives > 0 { RESPAWN_TICKS } else { 0 };
                p.lives
            }
            None => 0,
        };
        self.events.push(Event::Died {
            player: s.owner,
            ship: s.id,
            killer,
            lives_left,
        });
    }

    /// Destroy rock `index` and queue its two children (rotated ± and sped up), if any.
    fn split_rock(&mut self, index: usize, out: &mut Vec<Rock>) {
        let r = self.rocks[index];
        self.events.push(Event::Destroyed {
            id: r.id,
            cause: DestroyCause::Hit,
        });
        let Some(size) = r.size.smaller() else {
            return;
        };
        let a = self.make_rock(size, r.pose, r.vel * self.derived.split[0]);
        let b = self.make_rock(size, r.pose, r.vel * self.derived.split[1]);
        // Spawned events were pushed by make_rock; the split event names the pair.
        let n = self.events.len();
        self.events.insert(
            n - 2,
            Event::Split {
                parent: r.id,
                children: [a.id, b.id],
            },
        );
        out.push(a);
        out.push(b);
    }

    fn respawn(&mut self) {
        for i in 0..self.players.len() {
            let Some(p) = self.players[i].as_mut() else {
                continue;
            };
            if p.ship.is_some() || p.lives == 0 {
                continue;
            }
            p.respawn_in = p.respawn_in.saturating_sub(1);
            if p.respawn_in == 0 {
                let id = PlayerId::new(i as u8).expect("slot index < MAX_PLAYERS");
                self.spawn_ship(id);
            }
        }
    }

    fn spawn_ship(&mut self, player: PlayerId) -> EntityId {
        let k = self.kappa();
        let z = self
            .find_place(
                |w, z| {
                    let rocks = w.rocks.iter().map(|r| {
                        w.surface.distance_reduced(z, r.pose.position()) - r.size.radius()
                    });
                    let ships = w
                        .ships
                        .iter()
                        .map(|s| w.surface.distance_reduced(z, s.pose.position()) - SHIP_RADIUS);
                    rocks.chain(ships).fold(f64::INFINITY, f64::min) - SHIP_RADIUS
                },
                SAFE_RESPAWN_CLEARANCE,
            )
            .map_or(Complex::ZERO, |(z, _)| z);
        let heading = self.rng.range(-PI, PI);
        let pose = Isometry::from_pose(k, z, heading, Parity::Even);
        let id = self.alloc_id();
        self.events.push(Event::Spawned {
            id,
            kind: EntityKind::Ship,
            owner: Some(player),
        });
        self.ships.push(Ship {
            id,
            owner: player,
            pose,
            vel: Complex::ZERO,
            turn_rate: 0.0,
            cooldown: 0,
            invulnerable: INVULNERABLE_TICKS,
        });
        if let Some(p) = self.players[player.index()].as_mut() {
            p.ship = Some(id);
            p.respawn_in = 0;
        }
        id
    }

    /// Sample up to [`SPAWN_CANDIDATES`] area-uniform points of D; return the first whose
    /// `clearance(z)` reaches `want`, else the best one; `None` only if sampling failed.
    fn find_place(
        &mut self,
        clearance: impl Fn(&Self, Complex) -> f64,
        want: f64,
    ) -> Option<(Complex, f64)> {
        let mut best: Option<(Complex, f64)> = None;
        for _ in 0..SPAWN_CANDIDATES {
            let Some(z) = self.sample_point() else {
                continue;
            };
            let d = clearance(self, z);
            if best.is_none_or(|(_, bd)| d > bd) {
                best = Some((z, d));
            }
            if d >= want {
                break;
            }
        }
        best
    }

    /// An area-uniform point of D by rejection (box, then domain, then `λ²/λ²_max`).
    fn sample_point(&mut self) -> Option<Complex> {
        let (h, lmax) = (self.derived.sample_half, self.derived.lambda_max);
        for _ in 0..1000 {
            let z = c(self.rng.range(-h, h), self.rng.range(-h, h));
            if !self.surface.contains(z) {
                continue;
            }
            let l = self.kappa().lambda(z) / lmax;
            if self.rng.unit() < l * l {
                return Some(z);
            }
        }
        None
    }

    fn waves(&mut self) {
        if !self.config.waves || !self.rocks.is_empty() {
            return;
        }
        if self.wave_timer > 0 {
            self.wave_timer -= 1;
            return;
        }
        self.wave += 1;
        self.wave_timer = WAVE_DELAY_TICKS;
        self.events.push(Event::WaveStarted { wave: self.wave });
        let n = (WAVE_BASE_ROCKS + WAVE_EXTRA_ROCKS * (self.wave - 1)).min(WAVE_MAX_ROCKS);
        let k = self.kappa();
        let radius = RockSize::Large.radius();
        for _ in 0..n {
            let place = self.find_place(
                |w, z| {
                    w.ships
                        .iter()
                        .map(|s| w.surface.distance_reduced(z, s.pose.position()) - SHIP_RADIUS)
                        .fold(f64::INFINITY, f64::min)
                        - radius
                },
                ROCK_SPAWN_CLEARANCE,
            );
            let heading = self.rng.range(-PI, PI);
            // Rocks never spawn on a ship: a place without the clearance is skipped.
            if let Some((z, d)) = place
                && d >= ROCK_SPAWN_CLEARANCE
            {
                let pose = Isometry::from_pose(k, z, heading, Parity::Even);
                let rock = self.make_rock(RockSize::Large, pose, c(ROCK_SPEED, 0.0));
                self.rocks.push(rock);
            }
        }
    }

    // ---------------------------------------------------------------- hashing

    /// A 64-bit hash of the exact bits of the whole state (every float by `to_bits`, every
    /// entity in id order, the PRNG's stream position). Caches derived from the state (step
    /// elements), events and scratch buffers are not state and are not hashed.
    ///
    /// Why XXH3 (`xxhash-rust`): its output is fixed by a published, frozen specification
    /// (stable since xxHash 0.8.0) and identical on every platform, and it is fast. std's
    /// `DefaultHasher` is explicitly allowed to change between Rust releases, which would break
    /// stored replay hashes. No adversary picks our inputs, so a cryptographic hash (BLAKE3)
    /// would buy nothing.
    #[must_use]
    pub fn state_hash(&self) -> u64 {
        let mut h = StateHasher(Xxh3::new());
        let cfg = &self.config;
        h.u8(cfg.surface as u8);
        h.u8(u8::from(cfg.pvp) | u8::from(cfg.friendly_fire) << 1 | u8::from(cfg.waves) << 2);
        h.u8(cfg.lives);
        h.u8(cfg.free_motion.code());
        h.u64(self.seed);
        h.u64(self.tick);
        h.0.update(&self.rng.word_pos().to_le_bytes());
        h.u32(self.next_id);
        h.u32(self.wave);
        h.u16(self.wave_timer);
        for p in &self.players {
            match p {
                None => h.u8(0),
                Some(p) => {
                    h.u8(1);
                    h.u8(p.lives);
                    h.u32(p.score);
                    h.u32(p.ship.map_or(0, |s| s.0));
                    h.u16(p.respawn_in);
                }
            }
        }
        h.u64(self.ships.len() as u64);
        for s in &self.ships {
            h.u32(s.id.0);
            h.u8(s.owner.get());
            h.pose(s.pose);
            h.complex(s.vel);
            h.f64(s.turn_rate);
            h.u16(s.cooldown);
            h.u16(s.invulnerable);
        }
        h.u64(self.rocks.len() as u64);
        for r in &self.rocks {
            h.u32(r.id.0);
            h.u8(r.size.index() as u8);
            h.pose(r.pose);
            h.complex(r.vel);
        }
        h.u64(self.bullets.len() as u64);
        for b in &self.bullets {
            h.u32(b.id.0);
            h.u8(b.owner.get());
            h.pose(b.pose);
            h.complex(b.vel);
            h.f64(b.range_left);
        }
        h.0.digest()
    }
}

struct StateHasher(Xxh3);

impl StateHasher {
    fn u8(&mut self, x: u8) {
        self.0.update(&[x]);
    }
    fn u16(&mut self, x: u16) {
        self.0.update(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.0.update(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.update(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    fn complex(&mut self, z: Complex) {
        self.f64(z.re);
        self.f64(z.im);
    }
    fn pose(&mut self, p: Isometry) {
        self.complex(p.alpha);
        self.complex(p.beta);
        self.u8(p.parity.bit());
    }
}

/// Reduce a moved pose on `s`; on the (impossible for bounded speeds, finite poses) failure keep
/// `previous`.
///
/// `inner_sq` is [`inner_chart_radius_sq`]: a pose strictly inside that circle is returned as it
/// is, exactly what `try_reduce_pose` returns for it, without the call.
#[inline]
fn reduce_on(s: &Surface, inner_sq: f64, pose: Isometry, previous: Isometry) -> Isometry {
    if inside_inner(inner_sq, pose) {
        return pose;
    }
    reduce_outer(s, pose, || previous)
}

/// Whether `pose` is strictly inside the circle [`inner_chart_radius_sq`].
#[inline]
fn inside_inner(inner_sq: f64, pose: Isometry) -> bool {
    pose.beta.norm_sqr() < inner_sq * pose.alpha.norm_sqr()
}

/// A body on the exact geodesic flow: its pose advances by its cached step element.
trait FreeBody {
    fn pose_mut(&mut self) -> &mut Isometry;
    fn step(&self) -> Isometry;
}

impl FreeBody for Rock {
    fn pose_mut(&mut self) -> &mut Isometry {
        &mut self.pose
    }
    fn step(&self) -> Isometry {
        self.step
    }
}

impl FreeBody for Bullet {
    fn pose_mut(&mut self) -> &mut Isometry {
        &mut self.pose
    }
    fn step(&self) -> Isometry {
        self.step
    }
}

/// One exact-flow step of every body, renormalised and reduced: the same poses as
/// [`reduce_on`] body by body, in two passes so that "near the rim?" (a coin toss for the branch
/// predictor, ~30 % on the octagon) is a bit in a word, not a branch: move all, then reduce the
/// flagged.
fn exact_flow<T: FreeBody>(s: &Surface, inner_sq: f64, bodies: &mut [T], bits: &mut Vec<u64>) {
    let k = s.kappa;
    bits.clear();
    for chunk in bodies.chunks_mut(64) {
        let mut word = 0u64;
        for (i, b) in chunk.iter_mut().enumerate() {
            let step = b.step();
            let pose = b.pose_mut();
            let moved = renormalize(k, pose.mul_raw(k, step));
            word |= u64::from(!inside_inner(inner_sq, moved)) << i;
            *pose = moved;
        }
        bits.push(word);
    }
    for (w, &word) in bits.iter().enumerate() {
        let mut m = word;
        while m != 0 {
            let b = &mut bodies[w * 64 + m.trailing_zeros() as usize];
            m &= m - 1;
            let step = b.step();
            let pose = b.pose_mut();
            let moved = *pose;
            // The pose before the move, for the (impossible) failure: recomputed, not stored.
            *pose = reduce_outer(s, moved, || moved.mul_raw(k, step.inverse()));
        }
    }
}

/// [`reduce_on`] past its inner-circle test; `previous` is called only if the reduction fails.
#[inline]
fn reduce_outer(s: &Surface, pose: Isometry, previous: impl FnOnce() -> Isometry) -> Isometry {
    // `try_reduce_pose`'s own first test, same arithmetic in the same order: inside every
    // side (up to its tolerance), the pose is returned as it is.
    // (No side above the tolerance: its largest test, as `worst_side` finds it, is not
    // either; NaN tests are skipped by both.)
    let x = pose.embed_position(s.kappa);
    if crate::collide::tables(s.kind).sides_above(x, REDUCE_TOLERANCE) == 0 {
        return pose;
    }
    match s.try_reduce_pose(pose) {
        Ok(r) => r.value,
        Err(e) => {
            debug_assert!(false, "reduction failed ({e}) for {pose:?}");
            previous()
        }
    }
}

/// `tan_κ(inradius/2)²·(1 − 10⁻⁹)`: a point with `|a|²` below it is inside the inscribed circle
/// of D by a margin that covers `kappa-geom`'s own rounding of the same bound, so its reduction
/// is the identity.
fn inner_chart_radius_sq(s: &Surface) -> f64 {
    let r = s.kappa.chart_radius(s.inradius);
    r * r * (1.0 - 1e-9)
}

fn retain_alive<T>(v: &mut Vec<T>, dead: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        let keep = !dead[i];
        i += 1;
        keep
    });
}

fn rock_view(r: &Rock) -> EntityView {
    EntityView {
        id: r.id,
        kind: EntityKind::Rock(r.size),
        pose: r.pose,
        velocity: Twist::new(0.0, r.vel),
        radius: r.size.radius(),
        owner: None,
        lives: 0,
        score: 0,
        invulnerable_ticks: 0,
    }
}

fn bullet_view(b: &Bullet) -> EntityView {
    EntityView {
        id: b.id,
        kind: EntityKind::Bullet,
        pose: b.pose,
        velocity: Twist::new(0.0, b.vel),
        radius: BULLET_RADIUS,
        owner: Some(b.owner),
        lives: 0,
        score: 0,
        invulnerable_ticks: 0,
    }
}
