//! The JSON form of messages (SPEC §9), shared with the TypeScript codec through the golden
//! vectors: `*_to_json` renders a message, `with_*_from_json` builds one (borrowing from the
//! JSON value and from temporaries that live for the duration of the callback).

use serde_json::{Map, Value, json};

use crate::error::DecodeError;
use crate::list::List;
use crate::motion::{BodyMotion, PoseResidual, QPose, ShipMotion};
use crate::msg::{
    ClientMsg, EntityKind, Event, Role, RosterEntry, RoundEnd, RoundStats, ServerMsg, Shape,
    SurfaceCode, Token, Welcome,
};
use crate::snapshot::{
    BulletRecord, PlayerRecord, RockRecord, RockSize, ShipRecord, Snapshot, SnapshotHeader,
};

/// A JSON shape error (the vector file or a test is wrong, not a peer).
pub type JsonError = String;

fn hex(bytes: &[u8]) -> String {
    use core::fmt::Write as _;
    let mut s = String::with_capacity(bytes.len() * 2);
    for b in bytes {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// Lowercase hex of bytes.
#[must_use]
pub fn to_hex(bytes: &[u8]) -> String {
    hex(bytes)
}

/// Bytes of a hex string.
///
/// # Errors
/// Odd length or a non-hex digit.
pub fn from_hex(s: &str) -> Result<Vec<u8>, JsonError> {
    if !s.len().is_multiple_of(2) {
        return Err(format!("odd hex length: {s}"));
    }
    (0..s.len() / 2)
        .map(|i| {
            s.get(2 * i..2 * i + 2)
                .and_then(|d| u8::from_str_radix(d, 16).ok())
                .ok_or_else(|| format!("bad hex: {s}"))
        })
        .collect()
}

const fn role_str(r: Role) -> &'static str {
    match r {
        Role::Player => "player",
        Role::Spectator => "spectator",
    }
}

/// The JSON names of the surface codes, in code order.
const SURFACE_NAMES: [&str; 3] = ["torus", "elliptic", "genus2"];

pub(crate) fn surface_name(c: SurfaceCode) -> &'static str {
    surface_str(c)
}

/// The code of a surface's JSON name.
pub(crate) fn surface_code_of(name: &str) -> Result<SurfaceCode, JsonError> {
    SURFACE_NAMES
        .iter()
        .position(|n| *n == name)
        .and_then(|i| SurfaceCode::new(u8::try_from(i).ok()?))
        .ok_or_else(|| format!("bad surface {name}"))
}

fn surface_str(c: SurfaceCode) -> &'static str {
    SURFACE_NAMES
        .get(usize::from(c.get()))
        .copied()
        .unwrap_or("genus2")
}

const fn size_str(s: RockSize) -> &'static str {
    match s {
        RockSize::Small => "small",
        RockSize::Medium => "medium",
        RockSize::Large => "large",
    }
}

const fn kind_str(k: EntityKind) -> &'static str {
    match k {
        EntityKind::Ship => "ship",
        EntityKind::Rock => "rock",
        EntityKind::Bullet => "bullet",
    }
}

/// The JSON form of a client message.
#[must_use]
pub fn client_msg_to_json(m: &ClientMsg<'_>) -> Value {
    match *m {
        ClientMsg::Join {
            version,
            role,
            token,
            name,
        } => {
            json!({"type": "Join", "version": version, "role": role_str(role), "token": hex(&token), "name": name})
        }
        ClientMsg::Input { seq, tick, buttons } => {
            json!({"type": "Input", "seq": seq, "tick": tick, "buttons": buttons})
        }
        ClientMsg::Ack { tick } => json!({"type": "Ack", "tick": tick}),
        ClientMsg::Ping { nonce } => json!({"type": "Ping", "nonce": nonce}),
    }
}

