//! A results phase ignores every input and the field drifts on (kappa-sim `round.rs`): the
//! publisher's ship references must hold no buttons then, whatever the players press, so that
//! a drifting ship keeps its reference instead of getting a new one every snapshot.

mod common;

use kappa_geom::SurfaceKind;
use kappa_net::{Publisher, RefBody, Table};
use kappa_sim::{Buttons, Input, MatchConfig, PlayerId, RoundPhase, World};

const INTERVAL: u64 = 2;
/// A drifting ship's reference lasts at least this many ticks (16 snapshots): only the
/// quantization of its velocity takes it out of tolerance, after seconds.
const MIN_LIFE: u64 = 16 * INTERVAL;

#[test]
fn ships_drifting_through_a_results_phase_keep_their_references() {
    for kind in SurfaceKind::ALL {
        let config = MatchConfig {
            pvp: true,
            // A short round: it ends on its time limit with every ship still flying.
            round_ticks: 120,
            ..MatchConfig::new(kind)
        };
        let mut world = World::new(config, 3);
        let players: Vec<_> = (0..4).map(|p| PlayerId::new(p).expect("slot")).collect();
        for &p in &players {
            world.join(p).expect("free slot");
        }
        let mut publisher = Publisher::new(kind, INTERVAL);
        // The players hold thrust and a turn all along, as the server repeats their last input.
        let held = Buttons::LEFT | Buttons::THRUST;
        let mut buttons = [Buttons::NONE; 16];
        for p in &players {
            buttons[p.index()] = held;
        }
        let (mut results_snapshots, mut reissued_in_results) = (0, 0);
        let mut previous = None;
        let mut last_table = None;
        for _ in 0..600 {
            let inputs: Vec<_> = players
                .iter()
                .map(|&player| Input {
                    tick: world.tick(),
                    player,
                    buttons: held,
                })
                .collect();
            world.step(&inputs);
            let tick = world.tick();
            if !tick.is_multiple_of(INTERVAL) {
                continue;
            }
            let table = publisher.publish(tick, &world, &buttons);
            common::assert_references_predict(kind, &publisher, &table, &world, tick);
            let results = world.round().phase == RoundPhase::Results;
            if results && previous == Some(RoundPhase::Results) {
                results_snapshots += 1;
                // Ship references replaced young (quantization drift takes seconds).
                let last: &Table = last_table.as_deref().expect("a previous snapshot");
                reissued_in_results += table
                    .entities
                    .iter()
                    .filter(|(id, r)| {
                        matches!(r.body, RefBody::Ship { .. })
                            && last
                                .entities
                                .get(id)
                                .is_some_and(|old| old != *r && tick - old.anchor < MIN_LIFE)
                    })
                    .count();
            }
            if results {
                for r in table.entities.values() {
                    if let RefBody::Ship { buttons, .. } = r.body {
                        assert_eq!(
                            buttons, 0,
                            "{kind}: a ship holds buttons in a results phase"
                        );
                    }
                }
            }
            previous = Some(world.round().phase);
            last_table = Some(table);
        }
        assert!(
            results_snapshots > 100,
            "{kind}: the round ended and its results ran"
        );
        assert_eq!(
            reissued_in_results, 0,
            "{kind}: ship references replaced within {MIN_LIFE} ticks while the field drifts"
        );
    }
}
