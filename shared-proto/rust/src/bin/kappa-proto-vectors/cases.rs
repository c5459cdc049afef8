//! The cases of `proto.json`, in file order, as tables: the valid client messages
//! ([`CLIENT`]), the valid server messages ([`server_cases`], some built from the sample tables
//! at run time), then the malformed bytes ([`MALFORMED`]), each a name, a direction, a
//! [`Recipe`] and the error it must give.
//!
//! The outlines and constants of the `Welcome` cases are frozen sample data, not the game's
//! content (`kappa_net::shapes()`, `wire_constants()`): the file must not change when the
//! content does. Their values are those the file was first written with.

use kappa_proto::RoundEnd;
use kappa_proto::consts::{
    MAX_SERVER_MESSAGE_BYTES, MAX_SPECTATORS_PER_MATCH, PROTOCOL_VERSION, Q,
};
use kappa_proto::samples::{
    SampleTable, delta_header, keyframe_header, standard_delta_ships, standard_keyframe,
};
use kappa_proto::{
    BodyMotion, BulletRecord, ClientMsg, DecodeError, EntityKind, Event, List, PlayerRecord,
    PoseResidual, QPose, RockRecord, RockSize, Role, RosterEntry, ServerMsg, Shape, ShipMotion,
    ShipRecord, Snapshot, SnapshotHeader, SurfaceCode, Welcome,
};

use crate::events::{EVENTS, STATS};
use crate::recipe::{Base, Bases, Edit, Field, Header, Recipe, enc_client, enc_server};
use crate::{Cases, Dir};

// ---------------------------------------------------------------------------------------------
// Sample data

// Codec samples, not the game's outlines (those have one home, `kappa_net::shapes()`): a
// triangle with the extreme i8 values and an irregular pentagon, so the vectors pin the signed
// byte encoding at its ends; the bullet has no vertices, as in the game.
const SAMPLE_TRIANGLE: [[i8; 2]; 3] = [[127, 0], [-128, 127], [-1, -128]];
const SAMPLE_PENTAGON: [[i8; 2]; 5] = [[100, 3], [31, 97], [-81, 59], [-80, -58], [30, -96]];
const SAMPLE_EMPTY: [[i8; 2]; 0] = [];
const SHAPES: [Shape<'static>; 5] = [
    List::from_slice(&SAMPLE_TRIANGLE),
    List::from_slice(&SAMPLE_PENTAGON),
    List::from_slice(&SAMPLE_PENTAGON),
    List::from_slice(&SAMPLE_PENTAGON),
    List::from_slice(&SAMPLE_EMPTY),
];

/// Placeholder simulation constants.
const CONSTANTS: [f64; 10] = [0.025, 0.02, 0.04, 0.08, 0.004, 3.5, 1.2, 2.0, 2.5, 1.6];

const WELCOME: Welcome<'static> = Welcome {
    version: PROTOCOL_VERSION,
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
    shapes: List::from_slice(&SHAPES),
};

const SPECTATOR_WELCOME: Welcome<'static> = Welcome {
    role: Role::Spectator,
    slot: 0xFF,
    token: [0; 16],
    ..WELCOME
};

const ROSTER: [RosterEntry<'static>; 2] = [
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

const fn join(name: &str) -> ClientMsg<'_> {
    ClientMsg::Join {
        version: PROTOCOL_VERSION,
        role: Role::Player,
        token: [0; 16],
        name,
    }
}

/// Buttons `(7i) & 0xF` for i in 0..32.
const MANY_BUTTONS: [u8; 32] = {
    let mut b = [0u8; 32];
    let mut i = 0;
    while i < 32 {
        b[i] = ((i as u8) * 7) & 0x0F;
        i += 1;
    }
    b
};

// ---------------------------------------------------------------------------------------------
// Valid messages

