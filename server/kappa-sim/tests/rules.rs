//! Rules on the surfaces: the RP² rim mirrors a ship and its controls still turn it toward its
//! own left; a bullet comes round the torus and hits its shooter with friendly fire; joins,
//! leaves and events.

use kappa_geom::{Complex, Isometry, Parity, SurfaceKind, c, log};
use kappa_sim::config::{BULLET_RANGE, SHIP_TURN_RATE, TICK};
use kappa_sim::{Buttons, Event, Input, Killer, MatchConfig, PlayerError, PlayerId, World};

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

fn sandbox(kind: SurfaceKind, friendly_fire: bool) -> World {
    let config = MatchConfig {
        friendly_fire,
        waves: false,
        ..MatchConfig::new(kind)
    };
    let mut w = World::new(config, 1);
    w.join(pid(0)).expect("free slot");
    w
}

fn press(w: &World, buttons: Buttons) -> [Input; 1] {
    [Input {
        tick: w.tick(),
        player: pid(0),
        buttons,
    }]
}

#[test]
fn rp2_rim_crossing_mirrors_the_ship_and_left_is_still_left() {
    let mut w = sandbox(SurfaceKind::Elliptic, false);
    let k = SurfaceKind::Elliptic.kappa();
    // Near the rim (|z| = 0.97, i.e. 0.03 rad from it), heading out along +x at 0.5/s.
    let start = Isometry::from_pose(k, c(0.97, 0.0), 0.0, Parity::Even);
    w.set_ship_state(pid(0), start, Complex::real(0.5), 0)
        .expect("player 0 has a ship");
    let mut crossed = None;
    for _ in 0..30 {
        w.step(&[]);
        let ship = w
            .ship_of(pid(0))
            .expect("no rocks, no bullets: the ship lives");
        if ship.pose.parity == Parity::Odd {
            crossed = Some(ship);
            break;
        }
    }
    let ship = crossed.expect("the ship crosses the rim within 0.5 s");
    // It re-entered at the antipodal rim point (near −1), moving inward, mirrored.
    let z = ship.pose.position();
    assert!(z.re < -0.9 && z.abs() <= 1.0 + 1e-12, "re-entry at {z:?}");
    assert!(
        ship.velocity.v == Complex::real(0.5),
        "body velocity is kept"
    );
    // Stop it, then hold LEFT: the body-frame turn is positive (its own left) …
    w.set_ship_state(pid(0), ship.pose, Complex::ZERO, 0)
        .expect("ship alive");
    let before = w.ship_of(pid(0)).expect("alive").pose;
    w.step(&press(&w, Buttons::LEFT));
    let after = w.ship_of(pid(0)).expect("alive").pose;
    let rel = log(k, before.inverse().compose(k, after));
    let want = SHIP_TURN_RATE * TICK;
    assert!(
        (rel.omega - want).abs() < 1e-12 && rel.v.abs() < 1e-12,
        "turn in the body frame: {rel:?}, want ω = {want}"
    );
    // … which on the screen is clockwise, toward the mirrored body's left −i·e^{iθ}.
    let dtheta = kappa_geom::wrap_angle(after.heading() - before.heading());
    assert!(
        (dtheta + want).abs() < 1e-9,
        "screen heading change {dtheta}"
    );
    let left_on_screen = Complex::cis(before.heading()) * c(0.0, -1.0);
    assert!(Complex::cis(after.heading()).dot(left_on_screen) > 0.0);
    // RIGHT turns it back.
    w.step(&press(&w, Buttons::RIGHT));
    let back = w.ship_of(pid(0)).expect("alive").pose;
    assert!(kappa_geom::wrap_angle(back.heading() - before.heading()).abs() < 1e-12);
    // Thrust pushes it along its own nose, into the disk.
    w.step(&press(&w, Buttons::THRUST));
    let s = w.ship_of(pid(0)).expect("alive");
    assert!(s.velocity.v.re > 0.0 && s.velocity.v.im.abs() < 1e-15);
}

