//! The server under test, as `kappa-server --match-threads 1 --wt-listen …` runs it: the
//! connections' runtime in a thread "server" and the match runtime in a thread "match", both
//! single-threaded and pinned to [`SERVER_CPU`] (one core); the TCP listener as `kappa-server`
//! sets it up (64 KiB send buffer), the WebTransport listener with a self-signed certificate;
//! the per-client limits off (every client comes from 127.0.0.1) and room for 16 384
//! connections.

use std::net::SocketAddr;
use std::sync::Arc;

use kappa_server::AppState;
use kappa_server::config::{DEFAULT_SOCKET_SEND_BUFFER_BYTES, ServerConfig};
use kappa_server::transport::wt::WtListener;

use super::{Probe, SERVER_CPU, cpu_busy, pinned_runtime};

/// A running server and the probes on its two threads.
pub(crate) struct BenchServer {
    /// The HTTP/WebSocket address.
    pub(crate) http: SocketAddr,
    /// The WebTransport (UDP) address.
    pub(crate) wt: SocketAddr,
    /// The self-signed certificate's SHA-256, for the clients to pin.
    pub(crate) cert_hash: [u8; 32],
    /// The server's state: registry, metrics.
    pub(crate) state: AppState,
    server_probe: Arc<Probe>,
    match_probe: Arc<Probe>,
}

/// The server's core at one moment: its threads' CPU time and run-queue wait, and the core's
/// busy time (seconds).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CoreReading {
    server: (f64, f64),
    matches: (f64, f64),
    busy: Option<f64>,
}

/// What the server's core did between two readings, as shares of one core.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CoreShare {
    /// Both server threads' CPU.
    pub(crate) cpu: f64,
    /// The match thread's CPU alone.
    pub(crate) matches: f64,
    /// Both threads' run-queue wait (the other server thread or another process held the core).
    pub(crate) wait: f64,
    /// What other processes and interrupts used of the core (busy time less the server's).
    pub(crate) others: Option<f64>,
}

impl CoreReading {
    /// The shares of one core from `self` to `later`, over `secs`.
    pub(crate) fn until(&self, later: &Self, secs: f64) -> CoreShare {
        let matches = (later.matches.0 - self.matches.0) / secs;
        let cpu = (later.server.0 - self.server.0) / secs + matches;
        let wait = (later.server.1 - self.server.1 + later.matches.1 - self.matches.1) / secs;
        let others = self
            .busy
            .zip(later.busy)
            .map(|(a, b)| ((b - a) / secs - cpu).max(0.0));
        CoreShare {
            cpu,
            matches,
            wait,
            others,
        }
    }
}

impl BenchServer {
    /// Start the server; `tag` names its temporary data directory.
    pub(crate) fn start(tag: &str) -> Self {
        let server_probe = Arc::new(Probe::default());
        let match_probe = Arc::new(Probe::default());
        // The match runtime: one thread on the server's core, as `--match-threads 1`.
        let (mtx, mrx) = std::sync::mpsc::channel();
        let probe = match_probe.clone();
        std::thread::Builder::new()
            .name("match".into())
            .spawn(move || {
                let rt = pinned_runtime(SERVER_CPU);
                mtx.send(rt.handle().clone()).expect("main thread waits");
                // The probe keeps the runtime turning: match tasks are spawned onto it.
                rt.block_on(probe.run());
            })
            .expect("match thread");
        let match_runtime = mrx.recv().expect("match runtime");
        let (tx, rx) = std::sync::mpsc::channel();
        let probe = server_probe.clone();
        let data_dir = std::env::temp_dir().join(format!("kappa-{tag}-{}", std::process::id()));
        // Named, so that `perf report --comm server` shows the server's core alone.
        std::thread::Builder::new()
            .name("server".into())
            .spawn(move || {
                let rt = pinned_runtime(SERVER_CPU);
                rt.block_on(async move {
                    // As kappa-server's `listen`: every accepted socket inherits the send buffer.
                    let socket = tokio::net::TcpSocket::new_v4().expect("socket");
                    socket
                        .set_send_buffer_size(DEFAULT_SOCKET_SEND_BUFFER_BYTES)
                        .expect("SO_SNDBUF");
                    socket
                        .bind(SocketAddr::from(([127, 0, 0, 1], 0)))
                        .expect("bind");
                    let listener = socket.listen(1024).expect("listen");
                    let http = listener.local_addr().expect("addr");
                    let identity =
                        kappa_server::transport::cert::self_signed(&[]).expect("certificate");
                    let hash = identity.pinned_hash.clone().expect("self-signed is pinned");
                    let wt = WtListener::bind(SocketAddr::from(([127, 0, 0, 1], 0)), identity)
                        .expect("WebTransport listener");
                    let wt_addr = wt.local_addr();
                    let mut config = ServerConfig {
                        data_dir,
                        max_connections: 16_384,
                        ..ServerConfig::default()
                    };
                    config.edge = config.edge.without_client_limits();
                    let state =
                        kappa_server::Shared::with_match_runtime(config, Some(match_runtime));
                    tokio::spawn(probe.run());
                    tx.send((http, wt_addr, hash, state.clone()))
                        .expect("main thread waits");
                    let _ =
                        kappa_server::run_with(listener, Some(wt), state, std::future::pending())
                            .await;
                });
            })
            .expect("server thread");
        let (http, wt, hash, state) = rx.recv().expect("server started");
        let mut cert_hash = [0u8; 32];
        for (i, b) in cert_hash.iter_mut().enumerate() {
            *b = u8::from_str_radix(&hash[2 * i..2 * i + 2], 16).expect("hex hash");
        }
        Self {
            http,
            wt,
            cert_hash,
            state,
            server_probe,
            match_probe,
        }
    }

    /// The server's core now.
    pub(crate) fn core(&self) -> CoreReading {
        CoreReading {
            server: self.server_probe.read(),
            matches: self.match_probe.read(),
            busy: cpu_busy(SERVER_CPU),
        }
    }

    /// The server's metrics now, parsed (the text `GET /metrics` serves).
    pub(crate) fn scrape(&self) -> kappa_bot::prom::Scrape {
        let mut text = String::new();
        prometheus_client::encoding::text::encode(&mut text, &self.state.prometheus)
            .expect("metrics encode");
        kappa_bot::prom::Scrape::parse(&text)
    }
}
