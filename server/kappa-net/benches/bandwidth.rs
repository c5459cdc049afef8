//! Bandwidth of the wire protocol for the standard match (8 ships, 48 rocks, 128 bullets, every
//! entity moving), side by side with a whole-state JSON encoding and a float32 encoding of the
//! same snapshots.
//!
//! Run with `make bench-net` (= `cargo bench -p kappa-net --bench bandwidth`). It prints, per
//! surface: bits per entity in a keyframe, bits per moving entity in a delta, bytes per second
//! per client at 30 Hz, and the same for the baselines, with the ratios.
//!
//! Deltas are against the previous snapshot, as the server sends them to a client that keeps up:
//! over TCP a snapshot handed to the transport arrives before the next one, so it is a baseline
//! without waiting for the client's Ack. The last column models a client whose baseline is its
//! acknowledgement over a 100 ms round trip instead (3 snapshots old): what a client that falls
//! behind costs, and what every WebTransport client costs (its baseline is always an
//! acknowledged snapshot, SPEC §4.2).
//!
//! Then, per surface, both columns split by round phase (the match is PvP: rounds end and a
//! results phase, in which the field drifts on, follows), and for each phase and column the
//! breakdown of `breakdown/mod.rs`: bits per delta by section, mode, new or re-issued entity and
//! field — where the bits go.

mod breakdown;

use breakdown::Breakdown;
use kappa_geom::SurfaceKind;
use kappa_geom::{Isometry, Parity, c};
use kappa_net::Publisher;
use kappa_sim::config::{BULLET_SPEED, ROCK_SPEED};
use kappa_sim::scenario::{
    STANDARD_BULLETS, STANDARD_ROCKS, held_by_slot, standard_inputs, standard_match, step_bots,
};
use kappa_sim::{EntityKind, PlayerId, RockSize, World};

const SECONDS: u64 = 20;
const INTERVAL: u64 = 2; // 30 Hz
const ACK_LAG: usize = 3; // 100 ms at 30 Hz, for the last column