/// Fire one shot along +x from the centre of the torus, then sit still: the bullet wraps round
/// (side 2.378 < range) and hits the shooter from behind — only with friendly fire.
fn torus_round_trip(friendly_fire: bool) -> Option<(u64, Killer)> {
    let mut w = sandbox(SurfaceKind::Torus, friendly_fire);
    let k = SurfaceKind::Torus.kappa();
    let pose = Isometry::from_pose(k, Complex::ZERO, 0.0, Parity::Even);
    w.set_ship_state(pid(0), pose, Complex::ZERO, 0)
        .expect("player 0 has a ship");
    w.step(&press(&w, Buttons::FIRE));
    assert_eq!(w.counts().2, 1, "one bullet in flight");
    let ticks = (BULLET_RANGE / 1.4 / TICK) as u64 + 10;
    for _ in 0..ticks {
        for e in w.step(&[]) {
            if let Event::Died { player, killer, .. } = *e {
                assert_eq!(player, pid(0));
                return Some((w.tick(), killer));
            }
        }
    }
    None
}

#[test]
fn bullet_round_the_torus_hits_its_shooter_with_friendly_fire() {
    let (tick, killer) = torus_round_trip(true).expect("the shooter is hit");
    assert!(matches!(killer, Killer::Bullet { owner, .. } if owner == pid(0)));
    // Travel ≈ side − muzzle − radii = 2.378 − 0.08 − 0.07 at 1.4/s ≈ 1.6 s.
    assert!((80..120).contains(&tick), "hit at tick {tick}");
    assert_eq!(
        torus_round_trip(false),
        None,
        "no friendly fire: the bullet passes"
    );
}

#[test]
fn joins_leaves_and_events() {
    let mut w = World::new(MatchConfig::new(SurfaceKind::Genus2), 4);
    assert_eq!(w.join(pid(2)).map(|_| ()), Ok(()));
    assert_eq!(w.join(pid(2)), Err(PlayerError::AlreadyJoined(pid(2))));
    assert_eq!(w.leave(pid(5)), Err(PlayerError::NotJoined(pid(5))));
    let events = w.step(&[]).to_vec();
    assert!(matches!(events[0], Event::PlayerJoined { player } if player == pid(2)));
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::WaveStarted { wave: 1 }))
    );
    // Rocks never spawn on a ship.
    let ship = w.ship_of(pid(2)).expect("joined");
    for r in w.rocks() {
        let d = w
            .surface()
            .distance_reduced(ship.pose.position(), r.pose.position());
        assert!(d > r.radius + ship.radius, "rock {r:?} on the ship");
    }
    // Views come in id order; the ship view carries lives, score and invulnerability.
    let ids: Vec<_> = w.entities().map(|e| e.id).collect();
    assert!(ids.windows(2).all(|p| p[0] < p[1]));
    assert_eq!(ship.lives, 3);
    assert!(ship.invulnerable_ticks > 0);
    w.leave(pid(2)).expect("present");
    let events = w.step(&[]).to_vec();
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::PlayerLeft { player } if *player == pid(2)))
    );
    assert!(w.ship_of(pid(2)).is_none());
    // Inputs for another tick are ignored.
    w.join(pid(0)).expect("free");
    let before = w.ship_of(pid(0)).expect("joined").pose;
    w.step(&[Input {
        tick: w.tick() + 1,
        player: pid(0),
        buttons: Buttons::LEFT,
    }]);
    let after = w.ship_of(pid(0)).expect("alive").pose;
    assert!(kappa_geom::wrap_angle(after.heading() - before.heading()).abs() < 1e-12);
}

#[test]
fn invalid_config_is_an_error() {
    let config = MatchConfig {
        lives: 0,
        ..MatchConfig::new(SurfaceKind::Torus)
    };
    assert!(World::try_new(config, 0).is_err());
}

#[test]
fn fire_cooldown_and_bullet_cap() {
    use kappa_sim::config::{FIRE_COOLDOWN_TICKS, MAX_BULLETS_PER_SHIP};
    let mut w = sandbox(SurfaceKind::Genus2, false);
    let mut shots = Vec::new();
    for _ in 0..(FIRE_COOLDOWN_TICKS as u64 * 40) {
        let t = w.tick();
        for e in w.step(&press(&w, Buttons::FIRE)) {
            if matches!(
                e,
                Event::Spawned {
                    kind: kappa_sim::EntityKind::Bullet,
                    ..
                }
            ) {
                shots.push(t);
            }
        }
        assert!(w.counts().2 <= MAX_BULLETS_PER_SHIP);
    }
    assert!(
        shots
            .windows(2)
            .all(|p| p[1] - p[0] >= u64::from(FIRE_COOLDOWN_TICKS))
    );
    assert_eq!(shots[1] - shots[0], u64::from(FIRE_COOLDOWN_TICKS));
}