/// The valid client messages.
const CLIENT: [(&str, ClientMsg<'static>); 8] = [
    ("join_player_new", join("Ada")),
    (
        "join_spectator_token_utf8_name",
        ClientMsg::Join {
            version: PROTOCOL_VERSION,
            role: Role::Spectator,
            token: *b"\x00\x01\x02\x03\x04\x05\x06\x07\x08\x09\x0a\x0b\x0c\x0d\x0e\x0f",
            name: "Zoë κ-pilot ✈ ok",
        },
    ),
    ("join_name_24_bytes", join("abcdefghijklmnopqrstuvwx")),
    (
        "input_one",
        ClientMsg::Input {
            seq: 1,
            tick: 0,
            buttons: &[0x0B],
        },
    ),
    (
        "input_max_32",
        ClientMsg::Input {
            seq: u32::MAX,
            tick: 5000,
            buttons: &MANY_BUTTONS,
        },
    ),
    ("ack_keyframe_request", ClientMsg::Ack { tick: 0 }),
    ("ack_max", ClientMsg::Ack { tick: u32::MAX }),
    ("ping", ClientMsg::Ping { nonce: 0xDEAD_BEEF }),
];

/// The data the server cases borrow: sample tables and a full roster's names.
struct Samples {
    one: SampleTable,
    empty: SampleTable,
    residuals: SampleTable,
    edges: SampleTable,
    full: SampleTable,
    delta: SampleTable,
    keyframe: SampleTable,
    names: Vec<String>,
}

const fn ship(
    id: u32,
    slot: u8,
    flags: u8,
    buttons: u8,
    age: u32,
    motion: ShipMotion,
) -> ShipRecord {
    ShipRecord {
        id,
        slot,
        flags,
        buttons,
        age,
        motion,
    }
}

const fn player(slot: u8, lives: u8, alive: bool, score: u32) -> PlayerRecord {
    PlayerRecord {
        slot,
        lives,
        alive,
        score,
    }
}

const fn pose(qx: i32, qy: i32, h: u16, parity: u8) -> QPose {
    QPose { qx, qy, h, parity }
}

const fn residual(dqx: i32, dqy: i32, dh: i16, parity: u8) -> PoseResidual {
    PoseResidual {
        dqx,
        dqy,
        dh,
        parity,
    }
}

impl Samples {
    fn new() -> Self {
        let one = SampleTable {
            ships: vec![ship(
                3,
                2,
                1,
                0b0101,
                0,
                ShipMotion::Absolute {
                    pose: pose(-Q, Q, 2047, 1),
                    ux: i16::MIN,
                    uy: i16::MAX,
                },
            )],
            rocks: vec![RockRecord {
                id: 10,
                size: RockSize::Large,
                age: 120,
                motion: BodyMotion::Absolute {
                    pose: pose(12_345, -54_321, 1024, 0),
                    speed: 16_383,
                },
            }],
            bullets: vec![BulletRecord {
                id: 11,
                owner: 15,
                age: 7,
                motion: BodyMotion::Absolute {
                    pose: pose(0, 0, 0, 0),
                    speed: 0,
                },
            }],
            removed: vec![],
            players: vec![player(2, 7, true, 0), player(15, 0, false, 123_456)],
        };
        let residuals = SampleTable {
            ships: vec![ship(
                1,
                0,
                0,
                0,
                2,
                ShipMotion::Residual {
                    pose: residual(-262_142, 262_142, -1024, 1),
                    dux: -65_535,
                    duy: 65_535,
                },
            )],
            rocks: vec![RockRecord {
                id: 20,
                size: RockSize::Small,
                age: 1,
                motion: BodyMotion::Residual {
                    pose: residual(-1, 1, 1023, 0),
                    dspeed: -16_383,
                },
            }],
            bullets: vec![BulletRecord {
                id: 30,
                owner: 4,
                age: 0,
                motion: BodyMotion::Residual {
                    pose: residual(0, -2, -1, 0),
                    dspeed: 16_383,
                },
            }],
            removed: vec![5, 6, 9, 1000],
            players: vec![player(0, 2, true, 40)],
        };
        let edges = SampleTable {
            ships: vec![ship(
                u32::MAX,
                15,
                0,
                15,
                u32::MAX,
                ShipMotion::Absolute {
                    pose: pose(0, 0, 0, 0),
                    ux: 0,
                    uy: 0,
                },
            )],
            removed: vec![0, u32::MAX],
            players: vec![player(15, 7, true, u32::MAX)],
            ..SampleTable::default()
        };
        let full = SampleTable {
            ships: (0..16u32)
                .map(|i| {
                    let m = ShipMotion::Residual {
                        pose: residual(i as i32 - 8, 8 - i as i32, i as i16, (i % 2) as u8),
                        dux: -(i as i32),
                        duy: i as i32,
                    };
                    ship(100 + 2 * i, i as u8, (i % 2) as u8, (i % 16) as u8, i, m)
                })
                .collect(),
            players: (0..16u8)
                .map(|s| player(s, s % 8, s % 3 != 0, u32::from(s) * 1000))
                .collect(),
            ..SampleTable::default()
        };
        Self {
            one,
            empty: SampleTable::default(),
            residuals,
            edges,
            full,
            delta: standard_delta_ships(),
            keyframe: standard_keyframe(),
            names: (0..16)
                .map(|i| format!("player-{i:02}-abcdefghijklmn"))
                .collect(),
        }
    }
}

/// A valid server case: one message, or a snapshot split into parts named `{name}{i}`.
enum Valid<'a> {
    Msg(&'static str, ServerMsg<'a>),
    Parts(&'static str, Snapshot<'a>),
}

