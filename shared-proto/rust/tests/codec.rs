//! Layer (a) and (b) of STYLE.md 11: a round trip per message variant over a fixed-size buffer,
//! and exact bytes for known inputs.

use kappa_proto::consts::{MAX_CLIENT_MESSAGE_BYTES, MAX_SERVER_MESSAGE_BYTES};
use kappa_proto::samples::{
    delta_header, keyframe_header, standard_delta_ships, standard_keyframe,
};
use kappa_proto::{
    BodyMotion, BulletRecord, ClientMsg, DecodeError, EncodeError, EntityKind, Event, List,
    PlayerRecord, PoseResidual, QPose, RockRecord, RockSize, Role, RosterEntry, RoundEnd,
    ServerMsg, ShipMotion, ShipRecord, Snapshot, SnapshotHeader, SurfaceCode, Welcome, check_name,
};

fn client_round_trip(m: &ClientMsg<'_>) -> usize {
    let mut buf = [0xEEu8; MAX_CLIENT_MESSAGE_BYTES];
    let n = m.encode(&mut buf).expect("encodes");
    assert_eq!(ClientMsg::decode(&buf[..n]).as_ref(), Ok(m));
    n
}

fn server_round_trip(m: &ServerMsg<'_>) -> usize {
    let mut buf = [0xEEu8; MAX_SERVER_MESSAGE_BYTES];
    let n = m.encode(&mut buf).expect("encodes");
    let d = ServerMsg::decode(&buf[..n]).expect("decodes");
    assert_eq!(&d, m);
    // Canonical: the decoded (wire-backed) message encodes to the same bytes.
    let mut again = [0u8; MAX_SERVER_MESSAGE_BYTES];
    let n2 = d.encode(&mut again).expect("re-encodes");
    assert_eq!(&again[..n2], &buf[..n]);
    n
}

#[test]
fn every_client_variant_round_trips() {
    assert_eq!(
        client_round_trip(&ClientMsg::Join {
            version: kappa_proto::consts::PROTOCOL_VERSION,
            role: Role::Spectator,
            token: [7; 16],
            name: "Ünïcødé ok",
        }),
        1 + 2 + 1 + 16 + 1 + 14
    );
    client_round_trip(&ClientMsg::Input {
        seq: 77,
        tick: 31,
        buttons: &[0x0F; 32],
    });
    client_round_trip(&ClientMsg::Ack { tick: 9 });
    client_round_trip(&ClientMsg::Ping { nonce: 1 });
}

fn ship(id: u32, residual: bool) -> ShipRecord {
    ShipRecord {
        id,
        slot: 4,
        flags: 1,
        buttons: 9,
        age: 3,
        motion: if residual {
            ShipMotion::Residual {
                pose: PoseResidual {
                    dqx: -5,
                    dqy: 6,
                    dh: -7,
                    parity: 1,
                },
                dux: 8,
                duy: -9,
            }
        } else {
            ShipMotion::Absolute {
                pose: QPose {
                    qx: -100,
                    qy: 100,
                    h: 5,
                    parity: 0,
                },
                ux: -3,
                uy: 3,
            }
        },
    }
}

#[test]
fn every_server_variant_round_trips() {
    let shape = [[1i8, -1], [-128, 127]];
    let shapes = [List::from_slice(&shape[..]), List::from_slice(&[][..])];
    server_round_trip(&ServerMsg::Welcome(Welcome {
        version: kappa_proto::consts::PROTOCOL_VERSION,
        role: Role::Player,
        slot: 15,
        token: [0xAB; 16],
        tick: 1,
        surface: SurfaceCode::ELLIPTIC,
        tick_rate: 60,
        snapshot_rate: 30,
        max_players: 16,
        options: 3,
        constants: List::from_slice(&[1.5, -0.0, f64::MAX, f64::MIN_POSITIVE]),
        shapes: List::from_slice(&shapes),
    }));
    let ships = [ship(2, false), ship(9, true)];
    let rocks = [RockRecord {
        id: 10,
        size: RockSize::Medium,
        age: 0,
        motion: BodyMotion::Residual {
            pose: PoseResidual {
                dqx: 0,
                dqy: 0,
                dh: 0,
                parity: 0,
            },
            dspeed: -1,
        },
    }];
    let bullets = [BulletRecord {
        id: 11,
        owner: 2,
        age: 1,
        motion: BodyMotion::Absolute {
            pose: QPose {
                qx: 1,
                qy: 2,
                h: 3,
                parity: 1,
            },
            speed: 4,
        },
    }];
    let players = [PlayerRecord {
        slot: 4,
        lives: 3,
        alive: true,
        score: 10,
    }];
    server_round_trip(&ServerMsg::Snapshot(Snapshot {
        header: delta_header(10, 8, 0xAAAA_5555),
        ships: List::from_slice(&ships),
        rocks: List::from_slice(&rocks),
        bullets: List::from_slice(&bullets),
        removed: List::from_slice(&[3, 4, 100]),
        players: List::from_slice(&players),
    }));
    server_round_trip(&ServerMsg::Events {
        tick: 3,
        events: List::from_slice(&[
            Event::Spawn {
                id: 1,
                kind: EntityKind::Ship,
            },
            Event::Wave { number: 2 },
        ]),
    });
    server_round_trip(&ServerMsg::Pong { nonce: 1, tick: 2 });
    server_round_trip(&ServerMsg::Error {
        code: 12,
        text: "join expected",
    });
    server_round_trip(&ServerMsg::Kick {
        code: 100,
        text: &"x".repeat(255),
    });
    server_round_trip(&ServerMsg::Roster {
        spectators: 3,
        players: List::from_slice(&[RosterEntry {
            slot: 1,
            connected: true,
            name: "a",
        }]),
    });
}

