//! Determinism and replays: same seed → same hashes; record → replay → same hash on every
//! surface, with players joining and leaving mid-match; the broad phase equals the naive
//! baseline bit for bit.

use kappa_geom::SurfaceKind;
use kappa_sim::bot::Bot;
use kappa_sim::replay::{Recorder, Replay};
use kappa_sim::scenario::{standard_inputs, standard_match};
use kappa_sim::{CollisionMode, Input, MatchConfig, PlayerId, World};

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

/// A bot match of `ticks` ticks where player 3 joins at tick 100 and player 1 leaves at tick
/// 400 (and rejoins at 500), recorded. Returns the hashes every 50 ticks, the final world and
/// the replay.
fn bot_match(kind: SurfaceKind, seed: u64, ticks: u64, pvp: bool) -> (Vec<u64>, World, Replay) {
    let config = MatchConfig {
        pvp,
        friendly_fire: pvp,
        ..MatchConfig::new(kind)
    };
    let mut world = World::new(config, seed);
    let mut rec = Recorder::start(&world).expect("a new world is fresh");
    let mut bots: Vec<Bot> = Vec::new();
    for p in 0..3 {
        rec.join(&mut world, pid(p)).expect("free slot");
        bots.push(Bot::new(pid(p)));
    }
    let mut hashes = Vec::new();
    let mut inputs: Vec<Input> = Vec::new();
    for t in 0..ticks {
        match t {
            100 => {
                rec.join(&mut world, pid(3)).expect("free slot");
                bots.push(Bot::new(pid(3)));
            }
            400 => rec.leave(&mut world, pid(1)).expect("player 1 is in"),
            500 => {
                rec.join(&mut world, pid(1)).expect("slot 1 is free again");
            }
            _ => {}
        }
        inputs.clear();
        for b in &mut bots {
            if world.has_player(b.player()) {
                inputs.push(b.input(&world));
            }
        }
        rec.step(&mut world, &inputs);
        if t % 50 == 0 {
            hashes.push(world.state_hash());
        }
    }
    let replay = rec.finish(&world);
    (hashes, world, replay)
}

#[test]
fn same_seed_same_hashes() {
    for kind in SurfaceKind::ALL {
        let (a, wa, _) = bot_match(kind, 11, 700, false);
        let (b, wb, _) = bot_match(kind, 11, 700, false);
        assert_eq!(a, b, "{kind}: hash sequences differ");
        assert_eq!(wa.state_hash(), wb.state_hash());
        let (c, _, _) = bot_match(kind, 12, 700, false);
        assert_ne!(
            a.last(),
            c.last(),
            "{kind}: another seed gave the same state"
        );
    }
}

#[test]
fn record_replay_same_hash_on_every_surface() {
    for kind in SurfaceKind::ALL {
        for pvp in [false, true] {
            let (_, world, replay) = bot_match(kind, 5, 900, pvp);
            let bytes = replay.to_bytes();
            let parsed = Replay::from_bytes(&bytes).expect("a recorded replay parses");
            assert_eq!(parsed, replay, "{kind}: encode/parse round trip");
            let replayed = parsed.play().expect("a parsed config is valid");
            assert_eq!(replayed.tick(), world.tick());
            assert_eq!(
                replayed.state_hash(),
                world.state_hash(),
                "{kind} pvp={pvp}: replay diverged"
            );
        }
    }
}

#[test]
fn replay_records_leave_after_last_step() {
    let mut world = World::new(MatchConfig::new(SurfaceKind::Torus), 3);
    let mut rec = Recorder::start(&world).expect("fresh");
    rec.join(&mut world, pid(0)).expect("free");
    for _ in 0..10 {
        rec.step(&mut world, &[]);
    }
    rec.leave(&mut world, pid(0)).expect("present");
    let replay = Replay::from_bytes(&rec.finish(&world).to_bytes()).expect("valid");
    let w = replay.play().expect("valid config");
    assert!(!w.has_player(pid(0)));
    assert_eq!(w.state_hash(), world.state_hash());
}

#[test]
fn recorder_needs_a_fresh_world() {
    let mut world = World::new(MatchConfig::new(SurfaceKind::Torus), 3);
    world.join(pid(0)).expect("free");
    assert!(Recorder::start(&world).is_none());
}

/// The broad phase finds exactly the naive baseline's contacts: whole matches stay
/// bit-identical (the standard match is dense: many hits per tick).
#[test]
fn broad_phase_equals_naive() {
    for kind in SurfaceKind::ALL {
        let mut a = standard_match(kind, 9);
        let mut b = a.clone();
        b.set_collision_mode(CollisionMode::Naive);
        let ticks = if cfg!(debug_assertions) { 60 } else { 600 };
        let mut splits = 0;
        for _ in 0..ticks {
            let inputs = standard_inputs(&a);
            let ea = a.step(&inputs).to_vec();
            let eb = b.step(&inputs).to_vec();
            assert_eq!(ea, eb, "{kind}: events differ at tick {}", a.tick());
            splits += ea
                .iter()
                .filter(|e| matches!(e, kappa_sim::Event::Split { .. }))
                .count();
        }
        assert_eq!(a.state_hash(), b.state_hash(), "{kind}");
        assert!(
            splits >= 10,
            "{kind}: the dense scenario should split rocks ({splits})"
        );
    }
}
