//! The recorder's stream (format 4): the bytes it yields as the match runs are the file, at
//! every moment a valid interrupted replay; re-running any prefix reproduces every recorded
//! state hash, and the prefix keeps the name of everyone who joined in it; a hash that differs
//! is reported at its tick.

use kappa_geom::SurfaceKind;
use kappa_sim::bot::Bot;
use kappa_sim::replay::{
    Action, FRAME_TICKS, HEADER_BYTES, PlayError, Recorder, Replay, parse, parse_prefix,
};
use kappa_sim::{Input, MatchConfig, PlayerId, World};
use proptest::prelude::*;

/// A recorded bot match where player 0 leaves at `ticks / 2` and rejoins 7 ticks later: the
/// concatenated stream, the live hashes at every multiple of `FRAME_TICKS`, the final world.
fn streamed(
    kind: SurfaceKind,
    seed: u64,
    bots: u8,
    ticks: u64,
) -> (Vec<u8>, Vec<(u64, u64)>, World, Replay) {
    let mut world = World::new(MatchConfig::new(kind), seed);
    let mut rec = Recorder::start(&world).expect("fresh");
    let mut file = rec.take_bytes();
    assert_eq!(file.len(), HEADER_BYTES, "the header comes first, alone");
    let mut players = Vec::new();
    for p in 0..bots {
        let id = PlayerId::new(p).expect("< 16");
        rec.join_named(&mut world, id, &format!("bot {p}"))
            .expect("free");
        players.push(Bot::new(id));
    }
    let p0 = PlayerId::new(0).expect("0");
    let mut live = Vec::new();
    let mut inputs: Vec<Input> = Vec::new();
    for t in 0..ticks {
        if t == ticks / 2 {
            rec.leave(&mut world, p0).expect("present");
        }
        if t == ticks / 2 + 7 {
            rec.join_named(&mut world, p0, "Zoë returns")
                .expect("free again");
        }
        inputs.clear();
        for b in &mut players {
            if world.has_player(b.player()) {
                inputs.push(b.input(&world));
            }
        }
        rec.step(&mut world, &inputs);
        if world.tick().is_multiple_of(FRAME_TICKS) {
            live.push((world.tick(), world.state_hash()));
        }
        let bytes = rec.take_bytes();
        assert_eq!(
            bytes.is_empty(),
            !world.tick().is_multiple_of(FRAME_TICKS),
            "a frame exactly every FRAME_TICKS"
        );
        file.extend_from_slice(&bytes);
        assert_eq!(
            rec.replay().to_bytes(),
            file,
            "the stream is the file so far"
        );
    }
    rec.leave(&mut world, PlayerId::new(1).expect("1")).ok();
    rec.end(&world);
    file.extend_from_slice(&rec.take_bytes());
    let replay = rec.finish(&world);
    (file, live, world, replay)
}

#[test]
fn the_stream_is_the_file_and_replays_verified() {
    for kind in SurfaceKind::ALL {
        let (file, live, world, replay) = streamed(kind, 9, 3, 400);
        assert_eq!(replay.to_bytes(), file);
        let parsed = parse(&file).expect("valid");
        assert_eq!(parsed, replay);
        assert!(parsed.complete);
        assert_eq!(
            &parsed.hashes[..live.len()],
            &live[..],
            "{kind}: the live hashes"
        );
        assert_eq!(parsed.hashes.last(), Some(&(400, world.state_hash())));
        let w = parsed.play().expect("every hash matches");
        assert_eq!(w.state_hash(), world.state_hash());
    }
}

#[test]
fn a_wrong_hash_is_reported_at_its_tick() {
    let (file, _, _, _) = streamed(SurfaceKind::Torus, 4, 2, 200);
    let mut r = parse(&file).expect("valid");
    r.hashes[1].1 ^= 1;
    match r.play() {
        Err(PlayError::Diverged { tick, recorded, .. }) => {
            assert_eq!(tick, 120);
            assert_eq!(recorded, r.hashes[1].1);
        }
        other => panic!("{other:?}"),
    }
    let mut r = parse(&file).expect("valid");
    let last = r.hashes.len() - 1;
    r.hashes[last].1 ^= 1;
    assert!(matches!(
        r.play(),
        Err(PlayError::Diverged { tick: 200, .. })
    ));
    // A different seed re-runs into another match: caught at the first frame.
    let mut r = parse(&file).expect("valid");
    r.seed ^= 1;
    assert!(matches!(
        r.play(),
        Err(PlayError::Diverged { tick: 60, .. })
    ));
}

#[test]
fn rehash_gives_the_recorders_hashes() {
    let (_, _, _, replay) = streamed(SurfaceKind::Genus2, 5, 2, 250);
    let mut bare = replay.clone();
    bare.hashes.clear();
    bare.complete = false;
    bare.rehash().expect("valid config");
    assert_eq!(bare, replay);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// A crash at any byte: the file parses to the frames before it (never a torn one) and
    /// re-runs to every hash it recorded.
    #[test]
    fn any_cut_replays_to_its_recorded_hashes(
        kind in prop::sample::select(SurfaceKind::ALL.to_vec()),
        seed in any::<u64>(),
        bots in 1u8..4,
        ticks in 0u64..300,
        cut in any::<usize>(),
    ) {
        let (file, live, _, full) = streamed(kind, seed, bots, ticks);
        let n = HEADER_BYTES + cut % (file.len() - HEADER_BYTES + 1);
        let (r, covered) = parse_prefix(&file[..n]).expect("a cut after the header parses");
        prop_assert!(covered <= n);
        prop_assert_eq!(r.complete, n == file.len());
        if !r.complete {
            prop_assert!(live.starts_with(&r.hashes));
        }
        prop_assert_eq!(&file[..covered], &r.to_bytes()[..]);
        // Every join in the kept frames kept its name.
        prop_assert!(full.names.starts_with(&r.names));
        let joins = r.records.iter().filter(|x| matches!(x.action, Action::Join(_))).count();
        prop_assert_eq!(r.names.len(), joins);
        for (p, name) in r.roster() {
            let want = if p.get() == 0 && r.ticks > ticks / 2 + 7 {
                "Zoë returns".to_owned()
            } else {
                format!("bot {}", p.get())
            };
            prop_assert_eq!(name, Some(want.as_str()));
        }
        let w = r.play().map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(w.tick(), r.ticks);
    }
}
