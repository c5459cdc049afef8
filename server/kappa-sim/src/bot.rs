//! Built-in deterministic bots: aim at the nearest rock along the geodesic, thrust, fire.
//!
//! A bot reads only the world's state, so its inputs are a pure function of it; they are
//! recorded like any player's.

use kappa_geom::{Complex, Isometry};

use crate::entity::{EntityId, EntityView};
use crate::input::{Buttons, Input, PlayerId};
use crate::world::World;

/// Ticks between two searches for the nearest rock (between them the bot keeps its target).
pub const RETARGET_TICKS: u8 = 15;
/// Turn when the target is more than this off the nose, rad.
const AIM_TOLERANCE: f64 = 0.08;
/// Fire when the target is within this of the nose, rad.
const FIRE_CONE: f64 = 0.2;
/// Thrust when the target is within this of the nose, rad …
const THRUST_CONE: f64 = 0.6;
/// … and farther than this, metric units …
const THRUST_MIN_DISTANCE: f64 = 0.7;
/// … and the ship slower than this, metric units/s.
const THRUST_MAX_SPEED: f64 = 0.45;

/// One bot player.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bot {
    player: PlayerId,
    target: Option<EntityId>,
    retarget_in: u8,
}

/// The target's direction and chart radius in the ship's own frame, over the nearest image.
/// In the body chart of the ship (its pose's inverse), geodesics from the ship are rays, so
/// `arg` is the bearing (positive = to the ship's own left) and |w| grows with the distance.
fn bearing(world: &World, ship: Isometry, target: Complex) -> (f64, f64) {
    let w = world.surface().in_frame_nearest(ship, target);
    (w.arg(), w.abs())
}

impl Bot {
    /// A bot playing `player` (which must have joined for its inputs to count).
    #[must_use]
    pub const fn new(player: PlayerId) -> Self {
        Self {
            player,
            target: None,
            retarget_in: 0,
        }
    }

    /// The player it plays.
    #[must_use]
    pub const fn player(&self) -> PlayerId {
        self.player
    }

    /// This tick's input.
    pub fn input(&mut self, world: &World) -> Input {
        let none = Input {
            tick: world.tick(),
            player: self.player,
            buttons: Buttons::NONE,
        };
        let Some(ship) = world.ship_of(self.player) else {
            return none;
        };
        let current = self.target.and_then(|id| world.entity(id));
        let target = match current {
            Some(t) if self.retarget_in > 0 => {
                self.retarget_in -= 1;
                t
            }
            _ => {
                self.retarget_in = RETARGET_TICKS;
                let Some(t) = nearest_rock(world, &ship) else {
                    self.target = None;
                    return none;
                };
                self.target = Some(t.id);
                t
            }
        };
        let (angle, w) = bearing(world, ship.pose, target.pose.position());
        let distance = world.surface().kappa.distance_from_origin(Complex::real(w));
        let mut b = Buttons::NONE;
        if angle > AIM_TOLERANCE {
            b = b | Buttons::LEFT;
        } else if angle < -AIM_TOLERANCE {
            b = b | Buttons::RIGHT;
        }
        if angle.abs() < THRUST_CONE
            && distance > THRUST_MIN_DISTANCE
            && ship.velocity.speed() < THRUST_MAX_SPEED
        {
            b = b | Buttons::THRUST;
        }
        if angle.abs() < FIRE_CONE {
            b = b | Buttons::FIRE;
        }
        Input { buttons: b, ..none }
    }
}

fn nearest_rock(world: &World, ship: &EntityView) -> Option<EntityView> {
    let mut best: Option<(f64, EntityView)> = None;
    for r in world.rocks() {
        let (_, w) = bearing(world, ship.pose, r.pose.position());
        if best.is_none_or(|(bw, _)| w < bw) {
            best = Some((w, r));
        }
    }
    best.map(|(_, r)| r)
}
