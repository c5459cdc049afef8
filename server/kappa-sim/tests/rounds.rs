//! Rounds: a round ends and the next starts on every surface, co-op (all out) and PvP (last
//! alive, time limit, score limit); the results phase ignores inputs and spawns nothing; joins
//! mid-round and in the results phase; glued-edge crossings are counted (mirrored ones apart).

use kappa_geom::{Complex, Isometry, Parity, SurfaceKind, c};
use kappa_sim::config::{KILL_POINTS, RESULTS_TICKS, ROCK_POINTS};
use kappa_sim::{
    Buttons, DestroyCause, Event, Input, Killer, MatchConfig, PlayerId, RockSize, RoundEndReason,
    RoundPhase, World,
};

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

fn world(kind: SurfaceKind, pvp: bool, lives: u8, waves: bool, players: u8) -> World {
    let config = MatchConfig {
        pvp,
        lives,
        waves,
        ..MatchConfig::new(kind)
    };
    let mut w = World::new(config, 3);
    for p in 0..players {
        w.join(pid(p)).expect("free slot");
    }
    w
}

/// Put a small still rock on the player's (now vulnerable) ship: the next step kills it.
fn doom(w: &mut World, p: PlayerId) {
    let ship = w.ship_of(p).expect("the player has a ship");
    w.set_ship_state(p, ship.pose, Complex::ZERO, 0)
        .expect("the player has a ship");
    w.spawn_rock(RockSize::Small, ship.pose, Complex::ZERO);
}

/// Put `shooter`'s bullet on `victim`'s (now vulnerable) ship.
fn shoot(w: &mut World, shooter: PlayerId, victim: PlayerId) {
    let ship = w.ship_of(victim).expect("the victim has a ship");
    w.set_ship_state(victim, ship.pose, Complex::ZERO, 0)
        .expect("the victim has a ship");
    w.spawn_bullet(shooter, ship.pose, c(1.4, 0.0), 1.0)
        .expect("the shooter is in the match");
}

/// The `RoundEnded` of these events and the standings that follow it.
fn results(events: &[Event]) -> Option<(Event, Vec<Event>)> {
    let i = events
        .iter()
        .position(|e| matches!(e, Event::RoundEnded { .. }))?;
    let Event::RoundEnded { players, .. } = events[i] else {
        unreachable!("position matched a RoundEnded")
    };
    let standings = events[i + 1..i + 1 + usize::from(players)].to_vec();
    assert!(
        standings
            .iter()
            .all(|e| matches!(e, Event::Standing { .. })),
        "{standings:?}"
    );
    Some((events[i], standings))
}

/// Step through a whole results phase: nothing spawns and no round starts until its last step,
/// which starts round `next` with lives restored, scores reset, every ship back and wave 1.
fn through_results(w: &mut World, next: u32) {
    assert_eq!(w.round().phase, RoundPhase::Results);
    assert_eq!(w.round().timer, u32::from(RESULTS_TICKS));
    for _ in 1..RESULTS_TICKS {
        let events = w.step(&[]).to_vec();
        assert!(
            !events
                .iter()
                .any(|e| matches!(e, Event::Spawned { .. } | Event::RoundStarted { .. })),
            "results phase: {events:?}"
        );
        assert_eq!(w.round().phase, RoundPhase::Results);
    }
    let old: Vec<_> = w.entities().map(|e| e.id).collect();
    let events = w.step(&[]).to_vec();
    let started = events
        .iter()
        .position(|e| *e == Event::RoundStarted { round: next })
        .expect("the next round starts when the results end");
    // The old field is cleared first, then the wave and the ships come.
    let cleared: Vec<_> = events[..started]
        .iter()
        .filter_map(|e| match e {
            Event::Destroyed {
                id,
                cause: DestroyCause::RoundOver,
            } => Some(*id),
            _ => None,
        })
        .collect();
    let mut sorted = cleared.clone();
    sorted.sort();
    assert_eq!(sorted, old, "every old entity is cleared");
    let round = w.round();
    assert_eq!((round.number, round.phase), (next, RoundPhase::Playing));
    let lives = w.config().lives;
    for p in w.players() {
        assert_eq!(p.lives, lives, "{}: lives restored", p.id);
        assert_eq!(p.score, 0, "{}: score reset", p.id);
        assert_eq!(p.stats, kappa_sim::RoundStats::default());
        assert!(p.ship.is_some(), "{}: ship respawned", p.id);
    }
    if w.config().waves {
        assert_eq!(w.wave(), 1, "a fresh wave 1");
        assert!(w.counts().1 > 0, "wave 1 has rocks");
        assert!(events.contains(&Event::WaveStarted { wave: 1 }));
    }
}

