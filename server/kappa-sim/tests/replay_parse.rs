//! The replay parser on hostile input: random bytes, every truncation (a prefix, never a torn
//! frame), bit flips, foreign files and absurd sizes give typed errors or an interrupted
//! prefix, never a panic.

use kappa_geom::SurfaceKind;
use kappa_sim::replay::{
    Action, CHECKSUM_BYTES, FORMAT_VERSION, FRAME_CHECK, FRAME_END, Field, HEADER_BYTES,
    Inconsistency, MAGIC, PlayerName, Record, parse, parse_prefix,
};
use kappa_sim::{Buttons, MatchConfig, PlayerId, Replay, ReplayError};
use proptest::prelude::*;
use xxhash_rust::xxh3::xxh3_64;

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

fn rec(tick: u64, action: Action) -> Record {
    Record { tick, action }
}

/// A hand-built replay with made-up hashes (the parser does not re-run; `play` would refuse it).
fn sample() -> Replay {
    Replay {
        config: MatchConfig {
            pvp: true,
            ..MatchConfig::new(SurfaceKind::Genus2)
        },
        seed: 0x0123_4567_89ab_cdef,
        ticks: 6000,
        records: vec![
            rec(0, Action::Join(pid(0))),
            rec(0, Action::Join(pid(7))),
            rec(3, Action::Buttons(pid(0), Buttons::THRUST | Buttons::LEFT)),
            rec(200, Action::Buttons(pid(7), Buttons::FIRE)),
            rec(1000, Action::Leave(pid(0))),
            rec(5000, Action::Buttons(pid(7), Buttons::NONE)),
            rec(6000, Action::Leave(pid(7))),
        ],
        hashes: vec![(60, 1), (1000, 2), (1060, 3), (5000, 4), (6000, 5)],
        complete: true,
        names: vec![name(0, 1, 0, "Ann"), name(0, 2, 7, "Bob")],
    }
}

fn name(tick: u64, at: usize, player: u8, name: &str) -> PlayerName {
    PlayerName {
        tick,
        at,
        player: pid(player),
        name: name.into(),
    }
}

/// One frame with a valid length and checksum around `body` (kind, tick, hash, records).
fn frame(body: &[u8]) -> Vec<u8> {
    let mut f = (body.len() as u32).to_le_bytes().to_vec();
    f.extend_from_slice(body);
    let sum = xxh3_64(&f);
    f.extend_from_slice(&sum.to_le_bytes());
    f
}

/// The sample's header followed by `frames`.
fn with_frames(frames: &[Vec<u8>]) -> Vec<u8> {
    let mut b = sample().to_bytes()[..HEADER_BYTES].to_vec();
    for f in frames {
        b.extend_from_slice(f);
    }
    b
}

#[test]
fn round_trip_and_layout() {
    let r = sample();
    let bytes = r.to_bytes();
    assert_eq!(&bytes[..8], &MAGIC);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), FORMAT_VERSION);
    // The first frame: length, kind, tick 60 (1 byte), hash, 5 records (a join and its name
    // twice, a buttons change: 2+6+2+6+3 bytes).
    let first = u32::from_le_bytes(bytes[HEADER_BYTES..HEADER_BYTES + 4].try_into().unwrap());
    assert_eq!(first, 1 + 1 + 8 + 1 + 19);
    let names_at = HEADER_BYTES + 4 + 1 + 1 + 8 + 1;
    assert_eq!(&bytes[names_at..names_at + 8], b"\x00\x00\x00\xc0\x03Ann");
    assert_eq!(bytes[HEADER_BYTES + 4], FRAME_CHECK);
    assert_eq!(parse(&bytes), Ok(r.clone()));
    // The frames: 5, each length + checksum + kind + hash + count + tick.
    let records = 2 + 6 + 2 + 6 + 3 + 4 + 3 + 4 + 3;
    let ticks = 1 + 2 + 2 + 2 + 2;
    assert_eq!(
        bytes.len(),
        HEADER_BYTES + 5 * (4 + 8 + 1 + 8 + 1) + ticks + records
    );
    let mut open = r;
    open.complete = false;
    open.ticks = 5000;
    open.hashes.pop();
    open.records.retain(|r| r.tick < 5000);
    let open_bytes = open.to_bytes();
    assert_eq!(parse(&open_bytes), Ok(open));
    assert!(bytes.starts_with(&open_bytes[..open_bytes.len() - 20]));
}

