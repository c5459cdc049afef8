//! The naive baseline: all pairs × all images `{id} ∪ N`, by `Surface::distance_reduced`, for
//! the benchmark and the equivalence tests.

use kappa_geom::{Complex, Surface};

use super::{Bodies, Hit, Scratch};
use crate::config::{BULLET_RADIUS, SHIP_RADIUS};

impl Scratch {
    pub(super) fn detect_naive(&mut self, s: &Surface, bodies: &Bodies<'_>) {
        let touch = |za: Complex, zb: Complex, r: f64| s.distance_reduced(za, zb) < r;
        for (bi, b) in bodies.bullets.iter().enumerate() {
            let zp = b.pose.position();
            for (ri, r) in bodies.rocks.iter().enumerate() {
                if touch(zp, r.pose.position(), BULLET_RADIUS + r.size.radius()) {
                    self.hits.push(Hit::BulletRock {
                        bullet: bi as u32,
                        rock: ri as u32,
                    });
                }
            }
            for (si, sh) in bodies.ships.iter().enumerate() {
                if touch(zp, sh.pose.position(), BULLET_RADIUS + SHIP_RADIUS) {
                    self.hits.push(Hit::BulletShip {
                        bullet: bi as u32,
                        ship: si as u32,
                    });
                }
            }
        }
        for (si, sh) in bodies.ships.iter().enumerate() {
            let zp = sh.pose.position();
            for (ri, r) in bodies.rocks.iter().enumerate() {
                if touch(zp, r.pose.position(), SHIP_RADIUS + r.size.radius()) {
                    self.hits.push(Hit::ShipRock {
                        ship: si as u32,
                        rock: ri as u32,
                    });
                }
            }
            for (sj, other) in bodies.ships.iter().enumerate().skip(si + 1) {
                if touch(zp, other.pose.position(), 2.0 * SHIP_RADIUS) {
                    self.hits.push(Hit::ShipShip {
                        a: si as u32,
                        b: sj as u32,
                    });
                }
            }
        }
    }
}
