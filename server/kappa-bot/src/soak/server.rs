//! The server under load: start `kappa-server` as a child on 127.0.0.1 (or take `--server`)
//! and renice the bots once it runs, create the matches over HTTP, and SIGTERM the child at
//! the end (it must drain and exit 0).

use std::time::Duration;

use anyhow::{Context, bail};
use kappa_geom::SurfaceKind;
use tokio::time::Instant;
use tracing::{info, warn};

use super::SoakArgs;
use crate::process::{ServerOptions, ServerProcess, find_server_binary};

/// The server the soak loads.
pub(super) struct Target {
    /// Its base URL (no trailing `/`).
    pub(super) base: String,
    /// The child server (`None`: `--server`).
    pub(super) child: Option<ServerProcess>,
    /// The nice value the bots got (0: none).
    pub(super) bots_nice: i32,
}

/// Start the child server (or take `--server`), then renice the bots but the stall probe's
/// thread `probe_tid`.
pub(super) async fn start(args: &SoakArgs, probe_tid: Option<i32>) -> anyhow::Result<Target> {
    let mut child = None;
    let mut bots_nice = 0;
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
            if args.transport.any_wt() {
                // A free UDP port; the bots read it from /api/transport.
                opts.args
                    .extend(["--wt-listen".into(), "127.0.0.1:0".into()]);
            }
            opts.args.extend(args.server_args.iter().cloned());
            let p = ServerProcess::start(opts).await?;
            info!(pid = p.pid(), url = %p.url(), "kappa-server started");
            if args.bots_nice > 0 {
                match crate::process::renice_own_threads(args.bots_nice, probe_tid) {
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
    Ok(Target {
        base,
        child,
        bots_nice,
    })
}

/// The child server's RSS (`None`: an external server, or unknown).
pub(super) fn rss(child: Option<&ServerProcess>) -> Option<u64> {
    child.and_then(ServerProcess::rss_bytes)
}

/// A created match.
#[derive(Clone, Debug)]
pub(crate) struct Created {
    pub(crate) id: String,
    pub(crate) surface: SurfaceKind,
}

/// The `options` of the soak's matches (`POST /api/matches`): `--lives`, and with `--pvp` the
/// round limits (`--round-seconds`; no score limit, so rounds end by the clock or the last ship).
pub(super) fn match_options(args: &SoakArgs) -> serde_json::Value {
    let mut o = serde_json::json!({ "lives": args.lives });
    if args.pvp {
        o["pvp"] = true.into();
        o["score_limit"] = 0.into();
        if let Some(s) = args.round_seconds {
            o["round_seconds"] = s.into();
        }
    }
    o
}

pub(crate) async fn create_match(
    client: &reqwest::Client,
    base: &str,
    surface: SurfaceKind,
    max_players: u32,
    options: &serde_json::Value,
) -> anyhow::Result<Created> {
    let body = serde_json::json!({
        "surface": surface.as_str(),
        "max_players": max_players,
        "options": options,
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

/// SIGTERM the child (the bots get Kick SHUTTING_DOWN) and wait for it: its exit code, and
/// when the signal went (an external server: none, and now).
pub(super) async fn shutdown(
    child: Option<&mut ServerProcess>,
) -> anyhow::Result<(Option<i32>, Instant)> {
    let mut exit_code = None;
    let sigterm_at = Instant::now();
    if let Some(p) = child {
        p.terminate()?;
        match p.wait(Duration::from_secs(30)).await {
            Ok(status) => {
                exit_code = status.code();
                info!(%status, "kappa-server exited");
            }
            Err(e) => warn!(error = %e, "kappa-server did not exit"),
        }
    }
    Ok((exit_code, sigterm_at))
}