#[test]
fn typed_errors() {
    let bytes = sample().to_bytes();
    assert_eq!(parse(b""), Err(ReplayError::Truncated { offset: 0 }));
    assert_eq!(parse(b"PK\x03\x04zipfile"), Err(ReplayError::NotAReplay));
    assert_eq!(parse(b"{\"json\": true}"), Err(ReplayError::NotAReplay));
    for v in [2u16, 5] {
        let mut other = bytes.clone();
        other[8..10].copy_from_slice(&v.to_le_bytes());
        assert_eq!(parse(&other), Err(ReplayError::UnsupportedVersion(v)));
    }
    let msg = ReplayError::UnsupportedVersion(2).to_string();
    assert!(
        msg.contains("version 2") && msg.contains("reads versions 3–4"),
        "{msg}"
    );
    let mut bad_surface = bytes.clone();
    bad_surface[10] = 9;
    assert_eq!(
        parse(&bad_surface),
        Err(ReplayError::BadField {
            offset: 10,
            field: Field::Surface
        })
    );
    let mut corrupt = bytes.clone();
    corrupt[15] ^= 0x40; // inside the seed: structurally fine, the header checksum catches it
    assert!(matches!(
        parse(&corrupt),
        Err(ReplayError::Checksum { offset: 0, .. })
    ));
    let mut corrupt = bytes.clone();
    corrupt[HEADER_BYTES + 7] ^= 0x01; // the first frame's hash, frames follow: corrupt
    assert!(matches!(
        parse(&corrupt),
        Err(ReplayError::Checksum {
            offset: HEADER_BYTES,
            ..
        })
    ));
    let mut long = bytes.clone();
    long.push(0);
    assert_eq!(
        parse(&long),
        Err(ReplayError::TrailingBytes {
            offset: bytes.len()
        })
    );
    // Checksummed frames with bad content.
    let h = [0u8; 8];
    let body = |kind: u8, tick: &[u8], rest: &[u8]| {
        let mut b = vec![kind];
        b.extend_from_slice(tick);
        b.extend_from_slice(&h);
        b.extend_from_slice(rest);
        b
    };
    let cases: Vec<(Vec<u8>, ReplayError)> = vec![
        (
            frame(&body(9, &[1], &[0])),
            ReplayError::BadField {
                offset: HEADER_BYTES + 4,
                field: Field::FrameKind,
            },
        ),
        (
            // A tick past 24 h.
            frame(&body(FRAME_CHECK, &[0xff, 0xff, 0xff, 0xff, 0x0f], &[0])),
            ReplayError::BadField {
                offset: HEADER_BYTES + 5,
                field: Field::Ticks,
            },
        ),
        (
            // A check frame at tick 0.
            frame(&body(FRAME_CHECK, &[0], &[0])),
            ReplayError::Inconsistent {
                offset: HEADER_BYTES,
                index: 0,
                what: Inconsistency::FrameTick,
            },
        ),
        (
            // 2 ticks cannot hold 200 records.
            frame(&body(FRAME_CHECK, &[1], &[0xc8, 0x01])),
            ReplayError::BadField {
                offset: HEADER_BYTES + 14,
                field: Field::RecordCount,
            },
        ),
        (
            // A count of one record, with no record.
            frame(&body(FRAME_CHECK, &[1], &[1])),
            ReplayError::BadField {
                offset: HEADER_BYTES,
                field: Field::FrameLength,
            },
        ),
        (
            // A record at the check frame's own tick.
            frame(&body(FRAME_CHECK, &[1], &[1, 1, 0])),
            ReplayError::Inconsistent {
                offset: HEADER_BYTES + 15,
                index: 0,
                what: Inconsistency::OutsideFrame,
            },
        ),
        (
            // Bytes after the records, inside the frame.
            frame(&body(FRAME_END, &[1], &[0, 0])),
            ReplayError::BadField {
                offset: HEADER_BYTES,
                field: Field::FrameLength,
            },
        ),
        (
            // A non-canonical varint (0 in two bytes) as the tick.
            frame(&body(FRAME_END, &[0x80, 0x00], &[0])),
            ReplayError::BadField {
                offset: HEADER_BYTES + 5,
                field: Field::Varint,
            },
        ),
        (
            // An 11-byte varint.
            frame(&body(FRAME_END, &[0x80; 11], &[0])),
            ReplayError::BadField {
                offset: HEADER_BYTES + 5,
                field: Field::Varint,
            },
        ),
    ];
    for (f, want) in cases {
        assert_eq!(parse(&with_frames(&[f])), Err(want));
    }
    // Every error has a message.
    assert!(!ReplayError::NotAReplay.to_string().is_empty());
}