#[test]
fn coop_round_ends_when_all_are_out_and_the_next_starts() {
    for kind in SurfaceKind::ALL {
        let mut w = world(kind, false, 1, true, 2);
        let first = w.step(&[]).to_vec();
        assert!(first.contains(&Event::RoundStarted { round: 1 }), "{kind}");
        assert_eq!(w.wave(), 1);
        doom(&mut w, pid(0));
        let events = w.step(&[]).to_vec();
        assert!(
            results(&events).is_none(),
            "{kind}: one player still has lives"
        );
        // Out of lives: a watcher, still in the match, without a ship.
        let out = w.player(pid(0)).expect("still in the match");
        assert_eq!((out.lives, out.ship), (0, None));
        for _ in 0..100 {
            w.step(&[]);
            assert!(
                w.player(pid(0)).expect("in").ship.is_none(),
                "no respawn at 0"
            );
        }
        doom(&mut w, pid(1));
        let events = w.step(&[]).to_vec();
        let (ended, standings) = results(&events).expect("all out: the round ends");
        assert!(matches!(
            ended,
            Event::RoundEnded {
                round: 1,
                reason: RoundEndReason::AllOut,
                players: 2,
                ..
            }
        ));
        assert_eq!(standings.len(), 2);
        through_results(&mut w, 2);
    }
}

#[test]
fn pvp_round_ends_with_the_last_one_alive() {
    for kind in SurfaceKind::ALL {
        let mut w = world(kind, true, 1, false, 2);
        w.step(&[]);
        shoot(&mut w, pid(1), pid(0));
        let events = w.step(&[]).to_vec();
        assert!(events.iter().any(|e| matches!(
            e,
            Event::Died { player, killer: Killer::Bullet { owner, .. }, lives_left: 0, .. }
                if *player == pid(0) && *owner == pid(1)
        )));
        let (ended, standings) = results(&events).expect("one left: the round ends");
        assert_eq!(
            ended,
            Event::RoundEnded {
                round: 1,
                reason: RoundEndReason::LastAlive,
                winner: Some(pid(1)),
                players: 2,
            },
            "{kind}"
        );
        let Event::Standing {
            rank: 1,
            player,
            stats,
            ..
        } = standings[0]
        else {
            panic!("{standings:?}")
        };
        assert_eq!(player, pid(1));
        assert_eq!((stats.kills, stats.hits, stats.score), (1, 1, KILL_POINTS));
        let Event::Standing {
            rank: 2,
            player,
            stats,
            ..
        } = standings[1]
        else {
            panic!("{standings:?}")
        };
        assert_eq!((player, stats.deaths, stats.score), (pid(0), 1, 0));
        // The results phase: the survivor's ship drifts on, but inputs are ignored.
        let before = w.ship_of(pid(1)).expect("the survivor's ship").pose;
        let press = [Input {
            tick: w.tick(),
            player: pid(1),
            buttons: Buttons::FIRE | Buttons::LEFT,
        }];
        let events = w.step(&press).to_vec();
        assert!(!events.iter().any(|e| matches!(e, Event::Spawned { .. })));
        let after = w.ship_of(pid(1)).expect("still there").pose;
        assert!(
            (after.heading() - before.heading()).abs() < 1e-12,
            "no turn"
        );
        assert_eq!(w.round().timer, u32::from(RESULTS_TICKS) - 1);
        // Through the rest of the results (one step of them is gone).
        for _ in 2..RESULTS_TICKS {
            w.step(&[]);
        }
        let events = w.step(&[]).to_vec();
        assert!(events.contains(&Event::RoundStarted { round: 2 }), "{kind}");
        assert!(w.players().all(|p| p.lives == 1 && p.ship.is_some()));
    }
}

