//! Steering from the reference tables alone, the way a person plays from what the screen shows:
//! predict every entity to the tick the input will apply at (SPEC §6.3), aim at the nearest rock
//! along the geodesic over every image of the surface, dodge a rock that closes in, thrust
//! toward a far target, fire when it is in the cone.
//!
//! The aim is kappa-sim's built-in bot (`kappa_sim::bot`) read off a [`Table`] instead of a
//! `World`: in the ship's own body chart (its pose's inverse) geodesics from the ship are rays,
//! so the argument of a rock's image is its bearing and its modulus grows with the distance.

use kappa_geom::{Complex, Isometry};
use kappa_net::{Predictor, RefBody, Table};
use kappa_proto::consts::{BUTTON_FIRE, BUTTON_THRUST, BUTTON_TURN_LEFT, BUTTON_TURN_RIGHT};
use kappa_proto::snapshot::RockSize;
use kappa_sim::config::{ROCK_RADIUS, SHIP_RADIUS};

/// Turn when the target is more than this off the nose, rad.
pub const AIM_TOLERANCE: f64 = 0.08;
/// Fire when the target is within this of the nose, rad.
pub const FIRE_CONE: f64 = 0.2;
/// Thrust toward a target within this of the nose, rad …
pub const THRUST_CONE: f64 = 0.6;
/// … farther than this, metric units …
pub const THRUST_MIN_DISTANCE: f64 = 0.7;
/// … while slower than this, metric units/s.
pub const THRUST_MAX_SPEED: f64 = 0.45;
/// A rock whose gap to the ship (distance minus both radii) will be below this within
/// [`DODGE_LOOKAHEAD_TICKS`], and shrinking, is a threat, metric units.
pub const DODGE_GAP: f64 = 0.12;
/// How far ahead the dodge looks, ticks (0.4 s).
pub const DODGE_LOOKAHEAD_TICKS: u64 = 24;
/// Only rocks within this gap now are checked for a threat, metric units.
pub const DODGE_RANGE: f64 = 0.6;
/// Thrust away from a threat when it is farther than this off the nose, rad (behind the ship).
pub const FLEE_ANGLE: f64 = 2.0;

/// The radius of a rock of a size, metric units (`kappa_sim::config::ROCK_RADIUS` is indexed
/// large, medium, small).
#[must_use]
pub const fn rock_radius(size: RockSize) -> f64 {
    match size {
        RockSize::Large => ROCK_RADIUS[0],
        RockSize::Medium => ROCK_RADIUS[1],
        RockSize::Small => ROCK_RADIUS[2],
    }
}

/// What the pilot decided, for tests and logs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Intent {
    /// No ship (dead, waiting to respawn, or a spectator).
    Idle,
    /// No rock in play.
    Cruise,
    /// Aiming at a rock: its id, bearing (rad, + to the ship's left) and distance (units).
    Aim(u32, f64, f64),
    /// Turning away from a closing rock: its id and bearing.
    Dodge(u32, f64),
}

/// The steering of one player.
#[derive(Clone, Debug, Default)]
pub struct Pilot {
    /// The last decision.
    pub intent: Option<Intent>,
}

impl Pilot {
    /// A fresh pilot.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The buttons for `tick` of the ship of `slot` in `table` (bits as SPEC §3).
    pub fn decide(&mut self, p: &Predictor, table: &Table, slot: u8, tick: u64) -> u8 {
        let (buttons, intent) = decide(p, table, slot, tick);
        self.intent = Some(intent);
        buttons
    }
}

/// Bearing (rad, + to the ship's own left) and chart radius of the nearest image of `target`
/// in the body chart of `ship`.
#[must_use]
pub fn bearing(p: &Predictor, ship: Isometry, target: Complex) -> (f64, f64) {
    let w = p.surface().in_frame_nearest(ship, target);
    (w.arg(), w.abs())
}

