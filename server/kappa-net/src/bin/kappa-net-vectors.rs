//! Generates the cross-language reference vectors `shared-proto/vectors/net.json`: real matches
//! published by [`Publisher`] and the tables a receiver must assemble from them, plus prediction
//! cases. The TypeScript client (`client/src/net/*.test.ts`) replays the file and must reproduce
//! every table exactly (integers) and every prediction (integers exactly, floats to 1e-9): the
//! proof that the browser decodes exactly what the server means (SPEC §4.2–§6).
//!
//! Run with (from the repository root)
//! ```text
//! cargo run -q -p kappa-net --bin kappa-net-vectors -- shared-proto/vectors/net.json
//! cargo run -q -p kappa-net --bin kappa-net-vectors -- --check shared-proto/vectors/net.json
//! ```
//! Everything is fixed (seeded worlds, built-in bots, a seeded baseline schedule), so the file
//! changes only when the simulation, the publisher or the codec does. `--check` exits non-zero
//! when the file is stale. The generator also replays every step through [`Assembler`] and
//! fails if a table does not come back equal.
//!
//! Per surface: the standard match (8 ships, 48 rocks, 128 bullets; `kappa_sim::scenario`) with
//! the 8 built-in bots playing it for [`SECONDS`] s, a snapshot every [`INTERVAL`] ticks, each a
//! keyframe (the first, [`EARLY_KEYFRAMES`] and every [`KEYFRAME_EVERY`]-th; the early ones take two
//! parts) or a delta against a
//! baseline 1..=[`MAX_LAG`] snapshots old, drawn from a seeded generator.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::process::ExitCode;

use kappa_geom::{Complex, Isometry, Parity, SurfaceKind, c};
use kappa_net::{Assembler, Predictor, Publisher, QPose, RefBody, Reference, Table};
use kappa_proto::json::to_hex;
use kappa_proto::msg::ServerMsg;
use kappa_proto::snapshot::RockSize;
use kappa_sim::PlayerId;
use kappa_sim::bot::Bot;
use kappa_sim::scenario::{standard_match, step_bots};
use serde_json::{Value, json};

const COMMAND: &str =
    "cargo run -q -p kappa-net --bin kappa-net-vectors -- shared-proto/vectors/net.json";
/// Seconds of play per surface.
const SECONDS: u64 = 10;
/// Ticks per snapshot (30 Hz).
const INTERVAL: u64 = 2;
/// A keyframe every this many snapshots (besides the first).
const KEYFRAME_EVERY: usize = 75;
/// Extra keyframes while the standard population is still whole (two parts each).
const EARLY_KEYFRAMES: [usize; 2] = [4, 9];
/// Deltas go against a baseline 1..=MAX_LAG snapshots old.
const MAX_LAG: u64 = 6;
/// The world seed.
const SEED: u64 = 20_251_213;
/// Ticks after the anchor at which prediction cases are evaluated.
const PREDICTION_TICKS: [u64; 5] = [0, 1, 3, 61, 240];

/// A tiny seeded generator (SplitMix64) for the baseline schedule.
struct Mix(u64);

impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

fn size_code(s: RockSize) -> u8 {
    s.to_u8()
}

/// `[id, anchor, qx, qy, h, parity, kind, …]`: kind 0 ship `slot, flags, buttons, ux, uy`;
/// 1 rock `size, speed`; 2 bullet `owner, speed`.
fn entity_row(id: u32, r: &Reference) -> Value {
    let p = r.pose;
    let mut row = vec![
        json!(id),
        json!(r.anchor),
        json!(p.qx),
        json!(p.qy),
        json!(p.h),
        json!(p.parity),
    ];
    match r.body {
        RefBody::Ship {
            slot,
            flags,
            buttons,
            ux,
            uy,
        } => row.extend([
            json!(0),
            json!(slot),
            json!(flags),
            json!(buttons),
            json!(ux),
            json!(uy),
        ]),
        RefBody::Rock { size, speed } => {
            row.extend([json!(1), json!(size_code(size)), json!(speed)]);
        }
        RefBody::Bullet { owner, speed } => row.extend([json!(2), json!(owner), json!(speed)]),
    }
    Value::Array(row)
}

