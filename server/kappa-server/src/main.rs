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
use kappa_server::edge::EdgeConfig;
use kappa_server::edge::bucket::Rate;
use kappa_server::edge::client_ip::TrustedProxies;
use kappa_server::edge::origin::AllowedOrigins;
use kappa_server::edge::settings as edge;
use tracing_subscriber::EnvFilter;

#[cfg(feature = "agones")]
mod agones;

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
    /// Directory matches append their replays to as they run (`<id>.kreplay`, plus a
    /// `<id>.meta.json` when the match ends); scanned on start.
    #[arg(long, default_value = "data/replays")]
    data_dir: PathBuf,
    /// Most replay files kept in the data directory (the oldest finished ones go first).
    #[arg(long, default_value_t = kappa_server::replays::DEFAULT_REPLAY_KEEP)]
    replay_keep: usize,
    /// Most bytes of replay files kept in the data directory (the oldest go first).
    #[arg(long, default_value_t = kappa_server::replays::DEFAULT_REPLAY_MAX_BYTES)]
    replay_max_bytes: u64,
    /// Snapshots per second to each client (a divisor of 60).
    #[arg(long, default_value_t = kappa_proto::consts::DEFAULT_SNAPSHOT_RATE)]
    snapshot_rate: u16,
    /// Seconds a match with nobody connected lives on.
    #[arg(long, default_value_t = 60)]
    empty_match_timeout: u64,
    /// The most simultaneous WebSocket connections.
    #[arg(long, default_value_t = kappa_proto::consts::MAX_CONNECTIONS)]
    max_connections: u32,
    /// Kernel send buffer of each connection, bytes (SO_SNDBUF, set on the listening socket and
    /// inherited by every accepted one); 0 keeps the kernel's autotuning.
    #[arg(long, default_value_t = kappa_server::config::DEFAULT_SOCKET_SEND_BUFFER_BYTES)]
    socket_send_buffer: u32,
    /// Threads of the runtime the matches run on, apart from the connections' runtime, so that
    /// a tick never waits behind clients' writes; 0 runs the matches with the connections.
    #[arg(long, default_value_t = kappa_server::config::DEFAULT_MATCH_THREADS)]
    match_threads: usize,
    /// Proxies (IP or CIDR, comma-separated or repeated) whose X-Forwarded-For names the client:
    /// its right-most address that is not one of them. Default: none (the peer is the client).
    #[arg(long = "trusted-proxy", value_parser = |s: &str| s.parse::<TrustedProxies>())]
    trusted_proxy: Vec<TrustedProxies>,
    /// Page origins (scheme://host[:port], comma-separated or repeated; `*`: any) allowed to open
    /// WebSocket sessions besides the page's own. Default: pages from localhost.
    #[arg(long = "allowed-origin", value_parser = |s: &str| s.parse::<AllowedOrigins>())]
    allowed_origin: Vec<AllowedOrigins>,
    /// Matches one client may create at once (token bucket size); 0: no limit.
    #[arg(long, default_value_t = edge::DEFAULT_CREATE_RATE.burst)]
    create_burst: u32,
    /// Matches one client may create per minute once its burst is spent.
    #[arg(long, default_value_t = edge::DEFAULT_CREATE_RATE.per_minute)]
    create_per_minute: u32,
    /// Lobby reads (GET /api/matches[/id]) one client may make at once; 0: no limit.
    #[arg(long, default_value_t = edge::DEFAULT_LOBBY_RATE.burst)]
    lobby_burst: u32,
    /// Lobby reads per minute per client once its burst is spent.
    #[arg(long, default_value_t = edge::DEFAULT_LOBBY_RATE.per_minute)]
    lobby_per_minute: u32,
    /// Matches one client may host that no other client has joined; 0: no limit.
    #[arg(long, default_value_t = edge::DEFAULT_MAX_OPEN_MATCHES_PER_CLIENT)]
    max_open_matches_per_client: u32,
    /// Simultaneous HTTP connections per client (not counting trusted proxies); 0: no limit.
    #[arg(long, default_value_t = edge::DEFAULT_MAX_CONNECTIONS_PER_CLIENT)]
    max_connections_per_client: u32,
    /// Simultaneous WebSocket sessions per client; 0: no limit.
    #[arg(long, default_value_t = edge::DEFAULT_MAX_WEBSOCKETS_PER_CLIENT)]
    max_websockets_per_client: u32,
    /// Turn every per-client limit off (load tests from one address).
    #[arg(long)]
    no_client_limits: bool,
    /// Seconds a match created over HTTP lives if nobody ever connects to it.
    #[arg(long, default_value_t = edge::DEFAULT_UNJOINED_MATCH_TIMEOUT.as_secs())]
    unjoined_match_timeout: u64,
    /// Seconds a request's head may take to arrive (also the idle keep-alive timeout).
    #[arg(long, default_value_t = edge::DEFAULT_HEADER_READ_TIMEOUT.as_secs())]
    header_read_timeout: u64,
    /// Seconds a request may take, body included, before it is answered 408.
    #[arg(long, default_value_t = edge::DEFAULT_REQUEST_TIMEOUT.as_secs())]
    request_timeout: u64,
    /// Seconds a WebSocket session may take to send Join after the upgrade.
    #[arg(long, default_value_t = kappa_server::config::JOIN_TIMEOUT.as_secs())]
    join_timeout: u64,
    /// Also accept WebTransport (HTTP/3 over UDP) sessions on this address, e.g. 127.0.0.1:8443;
    /// default: off. Without --tls-cert the server makes a self-signed certificate valid 13
    /// days and publishes its hash at /api/transport for clients to pin.
    #[arg(long)]
    wt_listen: Option<SocketAddr>,
    /// PEM certificate chain for WebTransport (with --tls-key): one browsers trust.
    #[arg(long, requires = "tls_key")]
    tls_cert: Option<PathBuf>,
    /// PEM private key of --tls-cert.
    #[arg(long, requires = "tls_cert")]
    tls_key: Option<PathBuf>,
    /// Extra names (host names or IP addresses, comma-separated) of the self-signed
    /// WebTransport certificate, besides localhost, 127.0.0.1 and ::1.
    #[arg(long, value_delimiter = ',')]
    wt_cert_name: Vec<String>,
}