/// A version 1 file (recorded before rounds, under other rules) is refused with a clear error
/// rather than re-run into a different match.
#[test]
fn version_1_is_refused_clearly() {
    let v1 = include_bytes!("data/v1-torus.kreplay");
    assert_eq!(&v1[..8], &MAGIC);
    assert_eq!(parse(v1), Err(ReplayError::UnsupportedVersion(1)));
    let msg = ReplayError::UnsupportedVersion(1).to_string();
    assert!(
        msg.contains("older game rules") && msg.contains(&FORMAT_VERSION.to_string()),
        "{msg}"
    );
}

/// Any cut parses to the replay of the complete frames before it: a prefix of the records and
/// hashes, interrupted, encoding back to exactly the bytes it covers.
#[test]
fn every_truncation_is_a_prefix() {
    let full = sample();
    let bytes = full.to_bytes();
    for n in 0..bytes.len() {
        let got = parse_prefix(&bytes[..n]);
        if n < HEADER_BYTES {
            assert!(
                matches!(got, Err(ReplayError::Truncated { .. })),
                "prefix {n}: {got:?}"
            );
            continue;
        }
        let (r, covered) = got.unwrap_or_else(|e| panic!("prefix {n}: {e}"));
        assert!(!r.complete, "prefix {n}");
        assert!(covered <= n && covered >= HEADER_BYTES);
        assert!(full.hashes.starts_with(&r.hashes), "prefix {n}");
        assert!(full.records.starts_with(&r.records), "prefix {n}");
        assert!(full.names.starts_with(&r.names), "prefix {n}");
        assert_eq!(r.ticks, r.hashes.last().map_or(0, |h| h.0));
        assert_eq!(r.to_bytes(), &bytes[..covered], "prefix {n}");
    }
}

/// A flip is an error, or (in the last frame, which then looks torn) an interrupted prefix.
#[test]
fn every_single_bit_flip_is_caught() {
    let full = sample();
    let bytes = full.to_bytes();
    for i in 0..bytes.len() {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            if let Ok(r) = parse(&b) {
                assert!(
                    !r.complete && full.hashes.starts_with(&r.hashes),
                    "flip {i}.{bit} went unnoticed"
                );
            }
        }
    }
}

