//! The `kappa-soak` run: start `kappa-server` as a child on 127.0.0.1 (or target `--server`),
//! create the matches over HTTP, connect the bots, sample `/metrics` and the server's RSS while
//! the load runs for a bounded time, SIGTERM the server (it must drain, write every replay and
//! exit 0), re-run every replay offline against the hashes the bots saw, and check thresholds.
//!
//! `anyhow` is used here: this is the edge where a failure ends the run and is shown to a person.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, bail};
use kappa_geom::SurfaceKind;
use kappa_proto::consts::{KICK_SHUTTING_DOWN, MAX_PLAYERS_PER_MATCH};
use kappa_proto::msg::Role;
use kappa_sim::Replay;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;
use tracing::{info, warn};

use crate::client::{Bot, BotConfig, BotStats, End};
use crate::process::{ServerOptions, ServerProcess, find_server_binary, list_replays, panics_in};
use crate::prom::{Buckets, Scrape};
use crate::report::{
    BotTotals, Check, CpuFigures, ReplayFigures, Report, RssFigures, RunInfo, SamplePoint,
    TickFigures,
};
use crate::verify::{SeenHashes, verify};

/// The server's tick-time histogram.
pub const TICK_HISTOGRAM: &str = "kappa_tick_seconds";
/// The server's tick CPU-time histogram (older servers lack it).
pub const TICK_CPU_HISTOGRAM: &str = "kappa_tick_cpu_seconds";
/// The server's longest tick (a gauge; older servers lack it).
pub const TICK_MAX: &str = "kappa_tick_max_seconds";

/// Parse `500ms`, `60s`, `10m`, `1h` or a plain number of seconds.
///
/// # Errors
/// A text that is none of these.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let s = s.trim();
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix("us") {
        (n, 1e-6)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = s.strip_suffix('m') {
        (n, 60.0)
    } else if let Some(n) = s.strip_suffix('h') {
        (n, 3600.0)
    } else {
        (s, 1.0)
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("not a duration: {s:?} (e.g. 500ms, 60s, 10m)"))?;
    if !(v >= 0.0) || !v.is_finite() {
        return Err(format!("not a duration: {s:?}"));
    }
    Ok(Duration::from_secs_f64(v * scale))
}

/// Which surfaces the matches are played on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SurfaceChoice {
    /// κ = 0.
    Torus,
    /// κ = +1.
    Elliptic,
    /// κ = −1.
    Genus2,
    /// Round robin over the three.
    All,
}

impl SurfaceChoice {
    /// The surface of match `i`.
    #[must_use]
    pub fn of(self, i: usize) -> SurfaceKind {
        match self {
            Self::Torus => SurfaceKind::Torus,
            Self::Elliptic => SurfaceKind::Elliptic,
            Self::Genus2 => SurfaceKind::Genus2,
            Self::All => SurfaceKind::ALL[i % 3],
        }
    }
}