fn ship_json(s: &ShipRecord) -> Value {
    let mut o =
        json!({"id": s.id, "slot": s.slot, "flags": s.flags, "buttons": s.buttons, "age": s.age});
    let m = match s.motion {
        ShipMotion::Absolute { pose: p, ux, uy } => {
            json!({"mode": "absolute", "qx": p.qx, "qy": p.qy, "h": p.h, "parity": p.parity, "ux": ux, "uy": uy})
        }
        ShipMotion::Residual { pose: p, dux, duy } => {
            json!({"mode": "residual", "dqx": p.dqx, "dqy": p.dqy, "dh": p.dh, "parity": p.parity, "dux": dux, "duy": duy})
        }
    };
    merge(&mut o, m);
    o
}

fn body_json(m: &BodyMotion) -> Value {
    match *m {
        BodyMotion::Absolute { pose: p, speed } => {
            json!({"mode": "absolute", "qx": p.qx, "qy": p.qy, "h": p.h, "parity": p.parity, "speed": speed})
        }
        BodyMotion::Residual { pose: p, dspeed } => {
            json!({"mode": "residual", "dqx": p.dqx, "dqy": p.dqy, "dh": p.dh, "parity": p.parity, "dspeed": dspeed})
        }
    }
}

fn merge(into: &mut Value, from: Value) {
    if let (Value::Object(a), Value::Object(b)) = (into, from) {
        a.extend(b);
    }
}

fn event_json(e: &Event) -> Value {
    match *e {
        Event::Spawn { id, kind } => {
            json!({"kind": "spawn", "id": id, "entityKind": kind_str(kind)})
        }
        Event::Destroy { id } => json!({"kind": "destroy", "id": id}),
        Event::Split { parent, a, b } => json!({"kind": "split", "parent": parent, "a": a, "b": b}),
        Event::Death { slot, by } => json!({"kind": "death", "slot": slot, "by": by}),
        Event::Score { slot, score } => json!({"kind": "score", "slot": slot, "score": score}),
        Event::Wave { number } => json!({"kind": "wave", "number": number}),
        Event::RoundStarted { round } => json!({"kind": "roundStarted", "round": round}),
        Event::RoundEnded {
            round,
            reason,
            winner,
            next_in_ticks,
        } => json!({
            "kind": "roundEnded", "round": round, "reason": round_end_str(reason),
            "winner": winner, "nextInTicks": next_in_ticks,
        }),
        Event::Standing {
            round,
            rank,
            slot,
            stats: s,
        } => json!({
            "kind": "standing", "round": round, "rank": rank, "slot": slot,
            "stats": {
                "score": s.score, "rocks": s.rocks, "kills": s.kills, "deaths": s.deaths,
                "shots": s.shots, "hits": s.hits, "ticksAlive": s.ticks_alive,
                "crossings": s.crossings, "mirroredCrossings": s.mirrored_crossings,
            },
        }),
    }
}

/// The JSON names of [`RoundEnd`], in wire order.
const ROUND_END_NAMES: [(&str, RoundEnd); 4] = [
    ("allOut", RoundEnd::AllOut),
    ("lastAlive", RoundEnd::LastAlive),
    ("scoreLimit", RoundEnd::ScoreLimit),
    ("timeLimit", RoundEnd::TimeLimit),
];

fn round_end_str(r: RoundEnd) -> &'static str {
    ROUND_END_NAMES[usize::from(r.to_u8())].0
}

fn round_end_of(k: &str) -> Result<RoundEnd, JsonError> {
    ROUND_END_NAMES
        .iter()
        .find(|(n, _)| *n == k)
        .map(|(_, r)| *r)
        .ok_or_else(|| format!("bad reason {k}"))
}

