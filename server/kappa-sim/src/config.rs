//! Every game constant, once, with its unit; and the per-match options ([`MatchConfig`]).
//!
//! Units: lengths in metric units of the surface (curvature radius 1 for κ = ±1), times in
//! seconds or ticks, speeds in metric units per second. Scale: the smallest surface is the torus
//! (side 2.378, area 5.66), RP² has area 2π and a closed line of length π, the octagon area 4π
//! and inradius 1.53. The largest body (a large rock, radius 0.16) is ≈ 1/6 of the curvature
//! radius and ≈ 1/15 of the torus side, so it looks round and small on every surface.

use kappa_geom::SurfaceKind;

use crate::integrate::Integrator;

/// The fixed tick, s (60 Hz).
pub const TICK: f64 = 1.0 / 60.0;
/// Ticks per second.
pub const TICKS_PER_SECOND: u32 = 60;

/// The most players in one match (player ids are `0..MAX_PLAYERS`).
pub const MAX_PLAYERS: u8 = 16;
/// The most lives a match may grant a player.
pub const MAX_LIVES: u8 = 9;

/// Ship radius, metric units.
pub const SHIP_RADIUS: f64 = 0.06;
/// Ship turn rate while a turn button is held, rad/s.
pub const SHIP_TURN_RATE: f64 = 3.5;
/// Ship thrust (acceleration along the nose), metric units/s².
pub const SHIP_THRUST: f64 = 1.2;
/// Ship speed cap, metric units/s (the body velocity is clamped to it after each half kick).
pub const SHIP_MAX_SPEED: f64 = 0.8;
/// Ticks between two shots of one ship (0.2 s).
pub const FIRE_COOLDOWN_TICKS: u16 = 12;
/// The most bullets of one ship alive at once.
pub const MAX_BULLETS_PER_SHIP: usize = 16;
/// Ticks from a death to the respawn (1.5 s).
pub const RESPAWN_TICKS: u16 = 90;
/// Ticks of invulnerability after a (re)spawn (2 s).
pub const INVULNERABLE_TICKS: u16 = 120;
/// A respawn looks for a place at least this far (metric, centre to centre minus radii) from
/// every rock and other ship.
pub const SAFE_RESPAWN_CLEARANCE: f64 = 0.5;
/// Candidate places tried for a spawn; the best one is taken.
pub const SPAWN_CANDIDATES: u32 = 16;

/// Bullet radius, metric units.
pub const BULLET_RADIUS: f64 = 0.01;
/// Muzzle speed, added along the nose to the ship's body velocity, metric units/s.
pub const BULLET_SPEED: f64 = 1.4;
/// Distance a bullet travels before it expires, metric units. Longer than the torus side
/// (2.378) and RP²'s closed line (π), so a bullet can come round and hit its shooter.
pub const BULLET_RANGE: f64 = 3.4;
/// A bullet leaves this far ahead of the ship's centre (clear of the ship), metric units.
pub const MUZZLE_OFFSET: f64 = SHIP_RADIUS + BULLET_RADIUS + 0.01;

/// Rock radii by size (large, medium, small), metric units.
pub const ROCK_RADIUS: [f64; 3] = [0.16, 0.09, 0.05];
/// Points for destroying a rock, by size (the classic 20 / 50 / 100).
pub const ROCK_POINTS: [u32; 3] = [20, 50, 100];
/// Speed of a wave's large rocks, metric units/s.
pub const ROCK_SPEED: f64 = 0.25;
/// A split rock's children move at the parent's speed times this.
pub const SPLIT_SPEEDUP: f64 = 1.3;
/// The children's velocities are the parent's rotated by ± this, rad.
pub const SPLIT_ANGLE: f64 = 0.45;
/// The fastest a rock can be (a small rock, two splits from a wave rock), metric units/s.
pub const ROCK_MAX_SPEED: f64 = ROCK_SPEED * SPLIT_SPEEDUP * SPLIT_SPEEDUP;
/// Large rocks in wave n (n = 1, 2, …): `WAVE_BASE_ROCKS + WAVE_EXTRA_ROCKS·(n−1)`, at most
/// [`WAVE_MAX_ROCKS`].
pub const WAVE_BASE_ROCKS: u32 = 4;
/// See [`WAVE_BASE_ROCKS`].
pub const WAVE_EXTRA_ROCKS: u32 = 2;
/// See [`WAVE_BASE_ROCKS`].
pub const WAVE_MAX_ROCKS: u32 = 12;
/// Ticks from a cleared field to the next wave (2 s).
pub const WAVE_DELAY_TICKS: u16 = 120;
/// A wave rock spawns this far (metric, between the rims) from every ship where the field
/// allows it, …
pub const ROCK_SPAWN_CLEARANCE: f64 = 0.45;
/// … else at the clearest of its candidate places, if that is at least this far (a field
/// crowded with ships, e.g. a fresh round of 8 on the torus, still gets its rocks).
pub const ROCK_SPAWN_MIN_CLEARANCE: f64 = 0.2;
/// Points for shooting another player's ship (PvP).
pub const KILL_POINTS: u32 = 500;

