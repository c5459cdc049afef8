//! Property tests: arbitrary valid messages round trip (split into parts when too big), and
//! arbitrary or mutated bytes never make a decoder panic; whatever decodes re-encodes to the
//! same bytes (the encoding is canonical).

use std::collections::BTreeSet;

use kappa_proto::consts::{MAX_SERVER_MESSAGE_BYTES, Q};
use kappa_proto::json::from_hex;
use kappa_proto::parts::encode_snapshot_parts_vec;
use kappa_proto::samples::SampleTable;
use kappa_proto::{
    BodyMotion, BulletRecord, ClientMsg, EncodeError, EntityKind, Event, List, PlayerRecord,
    PoseResidual, QPose, RockRecord, RockSize, Role, RosterEntry, RoundEnd, RoundStats, ServerMsg,
    ShipMotion, ShipRecord, SnapshotHeader, SurfaceCode, Welcome, check_name,
};
use proptest::prelude::*;

fn name() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9é✈κ名_-][a-zA-Z0-9 é✈κ名_-]{0,6}[a-zA-Z0-9é✈κ_-]?"
        .prop_filter("name rules", |s| check_name(s).is_ok())
}

#[derive(Clone, Debug)]
enum OwnedClient {
    Join(Role, [u8; 16], String),
    Input(u32, u32, Vec<u8>),
    Ack(u32),
    Ping(u32),
}

fn role() -> impl Strategy<Value = Role> {
    prop_oneof![Just(Role::Player), Just(Role::Spectator)]
}

fn client() -> impl Strategy<Value = OwnedClient> {
    prop_oneof![
        (role(), any::<[u8; 16]>(), name()).prop_map(|(r, t, n)| OwnedClient::Join(r, t, n)),
        (
            any::<u32>(),
            31u32..,
            prop::collection::vec(0u8..16, 1..=32)
        )
            .prop_map(|(s, t, b)| OwnedClient::Input(s, t, b)),
        any::<u32>().prop_map(OwnedClient::Ack),
        any::<u32>().prop_map(OwnedClient::Ping),
    ]
}