/// The JSON form of a server message.
#[must_use]
pub fn server_msg_to_json(m: &ServerMsg<'_>) -> Value {
    match m {
        ServerMsg::Welcome(w) => json!({
            "type": "Welcome", "version": w.version, "role": role_str(w.role), "slot": w.slot,
            "token": hex(&w.token), "tick": w.tick, "surface": surface_str(w.surface),
            "tickRate": w.tick_rate, "snapshotRate": w.snapshot_rate, "maxPlayers": w.max_players,
            "options": w.options,
            "constants": w.constants.iter().collect::<Vec<_>>(),
            "shapes": w.shapes.iter().map(|s| s.iter().map(|[x, y]| json!([x, y])).collect::<Vec<_>>()).collect::<Vec<_>>(),
        }),
        ServerMsg::Snapshot(s) => {
            let h = &s.header;
            let mut o = json!({
                "type": "Snapshot", "tick": h.tick, "baseline": h.baseline, "moreParts": h.more_parts,
                "part": h.part, "hash": h.hash.map(|x| format!("{x:016x}")), "tableCrc": h.table_crc,
                "inputAck": h.input_ack,
            });
            let sections = json!({
                "ships": s.ships.iter().map(|r| ship_json(&r)).collect::<Vec<_>>(),
                "rocks": s.rocks.iter().map(|r| {
                    let mut o = json!({"id": r.id, "size": size_str(r.size), "age": r.age});
                    merge(&mut o, body_json(&r.motion));
                    o
                }).collect::<Vec<_>>(),
                "bullets": s.bullets.iter().map(|r| {
                    let mut o = json!({"id": r.id, "owner": r.owner, "age": r.age});
                    merge(&mut o, body_json(&r.motion));
                    o
                }).collect::<Vec<_>>(),
                "removed": s.removed.iter().collect::<Vec<_>>(),
                "players": s.players.iter().map(|p| json!({"slot": p.slot, "lives": p.lives, "alive": p.alive, "score": p.score})).collect::<Vec<_>>(),
            });
            merge(&mut o, sections);
            o
        }
        ServerMsg::Events { tick, events } => json!({
            "type": "Events", "tick": tick, "events": events.iter().map(|e| event_json(&e)).collect::<Vec<_>>(),
        }),
        ServerMsg::Pong { nonce, tick } => json!({"type": "Pong", "nonce": nonce, "tick": tick}),
        ServerMsg::Error { code, text } => json!({"type": "Error", "code": code, "text": text}),
        ServerMsg::Kick { code, text } => json!({"type": "Kick", "code": code, "text": text}),
        ServerMsg::Roster {
            spectators,
            players,
        } => json!({
            "type": "Roster", "spectators": spectators,
            "players": players.iter().map(|p| json!({"slot": p.slot, "connected": p.connected, "name": p.name})).collect::<Vec<_>>(),
        }),
        ServerMsg::MatchLog(m) => crate::json_log::match_log_to_json(m),
    }
}

// ---------------------------------------------------------------------------------------------
// From JSON

struct Obj<'v>(&'v Map<String, Value>);

impl<'v> Obj<'v> {
    fn of(v: &'v Value) -> Result<Self, JsonError> {
        v.as_object()
            .map(Obj)
            .ok_or_else(|| format!("not an object: {v}"))
    }
    fn get(&self, k: &str) -> Result<&'v Value, JsonError> {
        self.0.get(k).ok_or_else(|| format!("missing field {k}"))
    }
    fn int<T: TryFrom<i64>>(&self, k: &str) -> Result<T, JsonError> {
        let v = self.get(k)?;
        v.as_i64()
            .and_then(|i| T::try_from(i).ok())
            .ok_or_else(|| format!("field {k}: not an integer in range: {v}"))
    }
    fn str(&self, k: &str) -> Result<&'v str, JsonError> {
        self.get(k)?
            .as_str()
            .ok_or_else(|| format!("field {k}: not a string"))
    }
    fn bool(&self, k: &str) -> Result<bool, JsonError> {
        self.get(k)?
            .as_bool()
            .ok_or_else(|| format!("field {k}: not a bool"))
    }
    fn arr(&self, k: &str) -> Result<&'v Vec<Value>, JsonError> {
        self.get(k)?
            .as_array()
            .ok_or_else(|| format!("field {k}: not an array"))
    }
}

fn int_of<T: TryFrom<i64>>(v: &Value) -> Result<T, JsonError> {
    v.as_i64()
        .and_then(|i| T::try_from(i).ok())
        .ok_or_else(|| format!("not an integer in range: {v}"))
}