/// Ticks of the results phase between two rounds (5 s): the field drifts on, nothing collides
/// or spawns, inputs are ignored, then the next round starts.
pub const RESULTS_TICKS: u16 = 5 * TICKS_PER_SECOND as u16;
/// The default PvP round time limit, ticks (3 min); see [`MatchConfig::round_ticks`].
pub const DEFAULT_ROUND_TICKS: u32 = 3 * 60 * TICKS_PER_SECOND;
/// The default PvP round score limit, points (ten kills); see [`MatchConfig::score_limit`].
pub const DEFAULT_SCORE_LIMIT: u32 = 10 * KILL_POINTS;

/// The fastest a bullet can be, metric units/s.
pub const BULLET_MAX_SPEED: f64 = SHIP_MAX_SPEED + BULLET_SPEED;
/// The largest radius of a body that probes the collision grid (ships and bullets).
pub const PROBE_MAX_RADIUS: f64 = SHIP_RADIUS;

/// No tunnelling: for every pair of kinds that collide, the largest relative displacement in one
/// tick (sum of the top speeds × h, a bound on the change of their distance) is below the sum of
/// their radii, so two bodies cannot pass through each other between two ticks.
const fn no_tunnelling(speed_a: f64, speed_b: f64, r_a: f64, r_b: f64) -> bool {
    (speed_a + speed_b) * TICK < r_a + r_b
}
const _: () = {
    let small = ROCK_RADIUS[2];
    assert!(ROCK_RADIUS[0] > ROCK_RADIUS[1] && ROCK_RADIUS[1] > small);
    assert!(no_tunnelling(
        BULLET_MAX_SPEED,
        ROCK_MAX_SPEED,
        BULLET_RADIUS,
        small
    ));
    assert!(no_tunnelling(
        BULLET_MAX_SPEED,
        SHIP_MAX_SPEED,
        BULLET_RADIUS,
        SHIP_RADIUS
    ));
    assert!(no_tunnelling(
        SHIP_MAX_SPEED,
        ROCK_MAX_SPEED,
        SHIP_RADIUS,
        small
    ));
    assert!(no_tunnelling(
        SHIP_MAX_SPEED,
        SHIP_MAX_SPEED,
        SHIP_RADIUS,
        SHIP_RADIUS
    ));
    // Collisions use the minimum over {id} ∪ N, exact below the octagon's δ₂ ≈ 2.2568 (§7.3).
    assert!(ROCK_RADIUS[0] + PROBE_MAX_RADIUS < 2.25);
    assert!(ROCK_SPAWN_MIN_CLEARANCE > 0.0 && ROCK_SPAWN_MIN_CLEARANCE < ROCK_SPAWN_CLEARANCE);
    // A muzzle outside the ship, so a shot does not hit its own ship at once.
    assert!(MUZZLE_OFFSET > SHIP_RADIUS + BULLET_RADIUS);
    // Bullets can come round the smallest closed geodesics (torus side 2.378, RP² line π).
    assert!(BULLET_RANGE > core::f64::consts::PI + MUZZLE_OFFSET);
};

/// The options of one match; recorded in the replay header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MatchConfig {
    /// The surface the match is played on.
    pub surface: SurfaceKind,
    /// Bullets hit other players' ships, and ships that touch destroy each other.
    pub pvp: bool,
    /// A ship's own bullets hit it (e.g. after coming round the surface).
    pub friendly_fire: bool,
    /// Lives per player, `1..=MAX_LIVES`; example 3.
    pub lives: u8,
    /// Whether waves of rocks spawn (off for scripted scenarios and tests).
    pub waves: bool,
    /// The integrator of free bodies (rocks and bullets). Ships always use the body-frame
    /// Strang splitting (GEOMETRY.md §6.7).
    pub free_motion: Integrator,
    /// PvP: a round ends after this many ticks of play (0 = no time limit). Ignored in co-op.
    pub round_ticks: u32,
    /// PvP: a round ends when a player's round score reaches this (0 = no score limit).
    /// Ignored in co-op.
    pub score_limit: u32,
}

impl MatchConfig {
    /// The default options on `surface`: no PvP, no friendly fire, 3 lives, waves, exact flow,
    /// the default PvP round limits ([`DEFAULT_ROUND_TICKS`], [`DEFAULT_SCORE_LIMIT`]).
    #[must_use]
    pub const fn new(surface: SurfaceKind) -> Self {
        Self {
            surface,
            pvp: false,
            friendly_fire: false,
            lives: 3,
            waves: true,
            free_motion: Integrator::Exact,
            round_ticks: DEFAULT_ROUND_TICKS,
            score_limit: DEFAULT_SCORE_LIMIT,
        }
    }

    /// Whether the options are in range (`lives` in `1..=MAX_LIVES`).
    #[must_use]
    pub const fn is_valid(&self) -> bool {
        self.lives >= 1 && self.lives <= MAX_LIVES
    }
}

impl Default for MatchConfig {
    fn default() -> Self {
        Self::new(SurfaceKind::Torus)
    }
}
