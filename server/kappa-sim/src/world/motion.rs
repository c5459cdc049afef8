//! Motion: one step of every rock, bullet and ship (each pose renormalised and reduced into
//! D), firing (a ship's shots, time alive and glued-edge crossings go into its player's round
//! stats), and the constructors of bullets and rocks (which cache their exact-flow step).
//!
//! The free bodies move by [`exact_flow`] unless the match selects another
//! [`Integrator`]; ships by the Strang splitting of [`ship_step`].

use kappa_geom::{Complex, Isometry, Surface, c};

use super::World;
use crate::config::{
    BULLET_RANGE, BULLET_SPEED, FIRE_COOLDOWN_TICKS, MAX_BULLETS_PER_SHIP, MAX_PLAYERS,
    SHIP_MAX_SPEED, SHIP_THRUST, SHIP_TURN_RATE, TICK,
};
use crate::entity::{Bullet, EntityKind, Rock, RockSize};
use crate::event::{DestroyCause, Event};
use crate::input::{Buttons, PlayerId};
use crate::integrate::{Integrator, free_step, free_step_element, renormalize, ship_step};
use crate::reduce::{inside_inner, reduce_on, reduce_outer};
use crate::round::{RoundPhase, RoundStats};

impl World {
    /// Reduce a moved pose; on the (impossible for bounded speeds) failure keep `previous`.
    pub(super) fn reduce(&self, pose: Isometry, previous: Isometry) -> Isometry {
        reduce_on(self.surface, self.derived.inner_sq, pose, previous)
    }

    pub(super) fn move_rocks(&mut self) {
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

    pub(super) fn move_bullets(&mut self) {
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

    pub(super) fn move_ships(&mut self) {
        let k = self.kappa();
        let playing = self.round.phase == RoundPhase::Playing;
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
            let moved = pose;
            let pose = self.reduce(moved, s.pose);
            let fire = buttons.contains(Buttons::FIRE)
                && s.cooldown == 0
                && alive[s.owner.index()] < MAX_BULLETS_PER_SHIP;
            if playing && let Some(p) = self.players[s.owner.index()].as_mut() {
                count_motion(&mut p.stats, moved, pose, fire);
            }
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

    pub(super) fn make_bullet(
        &mut self,
        owner: PlayerId,
        pose: Isometry,
        vel: Complex,
        range: f64,
    ) -> Bullet {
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

    pub(super) fn make_rock(&mut self, size: RockSize, pose: Isometry, vel: Complex) -> Rock {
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
}

/// A ship's tick in its round stats: one more tick alive, a shot if it fired, and a crossing if
/// the reduction moved its pose by a deck map — the reduction returns a pose inside D bit for
/// bit unchanged, so "moved" is "crossed a glued edge" (a corner crossing, two sides at once,
/// counts once), and the deck map reverses orientation exactly when the parity flipped.
fn count_motion(stats: &mut RoundStats, moved: Isometry, reduced: Isometry, fired: bool) {
    stats.ticks_alive += 1;
    stats.shots += u32::from(fired);
    if reduced.parity != moved.parity {
        stats.mirrored_crossings += 1;
    } else if reduced != moved {
        stats.crossings += 1;
    }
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