fn token_of(o: &Obj<'_>) -> Result<Token, JsonError> {
    let bytes = from_hex(o.str("token")?)?;
    Token::try_from(bytes.as_slice()).map_err(|_| "token: not 16 bytes".to_owned())
}

fn role_of(o: &Obj<'_>) -> Result<Role, JsonError> {
    match o.str("role")? {
        "player" => Ok(Role::Player),
        "spectator" => Ok(Role::Spectator),
        r => Err(format!("bad role {r}")),
    }
}

/// Build the client message of a JSON form and pass it to `f`.
///
/// # Errors
/// A message naming the JSON defect.
pub fn with_client_msg_from_json<R>(
    v: &Value,
    f: impl FnOnce(&ClientMsg<'_>) -> R,
) -> Result<R, JsonError> {
    let o = Obj::of(v)?;
    let buttons: Vec<u8>;
    let m = match o.str("type")? {
        "Join" => ClientMsg::Join {
            version: o.int("version")?,
            role: role_of(&o)?,
            token: token_of(&o)?,
            name: o.str("name")?,
        },
        "Input" => {
            buttons = o
                .arr("buttons")?
                .iter()
                .map(int_of)
                .collect::<Result<_, _>>()?;
            ClientMsg::Input {
                seq: o.int("seq")?,
                tick: o.int("tick")?,
                buttons: &buttons,
            }
        }
        "Ack" => ClientMsg::Ack {
            tick: o.int("tick")?,
        },
        "Ping" => ClientMsg::Ping {
            nonce: o.int("nonce")?,
        },
        t => return Err(format!("unknown client type {t}")),
    };
    Ok(f(&m))
}

fn is_residual(o: &Obj<'_>) -> Result<bool, JsonError> {
    match o.str("mode")? {
        "absolute" => Ok(false),
        "residual" => Ok(true),
        m => Err(format!("bad mode {m}")),
    }
}

fn pose_of(o: &Obj<'_>) -> Result<QPose, JsonError> {
    Ok(QPose {
        qx: o.int("qx")?,
        qy: o.int("qy")?,
        h: o.int("h")?,
        parity: o.int("parity")?,
    })
}

fn pose_residual_of(o: &Obj<'_>) -> Result<PoseResidual, JsonError> {
    Ok(PoseResidual {
        dqx: o.int("dqx")?,
        dqy: o.int("dqy")?,
        dh: o.int("dh")?,
        parity: o.int("parity")?,
    })
}

fn ship_of(v: &Value) -> Result<ShipRecord, JsonError> {
    let o = Obj::of(v)?;
    let motion = if is_residual(&o)? {
        ShipMotion::Residual {
            pose: pose_residual_of(&o)?,
            dux: o.int("dux")?,
            duy: o.int("duy")?,
        }
    } else {
        ShipMotion::Absolute {
            pose: pose_of(&o)?,
            ux: o.int("ux")?,
            uy: o.int("uy")?,
        }
    };
    Ok(ShipRecord {
        id: o.int("id")?,
        slot: o.int("slot")?,
        flags: o.int("flags")?,
        buttons: o.int("buttons")?,
        age: o.int("age")?,
        motion,
    })
}

fn body_of(o: &Obj<'_>) -> Result<BodyMotion, JsonError> {
    Ok(if is_residual(o)? {
        BodyMotion::Residual {
            pose: pose_residual_of(o)?,
            dspeed: o.int("dspeed")?,
        }
    } else {
        BodyMotion::Absolute {
            pose: pose_of(o)?,
            speed: o.int("speed")?,
        }
    })
}

fn rock_of(v: &Value) -> Result<RockRecord, JsonError> {
    let o = Obj::of(v)?;
    let size = match o.str("size")? {
        "small" => RockSize::Small,
        "medium" => RockSize::Medium,
        "large" => RockSize::Large,
        s => return Err(format!("bad size {s}")),
    };
    Ok(RockRecord {
        id: o.int("id")?,
        size,
        age: o.int("age")?,
        motion: body_of(&o)?,
    })
}

fn bullet_of(v: &Value) -> Result<BulletRecord, JsonError> {
    let o = Obj::of(v)?;
    Ok(BulletRecord {
        id: o.int("id")?,
        owner: o.int("owner")?,
        age: o.int("age")?,
        motion: body_of(&o)?,
    })
}

fn player_of(v: &Value) -> Result<PlayerRecord, JsonError> {
    let o = Obj::of(v)?;
    Ok(PlayerRecord {
        slot: o.int("slot")?,
        lives: o.int("lives")?,
        alive: o.bool("alive")?,
        score: o.int("score")?,
    })
}

fn event_of(v: &Value) -> Result<Event, JsonError> {
    let o = Obj::of(v)?;
    Ok(match o.str("kind")? {
        "spawn" => Event::Spawn {
            id: o.int("id")?,
            kind: match o.str("entityKind")? {
                "ship" => EntityKind::Ship,
                "rock" => EntityKind::Rock,
                "bullet" => EntityKind::Bullet,
                k => return Err(format!("bad entityKind {k}")),
            },
        },
        "destroy" => Event::Destroy { id: o.int("id")? },
        "split" => Event::Split {
            parent: o.int("parent")?,
            a: o.int("a")?,
            b: o.int("b")?,
        },
        "death" => Event::Death {
            slot: o.int("slot")?,
            by: o.int("by")?,
        },
        "score" => Event::Score {
            slot: o.int("slot")?,
            score: o.int("score")?,
        },
        "wave" => Event::Wave {
            number: o.int("number")?,
        },
        "roundStarted" => Event::RoundStarted {
            round: o.int("round")?,
        },
        "roundEnded" => Event::RoundEnded {
            round: o.int("round")?,
            reason: round_end_of(o.str("reason")?)?,
            winner: o.int("winner")?,
            next_in_ticks: o.int("nextInTicks")?,
        },
        "standing" => {
            let s = Obj::of(o.get("stats")?)?;
            let rocks: Vec<u32> = list_of(&s, "rocks", int_of)?;
            Event::Standing {
                round: o.int("round")?,
                rank: o.int("rank")?,
                slot: o.int("slot")?,
                stats: RoundStats {
                    score: s.int("score")?,
                    rocks: rocks
                        .try_into()
                        .map_err(|_| "rocks: not 3 numbers".to_owned())?,
                    kills: s.int("kills")?,
                    deaths: s.int("deaths")?,
                    shots: s.int("shots")?,
                    hits: s.int("hits")?,
                    ticks_alive: s.int("ticksAlive")?,
                    crossings: s.int("crossings")?,
                    mirrored_crossings: s.int("mirroredCrossings")?,
                },
            }
        }
        k => return Err(format!("bad event kind {k}")),
    })
}

fn list_of<T>(
    o: &Obj<'_>,
    k: &str,
    f: impl Fn(&Value) -> Result<T, JsonError>,
) -> Result<Vec<T>, JsonError> {
    o.arr(k)?.iter().map(f).collect()
}

/// Build the server message of a JSON form and pass it to `f`.
///
/// # Errors
/// A message naming the JSON defect.
pub fn with_server_msg_from_json<R>(
    v: &Value,
    f: impl FnOnce(&ServerMsg<'_>) -> R,
) -> Result<R, JsonError> {
    let o = Obj::of(v)?;
    match o.str("type")? {
        "Welcome" => {
            let constants: Vec<f64> = o
                .arr("constants")?
                .iter()
                .map(|c| {
                    c.as_f64()
                        .ok_or_else(|| format!("constant not a number: {c}"))
                })
                .collect::<Result<_, _>>()?;
            let vertices: Vec<Vec<[i8; 2]>> = o
                .arr("shapes")?
                .iter()
                .map(|s| {
                    s.as_array()
                        .ok_or_else(|| "shape not an array".to_owned())?
                        .iter()
                        .map(|p| {
                            let p = p
                                .as_array()
                                .ok_or_else(|| "vertex not an array".to_owned())?;
                            match p.as_slice() {
                                [x, y] => Ok([int_of(x)?, int_of(y)?]),
                                _ => Err("vertex not a pair".to_owned()),
                            }
                        })
                        .collect()
                })
                .collect::<Result<_, JsonError>>()?;
            let shapes: Vec<Shape<'_>> = vertices.iter().map(|v| List::from_slice(v)).collect();
            let surface = surface_code_of(o.str("surface")?)?;
            let m = ServerMsg::Welcome(Welcome {
                version: o.int("version")?,
                role: role_of(&o)?,
                slot: o.int("slot")?,
                token: token_of(&o)?,
                tick: o.int("tick")?,
                surface,
                tick_rate: o.int("tickRate")?,
                snapshot_rate: o.int("snapshotRate")?,
                max_players: o.int("maxPlayers")?,
                options: o.int("options")?,
                constants: List::from_slice(&constants),
                shapes: List::from_slice(&shapes),
            });
            Ok(f(&m))
        }
        "Snapshot" => {
            let hash = match o.get("hash")? {
                Value::Null => None,
                Value::String(s) => {
                    Some(u64::from_str_radix(s, 16).map_err(|e| format!("hash: {e}"))?)
                }
                h => return Err(format!("bad hash {h}")),
            };
            let ships = list_of(&o, "ships", ship_of)?;
            let rocks = list_of(&o, "rocks", rock_of)?;
            let bullets = list_of(&o, "bullets", bullet_of)?;
            let removed = list_of(&o, "removed", int_of::<u32>)?;
            let players = list_of(&o, "players", player_of)?;
            let m = ServerMsg::Snapshot(Snapshot {
                header: SnapshotHeader {
                    tick: o.int("tick")?,
                    baseline: o.int("baseline")?,
                    more_parts: o.bool("moreParts")?,
                    part: o.int("part")?,
                    hash,
                    table_crc: o.int("tableCrc")?,
                    input_ack: o.int("inputAck")?,
                },
                ships: List::from_slice(&ships),
                rocks: List::from_slice(&rocks),
                bullets: List::from_slice(&bullets),
                removed: List::from_slice(&removed),
                players: List::from_slice(&players),
            });
            Ok(f(&m))
        }
        "Events" => {
            let events = list_of(&o, "events", event_of)?;
            Ok(f(&ServerMsg::Events {
                tick: o.int("tick")?,
                events: List::from_slice(&events),
            }))
        }
        "Pong" => Ok(f(&ServerMsg::Pong {
            nonce: o.int("nonce")?,
            tick: o.int("tick")?,
        })),
        "Error" => Ok(f(&ServerMsg::Error {
            code: o.int("code")?,
            text: o.str("text")?,
        })),
        "Kick" => Ok(f(&ServerMsg::Kick {
            code: o.int("code")?,
            text: o.str("text")?,
        })),
        "Roster" => {
            let players = o
                .arr("players")?
                .iter()
                .map(|v| {
                    let p = Obj::of(v)?;
                    Ok(RosterEntry {
                        slot: p.int("slot")?,
                        connected: p.bool("connected")?,
                        name: p.str("name")?,
                    })
                })
                .collect::<Result<Vec<_>, JsonError>>()?;
            Ok(f(&ServerMsg::Roster {
                spectators: o.int("spectators")?,
                players: List::from_slice(&players),
            }))
        }
        "MatchLog" => crate::json_log::with_match_log_from_json(v, |m| f(&ServerMsg::MatchLog(*m))),
        t => Err(format!("unknown server type {t}")),
    }
}

/// The error of a vector's `"error"` name.
///
/// # Errors
/// An unknown name.
pub fn decode_error_of(name: &str) -> Result<DecodeError, JsonError> {
    DecodeError::from_name(name).ok_or_else(|| format!("unknown error name {name}"))
}
