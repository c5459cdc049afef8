//! `kappa-server`: the authoritative Kappa Arcade server.
//!
//! Run with
//! ```text
//! cargo run --release -p kappa-server -- --bind 127.0.0.1:8080 --static client/dist
//! ```
//! then open <http://127.0.0.1:8080/>. `--help` lists every option and its default.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::Parser;
use kappa_server::config::ServerConfig;
use tracing_subscriber::EnvFilter;

/// The authoritative Kappa Arcade match server.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    /// Address to listen on (loopback by default).
    #[arg(long, default_value = "127.0.0.1:8080")]
    bind: SocketAddr,
    /// Directory of the built client served at `/` (e.g. client/dist); default: none, API only.
    #[arg(long = "static")]
    static_dir: Option<PathBuf>,
    /// Directory finished matches write their replays to.
    #[arg(long, default_value = "data/replays")]
    data_dir: PathBuf,
    /// Snapshots per second to each client (a divisor of 60).
    #[arg(long, default_value_t = kappa_proto::consts::DEFAULT_SNAPSHOT_RATE)]
    snapshot_rate: u16,
    /// Seconds a match with nobody connected lives on.
    #[arg(long, default_value_t = 60)]
    empty_match_timeout: u64,
    /// The most simultaneous WebSocket connections.
    #[arg(long, default_value_t = kappa_proto::consts::MAX_CONNECTIONS)]
    max_connections: u32,
}

async fn shutdown_signal() {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = term => {},
    }
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")),
        )
        .init();
    let args = Args::parse();
    if args.snapshot_rate == 0 || 60 % args.snapshot_rate != 0 {
        anyhow::bail!("--snapshot-rate must divide 60 (60, 30, 20, 15, 12, 10, …)");
    }
    let config = ServerConfig {
        bind: args.bind,
        static_dir: args.static_dir,
        data_dir: args.data_dir,
        snapshot_rate: args.snapshot_rate,
        empty_match_timeout: Duration::from_secs(args.empty_match_timeout),
        max_connections: args.max_connections,
    };
    if let Some(dir) = &config.static_dir
        && !dir.join("index.html").exists()
    {
        tracing::warn!(dir = %dir.display(), "no index.html there: build the client (make client-build)");
    }
    let listener = tokio::net::TcpListener::bind(config.bind)
        .await
        .with_context(|| format!("cannot listen on {}", config.bind))?;
    let addr = listener.local_addr()?;
    tracing::info!(%addr, "listening: open http://{addr}/");
    let state = kappa_server::Shared::new(config);
    kappa_server::run(listener, state, shutdown_signal()).await?;
    tracing::info!("stopped");
    Ok(())
}
