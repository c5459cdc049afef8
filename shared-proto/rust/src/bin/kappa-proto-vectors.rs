//! Generates the cross-language protocol vectors (`shared-proto/vectors/proto.json`): messages
//! with their exact bytes and JSON form (SPEC §9), and malformed bytes with the error each must
//! give. Both codecs' test suites replay the file.
//!
//! Run with (from the repository root)
//! ```text
//! cargo run -q -p kappa-proto --bin kappa-proto-vectors -- shared-proto/vectors/proto.json
//! cargo run -q -p kappa-proto --bin kappa-proto-vectors -- --check shared-proto/vectors/proto.json
//! cargo run -q -p kappa-proto --bin kappa-proto-vectors -- --corpus shared-proto/rust/fuzz/corpus
//! ```
//! Every case is fixed (no clock, a seeded generator), so the file changes only when the codec
//! does. The generator checks each case as it goes: a message must decode to itself and its
//! JSON must encode back to the same bytes; a malformed case must give exactly its error.

use std::fmt::Write as _;
use std::process::ExitCode;

use kappa_proto::bits::BitWriter;
use kappa_proto::consts::{MAX_SERVER_MESSAGE_BYTES, MSG_SNAPSHOT, Q};
use kappa_proto::json::{
    client_msg_to_json, server_msg_to_json, to_hex, with_client_msg_from_json,
    with_server_msg_from_json,
};
use kappa_proto::samples::{
    SampleTable, delta_header, keyframe_header, standard_delta_ships, standard_keyframe,
};
use kappa_proto::{
    BodyMotion, BulletRecord, ClientMsg, DecodeError, EntityKind, Event, List, PlayerRecord,
    PoseResidual, QPose, RockRecord, RockSize, Role, RosterEntry, ServerMsg, ShipMotion,
    ShipRecord, SnapshotHeader, SurfaceCode, Welcome, encode_snapshot_parts_vec,
};
use serde_json::{Value, json};

const COMMAND: &str =
    "cargo run -q -p kappa-proto --bin kappa-proto-vectors -- shared-proto/vectors/proto.json";

#[derive(Clone, Copy, PartialEq, Eq)]
enum Dir {
    Client,
    Server,
}

impl Dir {
    const fn as_str(self) -> &'static str {
        match self {
            Self::Client => "client",
            Self::Server => "server",
        }
    }
}

struct Case {
    name: String,
    dir: Dir,
    bytes: Vec<u8>,
    /// The JSON form (valid cases) or the error (malformed ones).
    outcome: Result<Value, DecodeError>,
}

#[derive(Default)]
struct Cases {
    list: Vec<Case>,
    problems: Vec<String>,
}

impl Cases {
    fn client(&mut self, name: &str, m: &ClientMsg<'_>) {
        let bytes = match m.encode_vec() {
            Ok(b) => b,
            Err(e) => return self.problems.push(format!("{name}: encode: {e}")),
        };
        let json = client_msg_to_json(m);
        match ClientMsg::decode(&bytes) {
            Ok(d) if d == *m => {}
            other => self.problems.push(format!("{name}: decodes to {other:?}")),
        }
        match with_client_msg_from_json(&json, |m| m.encode_vec()) {
            Ok(Ok(b)) if b == bytes => {}
            other => self
                .problems
                .push(format!("{name}: JSON re-encodes to {other:?}")),
        }
        self.list.push(Case {
            name: name.to_owned(),
            dir: Dir::Client,
            bytes,
            outcome: Ok(json),
        });
    }

    fn server(&mut self, name: &str, m: &ServerMsg<'_>) {
        let bytes = match m.encode_vec() {
            Ok(b) => b,
            Err(e) => return self.problems.push(format!("{name}: encode: {e}")),
        };
        self.server_bytes(name, bytes, Some(m));
    }

    fn server_bytes(&mut self, name: &str, bytes: Vec<u8>, expect: Option<&ServerMsg<'_>>) {
        let json = match ServerMsg::decode(&bytes) {
            Ok(d) => {
                if expect.is_some_and(|m| *m != d) {
                    self.problems
                        .push(format!("{name}: decodes to another message"));
                }
                server_msg_to_json(&d)
            }
            Err(e) => return self.problems.push(format!("{name}: decode: {e}")),
        };
        match with_server_msg_from_json(&json, |m| m.encode_vec()) {
            Ok(Ok(b)) if b == bytes => {}
            other => self
                .problems
                .push(format!("{name}: JSON re-encodes to {other:?}")),
        }
        self.list.push(Case {
            name: name.to_owned(),
            dir: Dir::Server,
            bytes,
            outcome: Ok(json),
        });
    }

