//! The tick cost of the host's spectator delay: a match of 8 house bots (genus 2, waves of
//! rocks, no clients) stepped by `Game::step` as the match task steps it, without a delay and
//! with a 10-s one (a second `World` stepped 600 ticks behind, `game/mirror.rs`), measured in the
//! same run. Criterion prints each line; at the end a line gives the two means and their ratio.
//!
//! Run with (from the repository root; about half a minute)
//! ```text
//! cargo bench -p kappa-server --bench delay
//! ```
//! Method: a sample of `iters` ticks is made of runs of at most [`WINDOW`] consecutive ticks,
//! each of a fresh match (same seed) first stepped [`WARM_TICKS`] untimed (past the delay, so
//! the mirror steps too): both variants time the same stretch of the same match.

use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode};
use kappa_geom::SurfaceKind;
use kappa_server::game::{Game, MatchSettings};
use kappa_server::metrics::Metrics;
use kappa_sim::MatchConfig;

/// Untimed ticks before a run: past the 10-s delay (600 ticks).
const WARM_TICKS: u64 = 700;
/// Timed ticks of one run (ticks 700..1300 of the match).
const WINDOW: u64 = 600;

fn game(delay_seconds: u32) -> Game {
    let settings = MatchSettings {
        id: "bench".into(),
        config: MatchConfig::new(SurfaceKind::Genus2),
        max_players: 8,
        snapshot_rate: 30,
        empty_timeout: Duration::from_secs(3600),
        data_dir: "replays".into(),
        seed: 17,
        bots: 8,
        spectator_delay_seconds: delay_seconds,
    };
    let metrics = Metrics::register(&mut prometheus_client::registry::Registry::default());
    let now = Instant::now();
    let mut g = Game::new(settings, metrics, now);
    for _ in 0..WARM_TICKS {
        g.step(now);
    }
    g
}

/// `iters` ticks with `delay_seconds`, in runs of at most [`WINDOW`] of fresh warmed matches.
fn timed(delay_seconds: u32, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let run = left.min(WINDOW);
        left -= run;
        let mut g = game(delay_seconds);
        let now = Instant::now();
        let t0 = Instant::now();
        for _ in 0..run {
            std::hint::black_box(g.step(now));
        }
        total += t0.elapsed();
    }
    total
}

fn main() {
    let mut c = Criterion::default()
        .sample_size(10)
        .measurement_time(Duration::from_secs(6))
        .warm_up_time(Duration::from_secs(1))
        .configure_from_args();
    let mut means = Vec::new();
    for delay in [0u32, 10] {
        let mut group = c.benchmark_group("match tick, 8 bots, genus 2");
        group.sampling_mode(SamplingMode::Flat);
        let (mut total, mut ticks) = (Duration::ZERO, 0u64);
        group.bench_function(format!("spectator delay {delay} s"), |b| {
            b.iter_custom(|iters| {
                let t = timed(delay, iters);
                total += t;
                ticks += iters;
                t
            });
        });
        group.finish();
        means.push(total.as_secs_f64() * 1e6 / ticks.max(1) as f64);
    }
    println!(
        "mean tick: undelayed {:.1} µs, delayed 10 s {:.1} µs (× {:.2})",
        means[0],
        means[1],
        means[1] / means[0]
    );
    c.final_summary();
}