fn players_json(t: &Table) -> Value {
    Value::Array(
        t.players
            .values()
            .map(|p| json!([p.slot, p.lives, p.alive, p.score]))
            .collect(),
    )
}

/// One line of the file: the step's snapshot parts and the table they must give, as the
/// changes from the previous step's table (`full`: from an empty table).
fn step_json(
    table: &Table,
    previous: Option<&Table>,
    baseline: Option<u64>,
    parts: &[Vec<u8>],
) -> Value {
    let empty = Table::default();
    let prev = previous.unwrap_or(&empty);
    let set: Vec<Value> = table
        .entities
        .iter()
        .filter(|(id, r)| prev.entities.get(id) != Some(r))
        .map(|(&id, r)| entity_row(id, r))
        .collect();
    let removed: Vec<u32> = prev
        .entities
        .keys()
        .filter(|id| !table.entities.contains_key(id))
        .copied()
        .collect();
    json!({
        "tick": table.tick,
        "baseline": baseline,
        "parts": parts.iter().map(|p| to_hex(p)).collect::<Vec<_>>(),
        "crc": table.crc,
        "entities": table.entities.len(),
        "full": previous.is_none(),
        "set": set,
        "removed": removed,
        "players": players_json(table),
    })
}

fn prediction_json(p: &Predictor, id: u32, r: &Reference, tick: u64) -> Value {
    let q = p.predict_quantized(r, tick);
    let f = p.predict(r, tick);
    json!({
        "ref": entity_row(id, r),
        "tick": tick,
        "expect": entity_row(id, &q),
        "pose": [f.pose.alpha.re, f.pose.alpha.im, f.pose.beta.re, f.pose.beta.im, f.pose.parity.bit()],
        "velocity": [f.velocity.re, f.velocity.im],
    })
}

/// Synthetic references: a ship with every button combination (both parities, near a side so
/// that reductions happen, at rest and at speed), and fast rocks and bullets.
fn synthetic_refs(p: &Predictor) -> Vec<Reference> {
    let rho = p.surface().chart_circumradius;
    let k = p.surface().kappa;
    let mut out = Vec::new();
    for buttons in 0..16u8 {
        let parity = if buttons % 2 == 0 {
            Parity::Even
        } else {
            Parity::Odd
        };
        let a = c(
            0.93 * rho * if buttons < 8 { 1.0 } else { -0.6 },
            0.11 * rho,
        );
        let pose = p.quantize(Isometry::from_pose(k, a, 0.37 * f64::from(buttons), parity));
        let (ux, uy) = if buttons % 3 == 0 {
            (0, 0)
        } else {
            (
                1400 - 60 * i16::from(buttons),
                -230 + 40 * i16::from(buttons),
            )
        };
        out.push(Reference {
            anchor: 1000,
            pose,
            body: RefBody::Ship {
                slot: buttons,
                flags: buttons & 1,
                buttons,
                ux,
                uy,
            },
        });
    }
    for (i, speed) in [0u16, 1, 700, 2929, 4710, 16_383].into_iter().enumerate() {
        let a = Complex::from_polar(0.97 * rho, 0.9 * i as f64);
        let pose = p.quantize(Isometry::from_pose(k, a, -1.3 * i as f64, Parity::Even));
        let body = if i % 2 == 0 {
            RefBody::Rock {
                size: [RockSize::Small, RockSize::Medium, RockSize::Large][i % 3],
                speed,
            }
        } else {
            RefBody::Bullet {
                owner: i as u8,
                speed,
            }
        };
        out.push(Reference {
            anchor: 2000,
            pose,
            body,
        });
    }
    // Far out in the quantized range: near the corners of the chart square, outside D (reduced
    // on dequantization) but inside the chart of every surface (κ < 0: |a| < 1), and odd bodies.
    for (qx, qy, parity) in [(90_000, 90_000, 0), (-131_071, 5, 1), (0, -131_071, 1)] {
        out.push(Reference {
            anchor: 10,
            pose: QPose {
                qx,
                qy,
                h: 2047,
                parity,
            },
            body: RefBody::Rock {
                size: RockSize::Large,
                speed: 3000,
            },
        });
    }
    out
}

