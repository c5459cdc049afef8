//! Live logs: a bot match logged as the server logs it for spectators re-simulates from its
//! keys alone to every logged hash (whole and cut at any tick), a log lacking a key stops with
//! [`LivePlayError::NeedsKey`], the bytes round-trip, the shared vector
//! (`shared-proto/vectors/livelog.bin`, written by the client's `LiveLog.toBytes`) parses to
//! the log it was made from, and no bytes panic the parser.

use kappa_geom::SurfaceKind;
use proptest::prelude::*;

use super::*;
use crate::bot::Bot;
use crate::input::Input;

/// A bot match as a spectator's log: three bots join at tick 0, a fourth at 150, the second
/// leaves at 500; the keys each step drew, a hash every 60 ticks. Also the seeded world's
/// final hash.
fn logged_match(surface: SurfaceKind, seed: u64, ticks: u64) -> (LiveLog, u64) {
    let config = MatchConfig::new(surface);
    let mut world = World::try_new(config, seed).expect("a valid config");
    let mut bots: Vec<Bot> = Vec::new();
    let mut held = [None::<Buttons>; MAX_PLAYERS as usize];
    let mut log = LiveLog {
        config,
        to: ticks,
        records: Vec::new(),
        keys: Vec::new(),
        hashes: vec![(0, world.state_hash())],
    };
    for t in 0..ticks {
        let joins: &[u8] = match t {
            0 => &[0, 1, 2],
            150 => &[3],
            _ => &[],
        };
        for &s in joins {
            let p = PlayerId::new(s).expect("a slot");
            world.join(p).expect("a free slot");
            bots.push(Bot::new(p));
            held[p.index()] = Some(Buttons::NONE);
            log.records.push(Record {
                tick: t,
                action: Action::Join(p),
            });
        }
        if t == 500 {
            let p = PlayerId::new(1).expect("a slot");
            world.leave(p).expect("present");
            bots.retain(|b| b.player() != p);
            held[p.index()] = None;
            log.records.push(Record {
                tick: t,
                action: Action::Leave(p),
            });
        }
        let inputs: Vec<Input> = bots.iter_mut().map(|b| b.input(&world)).collect();
        for i in &inputs {
            if held[i.player.index()] != Some(i.buttons) {
                held[i.player.index()] = Some(i.buttons);
                log.records.push(Record {
                    tick: t,
                    action: Action::Buttons(i.player, i.buttons),
                });
            }
        }
        world.step(&inputs);
        log.keys.extend_from_slice(world.drawn_keys());
        if (t + 1) % 60 == 0 {
            log.hashes.push((t + 1, world.state_hash()));
        }
    }
    (log, world.state_hash())
}

#[test]
fn a_logged_bot_match_resimulates_from_its_keys_to_every_hash_on_each_surface() {
    for surface in [
        SurfaceKind::Torus,
        SurfaceKind::Elliptic,
        SurfaceKind::Genus2,
    ] {
        let (log, final_hash) = logged_match(surface, 7, 900);
        assert!(log.keys.len() > 4, "spawns and waves drew keys");
        let back = parse(&log.to_bytes()).expect("its own bytes parse");
        assert_eq!(back, log);
        let played = back.play().expect("re-simulates");
        assert_eq!(played.checks, log.hashes.len());
        assert_eq!(played.world.state_hash(), final_hash, "{surface}");
        assert_eq!(played.world.tick(), 900);
        assert_eq!(played.world.seed(), 0, "never seeded");
    }
}

#[test]
fn a_replay_gives_the_log_its_spectators_would_hold() {
    let mut replay = Replay {
        config: MatchConfig::new(SurfaceKind::Torus),
        seed: 5,
        ticks: 400,
        records: vec![Record {
            tick: 0,
            action: Action::Join(PlayerId::new(2).expect("a slot")),
        }],
        hashes: Vec::new(),
        complete: false,
        names: Vec::new(),
    };
    replay.rehash().expect("a valid config");
    let log = LiveLog::of_replay(&replay).expect("a valid config");
    assert_eq!(
        log.hashes.len(),
        replay.hashes.len() - 1,
        "without the final hash"
    );
    let played = log.play().expect("re-simulates");
    assert_eq!(
        played.world.state_hash(),
        replay.play().expect("plays").state_hash()
    );
}

#[test]
fn every_cut_of_the_log_is_a_whole_log_that_the_longer_one_extends() {
    let (log, _) = logged_match(SurfaceKind::Genus2, 11, 700);
    let mut prev: Option<LiveLog> = None;
    for to in [0, 1, 59, 60, 61, 150, 151, 333, 500, 501, 699, 700] {
        let c = log.prefix(to);
        let played = parse(&c.to_bytes())
            .expect("a cut parses")
            .play()
            .expect("a cut re-simulates");
        assert_eq!(played.world.tick(), to);
        assert_eq!(played.checks, c.hashes.len());
        if let Some(p) = &prev {
            assert!(c.extends(p));
        }
        prev = Some(c);
    }
}

