//! Tick time of the standard match (8 ships, 48 rocks, 128 bullets, PvP and friendly fire on)
//! on each surface: the broad phase against the naive all-pairs × all-images baseline, measured
//! in the same run.
//!
//! Run with (from the repository root; about a minute)
//! ```text
//! cargo bench -p kappa-sim --bench tick
//! ```
//! Method: a sample takes a fresh clone of one of 16 standard worlds (different seeds, one
//! warm-up tick each; the clone is not timed) and steps it [`RUN`] consecutive ticks, as a
//! server steps its match; the inputs (every ship turns, thrusts and fires) are built before
//! the clock starts. Criterion prints each line; at the end a table gives the median tick of
//! both methods side by side and their ratio.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::Criterion;
use kappa_geom::SurfaceKind;
use kappa_sim::scenario::{standard_inputs, standard_match};
use kappa_sim::{CollisionMode, Input, World};

/// Worlds per surface (different seeds, so the bench is not one lucky layout).
const SNAPSHOTS: u64 = 16;
/// Consecutive ticks per clone (the population stays near the standard one).
const RUN: usize = 8;

struct Snapshot {
    world: World,
    /// The inputs of the next RUN ticks.
    inputs: Vec<Vec<Input>>,
}

fn snapshots(kind: SurfaceKind, mode: CollisionMode) -> Vec<Snapshot> {
    (0..SNAPSHOTS)
        .map(|seed| {
            let mut world = standard_match(kind, seed);
            world.set_collision_mode(mode);
            // One warm-up step sizes the scratch buffers (clones keep their capacity).
            world.step(&standard_inputs(&world));
            let mut probe = world.clone();
            let inputs = (0..RUN)
                .map(|_| {
                    let i = standard_inputs(&probe);
                    probe.step(&i);
                    i
                })
                .collect();
            Snapshot { world, inputs }
        })
        .collect()
}

/// Step `ticks` ticks in runs of RUN from fresh clones; return the time of each tick.
fn tick_times(snaps: &[Snapshot], ticks: usize) -> Vec<Duration> {
    let mut times = Vec::with_capacity(ticks);
    let mut i = 0;
    while times.len() < ticks {
        let s = &snaps[i % snaps.len()];
        i += 1;
        let mut w = s.world.clone();
        for inputs in s.inputs.iter().take(ticks - times.len()) {
            let t = Instant::now();
            black_box(w.step(inputs).len());
            times.push(t.elapsed());
        }
    }
    times
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort_unstable();
    v[v.len() / 2]
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let mut table = Vec::new();
    for kind in SurfaceKind::ALL {
        let broad = snapshots(kind, CollisionMode::BroadPhase);
        let naive = snapshots(kind, CollisionMode::Naive);
        {
            let mut g = c.benchmark_group(format!("tick/{kind}"));
            for (name, snaps) in [("broad phase", &broad), ("naive", &naive)] {
                if name == "naive" {
                    g.sample_size(10);
                }
                g.bench_function(name, |b| {
                    b.iter_custom(|iters| tick_times(snaps, iters as usize).into_iter().sum())
                });
            }
            g.finish();
        }
        let b = median(tick_times(&broad, 40 * RUN * SNAPSHOTS as usize));
        let n = median(tick_times(&naive, RUN * 8));
        table.push((kind, b, n));
    }
    c.final_summary();
    println!();
    println!("standard match (8 ships, 48 rocks, 128 bullets), median tick, same run:");
    println!("| surface | broad phase µs | naive µs | ratio |");
    println!("|---|---|---|---|");
    for (kind, b, n) in table {
        println!(
            "| {kind} | {:.2} | {:.1} | {:.0}× |",
            b.as_secs_f64() * 1e6,
            n.as_secs_f64() * 1e6,
            n.as_secs_f64() / b.as_secs_f64()
        );
    }
}
