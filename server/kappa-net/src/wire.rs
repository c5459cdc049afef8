//! What a `Welcome` tells a client about the match (SPEC §4.1): the simulation constants in wire
//! order ([`wire_constants`]) and the outlines of ships, rocks and bullets ([`shapes`]).

use kappa_geom::Complex;
use kappa_sim::config::{SHIP_MAX_SPEED, SHIP_THRUST, SHIP_TURN_RATE, TICK};

/// The simulation constants a client needs, in wire order (SPEC §4.1 `constants`): ship radius,
/// rock radii (small, medium, large), bullet radius, ship turn rate (rad/s), ship thrust
/// (units/s²), ship speed cap (units/s), muzzle speed (units/s), bullet range (units), tick (s).
/// The client's ship predictor uses exactly these values.
#[must_use]
pub fn wire_constants() -> Vec<f64> {
    use kappa_sim::config::{BULLET_RADIUS, BULLET_RANGE, BULLET_SPEED, ROCK_RADIUS, SHIP_RADIUS};
    vec![
        SHIP_RADIUS,
        ROCK_RADIUS[2],
        ROCK_RADIUS[1],
        ROCK_RADIUS[0],
        BULLET_RADIUS,
        SHIP_TURN_RATE,
        SHIP_THRUST,
        SHIP_MAX_SPEED,
        BULLET_SPEED,
        BULLET_RANGE,
        TICK,
    ]
}

/// Outlines in body coordinates (x forward, y to the left) as fractions ×127 of the body's
/// radius, in wire order: ship, rock small, rock medium, rock large, bullet (SPEC §4.1).
#[must_use]
pub fn shapes() -> Vec<Vec<[i8; 2]>> {
    // The classic Asteroids ship: a nose, two wing tips and a notch at the back.
    let ship = vec![[127, 0], [-90, 80], [-50, 0], [-90, -80]];
    // Rocks: lumpy polygons, one per size, fixed so every client draws the same rock.
    let rock = |bumps: &[i8]| -> Vec<[i8; 2]> {
        let n = bumps.len();
        bumps
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                let a = core::f64::consts::TAU * i as f64 / n as f64;
                let r = f64::from(r);
                // |r| ≤ 127 and |cos|, |sin| ≤ 1: the products fit an i8.
                [
                    (r * libm_cos(a)).round() as i8,
                    (r * libm_sin(a)).round() as i8,
                ]
            })
            .collect()
    };
    let small = rock(&[127, 100, 120, 95, 127, 105, 118]);
    let medium = rock(&[127, 96, 118, 127, 92, 120, 104, 127, 98]);
    let large = rock(&[120, 127, 94, 116, 127, 100, 121, 90, 127, 110, 99]);
    let bullet = vec![[127, 0], [0, 127], [-127, 0], [0, -127]];
    vec![ship, small, medium, large, bullet]
}

fn libm_cos(x: f64) -> f64 {
    Complex::cis(x).re
}

fn libm_sin(x: f64) -> f64 {
    Complex::cis(x).im
}