#[test]
fn exact_bytes() {
    assert_eq!(
        ClientMsg::Ping { nonce: 0xDEAD_BEEF }.encode_vec(),
        Ok(vec![0x04, 0xEF, 0xBE, 0xAD, 0xDE])
    );
    assert_eq!(
        ClientMsg::Ack { tick: 0 }.encode_vec(),
        Ok(vec![0x03, 0, 0, 0, 0])
    );
    let ended = [Event::RoundEnded {
        round: 3,
        reason: RoundEnd::ScoreLimit,
        winner: 0xFF,
        next_in_ticks: 300,
    }];
    assert_eq!(
        ServerMsg::Events {
            tick: 1,
            events: List::from_slice(&ended)
        }
        .encode_vec(),
        Ok(vec![0x83, 1, 0, 0, 0, 1, 0, 8, 3, 0, 2, 0xFF, 0x2C, 0x01])
    );
    let mut join = vec![0x01, 3, 0, 0];
    join.extend([0; 16]);
    join.extend([3, b'A', b'd', b'a']);
    assert_eq!(
        ClientMsg::Join {
            version: 3,
            role: Role::Player,
            token: [0; 16],
            name: "Ada"
        }
        .encode_vec(),
        Ok(join)
    );
    assert_eq!(
        ClientMsg::Input {
            seq: 1,
            tick: 0,
            buttons: &[0x0B]
        }
        .encode_vec(),
        Ok(vec![0x02, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0x0B])
    );
    assert_eq!(
        ServerMsg::Pong {
            nonce: 0x0102_0304,
            tick: 0x0A0B_0C0D
        }
        .encode_vec(),
        Ok(vec![0x84, 4, 3, 2, 1, 0x0D, 0x0C, 0x0B, 0x0A])
    );
    // An empty keyframe: header, then five ue(0) = five one bits.
    let empty = Snapshot::default();
    assert_eq!(
        ServerMsg::Snapshot(empty).encode_vec(),
        Ok(vec![
            0x82, 0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0b1_1111
        ])
    );
    // A delta removing id 5: ue(0)×3, ue(1) = 0,1,0, ue(5) = 0,0,1 then 2 in 2 bits (0,1),
    // ue(0): bits 1,1,1,0,1,0,0,0 | 1,0,1,1 → 0x17, 0x0D.
    let removal = Snapshot {
        header: SnapshotHeader {
            tick: 2,
            baseline: 1,
            ..SnapshotHeader::default()
        },
        removed: List::from_slice(&[5]),
        ..Snapshot::default()
    };
    let bytes = ServerMsg::Snapshot(removal).encode_vec().unwrap();
    assert_eq!(&bytes[19..], &[0x17, 0x0D]);
    assert_eq!(&bytes[..11], &[0x82, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0]);
    // Hash and more-parts flags.
    let flagged = Snapshot {
        header: SnapshotHeader {
            hash: Some(0x1122_3344_5566_7788),
            more_parts: true,
            ..SnapshotHeader::default()
        },
        ..Snapshot::default()
    };
    let bytes = ServerMsg::Snapshot(flagged).encode_vec().unwrap();
    assert_eq!(bytes[9], 0x03);
    assert_eq!(
        &bytes[11..19],
        &[0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11]
    );
    assert_eq!(bytes.len(), 28);
}