/// `kappa-soak` options (`kappa-soak --help`). Every threshold is a flag with its default.
#[derive(Clone, Debug, clap::Parser)]
#[command(
    name = "kappa-soak",
    version,
    about = "Bounded load and soak test of kappa-server with headless bots; writes report.json and chart.svg, exits 1 when a threshold fails."
)]
pub struct SoakArgs {
    /// Matches to create.
    #[arg(long, default_value_t = 3)]
    pub matches: u32,
    /// Player bots per match (1..=16).
    #[arg(long, default_value_t = 4)]
    pub bots_per_match: u32,
    /// Spectator bots in all (spread over the matches).
    #[arg(long, default_value_t = 0)]
    pub spectators: u32,
    /// How long the load runs (e.g. 60s, 10m).
    #[arg(long, default_value = "60s", value_parser = parse_duration)]
    pub duration: Duration,
    /// Surface of the matches (all: round robin).
    #[arg(long, value_enum, default_value_t = SurfaceChoice::All)]
    pub surface: SurfaceChoice,
    /// Target a running server (e.g. http://127.0.0.1:8080) instead of starting one. Then RSS,
    /// SIGTERM and the panic scan are skipped, and desyncs are checked only with --replay-dir.
    #[arg(long)]
    pub server: Option<String>,
    /// The kappa-server binary (default: next to kappa-soak in target/).
    #[arg(long)]
    pub server_bin: Option<PathBuf>,
    /// Extra arguments for the child server (repeat: --server-arg=--snapshot-rate --server-arg=20).
    #[arg(long = "server-arg", allow_hyphen_values = true)]
    pub server_args: Vec<String>,
    /// With --server: the server's replay directory (shared volume); its matches' replays appear
    /// there once they end (when empty, after the server's --empty-match-timeout).
    #[arg(long)]
    pub replay_dir: Option<PathBuf>,
    /// With --server and --replay-dir: how long to wait for the replays.
    #[arg(long, default_value = "90s", value_parser = parse_duration)]
    pub replay_wait: Duration,
    /// Where report.json, chart.svg and server.log go.
    #[arg(long, default_value = "target/soak")]
    pub out: PathBuf,
    /// Nice value for kappa-soak's own threads (the bots) once the child server runs (0: leave
    /// them as they are). The load generator shares the machine with the server it measures;
    /// at the default the scheduler runs the server first, as a machine of its own would.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(i32).range(0..=19))]
    pub bots_nice: i32,
    /// Time excluded from the RSS growth (allocator arenas, snapshot histories and per-client
    /// buffers filling up as the waves grow). Default: a quarter of --duration, at least 15 s
    /// (a 25-match run plateaus after ~2.5 minutes).
    #[arg(long, value_parser = parse_duration)]
    pub warmup: Option<Duration>,
    /// Interval of the /metrics and RSS samples.
    #[arg(long, default_value = "1s", value_parser = parse_duration)]
    pub sample_every: Duration,
    /// Lives per player in the created matches (1..=9).
    #[arg(long, default_value_t = 9)]
    pub lives: u8,
    /// Inputs go for the estimated server tick plus this many ticks.
    #[arg(long, default_value_t = crate::client::DEFAULT_LEAD_TICKS)]
    pub lead_ticks: u32,
    /// A bot counts a stall after this long without a snapshot.
    #[arg(long, default_value = "1s", value_parser = parse_duration)]
    pub stall_after: Duration,
    /// A reference farther than this from the previous one's prediction is a jump, units.
    #[arg(long, default_value_t = crate::checks::DEFAULT_JUMP_BOUND)]
    pub jump_bound: f64,
    /// Interval between two bot connections (spreads the join burst).
    #[arg(long, default_value = "5ms", value_parser = parse_duration)]
    pub connect_every: Duration,

    /// Only redraw `chart.svg` in --out from an existing report.json (no run).
    #[arg(long)]
    pub render_chart: Option<PathBuf>,

    /// Threshold: tick-time p99 (all matches, whole run).
    #[arg(long, default_value = "2ms", value_parser = parse_duration)]
    pub max_tick_p99: Duration,
    /// Threshold: ticks started more than a period late, outside the sample intervals in which
    /// the machine stalled (the stall probe, or `steal` ≥ 20 ms; the report gives both counts).
    #[arg(long, default_value_t = 0)]
    pub max_overruns: u64,
    /// Threshold: desyncs (hashes that differ from the offline replay).
    #[arg(long, default_value_t = 0)]
    pub max_desyncs: u64,
    /// Threshold: server RSS growth from the end of the warm-up to the end, percent.
    #[arg(long, default_value_t = 5.0)]
    pub max_rss_growth: f64,
    /// Threshold: panics in the server log.
    #[arg(long, default_value_t = 0)]
    pub max_panics: u64,
    /// Threshold: unexpected disconnects (and failed connections).
    #[arg(long, default_value_t = 0)]
    pub max_disconnects: u64,
    /// Threshold: protocol errors answered by the server.
    #[arg(long, default_value_t = 0)]
    pub max_protocol_errors: u64,
    /// Threshold: snapshots that did not decode or apply at a bot.
    #[arg(long, default_value_t = 0)]
    pub max_snapshot_errors: u64,
    /// Threshold: stalled streams.
    #[arg(long, default_value_t = 0)]
    pub max_stalls: u64,
    /// Threshold: entity jumps.
    #[arg(long, default_value_t = 0)]
    pub max_jumps: u64,
}

