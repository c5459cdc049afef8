//! The server's figures while the load runs: `/metrics` scrapes ([`scrape`]), the sampling
//! loop (tick-time quantiles per interval, counters, RSS, where the CPU went) and the tick
//! figures between two scrapes.

use std::time::Duration;

use tokio::time::Instant;
use tracing::warn;

use super::server::rss;
use super::{SoakArgs, TICK_CPU_HISTOGRAM, TICK_HISTOGRAM};
use crate::process::ServerProcess;
use crate::prom::{Buckets, Scrape};
use crate::report::{SamplePoint, TickFigures};

pub(super) async fn scrape(client: &reqwest::Client, base: &str) -> Option<Scrape> {
    let r = client.get(format!("{base}/metrics")).send().await.ok()?;
    if !r.status().is_success() {
        return None;
    }
    Some(Scrape::parse(&r.text().await.ok()?))
}

/// Sample `/metrics`, the server's RSS and the machine's CPU every `--sample-every` from `t0`
/// until `end_at`; `m0` is the scrape before the load. The samples, and the last scrape.
pub(super) async fn sample(
    args: &SoakArgs,
    http: &reqwest::Client,
    base: &str,
    m0: &Scrape,
    child: Option<&ServerProcess>,
    t0: Instant,
    end_at: Instant,
) -> (Vec<SamplePoint>, Scrape) {
    let mut samples: Vec<SamplePoint> = Vec::new();
    let mut prev = m0.histogram(TICK_HISTOGRAM);
    let mut prev_cpu = m0.histogram(TICK_CPU_HISTOGRAM);
    let mut last = m0.clone();
    let mut next = Instant::now();
    let me = std::process::id();
    let cpu_now = || {
        (
            child.and_then(ServerProcess::cpu_seconds),
            crate::process::cpu_seconds(me),
            crate::process::host_busy_seconds(),
            std::time::Instant::now(),
            child.and_then(ServerProcess::runqueue_wait_seconds),
            crate::process::host_steal_seconds(),
        )
    };
    let mut cpu_prev = cpu_now();
    loop {
        next += args.sample_every.max(Duration::from_millis(100));
        let now = Instant::now();
        if now >= end_at {
            break;
        }
        tokio::time::sleep_until(next.min(end_at)).await;
        let Some(m) = scrape(http, base).await else {
            warn!("a /metrics scrape failed");
            continue;
        };
        let h = m.histogram(TICK_HISTOGRAM);
        let d = h.since(&prev);
        let hc = m.histogram(TICK_CPU_HISTOGRAM);
        let dc = hc.since(&prev_cpu);
        prev_cpu = hc;
        let cpu = cpu_now();
        let dt = cpu.3.duration_since(cpu_prev.3).as_secs_f64().max(1e-3);
        let rate = |a: Option<f64>, b: Option<f64>| Some(((a? - b?) / dt).max(0.0));
        let server_cores = rate(cpu.0, cpu_prev.0);
        let soak_cores = rate(cpu.1, cpu_prev.1);
        let other_cores = rate(cpu.2, cpu_prev.2)
            .map(|host| (host - server_cores.unwrap_or(0.0) - soak_cores.unwrap_or(0.0)).max(0.0));
        let server_wait_cores = rate(cpu.4, cpu_prev.4);
        let steal_s = cpu.5.zip(cpu_prev.5).map(|(a, b)| (a - b).max(0.0));
        cpu_prev = cpu;
        samples.push(SamplePoint {
            server_wait_cores,
            steal_s,
            server_cores,
            soak_cores,
            other_cores,
            t_s: t0.elapsed().as_secs_f64(),
            rss_bytes: rss(child),
            tick_p50_us: d.quantile(0.5).map(|v| v * 1e6),
            tick_p99_us: d.quantile(0.99).map(|v| v * 1e6),
            tick_cpu_p99_us: dc.quantile(0.99).map(|v| v * 1e6),
            ticks: d.buckets.last().map_or(0.0, |&(_, c)| c),
            overruns: m.sum("kappa_tick_overruns_total") - m0.sum("kappa_tick_overruns_total"),
            bytes_out: m.sum("kappa_bytes_out_total") - m0.sum("kappa_bytes_out_total"),
            snapshots_dropped: m.sum("kappa_snapshots_dropped_total")
                - m0.sum("kappa_snapshots_dropped_total"),
            inputs_late: m.sum("kappa_inputs_late_total") - m0.sum("kappa_inputs_late_total"),
        });
        prev = h;
        last = m;
    }
    (samples, last)
}

/// The tick figures between two scrapes.
pub(super) fn tick_figures(
    h: &Buckets,
    cpu: &Buckets,
    max_gauge: Option<f64>,
    limit: f64,
) -> TickFigures {
    let us = |v: f64| v * 1e6;
    let count = h.buckets.last().map_or(0.0, |&(_, c)| c);
    TickFigures {
        count: count as u64,
        p50_us: h.quantile(0.5).map(us),
        p99_us: h.quantile(0.99).map(us),
        max_us: max_gauge
            .filter(|m| *m > 0.0)
            .or_else(|| h.max_bound())
            .map(us),
        mean_us: (count > 0.0).then(|| us(h.sum / count)),
        within_limit: h.fraction_at_most(limit),
        cpu_p50_us: cpu.quantile(0.5).map(us),
        cpu_p99_us: cpu.quantile(0.99).map(us),
        cpu_max_bound_us: cpu.max_bound().map(us),
    }
}
