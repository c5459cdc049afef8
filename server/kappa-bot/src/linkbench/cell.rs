//! One cell of the grid: a fresh [`Link`] with the cell's shape, `kappa-server` inside side A
//! (10.77.0.1), and the bots on a tokio runtime whose every thread has entered side B — so
//! every byte between them crosses the emulated link. With `--browser on` a headless Chromium
//! player joins from side B too ([`super::browser`]). The match is played for the cell's
//! duration, the server is sent SIGTERM (it drains and writes the replay), the replay is re-run
//! against the hashes the bots saw, and the figures are returned as a [`CellFigures`].

use std::os::fd::AsFd;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use kappa_link::{ADDR_A, Link, LinkConfig, LinkStats, Shape};
use kappa_proto::msg::Role;
use kappa_sim::Replay;
use serde::{Deserialize, Serialize};
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

use super::args::{BrowserMode, LinkBenchArgs, Transport};
use super::browser::{self, BrowserCell, BrowserSpec};
use crate::client::{Bot, BotConfig, End};
use crate::feel::{Feel, FeelFigures};
use crate::process::{ServerOptions, ServerProcess, list_replays};
use crate::soak::server::create_match;
use crate::verify::{SeenHashes, verify};

/// How long the drained server may take to exit.
const EXIT_TIMEOUT: Duration = Duration::from_secs(20);

/// With the browser on, the bots play this much longer: Chromium's start and its join over the
/// link come before its play window, which the bots' match must still cover.
const BROWSER_START: Duration = Duration::from_secs(15);

/// One cell's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellSpec {
    /// Round trip, ms (half each way).
    pub rtt_ms: f64,
    /// Loss per packet and direction.
    pub loss: f64,
    /// Jitter of each one-way delay, ms.
    pub jitter_ms: f64,
    /// The transport.
    pub transport: Transport,
}

/// One cell's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CellFigures {
    /// The settings.
    pub spec: CellSpec,
    /// The players' figures (pooled).
    pub players: FeelFigures,
    /// The spectators' figures (pooled).
    pub spectators: FeelFigures,
    /// Mean bytes per second received by a player.
    pub player_bytes_per_s: f64,
    /// Mean bytes per second received by a spectator.
    pub spectator_bytes_per_s: f64,
    /// Hashes compared with the replay.
    pub hashes_checked: u64,
    /// Desyncs (replay mismatches and bots that disagree).
    pub desyncs: u64,
    /// Bots that failed to connect or whose session ended before the deadline.
    pub failed_sessions: u64,
    /// Snapshots that did not decode or apply at a bot.
    pub apply_errors: u64,
    /// Loss the link applied, server → clients.
    pub measured_loss_down: f64,
    /// Loss the link applied, clients → server.
    pub measured_loss_up: f64,
    /// The Chromium player (absent with `--browser off`).
    #[serde(default)]
    pub browser: Option<BrowserCell>,
}

struct BotResult {
    role: Role,
    ok: bool,
    bytes: u64,
    apply_errors: u64,
    feel: Option<Feel>,
    hashes: Vec<(u64, u64)>,
}

async fn bot_task(config: BotConfig, until: Instant, stop: CancellationToken) -> BotResult {
    let role = config.role;
    match Bot::connect(config).await {
        Err(e) => {
            tracing::warn!(error = %e, "bot did not connect");
            BotResult {
                role,
                ok: false,
                bytes: 0,
                apply_errors: 0,
                feel: None,
                hashes: Vec::new(),
            }
        }
        Ok(mut bot) => {
            let end = bot.run(until, &stop).await;
            BotResult {
                role,
                ok: end == End::Deadline,
                bytes: bot.stats.bytes_in,
                apply_errors: bot.stats.apply_errors
                    + bot.stats.decode_errors
                    + bot.stats.crc_mismatches,
                feel: Some(bot.feel.clone()),
                hashes: std::mem::take(&mut bot.hashes),
            }
        }
    }
}

