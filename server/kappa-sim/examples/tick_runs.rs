//! The tick benchmark's method without criterion, for quick A/B runs and profilers: 16
//! standard worlds, runs of `RUN` consecutive ticks from fresh clones, median per tick.
//! `cargo run --release -p kappa-sim --example tick_runs -- genus2 [runs] [run length]`
use kappa_geom::SurfaceKind;
use kappa_sim::scenario::{standard_inputs, standard_match};
use std::time::{Duration, Instant};

fn main() {
    let mut args = std::env::args().skip(1);
    let kind: SurfaceKind = args
        .next()
        .map_or(SurfaceKind::Genus2, |s| s.parse().expect("surface"));
    let runs: usize = args.next().map_or(5000, |s| s.parse().expect("runs"));
    let run: usize = args.next().map_or(8, |s| s.parse().expect("run length"));
    let worlds: Vec<_> = (0..16)
        .map(|seed| {
            let mut w = standard_match(kind, seed);
            w.step(&standard_inputs(&w));
            let mut probe = w.clone();
            let inputs: Vec<_> = (0..run)
                .map(|_| {
                    let i = standard_inputs(&probe);
                    probe.step(&i);
                    i
                })
                .collect();
            (w, inputs)
        })
        .collect();
    let mut times: Vec<Vec<Duration>> = vec![Vec::with_capacity(runs); run];
    for r in 0..runs {
        let (w0, inputs) = &worlds[r % worlds.len()];
        let mut w = w0.clone();
        for (i, input) in inputs.iter().enumerate() {
            let t = Instant::now();
            std::hint::black_box(w.step(input).len());
            times[i].push(t.elapsed());
        }
    }
    if std::env::var_os("PER_SEED").is_some() {
        let mut by_seed: Vec<Vec<Duration>> = vec![Vec::new(); worlds.len()];
        for (i, t) in times[run / 2].iter().enumerate() {
            by_seed[i % worlds.len()].push(*t);
        }
        for (seed, v) in by_seed.iter_mut().enumerate() {
            v.sort_unstable();
            let w = &worlds[seed].0;
            println!(
                "seed {seed}: {:.2} µs ({} rocks, {} bullets)",
                v[v.len() / 2].as_secs_f64() * 1e6,
                w.rocks().count(),
                w.bullets().count()
            );
        }
    }
    let mut all: Vec<Duration> = times.iter().flatten().copied().collect();
    all.sort_unstable();
    let med = |v: &mut Vec<Duration>| {
        v.sort_unstable();
        v[v.len() / 2].as_secs_f64() * 1e6
    };
    let per: Vec<String> = times.iter_mut().map(|v| format!("{:.2}", med(v))).collect();
    println!(
        "{kind}: median {:.2} µs; by tick of the run {}",
        all[all.len() / 2].as_secs_f64() * 1e6,
        per.join(" ")
    );
}