#[test]
fn inconsistent_records_are_rejected() {
    let mut r = sample();
    r.records.insert(1, rec(0, Action::Join(pid(0))));
    assert!(matches!(
        parse(&r.to_bytes()),
        Err(ReplayError::Inconsistent {
            what: Inconsistency::JoinTwice,
            ..
        })
    ));
    let mut r = sample();
    r.records
        .insert(5, rec(1500, Action::Buttons(pid(0), Buttons::FIRE)));
    assert!(matches!(
        parse(&r.to_bytes()),
        Err(ReplayError::Inconsistent {
            what: Inconsistency::AbsentPlayer,
            ..
        })
    ));
    // Hashes out of order.
    let mut r = sample();
    r.hashes.swap(1, 2);
    assert!(matches!(
        parse(&r.to_bytes()),
        Err(ReplayError::Inconsistent {
            what: Inconsistency::FrameTick,
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = parse(&data);
    }

    #[test]
    fn random_frames_after_a_valid_header_never_panic(
        tail in proptest::collection::vec(any::<u8>(), 0..256),
        sealed in any::<bool>(),
    ) {
        // Raw, or sealed as one frame with a valid length and checksum (so the content is
        // what is tested).
        let data = if sealed { with_frames(&[frame(&tail)]) } else { with_frames(&[tail]) };
        if let Ok((r, covered)) = parse_prefix(&data) {
            prop_assert_eq!(r.to_bytes(), &data[..covered]);
        }
    }

    #[test]
    fn accepted_bytes_encode_back_identically(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..4),
    ) {
        // Edit the first frame's content, re-seal it, keep the rest.
        let bytes = sample().to_bytes();
        let len = u32::from_le_bytes(bytes[HEADER_BYTES..HEADER_BYTES + 4].try_into().unwrap())
            as usize;
        let mut body = bytes[HEADER_BYTES + 4..HEADER_BYTES + 4 + len].to_vec();
        for (i, b) in edits {
            let n = body.len();
            body[i % n] = b;
        }
        let mut data = with_frames(&[frame(&body)]);
        data.extend_from_slice(&bytes[HEADER_BYTES + 4 + len + CHECKSUM_BYTES..]);
        if let Ok((r, covered)) = parse_prefix(&data) {
            prop_assert_eq!(covered, data.len());
            prop_assert_eq!(r.to_bytes(), data);
        }
    }

    #[test]
    fn mutated_replays_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8),
        cut in any::<usize>(),
    ) {
        let mut data = sample().to_bytes();
        for (i, b) in edits {
            let n = data.len();
            data[i % n] = b;
        }
        let n = data.len();
        data.truncate(cut % (n + 1));
        let _ = parse(&data);
    }

    #[test]
    fn valid_replays_round_trip(
        seed in any::<u64>(),
        ops in proptest::collection::vec((0u64..300, 0u8..16, 0u8..16), 0..64),
        named in proptest::collection::vec(".{1,12}", 0..64),
        every in 1u64..400,
        complete in any::<bool>(),
    ) {
        let mut present = [false; 16];
        let mut tick = 0;
        let mut records = Vec::new();
        let mut names = Vec::new();
        for (i, (dt, p, b)) in ops.into_iter().enumerate() {
            tick += dt;
            let player = pid(p);
            let action = if !present[usize::from(p)] {
                present[usize::from(p)] = true;
                // A join, and its name (if the generated one is a valid name).
                if let Some(n) = named.get(i).and_then(|n| kappa_sim::replay::clean_name(n)) {
                    names.push(PlayerName { tick, at: records.len() + 1, player, name: n });
                }
                Action::Join(player)
            } else if b == 15 {
                present[usize::from(p)] = false;
                Action::Leave(player)
            } else {
                Action::Buttons(player, Buttons::from_bits_truncate(b))
            };
            records.push(rec(tick, action));
        }
        let ticks = tick + 1;
        let mut hashes: Vec<(u64, u64)> = (1..=ticks / every).map(|k| (k * every, k ^ seed)).collect();
        if complete {
            hashes.push((ticks, seed));
        } else {
            let last = hashes.last().map_or(0, |h| h.0);
            records.retain(|r| r.tick < last);
            names.retain(|n| n.tick < last);
        }
        let r = Replay {
            config: MatchConfig::new(SurfaceKind::Torus),
            seed,
            ticks: if complete { ticks } else { hashes.last().map_or(0, |h| h.0) },
            records,
            hashes,
            complete,
            names,
        };
        prop_assert_eq!(parse(&r.to_bytes()), Ok(r));
    }
}
