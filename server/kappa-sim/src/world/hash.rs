//! The state hash: XXH3 over the exact bits of the whole state, in a fixed order.

use kappa_geom::{Complex, Isometry};
use xxhash_rust::xxh3::Xxh3;

use super::World;
use crate::round::RoundStats;

impl World {
    /// A 64-bit hash of the exact bits of the whole state (every float by `to_bits`, every
    /// entity in id order, the draw counters). The seed is not hashed: it is a key, not state,
    /// and a revealed-key world (which never learns it) must reproduce the hashes. Caches derived from the state (step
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
        h.u32(cfg.round_ticks);
        h.u32(cfg.score_limit);
        h.u64(self.tick);
        for n in self.draws {
            h.u64(n);
        }
        h.u32(self.next_id);
        h.u32(self.wave);
        h.u16(self.wave_timer);
        h.u32(self.round.number);
        h.u8(self.round.phase.code());
        h.u32(self.round.timer);
        for p in &self.players {
            match p {
                None => h.u8(0),
                Some(p) => {
                    h.u8(1);
                    h.u8(p.lives);
                    h.stats(&p.stats);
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
    fn stats(&mut self, s: &RoundStats) {
        let RoundStats {
            score,
            rocks,
            kills,
            deaths,
            shots,
            hits,
            ticks_alive,
            crossings,
            mirrored_crossings,
        } = *s;
        for x in [
            score, rocks[0], rocks[1], rocks[2], kills, deaths, shots, hits,
        ] {
            self.u32(x);
        }
        for x in [ticks_alive, crossings, mirrored_crossings] {
            self.u32(x);
        }
    }
    fn pose(&mut self, p: Isometry) {
        self.complex(p.alpha);
        self.complex(p.beta);
        self.u8(p.parity.bit());
    }
}