/// Colyseus-like float32 state: id u32, kind u8, x, y, angle f32 (17 bytes per entity).
fn float32_bytes(world: &World) -> usize {
    let mut out = Vec::new();
    for e in world.entities() {
        out.extend_from_slice(&e.id.0.to_le_bytes());
        out.push(match e.kind {
            EntityKind::Ship => 0,
            EntityKind::Rock(_) => 1,
            EntityKind::Bullet => 2,
        });
        let a = e.pose.position();
        for v in [a.re as f32, a.im as f32, e.pose.heading() as f32] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out.len()
}

/// Whole-state JSON, as a naive server would send it.
fn json_bytes(world: &World) -> usize {
    let entities: Vec<serde_json::Value> = world
        .entities()
        .map(|e| {
            let a = e.pose.position();
            serde_json::json!({
                "id": e.id.0,
                "kind": match e.kind { EntityKind::Ship => "ship", EntityKind::Rock(_) => "rock", EntityKind::Bullet => "bullet" },
                "x": a.re as f32, "y": a.im as f32, "angle": e.pose.heading() as f32,
                "mirrored": e.pose.parity.is_odd(),
            })
        })
        .collect();
    serde_json::to_vec(&serde_json::json!({ "tick": world.tick(), "entities": entities }))
        .map(|v| v.len())
        .unwrap_or(0)
}

/// Keep the load standard: top the rocks up to 48 and the bullets up to 128 (at fresh random
/// places), and bring back players who ran out of lives.
fn keep_standard(world: &mut World, seed: &mut u64) {
    let mut rnd = || {
        *seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let s = world.surface();
    let k = s.kappa;
    let rho = s.chart_circumradius;
    let rocks = world.rocks().count();
    for i in rocks..STANDARD_ROCKS {
        let z = loop {
            let z = c(rho * (2.0 * rnd() - 1.0), rho * (2.0 * rnd() - 1.0));
            if s.contains(z) {
                break z;
            }
        };
        let pose = Isometry::from_pose(k, z, core::f64::consts::TAU * rnd(), Parity::Even);
        world.spawn_rock(RockSize::ALL[i % 3], pose, c(ROCK_SPEED, 0.0));
    }
    // Bullets: the ships fire continuously; top up to 16 per ship (128) with bullets in flight
    // at random places, as the standard scenario starts.
    let bullets = world.bullets().count();
    for i in bullets..STANDARD_BULLETS {
        let z = loop {
            let z = c(rho * (2.0 * rnd() - 1.0), rho * (2.0 * rnd() - 1.0));
            if s.contains(z) {
                break z;
            }
        };
        let owner = PlayerId::new((i % 8) as u8).expect("< 16");
        let pose = Isometry::from_pose(k, z, core::f64::consts::TAU * rnd(), Parity::Even);
        let _ = world.spawn_bullet(owner, pose, c(BULLET_SPEED, 0.0), 0.5 + 2.9 * rnd());
    }
    let out: Vec<_> = world
        .players()
        .filter(|p| p.ship.is_none() && p.lives == 0)
        .map(|p| p.id)
        .collect();
    for p in out {
        let _ = world.leave(p);
        let _ = world.join(p);
    }
}

fn kind_index(kind: EntityKind) -> usize {
    match kind {
        EntityKind::Ship => 0,
        EntityKind::Rock(_) => 1,
        EntityKind::Bullet => 2,
    }
}

fn main() {
    println!(
        "{:<9} {:>9} {:>9} {:>10} {:>11} | {:>10} {:>11} | {:>10} {:>11} | {:>7} {:>7} {:>6}",
        "surface",
        "entities",
        "key b/e",
        "delta b/e",
        "kbit/s/cl",
        "f32 b/e",
        "f32 kbit/s",
        "json b/e",
        "json kbit/s",
        "vs f32",
        "vs json",
        "parts"
    );
    let mut lag_notes = Vec::new();
    for kind in SurfaceKind::ALL {
        let mut world = standard_match(kind, 1);
        let mut seed = 0x1234_5678_u64;
        let mut publisher = Publisher::new(kind, INTERVAL);
        let mut acked: Vec<u64> = Vec::new();
        let (mut key_bits, mut key_entities) = (0u64, 0u64);
        let (mut delta_bytes, mut deltas, mut entity_snapshots) = (0u64, 0u64, 0u64);
        let (mut f32_total, mut json_total) = (0u64, 0u64);
        let mut max_parts = 0;
        let mut max_delta = 0usize;
        let mut lagged_bytes = 0u64;
        // By round phase: 0 playing, 1 results.
        let mut fresh: [Breakdown; 2] = Default::default();
        let mut lagged: [Breakdown; 2] = Default::default();
        // Bytes and deltas by round phase (0 playing, 1 results), for each column.
        let mut by_phase = [[(0u64, 0u64); 2]; 2];
        // By phase: ships, rocks, bullets born in the game's step, then topped up by the bench.
        let mut births = [[0u64; 6]; 2];
        let mut phase_ticks = [0u64; 2];
        for _ in 0..SECONDS * 60 {
            let inputs = standard_inputs(&world);
            let buttons = held_by_slot(&inputs);
            let step_phase = usize::from(world.round().phase.code());
            let first_new = world.entities().map(|e| e.id.0 + 1).max().unwrap_or(0);
            world.step(&inputs);
            // New entities of the game (fired bullets, split rocks, respawned ships), then the
            // bench's own top-ups at random places.
            for e in world.entities().filter(|e| e.id.0 >= first_new) {
                births[step_phase][kind_index(e.kind)] += 1;
            }
            let first_top_up = world.entities().map(|e| e.id.0 + 1).max().unwrap_or(0);
            keep_standard(&mut world, &mut seed);
            for e in world.entities().filter(|e| e.id.0 >= first_top_up) {
                births[step_phase][3 + kind_index(e.kind)] += 1;
            }
            phase_ticks[step_phase] += 1;
            let tick = world.tick();
            if !tick.is_multiple_of(INTERVAL) {
                continue;
            }
            publisher.publish(tick, &world, &buttons);
            let phase = usize::from(world.round().phase.code());
            let n = world.entities().count() as u64;
            if acked.len() >= ACK_LAG {
                let base = acked[acked.len() - ACK_LAG];
                let parts = publisher.encode(Some(base), None, 0).expect("encodes");
                lagged_bytes += parts.iter().map(Vec::len).sum::<usize>() as u64;
                lagged[phase].add(&parts, publisher.table_at(base).expect("held"));
                let b = &mut by_phase[1][phase];
                *b = (
                    b.0 + parts.iter().map(Vec::len).sum::<usize>() as u64,
                    b.1 + 1,
                );
            }
            if acked.is_empty() {
                let parts = publisher.encode(None, None, 0).expect("encodes");
                max_parts = max_parts.max(parts.len());
                key_bits += 8 * parts.iter().map(Vec::len).sum::<usize>() as u64;
                key_entities += n;
            } else {
                let base = acked[acked.len() - 1];
                let parts = publisher.encode(Some(base), None, 0).expect("encodes");
                max_parts = max_parts.max(parts.len());
                fresh[phase].add(&parts, publisher.table_at(base).expect("held"));
                let b: usize = parts.iter().map(Vec::len).sum();
                max_delta = max_delta.max(b);
                delta_bytes += b as u64;
                let f = &mut by_phase[0][phase];
                *f = (f.0 + b as u64, f.1 + 1);
                deltas += 1;
                entity_snapshots += n;
            }
            f32_total += float32_bytes(&world) as u64;
            json_total += json_bytes(&world) as u64;
            acked.push(tick);
        }
        // Also one keyframe of the final, fully loaded world.
        let parts = publisher.encode(None, None, 0).expect("encodes");
        let n = world.entities().count() as u64;
        let final_key_bits = 8 * parts.iter().map(Vec::len).sum::<usize>() as u64;
        let snapshots = (SECONDS * 60 / INTERVAL) as f64;
        let per_second = 60.0 / INTERVAL as f64;
        let delta_kbit = delta_bytes as f64 * 8.0 / deltas as f64 * per_second / 1000.0;
        let f32_kbit = f32_total as f64 * 8.0 / snapshots * per_second / 1000.0;
        let json_kbit = json_total as f64 * 8.0 / snapshots * per_second / 1000.0;
        let key_per_entity = (key_bits + final_key_bits) as f64 / (key_entities + n) as f64;
        let delta_per_entity = delta_bytes as f64 * 8.0 / entity_snapshots as f64;
        let avg_entities = entity_snapshots as f64 / deltas as f64;
        println!(
            "{:<9} {:>9.1} {:>9.1} {:>10.2} {:>11.1} | {:>10.1} {:>11.1} | {:>10.1} {:>11.1} | {:>6.1}x {:>6.1}x {:>6}",
            kind.as_str(),
            avg_entities,
            key_per_entity,
            delta_per_entity,
            delta_kbit,
            f32_total as f64 * 8.0 / (snapshots * avg_entities),
            f32_kbit,
            json_total as f64 * 8.0 / (snapshots * avg_entities),
            json_kbit,
            f32_kbit / delta_kbit,
            json_kbit / delta_kbit,
            max_parts,
        );
        lag_notes.push(format!(
            "{}: {:.1} kbit/s per client with the 100 ms-acknowledgement baseline",
            kind.as_str(),
            lagged_bytes as f64 * 8.0 / (deltas as f64 - ACK_LAG as f64 + 1.0) * per_second
                / 1000.0
        ));
        println!(
            "          largest delta {max_delta} B; final keyframe {} B in {} part(s) for {n} entities; references re-issued {:.1}/s",
            final_key_bits / 8,
            parts.len(),
            publisher.reissued as f64 / SECONDS as f64
        );
        let kbit =
            |(bytes, n): (u64, u64)| bytes as f64 * 8.0 / n.max(1) as f64 * per_second / 1000.0;
        println!(
            "  results phase: {:.0}% of the deltas; kbit/s playing / results: previous snapshot {:.1} / {:.1}, 100 ms acknowledgement {:.1} / {:.1}",
            100.0 * by_phase[0][1].1 as f64 / deltas as f64,
            kbit(by_phase[0][0]),
            kbit(by_phase[0][1]),
            kbit(by_phase[1][0]),
            kbit(by_phase[1][1]),
        );
        for (phase, name) in ["playing", "results"].into_iter().enumerate() {
            let per_s = |n: u64| n as f64 * 60.0 / phase_ticks[phase].max(1) as f64;
            let b = births[phase];
            println!(
                "  {name}: new entities per second — the game's: ships {:.1}, rocks (splits) {:.1}, bullets (fired) {:.1}; the bench's top-ups at random places: rocks {:.1}, bullets {:.1}",
                per_s(b[0]),
                per_s(b[1]),
                per_s(b[2]),
                per_s(b[4]),
                per_s(b[5]),
            );
            fresh[phase].print(
                &format!("{name}: delta against the previous snapshot"),
                per_second,
            );
            lagged[phase].print(
                &format!("{name}: delta against the 100 ms acknowledgement (3 snapshots old)"),
                per_second,
            );
        }
    }
    for n in lag_notes {
        println!("{n}");
    }
    println!();
    println!(
        "A match as the game plays it: 8 bots (kappa-sim's Bot, as the server runs them), PvP with friendly fire, no top-ups, {BOT_SECONDS} s:"
    );
    for kind in SurfaceKind::ALL {
        bot_match(kind);
    }
    println!(
        "b/e = bits per entity; delta b/e is averaged over every entity present, moving or not (all move here)."
    );
}

const BOT_SECONDS: u64 = 60;

/// The same two columns for a bot match: kbit/s per client, by round phase, with the breakdown
/// of the 100 ms-acknowledgement column in play.
fn bot_match(kind: SurfaceKind) {
    let (mut world, mut bots) = kappa_sim::scenario::bot_match(kind, 7);
    let mut publisher = Publisher::new(kind, INTERVAL);
    let mut acked: Vec<u64> = Vec::new();
    let mut by_phase = [[(0u64, 0u64); 2]; 2];
    let mut lagged_playing = Breakdown::default();
    let mut entities = 0u64;
    for _ in 0..BOT_SECONDS * 60 {
        let buttons = step_bots(&mut world, &mut bots);
        let tick = world.tick();
        if !tick.is_multiple_of(INTERVAL) {
            continue;
        }
        publisher.publish(tick, &world, &buttons);
        let phase = usize::from(world.round().phase.code());
        for (column, lag) in [1, ACK_LAG].into_iter().enumerate() {
            if acked.len() < lag {
                continue;
            }
            let base = acked[acked.len() - lag];
            let parts = publisher.encode(Some(base), None, 0).expect("encodes");
            let b = &mut by_phase[column][phase];
            *b = (
                b.0 + parts.iter().map(Vec::len).sum::<usize>() as u64,
                b.1 + 1,
            );
            if column == 1 && phase == 0 {
                lagged_playing.add(&parts, publisher.table_at(base).expect("held"));
            }
        }
        entities += world.entities().count() as u64;
        acked.push(tick);
    }
    let per_second = 60.0 / INTERVAL as f64;
    let kbit = |(bytes, n): (u64, u64)| bytes as f64 * 8.0 / n.max(1) as f64 * per_second / 1000.0;
    let all = |c: usize| {
        let [a, b] = by_phase[c];
        kbit((a.0 + b.0, a.1 + b.1))
    };
    let snapshots = by_phase[0][0].1 + by_phase[0][1].1;
    println!(
        "{:<9} {:.1} entities; kbit/s per client: previous snapshot {:.1} (playing {:.1}, results {:.1}), 100 ms acknowledgement {:.1} (playing {:.1}, results {:.1}); results phase {:.0}% of the deltas",
        kind.as_str(),
        entities as f64 / snapshots.max(1) as f64,
        all(0),
        kbit(by_phase[0][0]),
        kbit(by_phase[0][1]),
        all(1),
        kbit(by_phase[1][0]),
        kbit(by_phase[1][1]),
        100.0 * by_phase[0][1].1 as f64 / snapshots.max(1) as f64,
    );
    lagged_playing.print(
        "bots, playing: delta against the 100 ms acknowledgement",
        per_second,
    );
}
