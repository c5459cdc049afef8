//! The broad phase against the naive baseline: the same hit sets on random and crowded
//! bodies of every surface.

use kappa_geom::{Complex, Isometry, Parity, Surface, SurfaceKind, c};

use super::{Bodies, CollisionMode, Scratch};
use crate::entity::{Bullet, EntityId, Rock, RockSize, Ship};
use crate::input::PlayerId;

/// SplitMix64 in [0, 1).
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random pose in D, mostly within 0.3 of the boundary (where images matter), by pulling
/// chart points toward the rim of D's box and rejecting those outside D.
fn pose_near_edge(s: &Surface, rng: &mut Rng) -> Isometry {
    let k = s.kappa;
    let half = s.chart_box_half;
    loop {
        let u = 2.0 * rng.unit() - 1.0;
        let v = 2.0 * rng.unit() - 1.0;
        // Push |u|, |v| toward 1: most points land near the sides and corners.
        let f = |t: f64| t.signum() * t.abs().powf(0.3);
        let z = c(f(u) * half, f(v) * half);
        if s.contains(z) {
            let parity = if rng.unit() < 0.5 {
                Parity::Even
            } else {
                Parity::Odd
            };
            return Isometry::from_pose(k, z, 6.0 * rng.unit(), parity);
        }
    }
}

/// Bodies with the given poses: rocks of every size in turn, ships and bullets.
fn bodies(
    rocks: impl Iterator<Item = Isometry>,
    ships: impl Iterator<Item = Isometry>,
    bullets: impl Iterator<Item = Isometry>,
) -> (Vec<Rock>, Vec<Ship>, Vec<Bullet>) {
    let id = |i: usize| EntityId(i as u32 + 1);
    let owner = PlayerId::new(0).expect("0 < MAX_PLAYERS");
    let rocks = rocks
        .enumerate()
        .map(|(i, pose)| Rock {
            id: id(i),
            size: RockSize::ALL[i % 3],
            pose,
            vel: Complex::ZERO,
            step: Isometry::IDENTITY,
        })
        .collect();
    let ships = ships
        .enumerate()
        .map(|(i, pose)| Ship {
            id: id(100 + i),
            owner,
            pose,
            vel: Complex::ZERO,
            turn_rate: 0.0,
            cooldown: 0,
            invulnerable: 0,
        })
        .collect();
    let bullets = bullets
        .enumerate()
        .map(|(i, pose)| Bullet {
            id: id(200 + i),
            owner,
            pose,
            vel: Complex::ZERO,
            range_left: 1.0,
            step: Isometry::IDENTITY,
            step_len: 0.0,
        })
        .collect();
    (rocks, ships, bullets)
}

/// Detect with both methods, assert the same hits; return (hits, overflowing images).
fn same_hits(
    s: &Surface,
    (rocks, ships, bullets): &(Vec<Rock>, Vec<Ship>, Vec<Bullet>),
) -> (usize, usize) {
    let bodies = Bodies {
        ships,
        rocks,
        bullets,
    };
    let mut a = Scratch::default();
    let mut b = Scratch::default();
    a.detect(CollisionMode::BroadPhase, s, &bodies);
    b.detect(CollisionMode::Naive, s, &bodies);
    assert_eq!(a.hits, b.hits, "{}", s.kind);
    (a.hits.len(), a.overflow.len())
}

/// The broad phase finds exactly the naive hit set for random bodies near edges and
/// corners, on every surface (the grid, the candidate tables and the chart-circle tests
/// never drop a contact).
#[test]
fn broad_equals_naive_near_edges() {
    let mut rng = Rng(7);
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let mut total = 0;
        for _ in 0..150 {
            let mut pose = || pose_near_edge(s, &mut rng);
            let rocks: Vec<_> = (0..24).map(|_| pose()).collect();
            let ships: Vec<_> = (0..8).map(|_| pose()).collect();
            let bullets: Vec<_> = (0..64).map(|_| pose()).collect();
            let set = bodies(rocks.into_iter(), ships.into_iter(), bullets.into_iter());
            total += same_hits(s, &set).0;
        }
        assert!(
            total > 500,
            "{kind}: only {total} contacts: the test is too sparse"
        );
    }
}

/// Crowds: dozens of rocks and ships piled into one spot near a side, so that cells
/// overflow their lanes; the broad phase still finds exactly the naive hit set.
#[test]
fn crowded_cells_equal_naive() {
    let mut rng = Rng(11);
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        let (mut total, mut overflowed) = (0, 0);
        for _ in 0..40 {
            let centre = pose_near_edge(s, &mut rng);
            let mut near = |spread: f64| {
                let d = c(spread * (rng.unit() - 0.5), spread * (rng.unit() - 0.5));
                let p = centre.compose(k, Isometry::translation_to(k, d));
                s.try_reduce_pose(p).map_or(centre, |r| r.value)
            };
            let rocks: Vec<_> = (0..40).map(|_| near(0.3)).collect();
            let ships: Vec<_> = (0..8).map(|_| near(0.4)).collect();
            let bullets: Vec<_> = (0..64).map(|_| near(0.6)).collect();
            let set = bodies(rocks.into_iter(), ships.into_iter(), bullets.into_iter());
            let (hits, over) = same_hits(s, &set);
            total += hits;
            overflowed += over;
        }
        assert!(total > 500, "{kind}: only {total} contacts");
        assert!(
            overflowed > 100,
            "{kind}: only {overflowed} overflowing images"
        );
    }
}
