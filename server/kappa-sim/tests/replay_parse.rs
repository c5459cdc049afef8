//! The replay parser on hostile input: random bytes, every truncation, bit flips, foreign files
//! and absurd sizes give typed errors and never a panic.

use kappa_geom::SurfaceKind;
use kappa_sim::replay::{
    Action, CHECKSUM_BYTES, FORMAT_VERSION, Field, HEADER_BYTES, MAGIC, Record, parse,
};
use kappa_sim::{Buttons, MatchConfig, PlayerId, Replay, ReplayError};
use proptest::prelude::*;

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

fn sample() -> Replay {
    let mut records = vec![
        Record {
            tick: 0,
            action: Action::Join(pid(0)),
        },
        Record {
            tick: 0,
            action: Action::Join(pid(7)),
        },
        Record {
            tick: 3,
            action: Action::Buttons(pid(0), Buttons::THRUST | Buttons::LEFT),
        },
        Record {
            tick: 200,
            action: Action::Buttons(pid(7), Buttons::FIRE),
        },
        Record {
            tick: 1000,
            action: Action::Leave(pid(0)),
        },
    ];
    records.push(Record {
        tick: 5000,
        action: Action::Buttons(pid(7), Buttons::NONE),
    });
    Replay {
        config: MatchConfig {
            pvp: true,
            ..MatchConfig::new(SurfaceKind::Genus2)
        },
        seed: 0x0123_4567_89ab_cdef,
        ticks: 6000,
        records,
    }
}

#[test]
fn round_trip_and_layout() {
    let r = sample();
    let bytes = r.to_bytes();
    assert_eq!(&bytes[..8], &MAGIC);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), FORMAT_VERSION);
    // Header, varints 6000 (2 bytes) and 6 (1), records 2+2+3+4+3+4, checksum.
    assert_eq!(bytes.len(), HEADER_BYTES + 3 + 18 + CHECKSUM_BYTES);
    assert_eq!(parse(&bytes), Ok(r));
}

#[test]
fn typed_errors() {
    let bytes = sample().to_bytes();
    assert_eq!(parse(b""), Err(ReplayError::Truncated { offset: 0 }));
    assert_eq!(parse(b"PK\x03\x04zipfile"), Err(ReplayError::NotAReplay));
    assert_eq!(parse(b"{\"json\": true}"), Err(ReplayError::NotAReplay));
    let mut newer = bytes.clone();
    newer[8] = 3;
    assert_eq!(parse(&newer), Err(ReplayError::UnsupportedVersion(3)));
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
    corrupt[15] ^= 0x40; // inside the seed: structurally fine, checksum catches it
    assert!(matches!(parse(&corrupt), Err(ReplayError::Checksum { .. })));
    let mut long = bytes.clone();
    long.push(0);
    assert!(matches!(
        parse(&long),
        Err(ReplayError::TrailingBytes { .. })
    ));
    // Absurd sizes: a huge tick count and a huge record count, in a tiny file.
    let mut absurd = bytes[..HEADER_BYTES].to_vec();
    absurd.extend_from_slice(&[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01]);
    assert!(matches!(
        parse(&absurd),
        Err(ReplayError::BadField {
            field: Field::Ticks,
            ..
        })
    ));
    let mut absurd = bytes[..HEADER_BYTES].to_vec();
    absurd.extend_from_slice(&[0x01, 0xff, 0xff, 0xff, 0xff, 0x0f]);
    absurd.extend_from_slice(&[0; 16]);
    assert!(matches!(
        parse(&absurd),
        Err(ReplayError::BadField {
            field: Field::RecordCount,
            ..
        })
    ));
    // A non-canonical varint (0 written in two bytes).
    let mut absurd = bytes[..HEADER_BYTES].to_vec();
    absurd.extend_from_slice(&[0x80, 0x00]);
    assert!(matches!(
        parse(&absurd),
        Err(ReplayError::BadField {
            field: Field::Varint,
            ..
        })
    ));
    // An 11-byte varint.
    let mut absurd = bytes[..HEADER_BYTES].to_vec();
    absurd.extend_from_slice(&[0x80; 11]);
    assert!(matches!(
        parse(&absurd),
        Err(ReplayError::BadField {
            field: Field::Varint,
            ..
        })
    ));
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

#[test]
fn every_truncation_is_an_error() {
    let bytes = sample().to_bytes();
    for n in 0..bytes.len() {
        let e = parse(&bytes[..n]).expect_err("a strict prefix is not a replay");
        assert!(
            matches!(
                e,
                ReplayError::Truncated { .. } | ReplayError::Checksum { .. }
            ),
            "prefix {n}: {e:?}"
        );
    }
}

#[test]
fn every_single_bit_flip_is_an_error() {
    let bytes = sample().to_bytes();
    for i in 0..bytes.len() {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            assert!(parse(&b).is_err(), "flip {i}.{bit} went unnoticed");
        }
    }
}

#[test]
fn inconsistent_records_are_rejected() {
    let mut r = sample();
    r.records.insert(
        1,
        Record {
            tick: 0,
            action: Action::Join(pid(0)),
        },
    );
    assert!(matches!(
        parse(&r.to_bytes()),
        Err(ReplayError::Inconsistent { .. })
    ));
    let mut r = sample();
    r.records.push(Record {
        tick: 5500,
        action: Action::Buttons(pid(0), Buttons::FIRE),
    });
    assert!(matches!(
        parse(&r.to_bytes()),
        Err(ReplayError::Inconsistent { .. })
    ));
    let mut r = sample();
    r.ticks = 10;
    assert!(matches!(
        parse(&r.to_bytes()),
        Err(ReplayError::Inconsistent { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = parse(&data);
    }

    #[test]
    fn random_bytes_after_a_valid_header_never_panic(
        tail in proptest::collection::vec(any::<u8>(), 0..256),
    ) {
        let mut data = sample().to_bytes()[..HEADER_BYTES].to_vec();
        data.extend_from_slice(&tail);
        prop_assert!(parse(&data).is_err() || data.len() >= HEADER_BYTES + 2 + CHECKSUM_BYTES);
    }

    #[test]
    fn accepted_bytes_encode_back_identically(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..4),
    ) {
        let mut data = sample().to_bytes();
        for (i, b) in edits {
            let n = data.len() - CHECKSUM_BYTES;
            data[i % n] = b;
        }
        // Re-seal the checksum so that structural edits are what is tested.
        let n = data.len() - CHECKSUM_BYTES;
        let sum = xxhash_rust::xxh3::xxh3_64(&data[..n]);
        data[n..].copy_from_slice(&sum.to_le_bytes());
        if let Ok(r) = parse(&data) {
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
    ) {
        let mut present = [false; 16];
        let mut tick = 0;
        let mut records = Vec::new();
        for (dt, p, b) in ops {
            tick += dt;
            let player = pid(p);
            let action = if !present[usize::from(p)] {
                present[usize::from(p)] = true;
                Action::Join(player)
            } else if b == 15 {
                present[usize::from(p)] = false;
                Action::Leave(player)
            } else {
                Action::Buttons(player, Buttons::from_bits_truncate(b))
            };
            records.push(Record { tick, action });
        }
        let r = Replay {
            config: MatchConfig::new(SurfaceKind::Torus),
            seed,
            ticks: tick + 1,
            records,
        };
        prop_assert_eq!(parse(&r.to_bytes()), Ok(r));
    }
}
