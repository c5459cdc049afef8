//! The engine on a spectator's live log: opened at some tick it re-runs from the revealed keys
//! to the seeded replay's hashes, verified; extended with more ticks it scans on (checkpoints,
//! checks) and its playback runs into them; a log that does not extend the open one, and
//! `extend` on a replay, are refused.

use kappa_geom::SurfaceKind;
use kappa_proto::msg::ServerMsg;
use kappa_replay_wasm::{CHECKPOINT_TICKS, Engine};
use kappa_sim::bot::Bot;
use kappa_sim::livelog::LiveLog;
use kappa_sim::{MatchConfig, PlayerId, Recorder, Replay, World};

/// A 3-bot match of `ticks` ticks on `surface`, and its hash every 60 ticks.
fn recorded(surface: SurfaceKind, ticks: u64) -> (Replay, Vec<(u64, u64)>) {
    let mut world = World::new(MatchConfig::new(surface), 21);
    let mut rec = Recorder::start(&world).expect("fresh");
    let mut bots = Vec::new();
    for i in 0..3 {
        let id = PlayerId::new(i).expect("slot");
        rec.join(&mut world, id).expect("free");
        bots.push(Bot::new(id));
    }
    let mut hashes = vec![(0, world.state_hash())];
    for _ in 0..ticks {
        let inputs: Vec<_> = bots.iter_mut().map(|b| b.input(&world)).collect();
        rec.step(&mut world, &inputs);
        if world.tick().is_multiple_of(60) {
            hashes.push((world.tick(), world.state_hash()));
        }
    }
    (rec.finish(&world), hashes)
}

fn opened(bytes: &[u8]) -> Engine {
    match Engine::open_live(bytes) {
        Ok(e) => e,
        Err(e) => panic!("the live log opens: {}", e.0),
    }
}

#[test]
fn a_live_log_opens_verified_and_grows_as_the_match_goes_on() {
    for surface in SurfaceKind::ALL {
        let (replay, want) = recorded(surface, 1260);
        let full = LiveLog::of_replay(&replay).expect("a valid config");
        let early = full.prefix(600);
        let mut e = opened(&early.to_bytes());
        assert!(e.is_live());
        assert_eq!(e.ticks(), 600);
        let v = e.verification();
        assert_eq!(
            (v.checks as usize, v.first_mismatch),
            (early.hashes.len(), None)
        );
        assert_eq!(e.checkpoints(), 600 / CHECKPOINT_TICKS as usize + 1);
        // Play to the live end: nothing past it yet.
        e.seek(590);
        assert_eq!(e.step(100), 10);
        assert_eq!(e.state_hash(), want[10].1, "{surface} at 600");
        // More ticks arrive: the playback runs on, the scan went on from 600.
        assert_eq!(e.extend(&full.to_bytes()).expect("extends"), 1260);
        assert_eq!(e.step(60), 60);
        assert_eq!(
            (e.tick(), e.state_hash()),
            want[11],
            "{surface} past the old end"
        );
        let v = e.verification();
        assert_eq!(
            (v.checks as usize, v.first_mismatch),
            (full.hashes.len(), None)
        );
        assert_eq!(e.checkpoints(), 1260 / CHECKPOINT_TICKS as usize + 1);
        for &(t, h) in want[1..].iter().rev() {
            e.seek(t);
            assert_eq!((e.tick(), e.state_hash()), (t, h), "{surface} seek");
        }
        assert!(matches!(
            ServerMsg::decode(&e.take_messages()[0]),
            Ok(ServerMsg::Welcome(_))
        ));
    }
}

#[test]
fn a_log_that_does_not_extend_the_open_one_is_refused_and_a_replay_cannot_grow() {
    let (replay, _) = recorded(SurfaceKind::Torus, 400);
    let full = LiveLog::of_replay(&replay).expect("a valid config");
    let mut e = opened(&full.to_bytes());
    let shorter = full.prefix(200).to_bytes();
    assert!(e.extend(&shorter).is_err(), "a shorter log");
    let mut other = full.clone();
    other.config.lives = 5;
    assert!(e.extend(&other.to_bytes()).is_err(), "another match");
    assert!(e.extend(b"KLIVELOG").is_err(), "torn bytes");
    assert_eq!(e.ticks(), 400, "unchanged");
    let mut r = Engine::open(&replay.to_bytes()).expect("opens");
    assert!(r.extend(&full.to_bytes()).is_err());
    // A log lacking a key is not verified (and never panics).
    let mut lacking = full;
    lacking.keys.remove(0);
    let e = opened(&lacking.to_bytes());
    assert!(e.verification().first_mismatch.is_some());
}
