//! The engine against the replay tool's own re-run: the same hashes after stepping and after
//! any seek, messages a spectator's decoder accepts, markers, and bad bytes refused.

use kappa_geom::SurfaceKind;
use kappa_proto::msg::ServerMsg;
use kappa_replay_wasm::{CHECKPOINT_TICKS, Engine, MarkerKind};
use kappa_sim::bot::Bot;
use kappa_sim::config::TICKS_PER_SECOND;
use kappa_sim::{MatchConfig, PlayerId, Recorder, World};

/// The three bots' names: the third is longer than the wire allows (a replay holds up to 64
/// bytes), so the viewer's roster calls it `player 3`.
const NAMES: [&str; 3] = [
    "Ann",
    "Bob \"the\" builder",
    "a name of more than twenty-four bytes",
];

/// A bot match of `ticks` ticks on `surface`, as bytes.
fn record(surface: SurfaceKind, ticks: u64) -> Vec<u8> {
    let mut world = World::new(MatchConfig::new(surface), 11);
    let mut rec = Recorder::start(&world).expect("fresh");
    let mut bots = Vec::new();
    for i in 0..3 {
        let id = PlayerId::new(i).expect("slot");
        rec.join_named(&mut world, id, NAMES[usize::from(i)])
            .expect("free");
        bots.push(Bot::new(id));
    }
    for _ in 0..ticks {
        let inputs: Vec<_> = bots.iter_mut().map(|b| b.input(&world)).collect();
        rec.step(&mut world, &inputs);
    }
    rec.finish(&world).to_bytes()
}

/// The hash after every second, by `Replay::play_with`.
fn reference(bytes: &[u8]) -> Vec<(u64, u64)> {
    let replay = kappa_sim::Replay::from_bytes(bytes).expect("valid");
    let mut out = Vec::new();
    replay
        .play_with(|w, _| {
            if w.tick().is_multiple_of(u64::from(TICKS_PER_SECOND)) {
                out.push((w.tick(), w.state_hash()));
            }
        })
        .expect("plays");
    out
}

#[test]
fn stepping_and_seeking_give_the_replay_tools_hashes_on_every_surface() {
    for surface in SurfaceKind::ALL {
        let bytes = record(surface, 1300);
        let want = reference(&bytes);
        let mut e = Engine::open(&bytes).expect("opens");
        assert_eq!(e.ticks(), 1300);
        assert_eq!(e.checkpoints(), 1300 / CHECKPOINT_TICKS as usize + 1);
        for &(t, h) in &want {
            e.step(t - e.tick());
            assert_eq!((e.tick(), e.state_hash()), (t, h), "{surface} stepping");
        }
        // Seeks backwards and forwards, inside and on checkpoint boundaries.
        for &(t, h) in want.iter().rev().chain(want.iter().step_by(3)) {
            e.seek(t);
            assert_eq!((e.tick(), e.state_hash()), (t, h), "{surface} seek");
        }
        e.seek(u64::MAX >> 40);
        assert_eq!(e.tick(), 1300);
        assert_eq!(e.step(10), 0, "nothing past the end");
    }
}

#[test]
fn the_messages_are_a_welcome_then_snapshots_and_events_a_spectator_decodes() {
    let bytes = record(SurfaceKind::Torus, 600);
    let mut e = Engine::open(&bytes).expect("opens");
    let first = e.take_messages();
    assert!(matches!(
        ServerMsg::decode(&first[0]),
        Ok(ServerMsg::Welcome(_))
    ));
    assert!(matches!(
        ServerMsg::decode(&first[1]),
        Ok(ServerMsg::Roster { .. })
    ));
    assert_eq!(
        kappa_replay_wasm::info::names_json(&e),
        r#"[[0,0,"Ann"],[0,1,"Bob \"the\" builder"],[0,2,"a name of more than twenty-four bytes"]]"#
    );
    let mut asm = kappa_net::Assembler::new(SurfaceKind::Torus, 2);
    match ServerMsg::decode(&first[2]) {
        Ok(ServerMsg::Snapshot(s)) => assert!(asm.push(&s).expect("a keyframe").is_some()),
        other => panic!("not a snapshot: {other:?}"),
    }
    e.step(600);
    let (mut snapshots, mut events, mut rosters) = (0, 0, Vec::new());
    for m in e.take_messages() {
        match ServerMsg::decode(&m).expect("decodes") {
            ServerMsg::Snapshot(s) => {
                snapshots += 1;
                asm.push(&s).expect("applies to the previous table");
            }
            ServerMsg::Events { .. } => events += 1,
            ServerMsg::Roster { players, .. } => {
                rosters.push(
                    players
                        .iter()
                        .map(|p| p.name.to_owned())
                        .collect::<Vec<_>>(),
                );
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_eq!(snapshots, 300, "one per interval of 2 ticks");
    assert!(events > 0);
    assert_eq!(
        rosters,
        [[NAMES[0], NAMES[1], "player 3"]],
        "one roster when the three bots joined, under their recorded names"
    );
    assert!(
        e.markers().iter().any(|m| m.kind == MarkerKind::Wave),
        "the first wave is on the timeline"
    );
}

#[test]
fn the_recorded_hashes_are_checked_and_a_changed_input_is_found_at_its_tick() {
    let bytes = record(SurfaceKind::Elliptic, 1000);
    let e = Engine::open(&bytes).expect("opens");
    let v = e.verification();
    // one a second and the end frame
    assert_eq!((v.checks, v.first_mismatch), (1000 / 60 + 1, None));
    // the same file with one buttons change moved: the hashes after it differ
    let mut replay = kappa_sim::Replay::from_bytes(&bytes).expect("valid");
    let at = replay
        .records
        .iter()
        .position(|r| r.tick > 300 && matches!(r.action, kappa_sim::replay::Action::Buttons(..)))
        .expect("a buttons change after 5 s");
    let tick = replay.records[at].tick;
    replay.records.remove(at);
    let e = Engine::open(&replay.to_bytes()).expect("opens");
    let first = e.verification().first_mismatch.expect("found");
    assert!(
        first > tick && first <= tick + 60,
        "{first} within a second after {tick}"
    );
}

/// The error of bytes the engine must refuse (an `Engine` is too large to print).
fn refused(bytes: &[u8]) -> kappa_replay_wasm::engine::OpenError {
    match Engine::open(bytes) {
        Ok(_) => panic!("accepted {} bytes it should refuse", bytes.len()),
        Err(e) => e,
    }
}

#[test]
fn bad_bytes_are_refused_with_the_parsers_reason() {
    let err = refused(b"not a replay");
    assert!(err.0.contains("not a kappa-sim replay"), "{}", err.0);
    let mut bytes = record(SurfaceKind::Genus2, 60);
    // the surface code (after the magic and the version)
    bytes[10] = 9;
    let err = refused(&bytes);
    assert!(err.0.contains("surface"), "{}", err.0);
}
