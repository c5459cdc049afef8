//! Desync detection: re-run a finished match's replay offline (`Replay::play_with`) and compare
//! the state hash at every tick the bots saw a hash for. The snapshot of tick T carries
//! `World::state_hash()` after the step that reached T, which is what `play_with`'s hook sees
//! when `world.tick() == T`.

use std::collections::BTreeMap;

use kappa_sim::Replay;
use serde::Serialize;

/// The hashes the clients of one match saw, by tick; two clients reporting different hashes for
/// one tick is itself a desync.
#[derive(Clone, Debug, Default)]
pub struct SeenHashes {
    /// Tick → hash.
    pub by_tick: BTreeMap<u64, u64>,
    /// Ticks at which two clients saw different hashes.
    pub conflicts: Vec<u64>,
}

impl SeenHashes {
    /// Add what one client saw.
    pub fn add(&mut self, pairs: &[(u64, u64)]) {
        for &(tick, hash) in pairs {
            match self.by_tick.get(&tick) {
                Some(&h) if h != hash => self.conflicts.push(tick),
                Some(_) => {}
                None => {
                    self.by_tick.insert(tick, hash);
                }
            }
        }
    }
}

/// One desync: the tick, what the server published, what the replay gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Desync {
    /// The tick.
    pub tick: u64,
    /// The hash a snapshot carried.
    pub published: u64,
    /// The hash of the replayed world (`None`: the replay ends before that tick).
    pub replayed: Option<u64>,
}

/// The outcome of one match's verification.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Verification {
    /// Ticks the replay re-ran.
    pub ticks: u64,
    /// Hashes compared.
    pub checked: u64,
    /// The mismatches (also ticks with conflicting client hashes, and hashes past the replay's
    /// end), first few kept in [`Verification::examples`].
    pub desyncs: u64,
    /// Up to eight desyncs.
    pub examples: Vec<Desync>,
    /// Rounds that ended in the re-run (`RoundEnded` events).
    pub rounds_ended: u64,
    /// Hashes compared after the first round ended (a round's end, its results phase and the
    /// next round's fresh wave and lives are part of the state hash).
    pub checked_after_round_1: u64,
}

/// Re-run `replay` and compare with `seen`.
#[must_use]
pub fn verify(replay: &Replay, seen: &SeenHashes) -> Verification {
    let mut v = Verification {
        ticks: replay.ticks,
        desyncs: seen.conflicts.len() as u64,
        ..Verification::default()
    };
    let push = |v: &mut Verification, d: Desync| {
        v.desyncs += 1;
        if v.examples.len() < 8 {
            v.examples.push(d);
        }
    };
    let result = replay.play_with(|world, events| {
        let t = world.tick();
        v.rounds_ended += events
            .iter()
            .filter(|e| matches!(e, kappa_sim::Event::RoundEnded { .. }))
            .count() as u64;
        if let Some(&published) = seen.by_tick.get(&t) {
            v.checked += 1;
            if v.rounds_ended > 0 {
                v.checked_after_round_1 += 1;
            }
            let replayed = world.state_hash();
            if replayed != published {
                push(
                    &mut v,
                    Desync {
                        tick: t,
                        published,
                        replayed: Some(replayed),
                    },
                );
            }
        }
    });
    if result.is_err() {
        // A parsed replay has a valid config; count it as one desync all the same.
        push(
            &mut v,
            Desync {
                tick: 0,
                published: 0,
                replayed: None,
            },
        );
    }
    for (&tick, &published) in seen.by_tick.range(replay.ticks + 1..) {
        push(
            &mut v,
            Desync {
                tick,
                published,
                replayed: None,
            },
        );
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use kappa_geom::SurfaceKind;
    use kappa_sim::{Buttons, Input, MatchConfig, PlayerId, Recorder, World};

    fn recorded(ticks: u64) -> (Replay, Vec<(u64, u64)>) {
        let mut world = World::new(MatchConfig::new(SurfaceKind::Genus2), 42);
        let mut rec = Recorder::start(&world).expect("fresh");
        let p = PlayerId::new(0).expect("slot 0");
        rec.join(&mut world, p).expect("joins");
        let mut hashes = Vec::new();
        for t in 0..ticks {
            let b = if t % 20 < 10 {
                Buttons::THRUST
            } else {
                Buttons::LEFT
            };
            rec.step(
                &mut world,
                &[Input {
                    tick: t,
                    player: p,
                    buttons: b,
                }],
            );
            if world.tick().is_multiple_of(60) {
                hashes.push((world.tick(), world.state_hash()));
            }
        }
        (rec.finish(&world), hashes)
    }

    #[test]
    fn a_faithful_replay_matches_and_a_wrong_hash_is_a_desync() {
        let (replay, hashes) = recorded(200);
        let mut seen = SeenHashes::default();
        seen.add(&hashes);
        seen.add(&hashes);
        assert!(seen.conflicts.is_empty());
        let v = verify(&replay, &seen);
        assert_eq!((v.checked, v.desyncs), (3, 0));

        let mut wrong = hashes.clone();
        wrong[1].1 ^= 1;
        let mut seen2 = SeenHashes::default();
        seen2.add(&wrong);
        let v = verify(&replay, &seen2);
        assert_eq!(v.desyncs, 1);
        assert_eq!(v.examples[0].tick, 120);
        // Two clients disagreeing is a desync too, and so is a hash past the replay's end.
        seen2.add(&hashes);
        seen2.add(&[(600, 1)]);
        let v = verify(&replay, &seen2);
        assert_eq!(v.desyncs, 3);
    }

    #[test]
    fn the_re_run_counts_round_boundaries_and_the_hashes_after_them() {
        // PvP with a two-second time limit: round 2 starts after 2 s of play and 5 s of results.
        let mut config = MatchConfig::new(SurfaceKind::Torus);
        config.pvp = true;
        config.round_ticks = 120;
        let mut world = World::new(config, 9);
        let mut rec = Recorder::start(&world).expect("fresh");
        let players = [PlayerId::new(0).expect("0"), PlayerId::new(1).expect("1")];
        for p in players {
            rec.join(&mut world, p).expect("joins");
        }
        let mut hashes = Vec::new();
        while world.round().number < 3 && world.tick() < 60 * 60 {
            let t = world.tick();
            let inputs = players.map(|player| Input {
                tick: t,
                player,
                buttons: Buttons::LEFT,
            });
            rec.step(&mut world, &inputs);
            if world.tick().is_multiple_of(60) {
                hashes.push((world.tick(), world.state_hash()));
            }
        }
        assert_eq!(world.round().number, 3, "two time limits ran out");
        let after = hashes.iter().filter(|&&(t, _)| t > 2 * 60 + 60).count() as u64;
        let mut seen = SeenHashes::default();
        seen.add(&hashes);
        let v = verify(&rec.finish(&world), &seen);
        assert_eq!((v.desyncs, v.rounds_ended), (0, 2));
        assert!(v.checked_after_round_1 >= after, "{v:?}");
        assert!(v.checked_after_round_1 < v.checked, "{v:?}");
    }
}