/// The valid server messages, in file order.
fn server_cases<'a>(s: &'a Samples, roster: &'a [RosterEntry<'a>]) -> Vec<Valid<'a>> {
    use ServerMsg as M;
    use Valid::{Msg, Parts};
    let snap = |t: &'a SampleTable, h: SnapshotHeader| M::Snapshot(t.snapshot(h));
    vec![
        Msg("welcome_player", M::Welcome(WELCOME)),
        Msg(
            "welcome_spectator",
            M::Welcome(Welcome {
                surface: SurfaceCode::TORUS,
                max_players: 16,
                options: 0x03,
                constants: List::from_slice(&[]),
                shapes: List::from_slice(&[]),
                ..SPECTATOR_WELCOME
            }),
        ),
        Msg(
            "snapshot_keyframe_small_with_hash",
            snap(&s.one, keyframe_header(600, 0x1234_5678)),
        ),
        Msg(
            "snapshot_keyframe_empty",
            snap(&s.empty, SnapshotHeader::default()),
        ),
        Msg(
            "snapshot_delta_empty",
            snap(&s.empty, delta_header(602, 600, 7)),
        ),
        Msg(
            "snapshot_delta_residual_extremes",
            snap(&s.residuals, delta_header(604, 600, 0xFFFF_FFFF)),
        ),
        Msg(
            "snapshot_delta_golomb_l32_edges",
            snap(
                &s.edges,
                SnapshotHeader {
                    more_parts: true,
                    part: 3,
                    ..delta_header(u32::MAX, u32::MAX - 1, 0)
                },
            ),
        ),
        Msg(
            "snapshot_delta_16_ships_16_players",
            snap(&s.full, delta_header(700, 690, 1)),
        ),
        Msg(
            "snapshot_standard_delta_8_ship_residuals",
            snap(&s.delta, delta_header(1802, 1800, 0xC0FF_EE00)),
        ),
        Parts(
            "snapshot_standard_keyframe_part",
            s.keyframe.snapshot(keyframe_header(1800, 0xBEEF_0001)),
        ),
        Msg(
            "events_all_kinds",
            M::Events {
                tick: 777,
                events: List::from_slice(&EVENTS),
            },
        ),
        Msg(
            "events_empty",
            M::Events {
                tick: 0,
                events: List::from_slice(&[]),
            },
        ),
        Msg(
            "pong",
            M::Pong {
                nonce: 0xDEAD_BEEF,
                tick: 4242,
            },
        ),
        Msg(
            "error_bad_message",
            M::Error {
                code: 1,
                text: "bad message",
            },
        ),
        Msg("error_empty_text", M::Error { code: 12, text: "" }),
        Msg(
            "kick_timeout_utf8",
            M::Kick {
                code: 103,
                text: "idle ≥ 15 s",
            },
        ),
        Msg(
            "roster",
            M::Roster {
                spectators: 5,
                players: List::from_slice(&ROSTER),
            },
        ),
        Msg(
            "roster_16_players_4096_spectators",
            M::Roster {
                spectators: 4096,
                players: List::from_slice(roster),
            },
        ),
        Msg(
            "roster_empty",
            M::Roster {
                spectators: 0,
                players: List::from_slice(&[]),
            },
        ),
    ]
}