struct MatchOut {
    json: Value,
    problems: Vec<String>,
}

fn play(kind: SurfaceKind) -> MatchOut {
    let mut problems = Vec::new();
    let mut world = standard_match(kind, SEED);
    let mut bots: Vec<Bot> = (0..8)
        .map(|p| Bot::new(PlayerId::new(p).expect("8 < MAX_PLAYERS")))
        .collect();
    let mut publisher = Publisher::new(kind, INTERVAL);
    let mut receiver = Assembler::new(kind, INTERVAL);
    let mut mix = Mix(SEED ^ kind as u64);
    let mut sent: Vec<u64> = Vec::new();
    let mut steps = Vec::new();
    let mut previous: Option<Table> = None;
    let mut multipart = 0usize;
    let mut samples: BTreeMap<u32, Reference> = BTreeMap::new();
    while world.tick() < SECONDS * 60 {
        let buttons = step_bots(&mut world, &mut bots);
        let tick = world.tick();
        if !tick.is_multiple_of(INTERVAL) {
            continue;
        }
        let table = publisher.publish(tick, &world, &buttons);
        let index = sent.len();
        let baseline = if index.is_multiple_of(KEYFRAME_EVERY) || EARLY_KEYFRAMES.contains(&index) {
            None
        } else {
            let lag = 1 + mix.next() % MAX_LAG;
            let i = index.saturating_sub(usize::try_from(lag).unwrap_or(1));
            sent.get(i).copied()
        };
        let hash = tick.is_multiple_of(60).then(|| world.state_hash());
        let input_ack = u32::try_from(tick).unwrap_or(u32::MAX);
        let parts = match publisher.encode(baseline, hash, input_ack) {
            Ok(p) => p,
            Err(e) => {
                problems.push(format!("{kind} tick {tick}: encode: {e}"));
                break;
            }
        };
        if baseline.is_none() && parts.len() > 1 {
            multipart += 1;
        }
        let mut got = None;
        for bytes in &parts {
            match ServerMsg::decode(bytes) {
                Ok(ServerMsg::Snapshot(s)) => match receiver.push(&s) {
                    Ok(t) => got = t,
                    Err(e) => problems.push(format!("{kind} tick {tick}: apply: {e}")),
                },
                other => problems.push(format!("{kind} tick {tick}: decodes to {other:?}")),
            }
        }
        if got.as_deref() != Some(&*table) {
            problems.push(format!("{kind} tick {tick}: assembled table differs"));
        }
        steps.push(step_json(&table, previous.as_ref(), baseline, &parts));
        // Sample references of every kind for the prediction cases: the first ships, rocks and
        // bullets seen at a few moments of the match.
        if index % 150 == 25 {
            let mut n = [0usize; 3];
            for (&id, r) in &table.entities {
                let k = match r.body {
                    RefBody::Ship { .. } => 0,
                    RefBody::Rock { .. } => 1,
                    RefBody::Bullet { .. } => 2,
                };
                if n[k] < 3 {
                    n[k] += 1;
                    samples.insert(id, *r);
                }
            }
        }
        previous = Some(Table::clone(&table));
        sent.push(tick);
    }
    if multipart < 3 {
        problems.push(format!("{kind}: only {multipart} multi-part keyframes"));
    }
    let p = publisher.predictor();
    let mut predictions = Vec::new();
    for (&id, r) in &samples {
        for dt in PREDICTION_TICKS {
            predictions.push(prediction_json(p, id, r, r.anchor + dt));
        }
    }
    for r in synthetic_refs(p) {
        for dt in PREDICTION_TICKS {
            predictions.push(prediction_json(p, 0, &r, r.anchor + dt));
        }
    }
    let json = json!({
        "surface": kind.as_str(),
        "interval": INTERVAL,
        "tickRate": 60,
        "constants": kappa_net::wire_constants(),
        "steps": steps,
        "predictions": predictions,
    });
    MatchOut { json, problems }
}