impl Args {
    /// The edge's settings from the flags.
    fn edge(&self) -> EdgeConfig {
        let mut trusted_proxies = TrustedProxies::default();
        for t in &self.trusted_proxy {
            trusted_proxies.extend(t.clone());
        }
        let mut allowed_origins = AllowedOrigins::default();
        for o in &self.allowed_origin {
            allowed_origins.extend(o.clone());
        }
        let config = EdgeConfig {
            trusted_proxies,
            allowed_origins,
            create_rate: Rate::new(self.create_burst, self.create_per_minute),
            lobby_rate: Rate::new(self.lobby_burst, self.lobby_per_minute),
            max_open_matches_per_client: self.max_open_matches_per_client,
            max_connections_per_client: self.max_connections_per_client,
            max_websockets_per_client: self.max_websockets_per_client,
            unjoined_match_timeout: Duration::from_secs(self.unjoined_match_timeout),
            header_read_timeout: Duration::from_secs(self.header_read_timeout),
            request_timeout: Duration::from_secs(self.request_timeout),
            join_timeout: Duration::from_secs(self.join_timeout),
        };
        if self.no_client_limits {
            config.without_client_limits()
        } else {
            config
        }
    }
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
    let signal = tokio::select! {
        () = ctrl_c => "SIGINT",
        () = term => "SIGTERM",
    };
    tracing::info!(signal, "shutdown requested");
}