fn with_client<R>(o: &OwnedClient, f: impl FnOnce(&ClientMsg<'_>) -> R) -> R {
    let m = match o {
        OwnedClient::Join(role, token, name) => ClientMsg::Join {
            version: kappa_proto::consts::PROTOCOL_VERSION,
            role: *role,
            token: *token,
            name,
        },
        OwnedClient::Input(seq, tick, buttons) => ClientMsg::Input {
            seq: *seq,
            tick: *tick,
            buttons,
        },
        OwnedClient::Ack(tick) => ClientMsg::Ack { tick: *tick },
        OwnedClient::Ping(nonce) => ClientMsg::Ping { nonce: *nonce },
    };
    f(&m)
}

/// Entity ids: mostly dense and small, sometimes anywhere in u32.
fn ids(max: usize) -> impl Strategy<Value = Vec<u32>> {
    prop_oneof![
        prop::collection::btree_set(0u32..400, 0..=max),
        prop::collection::btree_set(any::<u32>(), 0..=max.min(8)),
    ]
    .prop_map(|s: BTreeSet<u32>| s.into_iter().collect())
}

fn age() -> impl Strategy<Value = u32> {
    prop_oneof![0u32..=120, any::<u32>()]
}

fn abs_pose() -> impl Strategy<Value = QPose> {
    (-Q..=Q, -Q..=Q, 0u16..2048, 0u8..2).prop_map(|(qx, qy, h, parity)| QPose { qx, qy, h, parity })
}

fn res_pose() -> impl Strategy<Value = PoseResidual> {
    let d = prop_oneof![-8i32..=8, -2 * Q..=2 * Q];
    (d.clone(), d, -1024i16..=1023, 0u8..2).prop_map(|(dqx, dqy, dh, parity)| PoseResidual {
        dqx,
        dqy,
        dh,
        parity,
    })
}

fn ship_motion(keyframe: bool) -> BoxedStrategy<ShipMotion> {
    let abs = (abs_pose(), any::<i16>(), any::<i16>())
        .prop_map(|(pose, ux, uy)| ShipMotion::Absolute { pose, ux, uy });
    if keyframe {
        return abs.boxed();
    }
    let res = (res_pose(), -65_535i32..=65_535, -65_535i32..=65_535)
        .prop_map(|(pose, dux, duy)| ShipMotion::Residual { pose, dux, duy });
    prop_oneof![abs, res].boxed()
}

fn body_motion(keyframe: bool) -> BoxedStrategy<BodyMotion> {
    let abs =
        (abs_pose(), 0u16..16_384).prop_map(|(pose, speed)| BodyMotion::Absolute { pose, speed });
    if keyframe {
        return abs.boxed();
    }
    let res = (res_pose(), -16_383i32..=16_383)
        .prop_map(|(pose, dspeed)| BodyMotion::Residual { pose, dspeed });
    prop_oneof![abs, res].boxed()
}

fn table(keyframe: bool) -> impl Strategy<Value = SampleTable> {
    let ships = ids(16).prop_flat_map(move |ids| {
        let n = ids.len();
        (
            Just(ids),
            prop::collection::vec((0u8..16, 0u8..2, 0u8..16, age(), ship_motion(keyframe)), n),
        )
            .prop_map(|(ids, v)| {
                ids.into_iter()
                    .zip(v)
                    .map(|(id, (slot, flags, buttons, age, motion))| ShipRecord {
                        id,
                        slot,
                        flags,
                        buttons,
                        age,
                        motion,
                    })
                    .collect::<Vec<_>>()
            })
    });
    let rocks = ids(40).prop_flat_map(move |ids| {
        let n = ids.len();
        let size = prop_oneof![
            Just(RockSize::Small),
            Just(RockSize::Medium),
            Just(RockSize::Large)
        ];
        (
            Just(ids),
            prop::collection::vec((size, age(), body_motion(keyframe)), n),
        )
            .prop_map(|(ids, v)| {
                ids.into_iter()
                    .zip(v)
                    .map(|(id, (size, age, motion))| RockRecord {
                        id,
                        size,
                        age,
                        motion,
                    })
                    .collect::<Vec<_>>()
            })
    });
    let bullets = ids(40).prop_flat_map(move |ids| {
        let n = ids.len();
        (
            Just(ids),
            prop::collection::vec((0u8..16, age(), body_motion(keyframe)), n),
        )
            .prop_map(|(ids, v)| {
                ids.into_iter()
                    .zip(v)
                    .map(|(id, (owner, age, motion))| BulletRecord {
                        id,
                        owner,
                        age,
                        motion,
                    })
                    .collect::<Vec<_>>()
            })
    });
    let removed = if keyframe {
        Just(vec![]).boxed()
    } else {
        ids(20).boxed()
    };
    let players = prop::collection::btree_set(0u8..16, 0..=16).prop_flat_map(|slots| {
        let n = slots.len();
        (
            Just(slots),
            prop::collection::vec(
                (0u8..8, any::<bool>(), prop_oneof![0u32..5000, any::<u32>()]),
                n,
            ),
        )
            .prop_map(|(slots, v)| {
                slots
                    .into_iter()
                    .zip(v)
                    .map(|(slot, (lives, alive, score))| PlayerRecord {
                        slot,
                        lives,
                        alive,
                        score,
                    })
                    .collect::<Vec<_>>()
            })
    });
    (ships, rocks, bullets, removed, players).prop_map(
        |(ships, rocks, bullets, removed, players)| SampleTable {
            ships,
            rocks,
            bullets,
            removed,
            players,
        },
    )
}

fn header() -> impl Strategy<Value = SnapshotHeader> {
    (
        any::<u32>(),
        any::<bool>(),
        any::<u32>(),
        any::<bool>(),
        any::<u8>(),
        any::<Option<u64>>(),
        any::<u32>(),
        any::<u32>(),
    )
        .prop_map(
            |(tick, keyframe, baseline, more_parts, part, hash, table_crc, input_ack)| {
                SnapshotHeader {
                    tick,
                    baseline: if keyframe {
                        u32::MAX
                    } else {
                        baseline.min(u32::MAX - 1)
                    },
                    more_parts,
                    part: if hash.is_some() { 0 } else { part },
                    hash,
                    table_crc,
                    input_ack,
                }
            },
        )
}

fn snapshot() -> impl Strategy<Value = (SnapshotHeader, SampleTable)> {
    header().prop_flat_map(|h| (Just(h), table(h.is_keyframe())))
}

#[derive(Clone, Debug)]
struct OwnedWelcome {
    role: Role,
    slot: u8,
    token: [u8; 16],
    tick: u32,
    surface: SurfaceCode,
    rates: (u16, u16),
    max_players: u8,
    options: u8,
    constants: Vec<f64>,
    shapes: Vec<Vec<[i8; 2]>>,
}

#[derive(Clone, Debug)]
enum OwnedServer {
    Welcome(Box<OwnedWelcome>),
    Snapshot(SnapshotHeader, SampleTable),
    Events(u32, Vec<Event>),
    Pong(u32, u32),
    Error(u16, String),
    Kick(u16, String),
    Roster(u16, Vec<(u8, bool, String)>),
}

fn event() -> impl Strategy<Value = Event> {
    let kind = prop_oneof![
        Just(EntityKind::Ship),
        Just(EntityKind::Rock),
        Just(EntityKind::Bullet)
    ];
    prop_oneof![
        (any::<u32>(), kind).prop_map(|(id, kind)| Event::Spawn { id, kind }),
        any::<u32>().prop_map(|id| Event::Destroy { id }),
        (any::<u32>(), any::<u32>(), any::<u32>()).prop_map(|(parent, a, b)| Event::Split {
            parent,
            a,
            b
        }),
        (0u8..16, prop_oneof![0u8..16, Just(0xFF)])
            .prop_map(|(slot, by)| Event::Death { slot, by }),
        (0u8..16, any::<u32>()).prop_map(|(slot, score)| Event::Score { slot, score }),
        any::<u16>().prop_map(|number| Event::Wave { number }),
        any::<u16>().prop_map(|round| Event::RoundStarted { round }),
        (
            any::<u16>(),
            round_end(),
            prop_oneof![0u8..16, Just(0xFF)],
            any::<u16>()
        )
            .prop_map(|(round, reason, winner, next_in_ticks)| Event::RoundEnded {
                round,
                reason,
                winner,
                next_in_ticks
            }),
        (any::<u16>(), 1u8..=16, 0u8..16, round_stats()).prop_map(|(round, rank, slot, stats)| {
            Event::Standing {
                round,
                rank,
                slot,
                stats,
            }
        }),
    ]
}

fn round_end() -> impl Strategy<Value = RoundEnd> {
    prop_oneof![
        Just(RoundEnd::AllOut),
        Just(RoundEnd::LastAlive),
        Just(RoundEnd::ScoreLimit),
        Just(RoundEnd::TimeLimit)
    ]
}

fn round_stats() -> impl Strategy<Value = RoundStats> {
    prop::array::uniform11(any::<u32>()).prop_map(|v| RoundStats {
        score: v[0],
        rocks: [v[1], v[2], v[3]],
        kills: v[4],
        deaths: v[5],
        shots: v[6],
        hits: v[7],
        ticks_alive: v[8],
        crossings: v[9],
        mirrored_crossings: v[10],
    })
}

/// The longest prefix of `events` whose `Events` message fits `MAX_SERVER_MESSAGE_BYTES`.
fn fitting(mut events: Vec<Event>) -> Vec<Event> {
    let mut room = MAX_SERVER_MESSAGE_BYTES - EVENTS_HEADER_BYTES;
    let fit = events
        .iter()
        .take_while(|e| {
            let fits = e.wire_len() <= room;
            room = room.saturating_sub(e.wire_len());
            fits
        })
        .count();
    events.truncate(fit);
    events
}

/// Type, tick and count of an `Events` message.
const EVENTS_HEADER_BYTES: usize = 7;

fn finite() -> impl Strategy<Value = f64> {
    any::<f64>().prop_filter("finite", |x| x.is_finite())
}

fn server() -> impl Strategy<Value = OwnedServer> {
    let surface = prop_oneof![
        Just(SurfaceCode::TORUS),
        Just(SurfaceCode::ELLIPTIC),
        Just(SurfaceCode::GENUS2)
    ];
    let welcome = (
        role(),
        0u8..16,
        any::<[u8; 16]>(),
        any::<u32>(),
        surface,
        (any::<u16>(), any::<u16>()),
        1u8..=16,
        0u8..4,
        prop::collection::vec(finite(), 0..20),
        prop::collection::vec(prop::collection::vec(any::<[i8; 2]>(), 0..12), 0..6),
    )
        .prop_map(
            |(role, slot, token, tick, surface, rates, max_players, options, constants, shapes)| {
                let spectator = role == Role::Spectator;
                OwnedServer::Welcome(Box::new(OwnedWelcome {
                    role,
                    slot: if spectator { 0xFF } else { slot },
                    token: if spectator { [0; 16] } else { token },
                    tick,
                    surface,
                    rates,
                    max_players,
                    options,
                    constants,
                    shapes,
                }))
            },
        );
    let text = ".{0,40}".prop_filter("≤ 255 bytes", |s: &String| s.len() <= 255);
    prop_oneof![
        welcome,
        snapshot().prop_map(|(h, t)| OwnedServer::Snapshot(h, t)),
        (any::<u32>(), prop::collection::vec(event(), 0..80))
            .prop_map(|(t, e)| OwnedServer::Events(t, fitting(e))),
        (any::<u32>(), any::<u32>()).prop_map(|(n, t)| OwnedServer::Pong(n, t)),
        (any::<u16>(), text.clone()).prop_map(|(c, t)| OwnedServer::Error(c, t)),
        (any::<u16>(), text).prop_map(|(c, t)| OwnedServer::Kick(c, t)),
        (
            0u16..=4096,
            prop::collection::btree_map(0u8..16, (any::<bool>(), name()), 0..=16)
        )
            .prop_map(|(s, m)| OwnedServer::Roster(
                s,
                m.into_iter().map(|(k, (c, n))| (k, c, n)).collect()
            )),
    ]
}

fn with_server<R>(o: &OwnedServer, f: impl FnOnce(&ServerMsg<'_>) -> R) -> R {
    match o {
        OwnedServer::Welcome(w) => {
            let shapes: Vec<_> = w.shapes.iter().map(|s| List::from_slice(s)).collect();
            f(&ServerMsg::Welcome(Welcome {
                version: kappa_proto::consts::PROTOCOL_VERSION,
                role: w.role,
                slot: w.slot,
                token: w.token,
                tick: w.tick,
                surface: w.surface,
                tick_rate: w.rates.0,
                snapshot_rate: w.rates.1,
                max_players: w.max_players,
                options: w.options,
                constants: List::from_slice(&w.constants),
                shapes: List::from_slice(&shapes),
            }))
        }
        OwnedServer::Snapshot(h, t) => f(&ServerMsg::Snapshot(t.snapshot(*h))),
        OwnedServer::Events(tick, e) => f(&ServerMsg::Events {
            tick: *tick,
            events: List::from_slice(e),
        }),
        OwnedServer::Pong(nonce, tick) => f(&ServerMsg::Pong {
            nonce: *nonce,
            tick: *tick,
        }),
        OwnedServer::Error(code, text) => f(&ServerMsg::Error { code: *code, text }),
        OwnedServer::Kick(code, text) => f(&ServerMsg::Kick { code: *code, text }),
        OwnedServer::Roster(spectators, p) => {
            let players: Vec<_> = p
                .iter()
                .map(|(slot, connected, name)| RosterEntry {
                    slot: *slot,
                    connected: *connected,
                    name,
                })
                .collect();
            f(&ServerMsg::Roster {
                spectators: *spectators,
                players: List::from_slice(&players),
            })
        }
    }
}

/// Decode with both decoders; whatever decodes must re-encode to the same bytes, and iterating
/// every list of it must visit exactly `len()` items.
fn decode_checked(bytes: &[u8]) {
    if let Ok(m) = ClientMsg::decode(bytes) {
        assert_eq!(m.encode_vec().as_deref(), Ok(bytes));
    }
    if let Ok(m) = ServerMsg::decode(bytes) {
        match &m {
            ServerMsg::Snapshot(s) => {
                assert_eq!(s.ships.iter().count(), s.ships.len());
                assert_eq!(s.rocks.iter().count(), s.rocks.len());
                assert_eq!(s.bullets.iter().count(), s.bullets.len());
                assert_eq!(s.removed.iter().count(), s.removed.len());
                assert_eq!(s.players.iter().count(), s.players.len());
            }
            ServerMsg::Welcome(w) => {
                assert_eq!(w.constants.iter().count(), w.constants.len());
                for s in &w.shapes {
                    assert_eq!(s.iter().count(), s.len());
                }
            }
            ServerMsg::Events { events, .. } => assert_eq!(events.iter().count(), events.len()),
            ServerMsg::Roster { players, .. } => assert_eq!(players.iter().count(), players.len()),
            _ => {}
        }
        assert_eq!(m.encode_vec().as_deref(), Ok(bytes));
    }
}

fn vector_bytes() -> Vec<Vec<u8>> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../vectors/proto.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| from_hex(c["hex"].as_str().unwrap()).unwrap())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn client_messages_round_trip(o in client()) {
        with_client(&o, |m| {
            let mut buf = [0u8; 64];
            let n = m.encode(&mut buf).unwrap();
            prop_assert_eq!(ClientMsg::decode(&buf[..n]), Ok(*m));
            Ok(())
        })?;
    }

    #[test]
    fn server_messages_round_trip(o in server()) {
        with_server(&o, |m| {
            let mut buf = [0u8; MAX_SERVER_MESSAGE_BYTES];
            match m.encode(&mut buf) {
                Ok(n) => {
                    let d = ServerMsg::decode(&buf[..n]).unwrap();
                    prop_assert_eq!(&d, m);
                    prop_assert_eq!(d.encode_vec().unwrap(), &buf[..n]);
                }
                Err(EncodeError::TooLarge) => {
                    // Too big for one message: only snapshots (split them) and huge Welcomes.
                    if let ServerMsg::Snapshot(s) = m {
                        let parts = encode_snapshot_parts_vec(s).unwrap();
                        prop_assert!(parts.len() >= 2);
                        let mut ships = Vec::new();
                        let mut removed = Vec::new();
                        for p in &parts {
                            prop_assert!(p.len() <= MAX_SERVER_MESSAGE_BYTES);
                            let Ok(ServerMsg::Snapshot(d)) = ServerMsg::decode(p) else {
                                return Err(TestCaseError::fail("part does not decode"));
                            };
                            ships.extend(d.ships.iter());
                            removed.extend(d.removed.iter());
                        }
                        prop_assert_eq!(ships, s.ships.iter().collect::<Vec<_>>());
                        prop_assert_eq!(removed, s.removed.iter().collect::<Vec<_>>());
                    } else {
                        // Events are cut to fit (`fitting`), so only a Welcome may be too large.
                        let allowed = matches!(m, ServerMsg::Welcome(_));
                        prop_assert!(allowed, "unexpected TooLarge");
                    }
                }
                Err(e) => return Err(TestCaseError::fail(format!("encode: {e}"))),
            }
            Ok(())
        })?;
    }

    #[test]
    fn event_wire_len_is_its_encoded_size(e in event()) {
        let events = [e];
        let one = ServerMsg::Events { tick: 0, events: List::from_slice(&events) };
        let n = one.encode_vec().unwrap().len();
        prop_assert_eq!(n, EVENTS_HEADER_BYTES + e.wire_len());
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..1400)) {
        decode_checked(&bytes);
    }

    #[test]
    fn arbitrary_bodies_of_real_types_never_panic(t in prop_oneof![1u8..=4, 0x81u8..=0x87], body in prop::collection::vec(any::<u8>(), 0..300)) {
        let mut bytes = vec![t];
        bytes.extend(body);
        decode_checked(&bytes);
    }

    #[test]
    fn mutated_vectors_never_panic(pick in any::<prop::sample::Index>(), edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..4), 1..6)) {
        let all = vector_bytes();
        let mut bytes = pick.get(&all).clone();
        for (at, value, op) in edits {
            if bytes.is_empty() {
                bytes.push(value);
                continue;
            }
            let i = at.index(bytes.len());
            match op {
                0 => bytes[i] = value,
                1 => bytes[i] ^= 1 << (value % 8),
                2 => { bytes.insert(i, value); }
                _ => { bytes.truncate(i); }
            }
        }
        decode_checked(&bytes);
    }
}
