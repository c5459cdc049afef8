//! Round statistics add up against the events, over bot matches of many rounds on every
//! surface, co-op and PvP; and a recorded match re-runs to the same hash and the same events
//! across round boundaries (with a join in a results phase and a leave).

use kappa_geom::SurfaceKind;
use kappa_sim::bot::Bot;
use kappa_sim::config::{KILL_POINTS, MAX_PLAYERS, ROCK_POINTS};
use kappa_sim::replay::{Recorder, Replay};
use kappa_sim::{
    EntityKind, Event, Input, Killer, MatchConfig, PlayerId, RoundPhase, RoundStats, World,
};

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

/// What the events say about one player's round.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    points: u32,
    kills: u32,
    deaths: u32,
    shots: u32,
}

/// Totals over a whole match, to show the checks were not vacuous.
#[derive(Debug, Default)]
struct Seen {
    rounds: u32,
    kills: u32,
    crossings: u32,
    mirrored: u32,
}

/// Check one standing against the events' tally.
fn check(kind: SurfaceKind, player: PlayerId, s: &RoundStats, t: &Tally) {
    let at = format!("{kind} {player}: {s:?} vs {t:?}");
    assert_eq!(s.score, t.points, "score = Σ points of the events; {at}");
    let rock_points: u32 = (0..3).map(|i| ROCK_POINTS[i] * s.rocks[i]).sum();
    assert_eq!(s.score, rock_points + KILL_POINTS * s.kills, "{at}");
    assert_eq!(
        s.kills, t.kills,
        "kills = deaths by this player's bullets; {at}"
    );
    assert_eq!(s.deaths, t.deaths, "{at}");
    assert_eq!(s.shots, t.shots, "{at}");
    assert!(s.hits <= s.shots, "{at}");
    assert!(s.rocks.iter().sum::<u32>() + s.kills <= s.hits, "{at}");
}

fn bot_match(kind: SurfaceKind, pvp: bool, ticks: u64) -> Seen {
    let config = MatchConfig {
        pvp,
        friendly_fire: pvp,
        lives: 1,
        round_ticks: 1500,
        ..MatchConfig::new(kind)
    };
    let mut w = World::new(config, 21);
    let mut bots: Vec<Bot> = (0..6).map(|p| Bot::new(pid(p))).collect();
    for b in &bots {
        w.join(b.player()).expect("free slot");
    }
    let mut tally = [Tally::default(); MAX_PLAYERS as usize];
    let mut seen = Seen::default();
    let mut owner_of_bullet = std::collections::BTreeMap::new();
    let mut inputs: Vec<Input> = Vec::new();
    for _ in 0..ticks {
        inputs.clear();
        inputs.extend(bots.iter_mut().map(|b| b.input(&w)));
        let playing = w.round().phase == RoundPhase::Playing;
        for e in w.step(&inputs) {
            match *e {
                Event::Spawned {
                    id,
                    kind: EntityKind::Bullet,
                    owner: Some(p),
                } => {
                    assert!(playing, "no shot in a results phase");
                    tally[p.index()].shots += 1;
                    owner_of_bullet.insert(id, p);
                }
                Event::Scored { player, points, .. } => tally[player.index()].points += points,
                Event::Died { player, killer, .. } => {
                    tally[player.index()].deaths += 1;
                    if let Killer::Bullet { owner, bullet } = killer {
                        assert_eq!(owner_of_bullet.get(&bullet), Some(&owner));
                        if owner != player {
                            tally[owner.index()].kills += 1;
                        }
                    }
                }
                Event::RoundEnded { players, .. } => {
                    seen.rounds += 1;
                    assert_eq!(usize::from(players), bots.len());
                }
                Event::Standing { player, stats, .. } => {
                    check(kind, player, &stats, &tally[player.index()]);
                    seen.kills += stats.kills;
                    seen.crossings += stats.crossings;
                    seen.mirrored += stats.mirrored_crossings;
                }
                Event::RoundStarted { .. } => tally = [Tally::default(); MAX_PLAYERS as usize],
                _ => {}
            }
        }
        // Between the events, the live stats agree with the tally too.
        for p in w.players() {
            check(kind, p.id, &p.stats, &tally[p.id.index()]);
        }
    }
    seen
}

#[test]
fn stats_add_up_over_many_rounds() {
    for kind in SurfaceKind::ALL {
        let mut crossings = (0, 0);
        for pvp in [false, true] {
            let seen = bot_match(kind, pvp, 9000);
            assert!(seen.rounds >= 2, "{kind} pvp={pvp}: {seen:?}");
            if pvp {
                assert!(seen.kills > 0, "{kind}: some PvP kills: {seen:?}");
            }
            crossings.0 += seen.crossings;
            crossings.1 += seen.mirrored;
        }
        // RP² has one glued side, its rim, whose deck map reverses orientation; the torus and
        // the octagon glue their sides by orientation-preserving maps.
        if kind == SurfaceKind::Elliptic {
            assert!(crossings.0 == 0 && crossings.1 > 0, "{kind}: {crossings:?}");
        } else {
            assert!(crossings.0 > 0 && crossings.1 == 0, "{kind}: {crossings:?}");
        }
    }
}

#[test]
fn replay_re_runs_across_round_boundaries() {
    for kind in SurfaceKind::ALL {
        let config = MatchConfig {
            pvp: true,
            lives: 1,
            round_ticks: 900,
            ..MatchConfig::new(kind)
        };
        let mut w = World::new(config, 8);
        let mut rec = Recorder::start(&w).expect("fresh");
        let mut bots: Vec<Bot> = Vec::new();
        for p in 0..4 {
            rec.join(&mut w, pid(p)).expect("free");
            bots.push(Bot::new(pid(p)));
        }
        let (mut events, mut hashes) = (Vec::new(), Vec::new());
        let (mut joined_in_results, mut left) = (false, false);
        let mut inputs = Vec::new();
        for _ in 0..4000 {
            if !joined_in_results && w.round().phase == RoundPhase::Results {
                assert_eq!(rec.join(&mut w, pid(4)), Ok(None));
                bots.push(Bot::new(pid(4)));
                joined_in_results = true;
            }
            if !left && w.round().number == 3 {
                rec.leave(&mut w, pid(2)).expect("present");
                left = true;
            }
            inputs.clear();
            for b in &mut bots {
                if w.has_player(b.player()) {
                    inputs.push(b.input(&w));
                }
            }
            events.extend_from_slice(rec.step(&mut w, &inputs));
            hashes.push(w.state_hash());
        }
        assert!(w.round().number >= 4, "{kind}: round {:?}", w.round());
        assert!(joined_in_results && left);
        let replay = Replay::from_bytes(&rec.finish(&w).to_bytes()).expect("valid");
        let (mut replayed_events, mut replayed_hashes) = (Vec::new(), Vec::new());
        let end = replay
            .play_with(|w, e| {
                replayed_events.extend_from_slice(e);
                replayed_hashes.push(w.state_hash());
            })
            .expect("valid config");
        assert_eq!(end.state_hash(), w.state_hash(), "{kind}");
        assert_eq!(replayed_hashes, hashes, "{kind}: hashes tick by tick");
        assert_eq!(replayed_events, events, "{kind}: the same events");
        assert!(
            events
                .iter()
                .filter(|e| matches!(e, Event::RoundStarted { .. }))
                .count()
                >= 4
        );
    }
}