fn decide(p: &Predictor, table: &Table, slot: u8, tick: u64) -> (u8, Intent) {
    let k = p.surface().kappa;
    let ship = table.entities.values().find(|r| match r.body {
        RefBody::Ship { slot: s, .. } => s == slot,
        _ => false,
    });
    let Some(ship) = ship else {
        return (0, Intent::Idle);
    };
    let me = p.predict(ship, tick);
    let speed = me.velocity.abs();
    // Where the ship will be over the dodge lookahead if it keeps its course (computed once,
    // only when some rock is near).
    let mut ship_later = None;
    // (id, bearing, distance) of the nearest rock; (id, bearing, future gap) of the worst threat.
    let mut nearest: Option<(u32, f64, f64)> = None;
    let mut threat: Option<(u32, f64, f64)> = None;
    for (&id, r) in &table.entities {
        let RefBody::Rock { size, .. } = r.body else {
            continue;
        };
        let radii = SHIP_RADIUS + rock_radius(size);
        let now = p.predict(r, tick);
        let (angle, w) = bearing(p, me.pose, now.pose.position());
        let distance = k.distance_from_origin(Complex::real(w));
        if nearest.is_none_or(|(_, _, d)| distance < d) {
            nearest = Some((id, angle, distance));
        }
        let gap = distance - radii;
        if gap < DODGE_RANGE {
            let later = p.predict(r, tick + DODGE_LOOKAHEAD_TICKS);
            let ship_pose = *ship_later
                .get_or_insert_with(|| p.predict(ship, tick + DODGE_LOOKAHEAD_TICKS).pose);
            let (_, wl) = bearing(p, ship_pose, later.pose.position());
            let gap_later = k.distance_from_origin(Complex::real(wl)) - radii;
            if gap_later < gap
                && gap_later < DODGE_GAP
                && threat.is_none_or(|(_, _, g)| gap_later < g)
            {
                threat = Some((id, angle, gap_later));
            }
        }
    }
    let turn_toward = |angle: f64| {
        if angle > AIM_TOLERANCE {
            BUTTON_TURN_LEFT
        } else if angle < -AIM_TOLERANCE {
            BUTTON_TURN_RIGHT
        } else {
            0
        }
    };
    if let Some((id, angle, _)) = threat {
        // Turn the tail toward it and thrust away; shoot it if it is in front anyway.
        let mut b = if angle.abs() < FLEE_ANGLE {
            if angle > 0.0 {
                BUTTON_TURN_RIGHT
            } else {
                BUTTON_TURN_LEFT
            }
        } else {
            BUTTON_THRUST
        };
        if angle.abs() < FIRE_CONE {
            b |= BUTTON_FIRE;
        }
        return (b, Intent::Dodge(id, angle));
    }
    let Some((id, angle, distance)) = nearest else {
        return (0, Intent::Cruise);
    };
    let mut b = turn_toward(angle);
    if angle.abs() < THRUST_CONE && distance > THRUST_MIN_DISTANCE && speed < THRUST_MAX_SPEED {
        b |= BUTTON_THRUST;
    }
    if angle.abs() < FIRE_CONE {
        b |= BUTTON_FIRE;
    }
    (b, Intent::Aim(id, angle, distance))
}

#[cfg(test)]
mod tests {
    use super::*;
    use kappa_geom::{Isometry, Parity, SurfaceKind};
    use kappa_net::Reference;

    fn table(p: &Predictor, ship: Isometry, rock: Isometry, rock_speed: u16) -> Table {
        let mut t = Table {
            tick: 0,
            ..Table::default()
        };
        t.entities.insert(
            1,
            Reference {
                anchor: 0,
                pose: p.quantize(ship),
                body: RefBody::Ship {
                    slot: 0,
                    flags: 0,
                    buttons: 0,
                    ux: 0,
                    uy: 0,
                },
            },
        );
        t.entities.insert(
            2,
            Reference {
                anchor: 0,
                pose: p.quantize(rock),
                body: RefBody::Rock {
                    size: RockSize::Large,
                    speed: rock_speed,
                },
            },
        );
        t
    }

    fn pose(kind: SurfaceKind, x: f64, y: f64, heading: f64) -> Isometry {
        let k = kind.kappa();
        Isometry::from_pose(k, kappa_geom::c(x, y), heading, Parity::Even)
    }

    #[test]
    fn turns_toward_a_rock_on_the_left_and_fires_when_aligned() {
        for kind in SurfaceKind::ALL {
            let p = Predictor::new(kind, 2);
            // Ship at the origin facing +x; a still rock up the +y axis (to its left).
            let t = table(&p, pose(kind, 0.0, 0.0, 0.0), pose(kind, 0.0, 0.3, 0.0), 0);
            let b = Pilot::new().decide(&p, &t, 0, 0);
            assert_eq!(b & BUTTON_TURN_LEFT, BUTTON_TURN_LEFT, "{kind}: {b:#x}");
            assert_eq!(b & BUTTON_FIRE, 0, "{kind}: not yet aligned");
            // Dead ahead and far: fire and no turn.
            let t = table(&p, pose(kind, 0.0, 0.0, 0.0), pose(kind, 0.25, 0.0, 0.0), 0);
            let mut pilot = Pilot::new();
            let b = pilot.decide(&p, &t, 0, 0);
            assert_eq!(
                b & (BUTTON_TURN_LEFT | BUTTON_TURN_RIGHT),
                0,
                "{kind}: {b:#x}"
            );
            assert_eq!(b & BUTTON_FIRE, BUTTON_FIRE, "{kind}: {b:#x}");
            assert!(matches!(pilot.intent, Some(Intent::Aim(2, _, _))));
        }
    }

    #[test]
    fn dodges_a_rock_that_closes_in() {
        for kind in SurfaceKind::ALL {
            let p = Predictor::new(kind, 2);
            // A rock on the ship's left (0.3 units: the chart has λ = 2 at the origin), heading
            // straight at it (heading −π/2) at 0.5 units/s.
            let rock = pose(kind, 0.0, 0.15, -core::f64::consts::FRAC_PI_2);
            let t = table(&p, pose(kind, 0.0, 0.0, 0.0), rock, 1024);
            let mut pilot = Pilot::new();
            let b = pilot.decide(&p, &t, 0, 0);
            assert!(
                matches!(pilot.intent, Some(Intent::Dodge(2, _))),
                "{kind}: {:?}",
                pilot.intent
            );
            assert_eq!(
                b & BUTTON_TURN_RIGHT,
                BUTTON_TURN_RIGHT,
                "{kind}: turns its tail to it"
            );
        }
    }

    #[test]
    fn no_ship_no_buttons() {
        let p = Predictor::new(SurfaceKind::Torus, 2);
        let t = Table::default();
        let mut pilot = Pilot::new();
        assert_eq!(pilot.decide(&p, &t, 3, 10), 0);
        assert_eq!(pilot.intent, Some(Intent::Idle));
    }
}
