//! 10⁵ ticks of random inputs on every surface: no NaN, every entity inside the domain, free
//! rocks keep their speed bit for bit, ships respect the speed cap, ids stay ordered, and the
//! match goes on round after round.

use std::collections::BTreeMap;

use kappa_geom::SurfaceKind;
use kappa_sim::config::{MAX_LIVES, SHIP_MAX_SPEED};
use kappa_sim::{Buttons, EntityKind, Input, MatchConfig, PlayerId, World};

/// SplitMix64: a small fixed generator for the inputs.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

const TICKS: u64 = 100_000;
const PLAYERS: u8 = 4;

fn run(kind: SurfaceKind) {
    let config = MatchConfig {
        pvp: true,
        friendly_fire: true,
        lives: MAX_LIVES,
        ..MatchConfig::new(kind)
    };
    let mut w = World::new(config, 0xC0FFEE);
    let ids: Vec<PlayerId> = (0..PLAYERS)
        .map(|p| PlayerId::new(p).expect("< MAX_PLAYERS"))
        .collect();
    for &p in &ids {
        w.join(p).expect("free slot");
    }
    let mut rng = Rng(u64::from(kind as u8) + 1);
    let mut speeds: BTreeMap<u32, u64> = BTreeMap::new();
    let mut inputs = Vec::new();
    let (mut max_rocks, mut max_wave) = (0, 0);
    for t in 0..TICKS {
        // Players out of lives watch until the next round, which gives every player a ship.
        inputs.clear();
        let r = rng.next();
        for (i, &p) in ids.iter().enumerate() {
            // Hold each random choice for 8 ticks (a human-like input rate).
            let bits = ((r >> (8 * i)) as u8) & 15;
            if (t / 8) % 2 == 0 || bits & 8 != 0 {
                inputs.push(Input {
                    tick: t,
                    player: p,
                    buttons: Buttons::from_bits_truncate(bits),
                });
            }
        }
        w.step(&inputs);
        let (_, rocks, _) = w.counts();
        max_rocks = max_rocks.max(rocks);
        max_wave = max_wave.max(w.wave());
        for r in w.rocks() {
            let bits = r.velocity.v.abs().to_bits();
            let old = *speeds.entry(r.id.0).or_insert(bits);
            assert_eq!(old, bits, "{kind}: rock {} changed speed at tick {t}", r.id);
        }
        if t % 16 == 0 {
            let s = w.surface();
            let mut last = 0;
            for e in w.entities() {
                assert!(e.id.0 > last, "{kind}: ids out of order");
                last = e.id.0;
                assert!(
                    e.pose.is_finite() && e.velocity.v.is_finite(),
                    "{kind}: NaN in {e:?}"
                );
                let z = e.pose.position();
                assert!(
                    s.contains(z),
                    "{kind}: {e:?} outside the domain at tick {t}"
                );
                let det = e.pose.det(s.kappa);
                assert!(
                    (det - 1.0).abs() < 1e-12,
                    "{kind}: pose not normalised ({det})"
                );
                if e.kind == EntityKind::Ship {
                    assert!(e.velocity.v.abs() <= SHIP_MAX_SPEED * (1.0 + 1e-12));
                }
            }
            // Forget rocks that are gone.
            speeds.retain(|id, _| w.entity(kappa_sim::EntityId(*id)).is_some());
        }
    }
    assert!(max_wave >= 2, "{kind}: waves went on (wave {max_wave})");
    assert!(w.round().number >= 2, "{kind}: rounds went on");
    assert!(max_rocks > 0);
}

#[test]
fn random_inputs_torus() {
    run(SurfaceKind::Torus);
}

#[test]
fn random_inputs_elliptic() {
    run(SurfaceKind::Elliptic);
}

#[test]
fn random_inputs_genus2() {
    run(SurfaceKind::Genus2);
}