    fn bad(&mut self, name: &str, dir: Dir, bytes: Vec<u8>, err: DecodeError) {
        let got = match dir {
            Dir::Client => ClientMsg::decode(&bytes).err(),
            Dir::Server => ServerMsg::decode(&bytes).err(),
        };
        if got != Some(err) {
            self.problems
                .push(format!("{name}: expected {err:?}, got {got:?}"));
        }
        self.list.push(Case {
            name: name.to_owned(),
            dir,
            bytes,
            outcome: Err(err),
        });
    }

    fn render(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{{\n  \"generated_by\": {},\n  \"cases\": [",
            json!(COMMAND)
        );
        for (i, c) in self.list.iter().enumerate() {
            let mut v =
                json!({"name": c.name, "direction": c.dir.as_str(), "hex": to_hex(&c.bytes)});
            match &c.outcome {
                Ok(m) => v["message"] = m.clone(),
                Err(e) => v["error"] = json!(e.name()),
            }
            let comma = if i + 1 < self.list.len() { "," } else { "" };
            let _ = writeln!(o, "    {v}{comma}");
        }
        o.push_str("  ]\n}\n");
        o
    }
}

fn enc_client(m: &ClientMsg<'_>) -> Vec<u8> {
    m.encode_vec().unwrap_or_default()
}

fn enc_server(m: &ServerMsg<'_>) -> Vec<u8> {
    m.encode_vec().unwrap_or_default()
}

fn with(mut bytes: Vec<u8>, at: usize, value: u8) -> Vec<u8> {
    if let Some(b) = bytes.get_mut(at) {
        *b = value;
    }
    bytes
}

fn join(name: &str) -> ClientMsg<'_> {
    ClientMsg::Join {
        version: 1,
        role: Role::Player,
        token: [0; 16],
        name,
    }
}

/// A join whose name bytes are given raw (for malformed names).
fn join_raw_name(name: &[u8]) -> Vec<u8> {
    let mut b = enc_client(&join("x"));
    b.truncate(b.len() - 2);
    b.push(name.len() as u8);
    b.extend_from_slice(name);
    b
}

const SHIP_OUTLINE: [[i8; 2]; 4] = [[127, 0], [-90, 80], [-50, 0], [-90, -80]];
const ROCK_OUTLINE: [[i8; 2]; 8] = [
    [127, 0],
    [80, 90],
    [0, 120],
    [-95, 85],
    [-127, 0],
    [-85, -95],
    [0, -127],
    [95, -80],
];
const BULLET_OUTLINE: [[i8; 2]; 0] = [];

/// Placeholder simulation constants (the real WIRE_ORDER values come from kappa-sim).
const CONSTANTS: [f64; 10] = [0.025, 0.02, 0.04, 0.08, 0.004, 3.5, 1.2, 2.0, 2.5, 1.6];

