//! The `kappa-soak` run, phase by phase: the server, the matches, the bots, sampling until the
//! end of the load, shutdown, replays, then the report's figures, its thresholds, and
//! `report.json` and `chart.svg` in `--out`.

use std::collections::BTreeMap;
use std::time::Duration;

use anyhow::{Context, bail};
use kappa_proto::consts::MAX_PLAYERS_PER_MATCH;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;
use tracing::info;

use super::bots::{self, Fleet, Totals};
use super::replays::{self, Verified};
use super::sampling::{self, scrape, tick_figures};
use super::server::{self, Target, create_match, rss};
use super::{SoakArgs, TICK_CPU_HISTOGRAM, TICK_HISTOGRAM, TICK_MAX, thresholds};
use crate::process::{ServerProcess, panics_in};
use crate::report::{CpuFigures, Report, RssFigures, RunInfo, SamplePoint};

/// Run the soak; the report says whether every threshold passed.
///
/// # Errors
/// When the run itself cannot be carried out (no server binary, the server does not start,
/// matches cannot be created, the output cannot be written).
#[allow(clippy::too_many_lines)]
pub async fn run(args: &SoakArgs) -> anyhow::Result<Report> {
    if args.bots_per_match as usize > MAX_PLAYERS_PER_MATCH {
        bail!("--bots-per-match must be at most {MAX_PLAYERS_PER_MATCH}");
    }
    let warmup = args
        .warmup
        .unwrap_or_else(|| (args.duration / 4).max(Duration::from_secs(15)));
    if args.matches == 0 {
        bail!("--matches must be at least 1");
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("create {}", args.out.display()))?;
    let http = reqwest::Client::builder()
        .timeout(Duration::from_secs(5))
        .build()?;

    // The server.
    // Whole-machine stalls, seen from outside the server: a gap of half a tick period (a
    // stall that long, on top of the ticks' own wake-up jitter and the other matches' work in
    // the same instant, makes ticks start a period late; a 1-ms sleeper at nice 0 on a machine
    // with a core to spare wakes within a millisecond otherwise).
    let probe = crate::process::StallProbe::start(Duration::from_secs_f64(
        0.5 / f64::from(kappa_sim::config::TICKS_PER_SECOND),
    ));
    let Target {
        base,
        mut child,
        bots_nice,
    } = server::start(args, probe.tid).await?;
    let m0 = scrape(&http, &base)
        .await
        .context("GET /metrics before the load")?;

    // The matches.
    let mut matches = Vec::new();
    let max_players = args.bots_per_match.max(1);
    let options = server::match_options(args);
    for i in 0..args.matches as usize {
        matches.push(create_match(&http, &base, args.surface.of(i), max_players, &options).await?);
    }
    info!(matches = matches.len(), "matches created");

    // The bots.
    let t0 = Instant::now();
    let end_at = t0 + args.duration;
    // Hard bound of every bot: the run, the shutdown and a margin.
    let bots_until = end_at + Duration::from_secs(60);
    let stop = CancellationToken::new();
    let Fleet {
        tasks,
        n,
        first_sample,
    } = bots::spawn_all(args, &base, &matches, child.as_ref(), bots_until, &stop).await;

    // Sampling until the end of the run (bounded by end_at).
    let (samples, mut last) =
        sampling::sample(args, &http, &base, &m0, child.as_ref(), t0, end_at).await;
    let measured = t0.elapsed().as_secs_f64();
    if let Some(m) = scrape(&http, &base).await {
        last = m;
    }
    let end_rss = rss(child.as_ref());
    info!(seconds = measured, "load done; stopping");

    // Shutdown: SIGTERM the child (the bots get Kick SHUTTING_DOWN), or stop the bots.
    let (exit_code, sigterm_at) = server::shutdown(child.as_mut()).await?;
    let outcomes = bots::collect(tasks, &stop).await;

    // Replays.
    let Verified {
        seen,
        replays,
        desyncs,
        hashes_checked,
        verify_ok,
    } = replays::verify_all(args, child.as_ref(), &matches, &outcomes).await?;

    // Disconnects, totals.
    let (disconnects, disconnect_examples) =
        bots::disconnects(&outcomes, n, child.is_some(), sigterm_at);
    let Totals {
        bots,
        snapshot_errors,
        stalls,
        jumps,
        max_jump,
        bytes_in,
    } = bots::totals(&outcomes);

    // Figures from the metrics.
    let delta = |name: &str| (last.sum(name) - m0.sum(name)).max(0.0);
    let hist = last
        .histogram(TICK_HISTOGRAM)
        .since(&m0.histogram(TICK_HISTOGRAM));
    let limit = args.max_tick_p99.as_secs_f64();
    let max_gauge = last.has(TICK_MAX).then(|| last.sum(TICK_MAX));
    let cpu_hist = last
        .histogram(TICK_CPU_HISTOGRAM)
        .since(&m0.histogram(TICK_CPU_HISTOGRAM));
    let tick = tick_figures(&hist, &cpu_hist, max_gauge, limit);
    let clients = f64::from(n);
    let bytes_out = delta("kappa_bytes_out_total");
    let per_client = |b: f64| (clients > 0.0 && measured > 0.0).then(|| b / measured / clients);
    let warm = samples
        .iter()
        .find(|p| p.t_s >= warmup.as_secs_f64())
        .and_then(|p| p.rss_bytes);
    let rss_start = samples.first().and_then(|p| p.rss_bytes).or(first_sample);
    let rss_end = end_rss.or_else(|| samples.last().and_then(|p| p.rss_bytes));
    let peak = samples.iter().filter_map(|p| p.rss_bytes).max();
    let growth = match (warm, rss_end) {
        (Some(w), Some(e)) if w > 0 => Some((e as f64 - w as f64) / w as f64 * 100.0),
        _ => None,
    };
    let log = child
        .as_ref()
        .map(ServerProcess::log_text)
        .unwrap_or_default();
    let panic_lines = panics_in(&log);

    let mut report = Report {
        run: RunInfo {
            matches: args.matches,
            bots_per_match: args.bots_per_match,
            spectators: args.spectators,
            surfaces: matches
                .iter()
                .map(|m| m.surface.as_str().to_owned())
                .collect(),
            duration_s: args.duration.as_secs_f64(),
            measured_s: measured,
            warmup_s: warmup.as_secs_f64(),
            server: base.clone(),
            child_server: child.is_some(),
        },
        tick,
        overruns: delta("kappa_tick_overruns_total") as u64,
        host_stalls: {
            let t0 = t0.into_std();
            let seen: Vec<(f64, f64)> = probe
                .stalls()
                .iter()
                .map(|(at, gap)| {
                    let at = at
                        .checked_duration_since(t0)
                        .map_or(-1.0, |d| d.as_secs_f64());
                    (at, gap.as_secs_f64())
                })
                .collect();
            crate::report::HostStalls::from_samples(&samples, &seen)
        },
        snapshots_dropped: delta("kappa_snapshots_dropped_total") as u64,
        bytes_out: bytes_out as u64,
        bytes_per_second_per_client: per_client(bytes_out),
        received_bytes_per_second_per_client: per_client(bytes_in as f64),
        cpu: {
            let mean = |f: fn(&SamplePoint) -> Option<f64>| {
                let v: Vec<f64> = samples.iter().filter_map(f).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            CpuFigures {
                server_cores: mean(|p| p.server_cores),
                soak_cores: mean(|p| p.soak_cores),
                other_cores: mean(|p| p.other_cores),
                other_cores_max: samples
                    .iter()
                    .filter_map(|p| p.other_cores)
                    .reduce(f64::max),
                server_wait_cores: mean(|p| p.server_wait_cores),
                cores: std::thread::available_parallelism().map_or(0, usize::from),
                bots_nice,
            }
        },
        rss: RssFigures {
            start_bytes: rss_start,
            warm_bytes: warm,
            end_bytes: rss_end,
            peak_bytes: peak,
            growth_percent: growth,
        },
        disconnects,
        disconnect_examples,
        protocol_errors: delta("kappa_protocol_errors_total") as u64,
        inputs_late: delta("kappa_inputs_late_total") as u64,
        snapshot_errors,
        stalls,
        jumps,
        max_jump,
        desyncs,
        hashes_checked,
        replays,
        panics: panic_lines.len() as u64,
        panic_lines: panic_lines.into_iter().take(8).collect(),
        server_exit_code: exit_code,
        bots,
        checks: Vec::new(),
        pass: false,
        samples,
    };

    // Thresholds.
    let checks = thresholds::checks(&report, args, verify_ok, &seen, child.is_some());
    report.pass = checks.iter().all(|c| c.pass);
    report.checks = checks;

    let json = serde_json::to_string_pretty(&report)?;
    std::fs::write(args.out.join("report.json"), json)
        .with_context(|| format!("write {}", args.out.join("report.json").display()))?;
    let svg = crate::report::chart_svg(&report, args.max_tick_p99.as_secs_f64() * 1e6);
    std::fs::write(args.out.join("chart.svg"), svg)?;
    // Matches by surface, for the log.
    let mut by_surface: BTreeMap<&str, usize> = BTreeMap::new();
    for m in &matches {
        *by_surface.entry(m.surface.as_str()).or_default() += 1;
    }
    info!(?by_surface, out = %args.out.display(), pass = report.pass, "report written");
    Ok(report)
}