impl Bases for Samples {
    fn bytes(&self, base: Base) -> Vec<u8> {
        match base {
            Base::Join => enc_client(&join("Ada")),
            Base::Input => enc_client(&ClientMsg::Input {
                seq: 9,
                tick: 9,
                buttons: &[1, 2, 3],
            }),
            Base::Welcome => enc_server(&ServerMsg::Welcome(WELCOME)),
            Base::SpectatorWelcome => enc_server(&ServerMsg::Welcome(SPECTATOR_WELCOME)),
            Base::SmallSnapshot => enc_server(&ServerMsg::Snapshot(
                self.one.snapshot(keyframe_header(600, 1)),
            )),
            Base::DeathEvent => enc_server(&ServerMsg::Events {
                tick: 1,
                events: List::from_slice(&[Event::Death { slot: 1, by: 2 }]),
            }),
            Base::SpawnEvent => enc_server(&ServerMsg::Events {
                tick: 1,
                events: List::from_slice(&[Event::Spawn {
                    id: 4,
                    kind: EntityKind::Rock,
                }]),
            }),
            Base::RoundEndedEvent => enc_server(&ServerMsg::Events {
                tick: 1,
                events: List::from_slice(&[Event::RoundEnded {
                    round: 1,
                    reason: RoundEnd::AllOut,
                    winner: 2,
                    next_in_ticks: 300,
                }]),
            }),
            Base::StandingEvent => enc_server(&ServerMsg::Events {
                tick: 1,
                events: List::from_slice(&[Event::Standing {
                    round: 1,
                    rank: 1,
                    slot: 2,
                    stats: STATS,
                }]),
            }),
            Base::Error => enc_server(&ServerMsg::Error {
                code: 1,
                text: "ab",
            }),
            Base::Roster => enc_server(&ServerMsg::Roster {
                spectators: 1,
                players: List::from_slice(&ROSTER),
            }),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Malformed bytes

const NAN_LE: [u8; 8] = f64::NAN.to_le_bytes();
const INFINITY_LE: [u8; 8] = f64::INFINITY.to_le_bytes();
const ONE_LE: [u8; 4] = 1u32.to_le_bytes();
const _: () = assert!(MAX_SPECTATORS_PER_MATCH < u16::MAX as u32);
/// One spectator past the limit, as the roster's u16 field.
const TOO_MANY_SPECTATORS_LE: [u8; 2] = ((MAX_SPECTATORS_PER_MATCH + 1) as u16).to_le_bytes();
const TWO_Q_PLUS_1: i64 = 2 * Q as i64 + 1;

/// A ship record head with id gap 0.
const fn head(residual: bool, flags: u64) -> Field {
    Field::ShipHead {
        gap: 0,
        residual,
        flags,
    }
}

/// One malformed case: name, direction, bytes, the error.
type Malformed = (&'static str, Dir, Recipe, DecodeError);

/// The malformed cases, in file order.
#[rustfmt::skip]
const MALFORMED: &[Malformed] = {
    use Base::*;
    use DecodeError as E;
    use Dir::{Client as C, Server as S};
    use Edit::*;
    use Field::{AbsPose, Bits, Se, Ue, UeL33, UePastU32};
    use Header::{Delta, Keyframe};
    use Recipe::{Edited, JoinName, Literal, Repeat, Stream};
    &[
        // Client messages
        ("client_empty", C, Literal(&[]), E::Truncated),
        ("client_unknown_type", C, Literal(&[0x05, 0, 0, 0, 0]), E::UnknownType),
        ("client_server_type", C, Literal(&[0x84, 0, 0, 0, 0, 0, 0, 0, 0]), E::UnknownType),
        ("client_oversize_1025", C, Repeat(0x03, 1025), E::Oversize),
        ("join_truncated_in_token", C, Edited(Join, &[Truncate(10)]), E::Truncated),
        ("join_truncated_in_name", C, Edited(Join, &[DropLast]), E::Truncated),
        ("join_trailing_byte", C, Edited(Join, &[Append(0)]), E::TrailingBytes),
        ("join_version_1", C, Edited(Join, &[Set(1, 1)]), E::VersionMismatch),
        ("join_version_4", C, Edited(Join, &[Set(1, 4)]), E::VersionMismatch),
        ("join_role_2", C, Edited(Join, &[Set(3, 2)]), E::BadValue),
        ("join_name_empty", C, JoinName(b""), E::BadName),
        ("join_name_25_bytes", C, JoinName(b"abcdefghijklmnopqrstuvwxy"), E::BadName),
        ("join_name_control_char", C, JoinName(b"Ad\x07a"), E::BadName),
        ("join_name_del", C, JoinName(b"Ada\x7f"), E::BadName),
        ("join_name_bidi_override", C, JoinName("a\u{202E}b".as_bytes()), E::BadName),
        ("join_name_leading_space", C, JoinName(b" Ada"), E::BadName),
        ("join_name_bad_utf8", C, JoinName(b"A\xC3\x28"), E::BadUtf8),
        ("join_name_overlong_utf8", C, JoinName(b"\xC0\x80"), E::BadUtf8),
        ("input_count_0", C, Edited(Input, &[Set(9, 0)]), E::BadCount),
        ("input_count_33", C, Edited(Input, &[Set(9, 33)]), E::BadCount),
        ("input_count_beyond_bytes", C, Edited(Input, &[Set(9, 4)]), E::Truncated),
        ("input_reserved_button_bits", C, Edited(Input, &[Set(11, 0x12)]), E::ReservedBits),
        ("input_tick_before_count", C, Edited(Input, &[Splice(5, &ONE_LE)]), E::BadValue),
        ("ack_truncated", C, Literal(&[0x03, 1, 2, 3]), E::Truncated),
        ("ping_trailing", C, Literal(&[0x04, 1, 2, 3, 4, 5]), E::TrailingBytes),
        // Server messages
        ("server_empty", S, Literal(&[]), E::Truncated),
        ("server_client_type", S, Literal(&[0x04, 0, 0, 0, 0]), E::UnknownType),
        ("server_unknown_type_0x80", S, Literal(&[0x80]), E::UnknownType),
        ("server_oversize_1201", S, Repeat(0x84, MAX_SERVER_MESSAGE_BYTES + 1), E::Oversize),
        ("welcome_version_1", S, Edited(Welcome, &[Set(1, 1)]), E::VersionMismatch),
        ("welcome_role_2", S, Edited(Welcome, &[Set(3, 2)]), E::BadValue),
        ("welcome_player_slot_16", S, Edited(Welcome, &[Set(4, 16)]), E::BadValue),
        ("welcome_spectator_slot_3", S, Edited(SpectatorWelcome, &[Set(4, 3)]), E::BadValue),
        ("welcome_spectator_token", S, Edited(SpectatorWelcome, &[Set(20, 1)]), E::BadValue),
        ("welcome_surface_3", S, Edited(Welcome, &[Set(25, 3)]), E::BadValue),
        ("welcome_max_players_0", S, Edited(Welcome, &[Set(30, 0)]), E::BadValue),
        ("welcome_max_players_17", S, Edited(Welcome, &[Set(30, 17)]), E::BadValue),
        ("welcome_options_reserved", S, Edited(Welcome, &[Set(31, 0x04)]), E::ReservedBits),
        ("welcome_constant_nan", S, Edited(Welcome, &[Splice(33, &NAN_LE)]), E::BadValue),
        ("welcome_constant_infinite", S, Edited(Welcome, &[Splice(41, &INFINITY_LE)]), E::BadValue),
        ("welcome_constants_beyond_bytes", S,
            Edited(Welcome, &[Truncate(40), Set(32, 1)]),
            E::Truncated),
        ("welcome_trailing_byte", S, Edited(Welcome, &[Append(0)]), E::TrailingBytes),
        ("welcome_truncated_in_shapes", S, Edited(Welcome, &[DropLast]), E::Truncated),
        ("snapshot_truncated_header", S, Edited(SmallSnapshot, &[Truncate(12)]), E::Truncated),
        ("snapshot_truncated_stream", S, Edited(SmallSnapshot, &[DropLast]), E::Truncated),
        ("snapshot_trailing_byte", S, Edited(SmallSnapshot, &[Append(0)]), E::TrailingBytes),
        ("snapshot_flags_reserved", S, Edited(SmallSnapshot, &[Set(9, 0x05)]), E::ReservedBits),
        ("snapshot_hash_in_part_1", S, Edited(SmallSnapshot, &[Set(10, 1)]), E::BadValue),
        // Hand-made streams for the bit-level defects (header: tick 100, no hash).
        ("snapshot_nonzero_padding", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(0), Ue(0), Ue(0), Bits(1, 1)]),
            E::NonzeroPadding),
        ("snapshot_whole_unused_byte", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(0), Ue(0), Ue(0), Bits(0, 8)]),
            E::TrailingBytes),
        ("snapshot_golomb_l33", S, Stream(Delta, &[UeL33]), E::GolombTooLong),
        ("snapshot_ships_count_17", S, Stream(Delta, &[Ue(17)]), E::BadCount),
        ("snapshot_players_count_17", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(0), Ue(0), Ue(17)]),
            E::BadCount),
        ("snapshot_count_beyond_bits", S, Stream(Delta, &[Ue(0), Ue(1000)]), E::Truncated),
        ("snapshot_keyframe_residual", S, Stream(Keyframe, &[Ue(1), head(true, 0)]), E::BadValue),
        ("snapshot_keyframe_removed", S,
            Stream(Keyframe, &[Ue(0), Ue(0), Ue(0), Ue(1), Ue(4), Ue(0)]),
            E::BadCount),
        ("snapshot_ship_flags_reserved", S,
            Stream(Delta, &[Ue(1), head(false, 2)]),
            E::ReservedBits),
        ("snapshot_ship_age_past_u32", S,
            Stream(Delta, &[Ue(1), Ue(0), Bits(0, 1), Bits(1, 4), Bits(0, 2), Bits(5, 4), UePastU32]),
            E::BadValue),
        ("snapshot_ship_qx_min", S,
            Stream(Delta, &[Ue(1), head(false, 0), AbsPose(-(1 << 17))]),
            E::BadValue),
        ("snapshot_ship_dqx_past_2q", S,
            Stream(Delta, &[Ue(1), head(true, 0), Se(TWO_Q_PLUS_1)]),
            E::BadValue),
        ("snapshot_ship_dh_1024", S,
            Stream(Delta, &[Ue(1), head(true, 0), Se(0), Se(0), Se(1024)]),
            E::BadValue),
        ("snapshot_ship_dux_past_65535", S,
            Stream(Delta, &[Ue(1), head(true, 0), Se(0), Se(0), Se(0), Bits(0, 1), Se(-65_536)]),
            E::BadValue),
        ("snapshot_rock_size_3", S,
            Stream(Delta, &[Ue(0), Ue(1), Ue(0), Bits(0, 1), Bits(3, 2)]),
            E::BadValue),
        ("snapshot_bullet_dspeed_past_16383", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(1), Ue(0), Bits(1, 1), Bits(0, 4), Ue(0), Se(0), Se(0), Se(0), Bits(0, 1), Se(16_384)]),
            E::BadValue),
        ("snapshot_id_past_u32", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(0), Ue(2), Ue(u32::MAX as u64), Ue(0)]),
            E::BadValue),
        ("snapshot_players_not_ascending", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(0), Ue(0), Ue(2), Bits(3, 4), Bits(1, 3), Bits(1, 1), Ue(0), Bits(3, 4)]),
            E::BadOrder),
        ("snapshot_score_past_u32", S,
            Stream(Delta, &[Ue(0), Ue(0), Ue(0), Ue(0), Ue(1), Bits(3, 4), Bits(1, 3), Bits(1, 1), UePastU32]),
            E::BadValue),
        ("events_kind_0", S, Edited(DeathEvent, &[Set(7, 0)]), E::BadValue),
        ("events_kind_10", S, Edited(DeathEvent, &[Set(7, 10)]), E::BadValue),
        ("events_round_ended_reason_4", S, Edited(RoundEndedEvent, &[Set(10, 4)]), E::BadValue),
        ("events_round_ended_winner_16", S, Edited(RoundEndedEvent, &[Set(11, 16)]), E::BadValue),
        ("events_round_ended_truncated", S, Edited(RoundEndedEvent, &[DropLast]), E::Truncated),
        ("events_standing_rank_0", S, Edited(StandingEvent, &[Set(10, 0)]), E::BadValue),
        ("events_standing_slot_16", S, Edited(StandingEvent, &[Set(11, 16)]), E::BadValue),
        ("events_standing_truncated", S, Edited(StandingEvent, &[DropLast]), E::Truncated),
        ("events_death_slot_16", S, Edited(DeathEvent, &[Set(8, 16)]), E::BadValue),
        ("events_death_by_16", S, Edited(DeathEvent, &[Set(9, 16)]), E::BadValue),
        ("events_count_beyond_bytes", S, Edited(DeathEvent, &[Set(5, 2)]), E::Truncated),
        ("events_spawn_kind_3", S, Edited(SpawnEvent, &[Set(12, 3)]), E::BadValue),
        ("error_text_bad_utf8", S, Edited(Error, &[Set(4, 0xFF)]), E::BadUtf8),
        ("error_text_truncated", S, Edited(Error, &[DropLast]), E::Truncated),
        ("roster_connected_2", S, Edited(Roster, &[Set(5, 2)]), E::BadBool),
        ("roster_slot_16", S, Edited(Roster, &[Set(4, 16)]), E::BadValue),
        ("roster_slots_not_ascending", S, Edited(Roster, &[Set(10, 0)]), E::BadOrder),
        ("roster_name_control_char", S, Edited(Roster, &[Set(7, 0x0A)]), E::BadName),
        ("roster_count_17", S, Edited(Roster, &[Set(3, 17)]), E::BadCount),
        ("roster_count_beyond_bytes", S, Edited(Roster, &[Set(3, 9)]), E::Truncated),
        ("roster_spectators_beyond_limit", S,
            Edited(Roster, &[Splice(1, &TOO_MANY_SPECTATORS_LE)]),
            E::BadCount),
    ]
};

// ---------------------------------------------------------------------------------------------
// The whole file

/// Every case, in file order, each checked as it is added.
pub(crate) fn build() -> Cases {
    let mut c = Cases::default();
    for (name, m) in &CLIENT {
        c.client(name, m);
    }
    let samples = Samples::new();
    let roster: Vec<RosterEntry<'_>> = samples
        .names
        .iter()
        .enumerate()
        .map(|(i, n)| RosterEntry {
            // 16 names: the slot fits.
            slot: i as u8,
            connected: i % 4 != 3,
            name: n,
        })
        .collect();
    for v in server_cases(&samples, &roster) {
        match v {
            Valid::Msg(name, m) => c.server(name, &m),
            Valid::Parts(name, snap) => match kappa_proto::encode_snapshot_parts_vec(&snap) {
                Ok(parts) => {
                    for (i, p) in parts.into_iter().enumerate() {
                        c.server_bytes(&format!("{name}{i}"), p, None);
                    }
                }
                Err(e) => c.problems.push(format!("{name}: {e}")),
            },
        }
    }
    for (name, dir, recipe, err) in MALFORMED {
        c.bad(name, *dir, recipe.bytes(&samples), *err);
    }
    crate::log_cases::add(&mut c);
    c
}
