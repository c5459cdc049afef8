//! Per-draw keys: a world given only the keys the server revealed (each at the tick of its draw)
//! reproduces the seeded world's hashes tick for tick; the same seed and inputs give the same
//! hashes; a world that lacks a key stops with [`NeedsKey`] instead of guessing.

use kappa_geom::SurfaceKind;
use kappa_sim::{Buttons, Input, KeyKind, MatchConfig, PlayerId, RevealedKey, World};
use proptest::prelude::*;

/// What happened at one tick of a seeded match: joins and leaves (before the step), the step's
/// inputs, the keys drawn at that tick, and the hash after the step.
#[derive(Clone, Debug, Default)]
struct Tick {
    joins: Vec<PlayerId>,
    leaves: Vec<PlayerId>,
    inputs: Vec<Input>,
    keys: Vec<RevealedKey>,
    hash: u64,
}

/// A seeded match driven by `script` (per tick: buttons of 3 players in the low 12 bits, a join
/// or a leave of player `(x >> 12) % 3` when bits 14–17 are 0 or 1).
fn seeded(kind: SurfaceKind, seed: u64, script: &[u32]) -> Vec<Tick> {
    let mut w = World::new(MatchConfig::new(kind), seed);
    let mut log = Vec::new();
    for (t, &x) in script.iter().enumerate() {
        let mut tick = Tick::default();
        let p = PlayerId::new(((x >> 12) % 3) as u8).expect("< 3");
        match (x >> 14) & 15 {
            0 | 2 if !w.has_player(p) => {
                w.join(p).expect("free");
                tick.joins.push(p);
            }
            1 if w.has_player(p) => {
                w.leave(p).expect("present");
                tick.leaves.push(p);
            }
            _ => {}
        }
        for i in 0..3u8 {
            let player = PlayerId::new(i).expect("< 3");
            if w.has_player(player) {
                tick.inputs.push(Input {
                    tick: t as u64,
                    player,
                    buttons: Buttons::from_bits(((x >> (4 * i)) & 15) as u8).expect("4 bits"),
                });
            }
        }
        w.step(&tick.inputs);
        // The joins' draws and the step's.
        tick.keys.extend_from_slice(w.drawn_keys());
        assert!(tick.keys.iter().all(|k| k.tick == t as u64));
        tick.hash = w.state_hash();
        log.push(tick);
    }
    log
}

/// Re-run `log` in a revealed-key world, revealing each tick's keys just before that tick.
/// Returns the hashes, or the tick that stopped it.
fn revealed(kind: SurfaceKind, log: &[Tick], withhold: Option<usize>) -> Result<Vec<u64>, u64> {
    let mut w = World::try_new_revealed(MatchConfig::new(kind)).expect("valid config");
    let mut hashes = Vec::new();
    let mut seen = 0;
    for (t, tick) in log.iter().enumerate() {
        for k in &tick.keys {
            if Some(seen) != withhold {
                w.reveal(k.id, k.key).expect("a revealed world takes keys");
            }
            seen += 1;
        }
        for p in &tick.leaves {
            w.leave(*p).expect("present");
        }
        for p in &tick.joins {
            w.join(*p).expect("free");
        }
        if let Err(e) = w.try_step(&tick.inputs) {
            assert_eq!(Some(e), w.fault());
            return Err(e.tick);
        }
        assert_eq!(w.tick(), t as u64 + 1);
        hashes.push(w.state_hash());
    }
    Ok(hashes)
}

fn surface() -> impl Strategy<Value = SurfaceKind> {
    prop::sample::select(SurfaceKind::ALL.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn revealed_world_reproduces_the_seeded_hashes(
        kind in surface(),
        seed in any::<u64>(),
        script in prop::collection::vec(any::<u32>(), 150..400),
    ) {
        let log = seeded(kind, seed, &script);
        let again = seeded(kind, seed, &script);
        let hashes: Vec<u64> = log.iter().map(|t| t.hash).collect();
        prop_assert_eq!(&hashes, &again.iter().map(|t| t.hash).collect::<Vec<_>>());
        prop_assert_eq!(revealed(kind, &log, None), Ok(hashes));
    }

    #[test]
    fn a_missing_key_stops_the_world_at_its_tick(
        kind in surface(),
        seed in any::<u64>(),
        script in prop::collection::vec(any::<u32>(), 150..300),
        pick in any::<prop::sample::Index>(),
    ) {
        let log = seeded(kind, seed, &script);
        let all: Vec<RevealedKey> = log.iter().flat_map(|t| t.keys.iter().copied()).collect();
        // The first wave is drawn at tick 0, so every match has a key.
        prop_assert!(!all.is_empty());
        let i = pick.index(all.len());
        prop_assert_eq!(revealed(kind, &log, Some(i)), Err(all[i].tick));
    }
}

#[test]
fn keys_are_drawn_per_kind_in_order() {
    let log = seeded(SurfaceKind::Torus, 7, &[0; 120]);
    let mut next = [0u64; 2];
    for k in log.iter().flat_map(|t| t.keys.iter()) {
        let i = usize::from(k.id.kind == KeyKind::Spawn);
        assert_eq!(k.id.n, next[i]);
        next[i] += 1;
    }
    assert!(
        next[0] >= 1 && next[1] >= 1,
        "a wave and a spawn were drawn: {next:?}"
    );
}

#[test]
fn a_seeded_world_takes_no_keys_and_another_seed_changes_the_draws() {
    let a = seeded(SurfaceKind::Genus2, 1, &[0; 10]);
    let b = seeded(SurfaceKind::Genus2, 2, &[0; 10]);
    assert_ne!(a[9].hash, b[9].hash);
    let mut w = World::new(MatchConfig::new(SurfaceKind::Torus), 1);
    let k = a[0].keys[0];
    assert_eq!(w.reveal(k.id, k.key), Err(kappa_sim::rng::KeyError::Seeded));
}