/// The file: stable, one step or prediction per line.
fn render(matches: &[Value]) -> String {
    let mut s = String::new();
    s.push_str("{\n");
    let _ = writeln!(s, "\"generated_by\": {},", json!(COMMAND));
    let layout = "entity rows: [id, anchor, qx, qy, h, parity, kind, ...]; kind 0 ship: slot, flags, \
                  buttons, ux, uy; 1 rock: size (0 small, 1 medium, 2 large), speed; 2 bullet: owner, \
                  speed. A step's parts (hex) are the snapshot messages of one tick; applied in order \
                  to the tables held (baseline: the tick of the delta's baseline, null for a \
                  keyframe) they give the table whose entities are the previous step's (none if \
                  full) with `set` rows replaced or added and `removed` ids dropped; players \
                  [slot, lives, alive, score]. A prediction: ref predicted at tick gives the \
                  quantized reference expect (anchor = tick) and the float pose [alpha.re, \
                  alpha.im, beta.re, beta.im, parity] and velocity [re, im] (tolerance 1e-9).";
    let _ = writeln!(s, "\"layout\": {},", json!(layout));
    s.push_str("\"matches\": [\n");
    for (mi, m) in matches.iter().enumerate() {
        s.push_str("{\n");
        for key in ["surface", "interval", "tickRate", "constants"] {
            let _ = writeln!(s, "\"{key}\": {},", m[key]);
        }
        for (ki, key) in ["steps", "predictions"].into_iter().enumerate() {
            let _ = writeln!(s, "\"{key}\": [");
            let items = m[key].as_array().map_or(&[][..], Vec::as_slice);
            for (i, item) in items.iter().enumerate() {
                let comma = if i + 1 < items.len() { "," } else { "" };
                let _ = writeln!(s, "{item}{comma}");
            }
            s.push_str(if ki == 0 { "],\n" } else { "]\n" });
        }
        s.push_str(if mi + 1 < matches.len() {
            "},\n"
        } else {
            "}\n"
        });
    }
    s.push_str("]\n}\n");
    s
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let check = args.iter().any(|a| a == "--check");
    let Some(path) = args.iter().find(|a| !a.starts_with("--")).cloned() else {
        eprintln!("usage: kappa-net-vectors [--check] FILE");
        return ExitCode::FAILURE;
    };
    let mut matches = Vec::new();
    let mut problems = Vec::new();
    for kind in SurfaceKind::ALL {
        let m = play(kind);
        matches.push(m.json);
        problems.extend(m.problems);
    }
    if !problems.is_empty() {
        for p in &problems {
            eprintln!("kappa-net-vectors: {p}");
        }
        return ExitCode::FAILURE;
    }
    let text = render(&matches);
    if check {
        match std::fs::read_to_string(&path) {
            Ok(old) if old == text => ExitCode::SUCCESS,
            Ok(_) => {
                eprintln!("kappa-net-vectors: {path} is stale: run `{COMMAND}`");
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!("kappa-net-vectors: {path}: {e}");
                ExitCode::FAILURE
            }
        }
    } else if let Err(e) = std::fs::write(&path, text) {
        eprintln!("kappa-net-vectors: {path}: {e}");
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
