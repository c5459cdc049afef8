//! Waves: when waves are on and no rock is left, a delay, then a new wave of large rocks at
//! places clear of every ship (the full clearance where the field allows, else a minimum; a
//! wave that finds no place at all is not started: it is tried again after the delay).

use core::f64::consts::PI;

use kappa_geom::{Isometry, Parity, c};

use super::World;
use crate::config::{
    ROCK_SPAWN_CLEARANCE, ROCK_SPAWN_MIN_CLEARANCE, ROCK_SPEED, SHIP_RADIUS, WAVE_BASE_ROCKS,
    WAVE_DELAY_TICKS, WAVE_EXTRA_ROCKS, WAVE_MAX_ROCKS,
};
use crate::entity::RockSize;
use crate::event::Event;
use crate::rng::KeyKind;

impl World {
    pub(super) fn waves(&mut self) {
        if !self.config.waves || !self.rocks.is_empty() {
            return;
        }
        if self.wave_timer > 0 {
            self.wave_timer -= 1;
            return;
        }
        let n = (WAVE_BASE_ROCKS + WAVE_EXTRA_ROCKS * self.wave).min(WAVE_MAX_ROCKS);
        let radius = RockSize::Large.radius();
        let mut places = Vec::with_capacity(n as usize);
        self.begin_draw(KeyKind::Wave);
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
                && d >= ROCK_SPAWN_MIN_CLEARANCE
            {
                places.push((z, heading));
            }
        }
        // Ships crowd the whole field: no wave yet, try again after the delay.
        if places.is_empty() {
            self.wave_timer = WAVE_DELAY_TICKS;
            return;
        }
        self.wave += 1;
        self.wave_timer = WAVE_DELAY_TICKS;
        self.events.push(Event::WaveStarted { wave: self.wave });
        let k = self.kappa();
        for (z, heading) in places {
            let pose = Isometry::from_pose(k, z, heading, Parity::Even);
            let rock = self.make_rock(RockSize::Large, pose, c(ROCK_SPEED, 0.0));
            self.rocks.push(rock);
        }
    }
}