/// Runs on the runtime inside side B.
async fn play(
    args: LinkBenchArgs,
    transport: Transport,
    ns_a: String,
    ns_b: String,
    binary: std::path::PathBuf,
    log: std::path::PathBuf,
) -> anyhow::Result<(Vec<BotResult>, u64, u64, f64, Option<BrowserCell>)> {
    let with_browser = args.browser == BrowserMode::On;
    let mut opts = ServerOptions::new(binary);
    opts.netns = Some(ns_a);
    opts.ip = ADDR_A.into();
    opts.log = Some(log);
    opts.args = vec![
        "--empty-match-timeout".into(),
        "600".into(),
        "--no-client-limits".into(),
    ];
    if transport == Transport::Wt {
        // A free UDP port beside the HTTP one; the bots read it from /api/transport.
        opts.args
            .extend(["--wt-listen".into(), format!("{ADDR_A}:0")]);
    }
    if with_browser {
        let dir = std::fs::canonicalize(&args.static_dir)
            .with_context(|| format!("the built client {}", args.static_dir.display()))?;
        opts.args
            .extend(["--static".into(), dir.to_string_lossy().into_owned()]);
        // The page's WebTransport session goes to another port than the page's origin, which
        // the server only accepts by default from localhost pages: inside the bench's closed
        // namespaces any origin may connect (its HTTP port is picked per start).
        opts.args.extend(["--allowed-origin".into(), "*".into()]);
    }
    let mut server = ServerProcess::start(opts)
        .await
        .context("kappa-server in side A")?;
    let base = server.url();
    let http = reqwest::Client::new();
    let surface = args.surface.of(0);
    let created = create_match(
        &http,
        &base,
        surface,
        // The browser player's slot beside the bots'.
        args.players.max(1) + u32::from(with_browser),
        &serde_json::json!({ "lives": 9 }),
    )
    .await?;
    let stop = CancellationToken::new();
    let mut tasks = tokio::task::JoinSet::new();
    let t0 = Instant::now();
    // Connecting takes a few round trips each (over a lossy link, retransmissions): the play
    // time is counted from when the last one had its chance.
    let until = t0
        + Duration::from_secs(3)
        + args.duration
        + if with_browser {
            BROWSER_START
        } else {
            Duration::ZERO
        };
    let player = if with_browser {
        let spec = BrowserSpec {
            netns: ns_b,
            base: base.clone(),
            match_id: created.id.clone(),
            transport,
            play: args.duration,
            script: args.browser_script.clone(),
            root: std::env::current_dir().context("the current directory")?,
        };
        Some(browser::spawn(&spec).context("start the browser player (node)"))
    } else {
        None
    };
    for i in 0..args.players + args.spectators {
        let role = if i < args.players {
            Role::Player
        } else {
            Role::Spectator
        };
        let config =
            BotConfig::new(&base, &created.id, role, &format!("link{i}")).over(transport.conn());
        tasks.spawn(bot_task(config, until, stop.clone()));
    }
    let mut results = Vec::new();
    while let Some(r) = tasks.join_next().await {
        results.push(r.context("bot task")?);
    }
    let played = t0.elapsed().as_secs_f64();
    let browser_cell = match player {
        None => None,
        Some(Err(e)) => Some(BrowserCell {
            report: None,
            problem: Some(format!("{e:#}")),
        }),
        Some(Ok(p)) => Some(p.finish().await),
    };
    server.terminate()?;
    server.wait(EXIT_TIMEOUT).await?;
    let mut seen = SeenHashes::default();
    for r in &results {
        seen.add(&r.hashes);
    }
    let file = list_replays(&server.data_dir)
        .into_iter()
        .find(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n == format!("{}.kreplay", created.id))
        })
        .context("the match's replay")?;
    let bytes = std::fs::read(&file).with_context(|| format!("read {}", file.display()))?;
    let replay = Replay::from_bytes(&bytes).map_err(|e| anyhow::anyhow!("replay: {e:?}"))?;
    let v = tokio::task::spawn_blocking(move || verify(&replay, &seen)).await?;
    Ok((results, v.checked, v.desyncs, played, browser_cell))
}