/// The listening socket, with the per-connection send buffer (accepted sockets inherit it).
fn listen(addr: SocketAddr, send_buffer: u32) -> std::io::Result<tokio::net::TcpListener> {
    let socket = if addr.is_ipv4() {
        tokio::net::TcpSocket::new_v4()?
    } else {
        tokio::net::TcpSocket::new_v6()?
    };
    // As TcpListener::bind does on Unix: a restarted server can bind while old sockets linger.
    socket.set_reuseaddr(true)?;
    if send_buffer > 0 {
        socket.set_send_buffer_size(send_buffer)?;
    }
    socket.bind(addr)?;
    socket.listen(1024)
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
    for (flag, secs) in [
        ("--header-read-timeout", args.header_read_timeout),
        ("--request-timeout", args.request_timeout),
        ("--join-timeout", args.join_timeout),
        ("--unjoined-match-timeout", args.unjoined_match_timeout),
    ] {
        if secs == 0 {
            anyhow::bail!("{flag} must be at least 1 second");
        }
    }
    let edge = args.edge();
    let config = ServerConfig {
        bind: args.bind,
        static_dir: args.static_dir,
        data_dir: args.data_dir,
        replay_retention: kappa_server::replays::Retention {
            keep: args.replay_keep,
            max_bytes: args.replay_max_bytes,
        },
        snapshot_rate: args.snapshot_rate,
        empty_match_timeout: Duration::from_secs(args.empty_match_timeout),
        max_connections: args.max_connections,
        edge,
    };
    if let Some(dir) = &config.static_dir
        && !dir.join("index.html").exists()
    {
        tracing::warn!(dir = %dir.display(), "no index.html there: build the client (make client-build)");
    }
    let listener = listen(config.bind, args.socket_send_buffer)
        .with_context(|| format!("cannot listen on {}", config.bind))?;
    let addr = listener.local_addr()?;
    tracing::info!(%addr, "listening: open http://{addr}/");
    let match_runtime = if args.match_threads > 0 {
        Some(
            tokio::runtime::Builder::new_multi_thread()
                .worker_threads(args.match_threads)
                .thread_name("kappa-match")
                .enable_all()
                .build()
                .context("cannot start the match runtime")?,
        )
    } else {
        None
    };
    let state = kappa_server::Shared::with_match_runtime(
        config,
        match_runtime.as_ref().map(|r| r.handle().clone()),
    );
    // Feature `agones`: Ready now that the socket listens; Shutdown once `run` has drained.
    #[cfg(feature = "agones")]
    let agones = agones::Agones::start(&state, addr).await?;
    #[cfg(feature = "agones")]
    let shutdown = agones.shutdown_on(shutdown_signal());
    #[cfg(not(feature = "agones"))]
    if std::env::var("KAPPA_AGONES").is_ok_and(|v| v.trim() == "on") {
        anyhow::bail!("KAPPA_AGONES=on, but this kappa-server was built without --features agones");
    }
    #[cfg(not(feature = "agones"))]
    let shutdown = shutdown_signal();
    let wt = match args.wt_listen {
        None => None,
        Some(at) => {
            use kappa_server::transport::{cert, wt::WtListener};
            let identity = match (&args.tls_cert, &args.tls_key) {
                (Some(c), Some(k)) => cert::from_files(c, k).await?,
                _ => cert::self_signed(&args.wt_cert_name)?,
            };
            let l = WtListener::bind(at, identity)
                .with_context(|| format!("cannot listen for WebTransport on {at}"))?;
            tracing::info!(addr = %l.local_addr(), pinned = ?l.info().certificate_hashes, "WebTransport");
            Some(l)
        }
    };
    kappa_server::run_with(listener, wt, state, shutdown).await?;
    #[cfg(feature = "agones")]
    agones.finish().await;
    // `run` waited for every match task; the runtime is idle (and may not be dropped here,
    // inside the connections' runtime).
    if let Some(rt) = match_runtime {
        rt.shutdown_background();
    }
    tracing::info!("stopped");
    Ok(())
}
