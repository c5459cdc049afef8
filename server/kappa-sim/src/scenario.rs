//! Ready-made worlds for benchmarks and tests.
//!
//! - [`standard_match`] and [`standard_inputs`]: the tick benchmark's crowded match.
//! - [`bot_match`] and [`step_bots`]: a match as the game plays it, 8 [`Bot`]s stepping it.
//! - [`held_by_slot`]: one tick's inputs as the buttons each slot holds (what a snapshot
//!   publisher takes).

use core::f64::consts::PI;

use kappa_geom::{Complex, Isometry, Parity, SurfaceKind, c};

use crate::bot::Bot;
use crate::config::{
    BULLET_RADIUS, BULLET_RANGE, BULLET_SPEED, MatchConfig, ROCK_SPEED, SPLIT_SPEEDUP,
};
use crate::entity::RockSize;
use crate::input::{Buttons, Input, PlayerId};
use crate::rng::Rng;
use crate::world::World;

/// Ships in the standard match.
pub const STANDARD_SHIPS: u8 = 8;
/// Rocks in the standard match.
pub const STANDARD_ROCKS: usize = 48;
/// Bullets in the standard match (16 per ship, the per-ship cap).
pub const STANDARD_BULLETS: usize = 128;

/// The standard match of the tick benchmark: 8 ships (PvP and friendly fire on, so every pair
/// kind is live), 48 rocks (16 of each size) and 128 bullets, all at area-uniform random places
/// of `kind`'s domain (no rock on a ship, no bullet on a rock or ship), waves off. The ships
/// have their spawn invulnerability (2 s). The same seed gives the same world.
#[must_use]
pub fn standard_match(kind: SurfaceKind, seed: u64) -> World {
    let config = MatchConfig {
        pvp: true,
        friendly_fire: true,
        waves: false,
        ..MatchConfig::new(kind)
    };
    let mut world = World::new(config, seed);
    for p in 0..STANDARD_SHIPS {
        let id = PlayerId::new(p).expect("8 < MAX_PLAYERS");
        // A fresh world has every slot free.
        world.join(id).expect("slot is free in a fresh world");
    }
    let mut rng = Rng::new(seed ^ 0x5eed_5eed);
    let k = kind.kappa();
    let s = kind.surface();
    let half = s.chart_box_half;
    let lambda_max = k
        .lambda(Complex::ZERO)
        .max(k.lambda(c(s.chart_circumradius, 0.0)));
    // Area-uniform random poses whose disk of radius `r` touches no ship or rock placed so far
    // (rocks may overlap rocks: they pass through each other), so the first tick starts from
    // the standard population instead of resolving a pile of overlaps.
    let place = |rng: &mut Rng, world: &World, r: f64, clear_rocks: bool| -> Isometry {
        loop {
            let z = c(rng.range(-half, half), rng.range(-half, half));
            if !s.contains(z) {
                continue;
            }
            let l = k.lambda(z) / lambda_max;
            if rng.unit() >= l * l {
                continue;
            }
            let free = |e: crate::entity::EntityView| {
                s.distance_reduced(z, e.pose.position()) > r + e.radius
            };
            let ok = world.ships().all(free) && (!clear_rocks || world.rocks().all(free));
            if ok {
                return Isometry::from_pose(k, z, rng.range(-PI, PI), Parity::Even);
            }
        }
    };
    for i in 0..STANDARD_ROCKS {
        let size = RockSize::ALL[i % 3];
        let speed = ROCK_SPEED * SPLIT_SPEEDUP.powi(size.index() as i32);
        let pose = place(&mut rng, &world, size.radius(), false);
        world.spawn_rock(size, pose, c(speed, 0.0));
    }
    for i in 0..STANDARD_BULLETS {
        let owner = PlayerId::new((i % usize::from(STANDARD_SHIPS)) as u8)
            .expect("owner < 8 < MAX_PLAYERS");
        let pose = place(&mut rng, &world, BULLET_RADIUS, true);
        let range = rng.range(0.5, BULLET_RANGE);
        world.spawn_bullet(owner, pose, Complex::real(BULLET_SPEED), range);
    }
    world
}

/// The standard match's inputs for one tick: every ship turns left, thrusts and fires (fire is
/// held back by the per-ship bullet cap while 16 are alive).
#[must_use]
pub fn standard_inputs(world: &World) -> Vec<Input> {
    world
        .players()
        .map(|p| Input {
            tick: world.tick(),
            player: p.id,
            buttons: Buttons::LEFT | Buttons::THRUST | Buttons::FIRE,
        })
        .collect()
}

/// A match as the game plays it: PvP with friendly fire, seed `seed`, 8 players joined and a
/// [`Bot`] for each (step them with [`step_bots`]).
#[must_use]
pub fn bot_match(kind: SurfaceKind, seed: u64) -> (World, Vec<Bot>) {
    let config = MatchConfig {
        pvp: true,
        friendly_fire: true,
        ..MatchConfig::new(kind)
    };
    let mut world = World::new(config, seed);
    let mut bots = Vec::new();
    for p in 0..8 {
        let id = PlayerId::new(p).expect("slot");
        world.join(id).expect("free slot");
        bots.push(Bot::new(id));
    }
    (world, bots)
}

/// One tick of `bots` playing `world`: their inputs, stepped. Returns the buttons each slot
/// held ([`held_by_slot`]).
pub fn step_bots(world: &mut World, bots: &mut [Bot]) -> [Buttons; 16] {
    let inputs: Vec<_> = bots.iter_mut().map(|b| b.input(world)).collect();
    world.step(&inputs);
    held_by_slot(&inputs)
}

/// One tick's `inputs` as the buttons each player slot holds (`NONE` for a slot without one).
#[must_use]
pub fn held_by_slot(inputs: &[Input]) -> [Buttons; 16] {
    let mut buttons = [Buttons::NONE; 16];
    for i in inputs {
        buttons[i.player.index()] = i.buttons;
    }
    buttons
}