#[test]
fn pvp_time_and_score_limits() {
    for kind in SurfaceKind::ALL {
        // Time limit: the round ends on its 30th played tick.
        let config = MatchConfig {
            pvp: true,
            waves: false,
            round_ticks: 30,
            ..MatchConfig::new(kind)
        };
        let mut w = World::new(config, 1);
        w.join(pid(0)).expect("free");
        w.join(pid(1)).expect("free");
        for t in 1..=30 {
            let events = w.step(&[]).to_vec();
            let ended = results(&events);
            assert_eq!(ended.is_some(), t == 30, "{kind}: tick {t}");
            if let Some((e, _)) = ended {
                assert!(matches!(
                    e,
                    Event::RoundEnded {
                        reason: RoundEndReason::TimeLimit,
                        ..
                    }
                ));
            }
        }
        through_results(&mut w, 2);
        // Score limit: a large rock (20 points) reaches a limit of 20; co-op has no limit.
        for pvp in [true, false] {
            let config = MatchConfig {
                pvp,
                waves: false,
                score_limit: ROCK_POINTS[0],
                ..MatchConfig::new(kind)
            };
            let mut w = World::new(config, 1);
            w.join(pid(0)).expect("free");
            w.join(pid(1)).expect("free");
            let k = kind.kappa();
            let pose = Isometry::from_pose(k, c(0.3, 0.0), 0.0, Parity::Even);
            w.spawn_rock(RockSize::Large, pose, Complex::ZERO);
            w.spawn_bullet(pid(0), pose, c(1.4, 0.0), 1.0)
                .expect("present");
            let events = w.step(&[]).to_vec();
            assert!(events.iter().any(|e| matches!(
                e,
                Event::Scored { player, points: 20, total: 20 } if *player == pid(0)
            )));
            let ended = results(&events);
            assert_eq!(ended.is_some(), pvp, "{kind} pvp={pvp}");
            if let Some((e, standings)) = ended {
                assert!(matches!(
                    e,
                    Event::RoundEnded { reason: RoundEndReason::ScoreLimit, winner: Some(p), .. }
                        if p == pid(0)
                ));
                let Event::Standing { stats, .. } = standings[0] else {
                    panic!("{standings:?}")
                };
                assert_eq!(stats.rocks, [1, 0, 0]);
            }
        }
    }
}

#[test]
fn joins_mid_round_and_in_the_results_phase() {
    let mut w = world(SurfaceKind::Genus2, false, 2, true, 2);
    w.step(&[]);
    doom(&mut w, pid(0));
    w.step(&[]);
    assert_eq!(w.player(pid(0)).expect("in").lives, 1);
    // Mid-round: full lives and a ship at once.
    let ship = w.join(pid(2)).expect("free");
    assert!(ship.is_some());
    let p2 = w.player(pid(2)).expect("joined");
    assert_eq!((p2.lives, p2.ship), (2, ship));
    // Everyone out (respawns included): the results phase.
    while w.round().phase == RoundPhase::Playing {
        for p in [pid(0), pid(1), pid(2)] {
            if w.ship_of(p).is_some() {
                doom(&mut w, p);
            }
        }
        w.step(&[]);
    }
    assert_eq!(w.round().number, 1);
    // In the results phase: full lives, no ship until the next round.
    assert_eq!(w.join(pid(3)), Ok(None));
    let p3 = w.player(pid(3)).expect("joined");
    assert_eq!((p3.lives, p3.ship), (2, None));
    // (The results phase is one step shorter by now; step to its end.)
    while w.round().phase == RoundPhase::Results {
        w.step(&[]);
    }
    assert_eq!(w.round().number, 2);
    assert!(w.ship_of(pid(3)).is_some(), "the late joiner plays round 2");
}

/// Fly a ship across a side of D: the torus counts a crossing, RP²'s rim a mirrored one.
#[test]
fn glued_edge_crossings_are_counted() {
    for (kind, mirrored) in [(SurfaceKind::Torus, false), (SurfaceKind::Elliptic, true)] {
        let mut w = world(kind, false, 3, false, 1);
        let k = kind.kappa();
        let s = kind.surface();
        // Just inside the side the +x ray leaves D by, heading out at 0.5/s.
        let mut x = 0.0;
        while s.contains(c(x + 0.01, 0.0)) {
            x += 0.01;
        }
        let start = Isometry::from_pose(k, c(x - 0.01, 0.0), 0.0, Parity::Even);
        w.set_ship_state(pid(0), start, Complex::real(0.5), 0)
            .expect("a ship");
        for _ in 0..60 {
            w.step(&[]);
        }
        let stats = w.player(pid(0)).expect("in").stats;
        let want = if mirrored { (0, 1) } else { (1, 0) };
        assert_eq!(
            (stats.crossings, stats.mirrored_crossings),
            want,
            "{kind}: {stats:?}"
        );
        assert_eq!(stats.ticks_alive, 60);
        let parity = w.ship_of(pid(0)).expect("alive").pose.parity;
        assert_eq!(parity == Parity::Odd, mirrored);
    }
}