/// One bot's outcome.
#[derive(Debug)]
struct Outcome {
    match_index: usize,
    name: String,
    role: Role,
    connect_error: Option<String>,
    end: Option<End>,
    ended_at: Option<Instant>,
    stats: BotStats,
    hashes: Vec<(u64, u64)>,
    score: u64,
}

/// A created match.
#[derive(Clone, Debug)]
struct Created {
    id: String,
    surface: SurfaceKind,
}

async fn scrape(client: &reqwest::Client, base: &str) -> Option<Scrape> {
    let r = client.get(format!("{base}/metrics")).send().await.ok()?;
    if !r.status().is_success() {
        return None;
    }
    Some(Scrape::parse(&r.text().await.ok()?))
}

async fn create_match(
    client: &reqwest::Client,
    base: &str,
    surface: SurfaceKind,
    max_players: u32,
    lives: u8,
) -> anyhow::Result<Created> {
    let body = serde_json::json!({
        "surface": surface.as_str(),
        "max_players": max_players,
        "options": { "lives": lives },
    });
    let r = client
        .post(format!("{base}/api/matches"))
        .json(&body)
        .send()
        .await
        .context("POST /api/matches")?;
    let status = r.status();
    let text = r.text().await.unwrap_or_default();
    if status.as_u16() != 201 {
        bail!("POST /api/matches: HTTP {status}: {text}");
    }
    let v: serde_json::Value = serde_json::from_str(&text).context("match JSON")?;
    let id = v["id"].as_str().context("match id")?.to_owned();
    Ok(Created { id, surface })
}

async fn bot_task(
    match_index: usize,
    config: BotConfig,
    until: Instant,
    stop: CancellationToken,
) -> Outcome {
    let name = config.name.clone();
    let role = config.role;
    match Bot::connect(config).await {
        Err(e) => Outcome {
            match_index,
            name,
            role,
            connect_error: Some(e.to_string()),
            end: None,
            ended_at: None,
            stats: BotStats::default(),
            hashes: Vec::new(),
            score: 0,
        },
        Ok(mut bot) => {
            let end = bot.run(until, &stop).await;
            let ended_at = bot.ended.as_ref().map(|(_, at)| *at);
            let score = bot.my_record().map_or(0, |r| u64::from(r.score));
            Outcome {
                match_index,
                name,
                role,
                connect_error: None,
                end: Some(end),
                ended_at,
                stats: std::mem::take(&mut bot.stats),
                hashes: std::mem::take(&mut bot.hashes),
                score,
            }
        }
    }
}