fn welcome<'a>(shapes: &'a [kappa_proto::Shape<'a>]) -> Welcome<'a> {
    Welcome {
        version: 1,
        role: Role::Player,
        slot: 3,
        token: *b"\x9a\x01\x22\x33\x44\x55\x66\x77\x88\x99\xaa\xbb\xcc\xdd\xee\xff",
        tick: 123_456,
        surface: SurfaceCode::GENUS2,
        tick_rate: 60,
        snapshot_rate: 30,
        max_players: 8,
        options: 0x01,
        constants: List::from_slice(&CONSTANTS),
        shapes: List::from_slice(shapes),
    }
}

fn header_bytes(tick: u32, baseline: u32, flags: u8, part: u8, hash: Option<u64>) -> Vec<u8> {
    let mut b = vec![MSG_SNAPSHOT];
    b.extend_from_slice(&tick.to_le_bytes());
    b.extend_from_slice(&baseline.to_le_bytes());
    b.push(flags);
    b.push(part);
    if let Some(h) = hash {
        b.extend_from_slice(&h.to_le_bytes());
    }
    b.extend_from_slice(&0xA5A5_5A5Au32.to_le_bytes());
    b.extend_from_slice(&99u32.to_le_bytes());
    b
}

/// A snapshot with a delta header (tick 100, baseline 90) and a hand-written bit stream.
fn raw_delta(bits: impl FnOnce(&mut BitWriter<'_>)) -> Vec<u8> {
    raw_snapshot(90, bits)
}

fn raw_keyframe(bits: impl FnOnce(&mut BitWriter<'_>)) -> Vec<u8> {
    raw_snapshot(0xFFFF_FFFF, bits)
}

fn raw_snapshot(baseline: u32, bits: impl FnOnce(&mut BitWriter<'_>)) -> Vec<u8> {
    let mut b = header_bytes(100, baseline, 0, 0, None);
    let mut buf = [0u8; 256];
    let mut w = BitWriter::new(&mut buf);
    bits(&mut w);
    let n = w.finish();
    b.extend_from_slice(&buf[..n]);
    b
}

/// Writes fields of hand-made streams; a failure here is a generator bug and shows up as a case
/// that does not give its expected error.
struct Raw<'w, 'b>(&'w mut BitWriter<'b>);

impl Raw<'_, '_> {
    fn ue(&mut self, v: u64) -> &mut Self {
        let _ = self.0.write_ue(v);
        self
    }
    fn se(&mut self, v: i64) -> &mut Self {
        let _ = self.0.write_se(v);
        self
    }
    fn bits(&mut self, v: u64, n: u32) -> &mut Self {
        let _ = self.0.write_bits(v, n);
        self
    }
    /// 33 zero bits then a one and 33 bits: an Exp-Golomb code with L = 33.
    fn ue_l33(&mut self) -> &mut Self {
        let _ = self.0.write_bits(0, 33);
        let _ = self.0.write_bit(true);
        let _ = self.0.write_bits(0, 33);
        self
    }
    /// `ue(2³²)`: L = 32, a value past u32.
    fn ue_past_u32(&mut self) -> &mut Self {
        self.ue(1 << 32)
    }
    fn abs_pose(&mut self, qx: i64) -> &mut Self {
        let _ = self.0.write_signed(qx, 18);
        let _ = self.0.write_signed(0, 18);
        self.bits(0, 11).bits(0, 1)
    }
    /// A ship record head: gap, mode, slot, flags, buttons, age.
    fn ship_head(&mut self, gap: u64, residual: bool, flags: u64) -> &mut Self {
        self.ue(gap)
            .bits(u64::from(residual), 1)
            .bits(1, 4)
            .bits(flags, 2)
            .bits(5, 4)
            .ue(3)
    }
}

fn raw<'w, 'b>(w: &'w mut BitWriter<'b>) -> Raw<'w, 'b> {
    Raw(w)
}

fn build() -> Cases {
    let mut c = Cases::default();
    let (client, server) = (Dir::Client, Dir::Server);

    // ---- Client messages
    c.client("join_player_new", &join("Ada"));
    let rejoin = ClientMsg::Join {
        version: 1,
        role: Role::Spectator,
        token: *b"\x00\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a\x0b\x0c\x0d\x0e\x0f",
        name: "Zoë κ-pilot ✈ ok",
    };
    c.client("join_spectator_token_utf8_name", &rejoin);
    c.client("join_name_24_bytes", &join("abcdefghijklmnopqrstuvwx"));
    c.client(
        "input_one",
        &ClientMsg::Input {
            seq: 1,
            tick: 0,
            buttons: &[0x0B],
        },
    );
    let many: Vec<u8> = (0..32u8).map(|i| (i * 7) & 0x0F).collect();
    c.client(
        "input_max_32",
        &ClientMsg::Input {
            seq: u32::MAX,
            tick: 5000,
            buttons: &many,
        },
    );
    c.client("ack_keyframe_request", &ClientMsg::Ack { tick: 0 });
    c.client("ack_max", &ClientMsg::Ack { tick: u32::MAX });
    c.client("ping", &ClientMsg::Ping { nonce: 0xDEAD_BEEF });

    // ---- Server messages
    let shapes = [
        List::from_slice(&SHIP_OUTLINE[..]),
        List::from_slice(&ROCK_OUTLINE[..]),
        List::from_slice(&ROCK_OUTLINE[..]),
        List::from_slice(&ROCK_OUTLINE[..]),
        List::from_slice(&BULLET_OUTLINE[..]),
    ];
    let w = welcome(&shapes);
    c.server("welcome_player", &ServerMsg::Welcome(w));
    c.server(
        "welcome_spectator",
        &ServerMsg::Welcome(Welcome {
            role: Role::Spectator,
            slot: 0xFF,
            token: [0; 16],
            surface: SurfaceCode::TORUS,
            max_players: 16,
            options: 0x03,
            constants: List::from_slice(&[]),
            shapes: List::from_slice(&[]),
            ..w
        }),
    );

    let one = SampleTable {
        ships: vec![ShipRecord {
            id: 3,
            slot: 2,
            flags: 1,
            buttons: 0b0101,
            age: 0,
            motion: ShipMotion::Absolute {
                pose: QPose {
                    qx: -Q,
                    qy: Q,
                    h: 2047,
                    parity: 1,
                },
                ux: i16::MIN,
                uy: i16::MAX,
            },
        }],
        rocks: vec![RockRecord {
            id: 10,
            size: RockSize::Large,
            age: 120,
            motion: BodyMotion::Absolute {
                pose: QPose {
                    qx: 12_345,
                    qy: -54_321,
                    h: 1024,
                    parity: 0,
                },
                speed: 16_383,
            },
        }],
        bullets: vec![BulletRecord {
            id: 11,
            owner: 15,
            age: 7,
            motion: BodyMotion::Absolute {
                pose: QPose {
                    qx: 0,
                    qy: 0,
                    h: 0,
                    parity: 0,
                },
                speed: 0,
            },
        }],
        removed: vec![],
        players: vec![
            PlayerRecord {
                slot: 2,
                lives: 7,
                alive: true,
                score: 0,
            },
            PlayerRecord {
                slot: 15,
                lives: 0,
                alive: false,
                score: 123_456,
            },
        ],
    };
    c.server(
        "snapshot_keyframe_small_with_hash",
        &ServerMsg::Snapshot(one.snapshot(keyframe_header(600, 0x1234_5678))),
    );
    let empty = SampleTable::default();
    c.server(
        "snapshot_keyframe_empty",
        &ServerMsg::Snapshot(empty.snapshot(SnapshotHeader::default())),
    );
    c.server(
        "snapshot_delta_empty",
        &ServerMsg::Snapshot(empty.snapshot(delta_header(602, 600, 7))),
    );
    let residuals = SampleTable {
        ships: vec![ShipRecord {
            id: 1,
            slot: 0,
            flags: 0,
            buttons: 0,
            age: 2,
            motion: ShipMotion::Residual {
                pose: PoseResidual {
                    dqx: -262_142,
                    dqy: 262_142,
                    dh: -1024,
                    parity: 1,
                },
                dux: -65_535,
                duy: 65_535,
            },
        }],
        rocks: vec![RockRecord {
            id: 20,
            size: RockSize::Small,
            age: 1,
            motion: BodyMotion::Residual {
                pose: PoseResidual {
                    dqx: -1,
                    dqy: 1,
                    dh: 1023,
                    parity: 0,
                },
                dspeed: -16_383,
            },
        }],
        bullets: vec![BulletRecord {
            id: 30,
            owner: 4,
            age: 0,
            motion: BodyMotion::Residual {
                pose: PoseResidual {
                    dqx: 0,
                    dqy: -2,
                    dh: -1,
                    parity: 0,
                },
                dspeed: 16_383,
            },
        }],
        removed: vec![5, 6, 9, 1000],
        players: vec![PlayerRecord {
            slot: 0,
            lives: 2,
            alive: true,
            score: 40,
        }],
    };
    c.server(
        "snapshot_delta_residual_extremes",
        &ServerMsg::Snapshot(residuals.snapshot(delta_header(604, 600, 0xFFFF_FFFF))),
    );
    let edges = SampleTable {
        ships: vec![ShipRecord {
            id: u32::MAX,
            slot: 15,
            flags: 0,
            buttons: 15,
            age: u32::MAX,
            motion: ShipMotion::Absolute {
                pose: QPose {
                    qx: 0,
                    qy: 0,
                    h: 0,
                    parity: 0,
                },
                ux: 0,
                uy: 0,
            },
        }],
        removed: vec![0, u32::MAX],
        players: vec![PlayerRecord {
            slot: 15,
            lives: 7,
            alive: true,
            score: u32::MAX,
        }],
        ..SampleTable::default()
    };
    c.server(
        "snapshot_delta_golomb_l32_edges",
        &ServerMsg::Snapshot(edges.snapshot(SnapshotHeader {
            more_parts: true,
            part: 3,
            ..delta_header(u32::MAX, u32::MAX - 1, 0)
        })),
    );
    let full = SampleTable {
        ships: (0..16u32)
            .map(|i| ShipRecord {
                id: 100 + 2 * i,
                slot: i as u8,
                flags: (i % 2) as u8,
                buttons: (i % 16) as u8,
                age: i,
                motion: ShipMotion::Residual {
                    pose: PoseResidual {
                        dqx: i as i32 - 8,
                        dqy: 8 - i as i32,
                        dh: i as i16,
                        parity: (i % 2) as u8,
                    },
                    dux: -(i as i32),
                    duy: i as i32,
                },
            })
            .collect(),
        players: (0..16u8)
            .map(|slot| PlayerRecord {
                slot,
                lives: slot % 8,
                alive: slot % 3 != 0,
                score: u32::from(slot) * 1000,
            })
            .collect(),
        ..SampleTable::default()
    };
    c.server(
        "snapshot_delta_16_ships_16_players",
        &ServerMsg::Snapshot(full.snapshot(delta_header(700, 690, 1))),
    );
    let delta = standard_delta_ships();
    c.server(
        "snapshot_standard_delta_8_ship_residuals",
        &ServerMsg::Snapshot(delta.snapshot(delta_header(1802, 1800, 0xC0FF_EE00))),
    );
    let kf = standard_keyframe();
    match encode_snapshot_parts_vec(&kf.snapshot(keyframe_header(1800, 0xBEEF_0001))) {
        Ok(parts) => {
            for (i, p) in parts.into_iter().enumerate() {
                c.server_bytes(&format!("snapshot_standard_keyframe_part{i}"), p, None);
            }
        }
        Err(e) => c.problems.push(format!("standard keyframe parts: {e}")),
    }

    let events = [
        Event::Spawn {
            id: 57,
            kind: EntityKind::Bullet,
        },
        Event::Spawn {
            id: 1,
            kind: EntityKind::Ship,
        },
        Event::Destroy { id: u32::MAX },
        Event::Split {
            parent: 9,
            a: 185,
            b: 186,
        },
        Event::Death { slot: 3, by: 0xFF },
        Event::Death { slot: 0, by: 15 },
        Event::Score {
            slot: 15,
            score: 99_999,
        },
        Event::Wave { number: 65_535 },
        Event::Spawn {
            id: 200,
            kind: EntityKind::Rock,
        },
    ];
    c.server(
        "events_all_kinds",
        &ServerMsg::Events {
            tick: 777,
            events: List::from_slice(&events),
        },
    );
    c.server(
        "events_empty",
        &ServerMsg::Events {
            tick: 0,
            events: List::from_slice(&[]),
        },
    );
    c.server(
        "pong",
        &ServerMsg::Pong {
            nonce: 0xDEAD_BEEF,
            tick: 4242,
        },
    );
    c.server(
        "error_bad_message",
        &ServerMsg::Error {
            code: 1,
            text: "bad message",
        },
    );
    c.server("error_empty_text", &ServerMsg::Error { code: 12, text: "" });
    c.server(
        "kick_timeout_utf8",
        &ServerMsg::Kick {
            code: 103,
            text: "idle ≥ 15 s",
        },
    );
    let roster = [
        RosterEntry {
            slot: 0,
            connected: true,
            name: "Ada",
        },
        RosterEntry {
            slot: 5,
            connected: false,
            name: "Zoë ✈",
        },
    ];
    c.server(
        "roster",
        &ServerMsg::Roster {
            spectators: 5,
            players: List::from_slice(&roster),
        },
    );
    let names: Vec<String> = (0..16)
        .map(|i| format!("player-{i:02}-abcdefghijklmn"))
        .collect();
    let full_roster: Vec<RosterEntry<'_>> = names
        .iter()
        .enumerate()
        .map(|(i, n)| RosterEntry {
            slot: i as u8,
            connected: i % 4 != 3,
            name: n,
        })
        .collect();
    c.server(
        "roster_16_players_4096_spectators",
        &ServerMsg::Roster {
            spectators: 4096,
            players: List::from_slice(&full_roster),
        },
    );
    c.server(
        "roster_empty",
        &ServerMsg::Roster {
            spectators: 0,
            players: List::from_slice(&[]),
        },
    );

    // ---- Malformed client messages
    use DecodeError as E;
    c.bad("client_empty", client, vec![], E::Truncated);
    c.bad(
        "client_unknown_type",
        client,
        vec![0x05, 0, 0, 0, 0],
        E::UnknownType,
    );
    c.bad(
        "client_server_type",
        client,
        vec![0x84, 0, 0, 0, 0, 0, 0, 0, 0],
        E::UnknownType,
    );
    c.bad(
        "client_oversize_1025",
        client,
        vec![0x03; 1025],
        E::Oversize,
    );
    let j = enc_client(&join("Ada"));
    c.bad(
        "join_truncated_in_token",
        client,
        j[..10].to_vec(),
        E::Truncated,
    );
    c.bad(
        "join_truncated_in_name",
        client,
        j[..j.len() - 1].to_vec(),
        E::Truncated,
    );
    let mut trailing = j.clone();
    trailing.push(0);
    c.bad("join_trailing_byte", client, trailing, E::TrailingBytes);
    c.bad(
        "join_version_2",
        client,
        with(j.clone(), 1, 2),
        E::VersionMismatch,
    );
    c.bad("join_role_2", client, with(j.clone(), 3, 2), E::BadValue);
    c.bad("join_name_empty", client, join_raw_name(b""), E::BadName);
    c.bad(
        "join_name_25_bytes",
        client,
        join_raw_name(b"abcdefghijklmnopqrstuvwxy"),
        E::BadName,
    );
    c.bad(
        "join_name_control_char",
        client,
        join_raw_name(b"Ad\x07a"),
        E::BadName,
    );
    c.bad(
        "join_name_del",
        client,
        join_raw_name(b"Ada\x7f"),
        E::BadName,
    );
    c.bad(
        "join_name_bidi_override",
        client,
        join_raw_name("a\u{202E}b".as_bytes()),
        E::BadName,
    );
    c.bad(
        "join_name_leading_space",
        client,
        join_raw_name(b" Ada"),
        E::BadName,
    );
    c.bad(
        "join_name_bad_utf8",
        client,
        join_raw_name(b"A\xC3\x28"),
        E::BadUtf8,
    );
    c.bad(
        "join_name_overlong_utf8",
        client,
        join_raw_name(b"\xC0\x80"),
        E::BadUtf8,
    );
    let input = enc_client(&ClientMsg::Input {
        seq: 9,
        tick: 9,
        buttons: &[1, 2, 3],
    });
    c.bad(
        "input_count_0",
        client,
        with(input.clone(), 9, 0),
        E::BadCount,
    );
    c.bad(
        "input_count_33",
        client,
        with(input.clone(), 9, 33),
        E::BadCount,
    );
    c.bad(
        "input_count_beyond_bytes",
        client,
        with(input.clone(), 9, 4),
        E::Truncated,
    );
    c.bad(
        "input_reserved_button_bits",
        client,
        with(input.clone(), 11, 0x12),
        E::ReservedBits,
    );
    let mut early = input.clone();
    early[5..9].copy_from_slice(&1u32.to_le_bytes());
    c.bad("input_tick_before_count", client, early, E::BadValue);
    c.bad("ack_truncated", client, vec![0x03, 1, 2, 3], E::Truncated);
    c.bad(
        "ping_trailing",
        client,
        vec![0x04, 1, 2, 3, 4, 5],
        E::TrailingBytes,
    );

    // ---- Malformed server messages
    c.bad("server_empty", server, vec![], E::Truncated);
    c.bad(
        "server_client_type",
        server,
        vec![0x04, 0, 0, 0, 0],
        E::UnknownType,
    );
    c.bad(
        "server_unknown_type_0x80",
        server,
        vec![0x80],
        E::UnknownType,
    );
    c.bad(
        "server_oversize_1201",
        server,
        vec![0x84; MAX_SERVER_MESSAGE_BYTES + 1],
        E::Oversize,
    );
    let wb = enc_server(&ServerMsg::Welcome(w));
    c.bad(
        "welcome_version_2",
        server,
        with(wb.clone(), 1, 2),
        E::VersionMismatch,
    );
    c.bad(
        "welcome_role_2",
        server,
        with(wb.clone(), 3, 2),
        E::BadValue,
    );
    c.bad(
        "welcome_player_slot_16",
        server,
        with(wb.clone(), 4, 16),
        E::BadValue,
    );
    let spect = enc_server(&ServerMsg::Welcome(Welcome {
        role: Role::Spectator,
        slot: 0xFF,
        token: [0; 16],
        ..w
    }));
    c.bad(
        "welcome_spectator_slot_3",
        server,
        with(spect.clone(), 4, 3),
        E::BadValue,
    );
    c.bad(
        "welcome_spectator_token",
        server,
        with(spect, 20, 1),
        E::BadValue,
    );
    c.bad(
        "welcome_surface_3",
        server,
        with(wb.clone(), 25, 3),
        E::BadValue,
    );
    c.bad(
        "welcome_max_players_0",
        server,
        with(wb.clone(), 30, 0),
        E::BadValue,
    );
    c.bad(
        "welcome_max_players_17",
        server,
        with(wb.clone(), 30, 17),
        E::BadValue,
    );
    c.bad(
        "welcome_options_reserved",
        server,
        with(wb.clone(), 31, 0x04),
        E::ReservedBits,
    );
    let mut nan = wb.clone();
    nan[33..41].copy_from_slice(&f64::NAN.to_le_bytes());
    c.bad("welcome_constant_nan", server, nan, E::BadValue);
    let mut inf = wb.clone();
    inf[41..49].copy_from_slice(&f64::INFINITY.to_le_bytes());
    c.bad("welcome_constant_infinite", server, inf, E::BadValue);
    c.bad(
        "welcome_constants_beyond_bytes",
        server,
        with(wb[..40].to_vec(), 32, 1),
        E::Truncated,
    );
    let mut wtrail = wb.clone();
    wtrail.push(0);
    c.bad("welcome_trailing_byte", server, wtrail, E::TrailingBytes);
    c.bad(
        "welcome_truncated_in_shapes",
        server,
        wb[..wb.len() - 1].to_vec(),
        E::Truncated,
    );

    let small = enc_server(&ServerMsg::Snapshot(one.snapshot(keyframe_header(600, 1))));
    c.bad(
        "snapshot_truncated_header",
        server,
        small[..12].to_vec(),
        E::Truncated,
    );
    c.bad(
        "snapshot_truncated_stream",
        server,
        small[..small.len() - 1].to_vec(),
        E::Truncated,
    );
    let mut strail = small.clone();
    strail.push(0);
    c.bad("snapshot_trailing_byte", server, strail, E::TrailingBytes);
    c.bad(
        "snapshot_flags_reserved",
        server,
        with(small.clone(), 9, 0x05),
        E::ReservedBits,
    );
    c.bad(
        "snapshot_hash_in_part_1",
        server,
        with(small.clone(), 10, 1),
        E::BadValue,
    );
    // Header with hash flag clear but a delta: the small keyframe's stream has no residuals, so
    // use hand-made streams for the bit-level defects.
    c.bad(
        "snapshot_nonzero_padding",
        server,
        raw_delta(|w| {
            raw(w).ue(0).ue(0).ue(0).ue(0).ue(0).bits(1, 1);
        }),
        E::NonzeroPadding,
    );
    c.bad(
        "snapshot_whole_unused_byte",
        server,
        raw_delta(|w| {
            raw(w).ue(0).ue(0).ue(0).ue(0).ue(0).bits(0, 8);
        }),
        E::TrailingBytes,
    );
    c.bad(
        "snapshot_golomb_l33",
        server,
        raw_delta(|w| {
            raw(w).ue_l33();
        }),
        E::GolombTooLong,
    );
    c.bad(
        "snapshot_ships_count_17",
        server,
        raw_delta(|w| {
            raw(w).ue(17);
        }),
        E::BadCount,
    );
    c.bad(
        "snapshot_players_count_17",
        server,
        raw_delta(|w| {
            raw(w).ue(0).ue(0).ue(0).ue(0).ue(17);
        }),
        E::BadCount,
    );
    c.bad(
        "snapshot_count_beyond_bits",
        server,
        raw_delta(|w| {
            raw(w).ue(0).ue(1000);
        }),
        E::Truncated,
    );
    c.bad(
        "snapshot_keyframe_residual",
        server,
        raw_keyframe(|w| {
            raw(w).ue(1).ship_head(0, true, 0);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_keyframe_removed",
        server,
        raw_keyframe(|w| {
            raw(w).ue(0).ue(0).ue(0).ue(1).ue(4).ue(0);
        }),
        E::BadCount,
    );
    c.bad(
        "snapshot_ship_flags_reserved",
        server,
        raw_delta(|w| {
            raw(w).ue(1).ship_head(0, false, 2);
        }),
        E::ReservedBits,
    );
    c.bad(
        "snapshot_ship_age_past_u32",
        server,
        raw_delta(|w| {
            raw(w)
                .ue(1)
                .ue(0)
                .bits(0, 1)
                .bits(1, 4)
                .bits(0, 2)
                .bits(5, 4)
                .ue_past_u32();
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_ship_qx_min",
        server,
        raw_delta(|w| {
            raw(w).ue(1).ship_head(0, false, 0).abs_pose(-(1 << 17));
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_ship_dqx_past_2q",
        server,
        raw_delta(|w| {
            raw(w).ue(1).ship_head(0, true, 0).se(2 * i64::from(Q) + 1);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_ship_dh_1024",
        server,
        raw_delta(|w| {
            raw(w).ue(1).ship_head(0, true, 0).se(0).se(0).se(1024);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_ship_dux_past_65535",
        server,
        raw_delta(|w| {
            raw(w)
                .ue(1)
                .ship_head(0, true, 0)
                .se(0)
                .se(0)
                .se(0)
                .bits(0, 1)
                .se(-65_536);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_rock_size_3",
        server,
        raw_delta(|w| {
            raw(w).ue(0).ue(1).ue(0).bits(0, 1).bits(3, 2);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_bullet_dspeed_past_16383",
        server,
        raw_delta(|w| {
            raw(w)
                .ue(0)
                .ue(0)
                .ue(1)
                .ue(0)
                .bits(1, 1)
                .bits(0, 4)
                .ue(0)
                .se(0)
                .se(0)
                .se(0)
                .bits(0, 1)
                .se(16_384);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_id_past_u32",
        server,
        raw_delta(|w| {
            raw(w).ue(0).ue(0).ue(0).ue(2).ue(u64::from(u32::MAX)).ue(0);
        }),
        E::BadValue,
    );
    c.bad(
        "snapshot_players_not_ascending",
        server,
        raw_delta(|w| {
            raw(w)
                .ue(0)
                .ue(0)
                .ue(0)
                .ue(0)
                .ue(2)
                .bits(3, 4)
                .bits(1, 3)
                .bits(1, 1)
                .ue(0)
                .bits(3, 4);
        }),
        E::BadOrder,
    );
    c.bad(
        "snapshot_score_past_u32",
        server,
        raw_delta(|w| {
            raw(w)
                .ue(0)
                .ue(0)
                .ue(0)
                .ue(0)
                .ue(1)
                .bits(3, 4)
                .bits(1, 3)
                .bits(1, 1)
                .ue_past_u32();
        }),
        E::BadValue,
    );

    let ev = enc_server(&ServerMsg::Events {
        tick: 1,
        events: List::from_slice(&[Event::Death { slot: 1, by: 2 }]),
    });
    c.bad("events_kind_0", server, with(ev.clone(), 7, 0), E::BadValue);
    c.bad("events_kind_7", server, with(ev.clone(), 7, 7), E::BadValue);
    c.bad(
        "events_death_slot_16",
        server,
        with(ev.clone(), 8, 16),
        E::BadValue,
    );
    c.bad(
        "events_death_by_16",
        server,
        with(ev.clone(), 9, 16),
        E::BadValue,
    );
    c.bad(
        "events_count_beyond_bytes",
        server,
        with(ev.clone(), 5, 2),
        E::Truncated,
    );
    let spawn = enc_server(&ServerMsg::Events {
        tick: 1,
        events: List::from_slice(&[Event::Spawn {
            id: 4,
            kind: EntityKind::Rock,
        }]),
    });
    c.bad(
        "events_spawn_kind_3",
        server,
        with(spawn, 12, 3),
        E::BadValue,
    );
    let err = enc_server(&ServerMsg::Error {
        code: 1,
        text: "ab",
    });
    c.bad(
        "error_text_bad_utf8",
        server,
        with(err.clone(), 4, 0xFF),
        E::BadUtf8,
    );
    c.bad(
        "error_text_truncated",
        server,
        err[..err.len() - 1].to_vec(),
        E::Truncated,
    );
    let ro = enc_server(&ServerMsg::Roster {
        spectators: 1,
        players: List::from_slice(&roster),
    });
    c.bad(
        "roster_connected_2",
        server,
        with(ro.clone(), 5, 2),
        E::BadBool,
    );
    c.bad(
        "roster_slot_16",
        server,
        with(ro.clone(), 4, 16),
        E::BadValue,
    );
    c.bad(
        "roster_slots_not_ascending",
        server,
        with(ro.clone(), 10, 0),
        E::BadOrder,
    );
    c.bad(
        "roster_name_control_char",
        server,
        with(ro.clone(), 7, 0x0A),
        E::BadName,
    );
    c.bad(
        "roster_count_17",
        server,
        with(ro.clone(), 3, 17),
        E::BadCount,
    );
    c.bad(
        "roster_count_beyond_bytes",
        server,
        with(ro.clone(), 3, 9),
        E::Truncated,
    );
    let mut many_spect = ro.clone();
    let too_many = u16::try_from(kappa_proto::consts::MAX_SPECTATORS_PER_MATCH + 1)
        .expect("the limit fits the u16 field");
    many_spect[1..3].copy_from_slice(&too_many.to_le_bytes());
    c.bad(
        "roster_spectators_beyond_limit",
        server,
        many_spect,
        E::BadCount,
    );
    c
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let check = args.iter().any(|a| a == "--check");
    let corpus = args
        .iter()
        .position(|a| a == "--corpus")
        .and_then(|i| args.get(i + 1));
    let path = args
        .iter()
        .enumerate()
        .find(|(i, a)| !a.starts_with("--") && (*i == 0 || args[i - 1] != "--corpus"))
        .map(|(_, a)| a.clone());
    let cases = build();
    if !cases.problems.is_empty() {
        for p in &cases.problems {
            eprintln!("kappa-proto-vectors: {p}");
        }
        return ExitCode::FAILURE;
    }
    if let Some(dir) = corpus {
        // Seeds: valid cases for every target, malformed ones too (they steer the fuzzer to
        // the error paths).
        for c in &cases.list {
            let targets: &[&str] = match c.dir {
                Dir::Client => &["client_msg", "roundtrip"],
                Dir::Server => &["server_msg", "roundtrip"],
            };
            for t in targets {
                let d = std::path::Path::new(dir).join(t);
                let written = std::fs::create_dir_all(&d)
                    .and_then(|()| std::fs::write(d.join(&c.name), &c.bytes));
                if let Err(e) = written {
                    eprintln!("kappa-proto-vectors: {}: {e}", d.display());
                    return ExitCode::FAILURE;
                }
            }
        }
    }
    let Some(path) = path else {
        if corpus.is_some() {
            return ExitCode::SUCCESS;
        }
        eprintln!("usage: kappa-proto-vectors [--check] FILE [--corpus DIR]");
        return ExitCode::FAILURE;
    };
    let text = cases.render();
    if check {
        match std::fs::read_to_string(&path) {
            Ok(old) if old == text => ExitCode::SUCCESS,
            Ok(_) => {
                eprintln!("kappa-proto-vectors: {path} is stale: run `make vectors`");
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!("kappa-proto-vectors: {path}: {e}");
                ExitCode::FAILURE
            }
        }
    } else if let Err(e) = std::fs::write(&path, text) {
        eprintln!("kappa-proto-vectors: {path}: {e}");
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