fn loss_of(d: kappa_link::DirectionStats) -> f64 {
    if d.arrived == 0 {
        0.0
    } else {
        d.lost as f64 / d.arrived as f64
    }
}

fn mean_rate(results: &[BotResult], role: Role, secs: f64) -> f64 {
    let r: Vec<u64> = results
        .iter()
        .filter(|r| r.role == role && r.ok)
        .map(|r| r.bytes)
        .collect();
    if r.is_empty() || !(secs > 0.0) {
        0.0
    } else {
        r.iter().sum::<u64>() as f64 / r.len() as f64 / secs
    }
}

/// Run one cell (blocking: it builds its own runtime inside side B).
///
/// # Errors
/// The link, the server or the replay could not be set up or read.
pub fn run_cell(args: &LinkBenchArgs, spec: CellSpec, index: u64) -> anyhow::Result<CellFigures> {
    let binary = crate::process::find_server_binary(args.server_bin.as_deref())?;
    let shape = Shape::with(
        Duration::from_secs_f64(spec.rtt_ms / 2e3),
        Duration::from_secs_f64(spec.jitter_ms / 1e3),
        spec.loss,
    );
    let mut config = LinkConfig::symmetric(shape, args.seed.wrapping_add(index));
    config.max_run = args.duration + Duration::from_secs(120);
    let link = Link::start(&config).map_err(|e| anyhow::anyhow!("{e}"))?;
    let ns_b = Arc::new(
        std::fs::File::open(format!("/run/netns/{}", link.b().name()))
            .context("open side B's namespace")?,
    );
    let failed = Arc::new(AtomicBool::new(false));
    let (ns, flag) = (ns_b.clone(), failed.clone());
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .on_thread_start(move || {
            let r = rustix::thread::move_into_link_name_space(
                ns.as_fd(),
                Some(rustix::thread::LinkNameSpaceType::Network),
            );
            if r.is_err() {
                flag.store(true, Ordering::SeqCst);
            }
        })
        .build()
        .context("runtime")?;
    let log = args.out.join(format!("server-{index}.log"));
    let ns_a = link.a().name().to_owned();
    let ns_b = link.b().name().to_owned();
    let task = play(args.clone(), spec.transport, ns_a, ns_b, binary, log);
    let outcome = rt.block_on(async {
        let handle = tokio::spawn(task);
        handle.await
    });
    rt.shutdown_timeout(Duration::from_secs(2));
    if failed.load(Ordering::SeqCst) {
        bail!("a runtime thread could not enter side B's namespace");
    }
    let (results, checked, desyncs, played, browser) = outcome.context("cell task")??;
    let stats: LinkStats = link.stats();
    drop(link);
    let pooled = |role: Role| {
        let feels: Vec<&Feel> = results
            .iter()
            .filter(|r| r.role == role)
            .filter_map(|r| r.feel.as_ref())
            .collect();
        FeelFigures::from_samples(&feels)
    };
    Ok(CellFigures {
        spec,
        players: pooled(Role::Player),
        spectators: pooled(Role::Spectator),
        player_bytes_per_s: mean_rate(&results, Role::Player, played),
        spectator_bytes_per_s: mean_rate(&results, Role::Spectator, played),
        hashes_checked: checked,
        desyncs,
        failed_sessions: results.iter().filter(|r| !r.ok).count() as u64,
        apply_errors: results.iter().map(|r| r.apply_errors).sum(),
        measured_loss_down: loss_of(stats.a_to_b),
        measured_loss_up: loss_of(stats.b_to_a),
        browser,
    })
}