/// The tick figures between two scrapes.
fn tick_figures(h: &Buckets, cpu: &Buckets, max_gauge: Option<f64>, limit: f64) -> TickFigures {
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

/// Redraw `chart.svg` in `--out` from the report.json at `path`.
///
/// # Errors
/// When the report cannot be read or parsed, or the chart not written.
pub fn render_chart(path: &std::path::Path, args: &SoakArgs) -> anyhow::Result<Report> {
    let text = std::fs::read_to_string(path).with_context(|| format!("read {}", path.display()))?;
    let report: Report = serde_json::from_str(&text).context("report.json")?;
    std::fs::create_dir_all(&args.out)?;
    let svg = crate::report::chart_svg(&report, args.max_tick_p99.as_secs_f64() * 1e6);
    std::fs::write(args.out.join("chart.svg"), svg)?;
    Ok(report)
}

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
    let mut child = None;
    // The nice value the bots got (0: none).
    let mut bots_nice = 0;
    // Whole-machine stalls, seen from outside the server: a gap of half a tick period (a
    // stall that long, on top of the ticks' own wake-up jitter and the other matches' work in
    // the same instant, makes ticks start a period late; a 1-ms sleeper at nice 0 on a machine
    // with a core to spare wakes within a millisecond otherwise).
    let probe = crate::process::StallProbe::start(Duration::from_secs_f64(
        0.5 / f64::from(kappa_sim::config::TICKS_PER_SECOND),
    ));
    let base = match &args.server {
        Some(url) => url.trim_end_matches('/').to_owned(),
        None => {
            let binary = find_server_binary(args.server_bin.as_deref())?;
            let mut opts = ServerOptions::new(binary);
            opts.log = Some(args.out.join("server.log"));
            // Matches must outlive the run even if every bot of one drops.
            let keep = (args.duration + Duration::from_secs(300)).as_secs();
            // Every bot connects from this host: the server's per-client limits would refuse
            // most of them (a remote --server is the operator's to configure).
            opts.args = vec![
                "--empty-match-timeout".into(),
                keep.to_string(),
                "--no-client-limits".into(),
            ];
            opts.args.extend(args.server_args.iter().cloned());
            let p = ServerProcess::start(opts).await?;
            info!(pid = p.pid(), url = %p.url(), "kappa-server started");
            if args.bots_nice > 0 {
                match crate::process::renice_own_threads(args.bots_nice, probe.tid) {
                    Ok(n) => {
                        bots_nice = args.bots_nice;
                        info!(threads = n, nice = bots_nice, "bots reniced");
                    }
                    Err(e) => {
                        warn!(error = %e, "could not renice the bots; they compete with the server")
                    }
                }
            }
            let url = p.url();
            child = Some(p);
            url
        }
    };
    let rss = |child: &Option<ServerProcess>| child.as_ref().and_then(ServerProcess::rss_bytes);
    let m0 = scrape(&http, &base)
        .await
        .context("GET /metrics before the load")?;

    // The matches.
    let mut matches = Vec::new();
    let max_players = args.bots_per_match.max(1);
    for i in 0..args.matches as usize {
        matches
            .push(create_match(&http, &base, args.surface.of(i), max_players, args.lives).await?);
    }
    info!(matches = matches.len(), "matches created");

    // The bots.
    let t0 = Instant::now();
    let end_at = t0 + args.duration;
    // Hard bound of every bot: the run, the shutdown and a margin.
    let bots_until = end_at + Duration::from_secs(60);
    let stop = CancellationToken::new();
    let mut tasks = tokio::task::JoinSet::new();
    let mut first_sample = None;
    let spawn = |tasks: &mut tokio::task::JoinSet<Outcome>, mi: usize, role, name: String| {
        let mut cfg = BotConfig::new(&base, &matches[mi].id, role, &name);
        cfg.lead_ticks = args.lead_ticks;
        cfg.stall_after = args.stall_after;
        cfg.jump_bound = args.jump_bound;
        tasks.spawn(bot_task(mi, cfg, bots_until, stop.clone()));
    };
    let mut n = 0u32;
    for mi in 0..matches.len() {
        for b in 0..args.bots_per_match {
            spawn(&mut tasks, mi, Role::Player, format!("p{mi}-{b}"));
            n += 1;
            tokio::time::sleep(args.connect_every).await;
            if first_sample.is_none() {
                first_sample = rss(&child);
            }
        }
    }
    for s in 0..args.spectators as usize {
        let mi = s % matches.len();
        spawn(&mut tasks, mi, Role::Spectator, format!("s{mi}-{s}"));
        n += 1;
        tokio::time::sleep(args.connect_every).await;
    }
    info!(bots = n, "bots started");

    // Sampling until the end of the run (bounded by end_at).
    let mut samples: Vec<SamplePoint> = Vec::new();
    let mut prev = m0.histogram(TICK_HISTOGRAM);
    let mut prev_cpu = m0.histogram(TICK_CPU_HISTOGRAM);
    let mut last = m0.clone();
    let mut next = Instant::now();
    let me = std::process::id();
    let cpu_now = |child: &Option<ServerProcess>| {
        (
            child.as_ref().and_then(ServerProcess::cpu_seconds),
            crate::process::cpu_seconds(me),
            crate::process::host_busy_seconds(),
            std::time::Instant::now(),
            child
                .as_ref()
                .and_then(ServerProcess::runqueue_wait_seconds),
            crate::process::host_steal_seconds(),
        )
    };
    let mut cpu_prev = cpu_now(&child);
    loop {
        next += args.sample_every.max(Duration::from_millis(100));
        let now = Instant::now();
        if now >= end_at {
            break;
        }
        tokio::time::sleep_until(next.min(end_at)).await;
        let Some(m) = scrape(&http, &base).await else {
            warn!("a /metrics scrape failed");
            continue;
        };
        let h = m.histogram(TICK_HISTOGRAM);
        let d = h.since(&prev);
        let hc = m.histogram(TICK_CPU_HISTOGRAM);
        let dc = hc.since(&prev_cpu);
        prev_cpu = hc;
        let cpu = cpu_now(&child);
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
            rss_bytes: rss(&child),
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
    let measured = t0.elapsed().as_secs_f64();
    if let Some(m) = scrape(&http, &base).await {
        last = m;
    }
    let end_rss = rss(&child);
    info!(seconds = measured, "load done; stopping");

    // Shutdown: SIGTERM the child (the bots get Kick SHUTTING_DOWN), or stop the bots.
    let mut exit_code = None;
    let sigterm_at = Instant::now();
    if let Some(p) = child.as_mut() {
        p.terminate()?;
        match p.wait(Duration::from_secs(30)).await {
            Ok(status) => {
                exit_code = status.code();
                info!(%status, "kappa-server exited");
            }
            Err(e) => warn!(error = %e, "kappa-server did not exit"),
        }
    }
    // Let the bots read their kick, then stop the rest.
    tokio::time::sleep(Duration::from_millis(300)).await;
    stop.cancel();
    let mut outcomes = Vec::new();
    let collect = async {
        while let Some(r) = tasks.join_next().await {
            if let Ok(o) = r {
                outcomes.push(o);
            }
        }
    };
    if tokio::time::timeout(Duration::from_secs(20), collect)
        .await
        .is_err()
    {
        warn!("some bots did not stop in time");
    }
    tasks.abort_all();

    // Replays.
    let replay_dir = match (&child, &args.replay_dir) {
        (Some(p), _) => Some(p.data_dir.clone()),
        (None, Some(d)) => Some(d.clone()),
        (None, None) => None,
    };
    let mut seen: Vec<SeenHashes> = vec![SeenHashes::default(); matches.len()];
    for o in &outcomes {
        seen[o.match_index].add(&o.hashes);
    }
    let mut replays = ReplayFigures {
        expected: matches.len() as u64,
        ..ReplayFigures::default()
    };
    let mut desyncs = 0u64;
    let mut hashes_checked = 0u64;
    let mut verify_ok = replay_dir.is_some();
    if let Some(dir) = &replay_dir {
        let find = |id: &str| {
            list_replays(dir).into_iter().find(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(&format!("{id}-")))
            })
        };
        if child.is_none() {
            let deadline = Instant::now() + args.replay_wait;
            while Instant::now() < deadline && matches.iter().any(|m| find(&m.id).is_none()) {
                tokio::time::sleep(Duration::from_millis(500)).await;
            }
        }
        let files: Vec<Option<PathBuf>> = matches.iter().map(|m| find(&m.id)).collect();
        // Re-run on up to two threads (the machine has two cores).
        let jobs: Vec<(usize, PathBuf, SeenHashes)> = files
            .iter()
            .enumerate()
            .filter_map(|(i, f)| f.clone().map(|f| (i, f, seen[i].clone())))
            .collect();
        let results = tokio::task::spawn_blocking(move || {
            let (a, b): (Vec<_>, Vec<_>) = jobs.into_iter().partition(|(i, _, _)| i % 2 == 0);
            let run = |jobs: Vec<(usize, PathBuf, SeenHashes)>| {
                jobs.into_iter()
                    .map(|(i, f, s)| {
                        let r = std::fs::read(&f)
                            .ok()
                            .and_then(|b| Replay::from_bytes(&b).ok())
                            .map(|replay| verify(&replay, &s));
                        (i, r)
                    })
                    .collect::<Vec<_>>()
            };
            std::thread::scope(|sc| {
                let h = sc.spawn(|| run(b));
                let mut out = run(a);
                out.extend(h.join().unwrap_or_default());
                out
            })
        })
        .await
        .context("replay verification")?;
        for (i, r) in results {
            match r {
                Some(v) => {
                    replays.verified += 1;
                    replays.ticks += v.ticks;
                    desyncs += v.desyncs;
                    hashes_checked += v.checked;
                    for d in &v.examples {
                        warn!(match_id = %matches[i].id, tick = d.tick, published = format!("{:016x}", d.published),
                              replayed = ?d.replayed.map(|h| format!("{h:016x}")), "desync");
                    }
                }
                None => warn!(match_id = %matches[i].id, "replay unreadable"),
            }
        }
        verify_ok = replays.verified == replays.expected;
    }

    // Disconnects: anything but our own stop, the deadline, or the kick after our SIGTERM (a
    // close without that kick means the drain lost it).
    let mut disconnects = 0u64;
    let mut disconnect_examples = Vec::new();
    for o in &outcomes {
        let why = if let Some(e) = &o.connect_error {
            Some(format!("connect: {e}"))
        } else {
            match &o.end {
                Some(End::Stopped | End::Deadline) | None => None,
                Some(End::Kicked { code, .. })
                    if *code == KICK_SHUTTING_DOWN
                        && child.is_some()
                        && o.ended_at.is_some_and(|t| t >= sigterm_at) =>
                {
                    None
                }
                Some(other) => Some(format!("{other:?}")),
            }
        };
        if let Some(why) = why {
            disconnects += 1;
            if disconnect_examples.len() < 8 {
                disconnect_examples.push(format!("{} ({:?}): {why}", o.name, o.role));
            }
        }
    }
    let lost = u64::from(n).saturating_sub(outcomes.len() as u64);
    disconnects += lost;

    // Totals.
    let mut bots = BotTotals {
        sessions: outcomes.len() as u64,
        ..BotTotals::default()
    };
    let (mut snapshot_errors, mut stalls, mut jumps, mut max_jump, mut bytes_in) =
        (0u64, 0u64, 0u64, 0f64, 0u64);
    for o in &outcomes {
        let s = &o.stats;
        bots.tables += s.tables;
        bots.keyframes += s.keyframes;
        bots.keyframe_requests += s.keyframe_requests;
        bots.input_messages += s.input_messages;
        bots.input_ticks += s.input_ticks;
        bots.fire_ticks += s.fire_ticks;
        bots.max_rtt_ms = bots.max_rtt_ms.max(s.max_rtt_ms);
        bots.longest_gap_ms = bots.longest_gap_ms.max(s.longest_gap_ms);
        bots.total_score += o.score;
        snapshot_errors += s.decode_errors + s.apply_errors + s.crc_mismatches;
        stalls += s.stalls;
        jumps += s.jumps;
        max_jump = max_jump.max(s.max_jump);
        bytes_in += s.bytes_in;
        if let Some(e) = &s.first_error {
            warn!(bot = %o.name, error = %e, "bot noticed");
        }
    }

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
    let f = |v: u64| Some(v as f64);
    let mut checks = vec![
        Check::at_most(
            "tick p99 (µs)",
            report.tick.p99_us,
            args.max_tick_p99.as_secs_f64() * 1e6,
        ),
        // A tick cannot start while the hypervisor holds the machine: those overruns are the
        // host's (reported above with the stalls), the rest are the server's.
        Check::at_most(
            "overruns outside host stalls",
            f(report
                .overruns
                .saturating_sub(report.host_stalls.overruns_during)),
            args.max_overruns as f64,
        ),
        Check::at_most(
            "desyncs",
            verify_ok.then_some(report.desyncs as f64),
            args.max_desyncs as f64,
        ),
        Check::at_most(
            "disconnects",
            f(report.disconnects),
            args.max_disconnects as f64,
        ),
        Check::at_most(
            "protocol errors",
            f(report.protocol_errors),
            args.max_protocol_errors as f64,
        ),
        Check::at_most(
            "snapshot errors",
            f(report.snapshot_errors),
            args.max_snapshot_errors as f64,
        ),
        Check::at_most("stalls", f(report.stalls), args.max_stalls as f64),
        Check::at_most("jumps", f(report.jumps), args.max_jumps as f64),
        Check::at_most(
            "hashes checked ≥ 1 per match (missing)",
            Some(seen.iter().filter(|s| s.by_tick.is_empty()).count() as f64),
            0.0,
        ),
    ];
    if child.is_some() {
        checks.push(Check::at_most(
            "RSS growth after warm-up (%)",
            report.rss.growth_percent,
            args.max_rss_growth,
        ));
        checks.push(Check::at_most(
            "panics",
            f(report.panics),
            args.max_panics as f64,
        ));
        checks.push(Check::at_most(
            "server exit code after SIGTERM",
            report.server_exit_code.map(f64::from),
            0.0,
        ));
        checks.push(Check::at_most(
            "replays missing",
            Some((report.replays.expected - report.replays.verified) as f64),
            0.0,
        ));
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn durations() {
        assert_eq!(parse_duration("60s"), Ok(Duration::from_secs(60)));
        assert_eq!(parse_duration("10m"), Ok(Duration::from_secs(600)));
        assert_eq!(parse_duration("2ms"), Ok(Duration::from_millis(2)));
        assert_eq!(parse_duration("1.5"), Ok(Duration::from_millis(1500)));
        assert!(parse_duration("soon").is_err());
        assert!(parse_duration("-1s").is_err());
    }

    #[test]
    fn cli_defaults_are_the_documented_thresholds() {
        let a = SoakArgs::try_parse_from(["kappa-soak"]).expect("defaults parse");
        assert_eq!(a.max_tick_p99, Duration::from_millis(2));
        assert_eq!(a.max_overruns, 0);
        assert_eq!(a.max_desyncs, 0);
        assert_eq!(a.max_rss_growth, 5.0);
        assert_eq!(a.max_panics, 0);
        assert_eq!(a.max_disconnects, 0);
        let a = SoakArgs::try_parse_from([
            "kappa-soak",
            "--matches",
            "25",
            "--bots-per-match",
            "8",
            "--spectators",
            "8",
            "--duration",
            "10m",
            "--surface",
            "genus2",
            "--server-arg=--snapshot-rate",
            "--server-arg=20",
        ])
        .expect("parses");
        assert_eq!(a.duration, Duration::from_secs(600));
        assert_eq!(a.surface.of(1), SurfaceKind::Genus2);
        assert_eq!(a.server_args, ["--snapshot-rate", "20"]);
        assert_eq!(SurfaceChoice::All.of(4), SurfaceKind::Elliptic);
    }
}