#[test]
fn encoder_rejects_what_the_decoder_would() {
    let bad = |m: ClientMsg<'_>| m.encode_vec().err();
    let inv = |e| Some(EncodeError::Invalid(e));
    assert_eq!(
        bad(ClientMsg::Input {
            seq: 0,
            tick: 5,
            buttons: &[]
        }),
        inv(DecodeError::BadCount)
    );
    assert_eq!(
        bad(ClientMsg::Input {
            seq: 0,
            tick: 0,
            buttons: &[0, 0]
        }),
        inv(DecodeError::BadValue)
    );
    assert_eq!(
        bad(ClientMsg::Input {
            seq: 0,
            tick: 5,
            buttons: &[0x10]
        }),
        inv(DecodeError::ReservedBits)
    );
    assert_eq!(
        bad(ClientMsg::Join {
            version: kappa_proto::consts::PROTOCOL_VERSION,
            role: Role::Player,
            token: [0; 16],
            name: ""
        }),
        inv(DecodeError::BadName)
    );
    // A keyframe may not carry a residual or a removal; ids must ascend.
    let residual = [ship(1, true)];
    let kf = Snapshot {
        ships: List::from_slice(&residual),
        ..Snapshot::default()
    };
    assert_eq!(
        ServerMsg::Snapshot(kf).encode_vec().err(),
        inv(DecodeError::BadValue)
    );
    let removal = Snapshot {
        removed: List::from_slice(&[1]),
        ..Snapshot::default()
    };
    assert_eq!(
        ServerMsg::Snapshot(removal).encode_vec().err(),
        inv(DecodeError::BadCount)
    );
    let unordered = [ship(5, false), ship(5, false)];
    let s = Snapshot {
        ships: List::from_slice(&unordered),
        ..Snapshot::default()
    };
    assert_eq!(
        ServerMsg::Snapshot(s).encode_vec().err(),
        inv(DecodeError::BadOrder)
    );
    let hash_late = Snapshot {
        header: SnapshotHeader {
            hash: Some(1),
            part: 1,
            ..SnapshotHeader::default()
        },
        ..Snapshot::default()
    };
    assert_eq!(
        ServerMsg::Snapshot(hash_late).encode_vec().err(),
        inv(DecodeError::BadValue)
    );
    // Too big for one message, and too small a buffer.
    let kf = standard_keyframe();
    assert_eq!(
        ServerMsg::Snapshot(kf.snapshot(keyframe_header(60, 0)))
            .encode_vec()
            .err(),
        Some(EncodeError::TooLarge)
    );
    let mut tiny = [0u8; 4];
    assert_eq!(
        ServerMsg::Pong { nonce: 0, tick: 0 }.encode(&mut tiny),
        Err(EncodeError::BufferTooSmall)
    );
}

#[test]
fn names() {
    for ok in [
        "a",
        "Ada Lovelace",
        "Zoë ✈",
        "名前",
        "abcdefghijklmnopqrstuvwx",
        "a b",
    ] {
        assert_eq!(check_name(ok), Ok(()), "{ok:?}");
    }
    for bad in [
        "",
        " a",
        "a ",
        "a\tb",
        "a\u{7f}",
        "a\u{85}",
        "a\u{200B}",
        "a\u{202E}",
        "a\u{2066}",
        "\u{FEFF}a",
        "abcdefghijklmnopqrstuvwxy",
        "ééééééééééééé",
    ] {
        assert_eq!(check_name(bad), Err(DecodeError::BadName), "{bad:?}");
    }
}

#[test]
fn lists_compare_by_items_whatever_their_origin() {
    let delta = standard_delta_ships();
    let m = ServerMsg::Snapshot(delta.snapshot(delta_header(5, 3, 0)));
    let bytes = m.encode_vec().unwrap();
    let d = ServerMsg::decode(&bytes).unwrap();
    assert_eq!(d, m);
    let ServerMsg::Snapshot(s) = d else {
        panic!("not a snapshot");
    };
    assert!(
        s.ships.as_slice().is_none(),
        "decoded lists are wire-backed"
    );
    assert_eq!(s.ships.iter().len(), 8);
    assert_eq!(s.ships.iter().collect::<Vec<_>>(), delta.ships);
    assert_eq!(format!("{:?}", s.ships), format!("{:?}", delta.ships));
}