#[test]
fn a_log_without_a_key_stops_at_that_draw_and_a_wrong_hash_is_reported() {
    let (log, _) = logged_match(SurfaceKind::Torus, 3, 300);
    let mut lacking = log.clone();
    let gone = lacking.keys.remove(1);
    match lacking.play() {
        Err(LivePlayError::NeedsKey(n)) => {
            assert_eq!(n.id, gone.id);
            assert_eq!(n.tick, gone.tick);
        }
        other => panic!("expected NeedsKey, got {other:?}"),
    }
    let mut wrong = log;
    wrong.hashes[2].1 ^= 1;
    let t = wrong.hashes[2].0;
    assert!(matches!(
        wrong.play(),
        Err(LivePlayError::Diverged { tick, .. }) if tick == t
    ));
}

/// The shared vector's log, as `client/src/replay/live-log.test.ts` builds it from chunks.
fn vector_log() -> LiveLog {
    let p = |s| PlayerId::new(s).expect("a slot");
    let mut key = [0u8; 32];
    for (i, b) in key.iter_mut().enumerate() {
        *b = i as u8;
    }
    LiveLog {
        config: MatchConfig {
            pvp: true,
            waves: true,
            lives: 3,
            round_ticks: 7200,
            score_limit: 50,
            ..MatchConfig::new(SurfaceKind::Genus2)
        },
        to: 130,
        records: vec![
            Record {
                tick: 0,
                action: Action::Join(p(0)),
            },
            Record {
                tick: 5,
                action: Action::Buttons(p(0), Buttons::from_bits(0b1011).expect("4 bits")),
            },
            Record {
                tick: 70,
                action: Action::Join(p(3)),
            },
            Record {
                tick: 129,
                action: Action::Leave(p(0)),
            },
        ],
        keys: vec![
            RevealedKey {
                tick: 0,
                id: KeyId {
                    kind: KeyKind::Spawn,
                    n: 0,
                },
                key,
            },
            RevealedKey {
                tick: 70,
                id: KeyId {
                    kind: KeyKind::Wave,
                    n: 1,
                },
                key: [0xab; 32],
            },
        ],
        hashes: vec![
            (30, 0x0123_4567_89ab_cdef),
            (60, 0xfedc_ba98_7654_3210),
            (120, 1),
        ],
    }
}

#[test]
fn the_shared_vector_written_by_the_client_parses_to_its_log() {
    let bytes = include_bytes!("../../../shared-proto/vectors/livelog.bin");
    assert_eq!(parse(bytes), Ok(vector_log()));
    assert_eq!(vector_log().to_bytes(), bytes.to_vec());
}

#[test]
fn bad_bytes_get_a_reason() {
    let good = vector_log().to_bytes();
    assert_eq!(parse(b"KSREPLAY"), Err(LiveLogError::BadMagic));
    let mut v = good.clone();
    v[8] = 2;
    assert_eq!(parse(&v), Err(LiveLogError::UnsupportedVersion(2)));
    let mut s = good.clone();
    s[10] = 99;
    assert!(matches!(
        parse(&s),
        Err(LiveLogError::BadField {
            field: "surface",
            ..
        })
    ));
    let mut t = good.clone();
    t.push(0);
    assert!(matches!(parse(&t), Err(LiveLogError::Trailing { .. })));
    for n in 0..good.len() {
        assert!(parse(&good[..n]).is_err(), "a cut at {n} is not a log");
    }
}

fn arb_log() -> impl Strategy<Value = LiveLog> {
    let record = (0u64..1000, 0u8..16, 0u8..3, 0u8..16).prop_map(|(tick, s, op, b)| {
        let p = PlayerId::new(s).expect("a slot");
        let action = match op {
            0 => Action::Join(p),
            1 => Action::Leave(p),
            _ => Action::Buttons(p, Buttons::from_bits(b).expect("4 bits")),
        };
        Record { tick, action }
    });
    let key = (0u64..1000, any::<bool>(), any::<u32>(), any::<[u8; 32]>()).prop_map(
        |(tick, wave, n, key)| RevealedKey {
            tick,
            id: KeyId {
                kind: if wave { KeyKind::Wave } else { KeyKind::Spawn },
                n: u64::from(n),
            },
            key,
        },
    );
    (
        prop::collection::vec(record, 0..40),
        prop::collection::vec(key, 0..10),
        prop::collection::btree_map(0u64..=1000, any::<u64>(), 0..20),
        any::<bool>(),
        1u8..=MAX_LIVES,
    )
        .prop_map(|(mut records, mut keys, hashes, pvp, lives)| {
            records.sort_by_key(|r| r.tick);
            keys.sort_by_key(|k| k.tick);
            LiveLog {
                config: MatchConfig {
                    pvp,
                    lives,
                    ..MatchConfig::new(SurfaceKind::Elliptic)
                },
                to: 1000,
                records,
                keys,
                hashes: hashes.into_iter().collect(),
            }
        })
}

proptest! {
    #[test]
    fn logs_in_order_round_trip_through_bytes(log in arb_log()) {
        prop_assert_eq!(parse(&log.to_bytes()), Ok(log));
    }

    #[test]
    fn no_bytes_panic_the_parser(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = parse(&bytes);
        let mut framed = MAGIC.to_vec();
        framed.extend_from_slice(&VERSION.to_le_bytes());
        framed.extend_from_slice(&bytes);
        if let Ok(log) = parse(&framed) {
            prop_assert_eq!(log.to_bytes(), framed);
        }
    }
}
