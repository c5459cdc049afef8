//! Steps the standard match many times (for a profiler): a fresh clone of a warmed-up world per
//! tick, like the tick benchmark.
//!
//! Run with `cargo run --release -p kappa-sim --example profile_tick -- genus2`.
use kappa_sim::scenario::{standard_inputs, standard_match};
fn main() {
    let kind = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(kappa_geom::SurfaceKind::Genus2);
    let mut base = standard_match(kind, 1);
    base.step(&standard_inputs(&base));
    let inputs = standard_inputs(&base);
    let rounds: u32 = 50_000;
    let mut times = Vec::with_capacity(rounds as usize);
    let mut n = 0u64;
    for _ in 0..rounds {
        let mut w = base.clone();
        let t = std::time::Instant::now();
        w.step(&inputs);
        times.push(t.elapsed());
        n += w.events().len() as u64;
    }
    times.sort_unstable();
    if std::env::var_os("EVENTS").is_some() {
        let mut w = base.clone();
        for e in w.step(&inputs) {
            println!("{e:?}");
        }
    }
    println!(
        "{kind}: median {:.2} µs/tick, min {:.2}, {:.1} events/tick",
        times[times.len() / 2].as_secs_f64() * 1e6,
        times[0].as_secs_f64() * 1e6,
        n as f64 / f64::from(rounds)
    );
}
