//! # kappa-server: the authoritative match server
//!
//! An axum HTTP API to host and list matches, a WebSocket endpoint per match, and one tokio task
//! per match that steps the deterministic `kappa-sim` world at exactly 60 Hz and streams
//! quantized references (`kappa-net`, `kappa-proto`) to every player and spectator.
//!
//! ## Layout
//! - [`config`]: command-line settings and the server's own limits.
//! - [`registry`]: the live matches, by id and join code; quick play's choice among them.
//! - [`options`]: the bodies of the match API and their check (a request → a `MatchConfig`).
//! - [`quickplay`]: `POST /api/quickplay`: join the fullest open public match or host one.
//! - [`command`]: the messages from the sessions to a match task (join, input, leave).
//! - [`game`]: one match's rules, sans IO (joins, rejoin grace, inputs, the tick, snapshots
//!   per baseline and spectator phases, the empty-match timeout); time is an argument.
//! - [`match_task`]: the tokio loop around a game (60 Hz schedule, commands, lobby counts,
//!   the replay's bytes to its writer as they are made).
//! - [`replays`]: replays on disk: the append-as-you-go writer, the index (scanned on start:
//!   interrupted files listed as such), retention, `GET /api/replays[/{id}]`.
//! - [`mailbox`]: what a match and a session share per client (the outbox, the closer).
//! - [`random`]: random bytes from the OS (ids, join codes, tokens, seeds).
//! - [`session`]: one session over any transport (Join handshake, reader with limits, writer).
//! - [`transport`]: WebSocket and WebTransport behind one interface; the WebTransport listener
//!   and its certificate.
//! - [`metrics`]: Prometheus metrics.
//! - [`edge`]: the public edge: per-client limits, timeouts, security and cache headers, the
//!   origin policy, the accept loop.
//! - [`app`] builds the router (tests call it directly); [`run`] serves it until shutdown.
//!
//! ## Errors
//! `anyhow` appears only in [`run`] and `main`, at the edge where any failure ends the process;
//! everything a peer can cause is a typed protocol error answered on its own connection.

pub mod command;
pub mod config;
pub mod edge;
pub mod game;
pub mod mailbox;
pub mod match_task;
pub mod metrics;
pub mod options;
pub mod quickplay;
pub mod random;
pub mod registry;
pub mod replays;
pub mod session;
pub mod transport;

use std::future::Future;
use std::net::{IpAddr, Ipv4Addr};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use axum::extract::ws::WebSocketUpgrade;
use axum::extract::{DefaultBodyLimit, Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Extension, Json, Router};
use kappa_proto::consts::{MAX_CLIENT_MESSAGE_BYTES, MAX_NAME_BYTES};
use kappa_proto::msg::Role;
use kappa_sim::MatchConfig;
use serde::Deserialize;
use tokio::net::TcpListener;
use tokio::sync::{Semaphore, mpsc};
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;
use tower_http::timeout::TimeoutLayer;
use tracing::{info, warn};

use crate::command::Command;
use crate::config::{MAX_HTTP_BODY_BYTES, ServerConfig, WS_READ_BUFFER_BYTES};
use crate::edge::client_ip::client_key;
use crate::edge::limits::Clients;
use crate::edge::serve::Peer;
use crate::edge::{Limit, Refusal};
use crate::game::{MatchSettings, Occupancy};
use crate::metrics::Metrics;
pub use crate::options::{CreateMatch, Created, Hosting, MatchOptions};
use crate::random::random_bytes;
use crate::registry::{InsertRefused, MatchEntry, Registry};

/// How long shutdown waits for the sessions to send their Kick and close (a writer gives up on a
/// peer that does not read after 5 s).
const SESSION_DRAIN_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(8);
/// Commands a match task may have queued before senders wait.
const MATCH_COMMAND_QUEUE: usize = 1024;
/// The transport refuses frames above this before buffering them; between this and
/// `MAX_CLIENT_MESSAGE_BYTES` the session answers `OVERSIZE` itself.
const TRANSPORT_FRAME_LIMIT: usize = 16 * MAX_CLIENT_MESSAGE_BYTES;

/// State shared by every handler.
pub struct Shared {
    /// The live matches.
    pub registry: Registry,
    /// Metrics.
    pub metrics: Metrics,
    /// The Prometheus registry the metrics live in.
    pub prometheus: prometheus_client::registry::Registry,
    /// Settings.
    pub config: ServerConfig,
    /// Set when shutdown starts: no new matches or joins.
    pub shutdown: CancellationToken,
    /// Places in the connection limit.
    pub connections: Arc<Semaphore>,
    /// The per-client limits.
    pub clients: Arc<Clients>,
    /// The match tasks (waited for at shutdown).
    pub tasks: TaskTracker,
    /// The runtime the match tasks run on; `None`: the caller's. A match's ticks are due every
    /// 16.7 ms: on a runtime of their own they never wait in a queue behind thousands of
    /// clients' writes (the scheduler lets a thread that wakes from a sleep run first).
    pub match_runtime: Option<tokio::runtime::Handle>,
    /// The most recent finished matches (newest last, at most [`FINISHED_KEPT`]).
    pub finished: Mutex<Vec<Finished>>,
    /// Held while a quick play chooses or hosts its match: concurrent quick plays see each
    /// other's choice (see [`quickplay`]).
    pub quickplay: Mutex<()>,
    /// The replays of the data directory (listed, and being written).
    pub replays: Arc<replays::ReplayIndex>,
    /// The WebTransport listener's port and pinned certificate hash, once it listens
    /// (`GET /api/transport`).
    pub webtransport: std::sync::OnceLock<transport::wt::WtInfo>,
}

/// How many finished matches [`Shared::finished`] remembers.
pub const FINISHED_KEPT: usize = 256;

/// A finished match: where its replay is and the state hash it ended with.
#[derive(Clone, Debug)]
pub struct Finished {
    /// Registry id.
    pub id: String,
    /// The replay file.
    pub replay: std::path::PathBuf,
    /// The last tick.
    pub tick: u64,
    /// `World::state_hash()` at that tick (what `kappa-sim replay` of the file prints).
    pub hash: u64,
}

/// The handlers' state.
pub type AppState = Arc<Shared>;

impl Shared {
    /// Fresh state for `config`; match tasks run on the caller's runtime.
    pub fn new(config: ServerConfig) -> AppState {
        Self::with_match_runtime(config, None)
    }

    /// Fresh state for `config`; match tasks run on `match_runtime` (`None`: the caller's).
    pub fn with_match_runtime(
        config: ServerConfig,
        match_runtime: Option<tokio::runtime::Handle>,
    ) -> AppState {
        let mut prometheus = prometheus_client::registry::Registry::default();
        let metrics = Metrics::register(&mut prometheus);
        let clients = Clients::new(config.edge.clone(), metrics.clone());
        let replays = Arc::new(replays::ReplayIndex::open(
            &config.data_dir,
            config.replay_retention,
        ));
        Arc::new(Self {
            registry: Registry::default(),
            metrics,
            prometheus,
            connections: Arc::new(Semaphore::new(config.max_connections as usize)),
            clients,
            config,
            shutdown: CancellationToken::new(),
            tasks: TaskTracker::new(),
            match_runtime,
            finished: Mutex::new(Vec::new()),
            quickplay: Mutex::new(()),
            replays,
            webtransport: std::sync::OnceLock::new(),
        })
    }

    /// The per-client key of a request from `peer` with `headers` (the trusted proxies'
    /// `X-Forwarded-For` considered). A request with no peer (not from [`edge::serve`]) is the
    /// unspecified address.
    pub fn client(&self, peer: Option<&Peer>, headers: &HeaderMap) -> IpAddr {
        let ip = peer.map_or(IpAddr::V4(Ipv4Addr::UNSPECIFIED), |Peer(a)| {
            self.config.edge.trusted_proxies.client_ip(a.ip(), headers)
        });
        client_key(ip)
    }

    /// Count and log `refusal` of `client`'s request, and answer it.
    pub fn refuse(&self, client: IpAddr, refusal: Refusal) -> Response {
        self.clients.refused(client, refusal, Instant::now());
        refusal.into_response()
    }
}

/// The router: HTTP API, WebSocket, health, metrics, and the built client at `/`; every
/// response with the security headers, every request done within `--request-timeout` (408).
pub fn app(state: AppState) -> Router {
    let mut router = Router::new()
        .route("/api/matches", get(list_matches).post(create_match))
        .route("/api/matches/{id}", get(get_match))
        .route("/api/quickplay", post(quickplay::quickplay))
        .route("/api/replays", get(replays::api::list))
        .route("/api/replays/{id}", get(replays::api::download))
        .route("/ws/{id}", get(websocket))
        .route("/api/transport", get(transports))
        .route("/healthz", get(|| async { "ok" }))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics))
        .layer(DefaultBodyLimit::max(MAX_HTTP_BODY_BYTES));
    if let Some(dir) = &state.config.static_dir {
        router = router.fallback_service(edge::headers::static_client(dir));
    }
    let timeout = state.config.edge.request_timeout;
    router
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            timeout,
        ))
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            count_timeouts,
        ))
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            edge::headers::security_headers,
        ))
        .with_state(state)
}

/// Middleware: count (and log, within bounds) the requests `--request-timeout` answered 408.
async fn count_timeouts(
    State(state): State<AppState>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let client = state.client(req.extensions().get::<Peer>(), req.headers());
    let resp = next.run(req).await;
    if resp.status() == StatusCode::REQUEST_TIMEOUT {
        let r = Refusal {
            limit: Limit::RequestTimeout,
            retry_after: None,
        };
        state.clients.refused(client, r, Instant::now());
    }
    resp
}

/// A JSON error body `{"error": "…"}` with a status.
pub(crate) fn error(status: StatusCode, text: &str) -> Response {
    (status, Json(serde_json::json!({ "error": text }))).into_response()
}

/// 503 while the server shuts down: hosting and quick play are refused then.
pub(crate) fn shutting_down(state: &AppState) -> Option<Response> {
    state.shutdown.is_cancelled().then(|| {
        error(
            StatusCode::SERVICE_UNAVAILABLE,
            "the server is shutting down",
        )
    })
}

/// The answer to a request body that could not be read: over the size limit, the client's
/// `BodySize` refusal (413, counted and logged like every refusal); otherwise 400 with the
/// extractor's text.
pub(crate) fn body_rejected(
    state: &AppState,
    client: IpAddr,
    status: StatusCode,
    text: &str,
) -> Response {
    if status == StatusCode::PAYLOAD_TOO_LARGE {
        let r = Refusal {
            limit: Limit::BodySize,
            retry_after: None,
        };
        return state.refuse(client, r);
    }
    error(StatusCode::BAD_REQUEST, text)
}

async fn create_match(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    body: Result<Json<CreateMatch>, axum::extract::rejection::JsonRejection>,
) -> Response {
    if let Some(r) = shutting_down(&state) {
        return r;
    }
    let client = state.client(peer.as_deref(), &headers);
    if let Err(r) = state.clients.take_create(client, Instant::now()) {
        return state.refuse(client, r);
    }
    let Json(req) = match body {
        Ok(b) => b,
        Err(e) => return body_rejected(&state, client, e.status(), &e.body_text()),
    };
    let hosting = match req.hosting() {
        Ok(h) => h,
        Err(e) => return error(StatusCode::BAD_REQUEST, &e),
    };
    match host_match(&state, client, hosting) {
        Ok(entry) => (StatusCode::CREATED, Json(Created::of(&entry))).into_response(),
        Err(refused) => refused_answer(&state, client, refused),
    }
}

/// Start the match `hosting` describes for `client`, with a fresh seed.
///
/// # Errors
/// [`InsertRefused`]: the server is full, or the client is at its cap of open matches.
pub(crate) fn host_match(
    state: &AppState,
    client: IpAddr,
    hosting: Hosting,
) -> Result<Arc<MatchEntry>, InsertRefused> {
    let seed = u64::from_le_bytes(random_bytes::<8>());
    spawn_hosted_match(state, Some(client), hosting, seed)
}

/// The answer to a host whose match the registry refused.
pub(crate) fn refused_answer(state: &AppState, client: IpAddr, refused: InsertRefused) -> Response {
    match refused {
        InsertRefused::HostCap => {
            let wait = state.config.edge.unjoined_match_timeout;
            let r = Refusal {
                limit: Limit::OpenMatches,
                retry_after: Some(wait),
            };
            state.refuse(client, r)
        }
        InsertRefused::Full => error(
            StatusCode::SERVICE_UNAVAILABLE,
            "the server runs as many matches as it can",
        ),
    }
}

/// Start a match task and register it. `None` at the match limit.
pub fn spawn_match(
    state: &AppState,
    config: MatchConfig,
    max_players: u8,
    seed: u64,
    bots: u8,
) -> Option<Arc<MatchEntry>> {
    let hosting = Hosting {
        config,
        max_players,
        bots,
        private: false,
        spectator_delay_seconds: 0,
    };
    spawn_hosted_match(state, None, hosting, seed).ok()
}

/// As [`spawn_match`], for the client `host` (its per-client key): refused when it already
/// hosts `--max-open-matches-per-client` matches nobody else opened a session on; ended after
/// `--unjoined-match-timeout` if nobody at all has by then. A `private` match is unlisted; a
/// spectator delay gives its spectators the lagged mirror of the match (`game/mirror.rs`).
///
/// # Errors
/// [`InsertRefused`]: the server is full, or the host is at its cap.
pub fn spawn_hosted_match(
    state: &AppState,
    host: Option<IpAddr>,
    hosting: Hosting,
    seed: u64,
) -> Result<Arc<MatchEntry>, InsertRefused> {
    let Hosting {
        config,
        max_players,
        bots,
        private,
        spectator_delay_seconds,
    } = hosting;
    let (tx, rx) = mpsc::channel(MATCH_COMMAND_QUEUE);
    // Until the task publishes: a delayed match starts for its spectators after the delay.
    let occupancy = Arc::new(Mutex::new(Occupancy {
        spectator_wait_ticks: u64::from(hosting.spectator_delay_seconds)
            * u64::from(kappa_sim::config::TICKS_PER_SECOND),
        ..Occupancy::default()
    }));
    let cap = state.config.edge.max_open_matches_per_client;
    let entry = state
        .registry
        .insert_hosted(host.map(|h| (h, cap)), |id, code| MatchEntry {
            id,
            code,
            config,
            max_players,
            created: Instant::now(),
            tx,
            occupancy: occupancy.clone(),
            host,
            claimed: false.into(),
            touched: false.into(),
            private,
            spectator_delay_seconds,
            closing: false.into(),
            handed_out: Mutex::new(Vec::new()),
        })?;
    let settings = MatchSettings {
        id: entry.id.clone(),
        config,
        max_players,
        snapshot_rate: state.config.snapshot_rate,
        empty_timeout: state.config.empty_match_timeout,
        data_dir: state.config.data_dir.clone(),
        seed,
        bots,
        spectator_delay_seconds,
    };
    let st = state.clone();
    let id = entry.id.clone();
    state.metrics.matches.inc();
    let task = async move {
        let result = match_task::run(
            settings,
            rx,
            occupancy,
            st.metrics.clone(),
            st.replays.clone(),
        )
        .await;
        st.registry.remove(&id);
        if let Some((replay, tick, hash)) = result {
            // Never poisoned: the lock only guards a push and a drain.
            let mut f = st.finished.lock().unwrap_or_else(|e| e.into_inner());
            if f.len() == FINISHED_KEPT {
                f.remove(0);
            }
            f.push(Finished {
                id: id.clone(),
                replay,
                tick,
                hash,
            });
        }
        st.metrics.matches.dec();
    };
    match &state.match_runtime {
        Some(rt) => drop(state.tasks.spawn_on(task, rt)),
        None => drop(state.tasks.spawn(task)),
    }
    if host.is_some() {
        reclaim_if_never_joined(state, entry.clone());
    }
    info!(match_id = %entry.id, code = %entry.code, %seed, surface = %config.surface, "match created");
    Ok(entry)
}

/// End `entry` after `--unjoined-match-timeout` unless somebody opened a session on it by then.
fn reclaim_if_never_joined(state: &AppState, entry: Arc<MatchEntry>) {
    let wait = state.config.edge.unjoined_match_timeout;
    let shutdown = state.shutdown.clone();
    drop(state.tasks.spawn(async move {
        tokio::select! {
            () = tokio::time::sleep(wait) => {}
            () = shutdown.cancelled() => return,
        }
        if !entry.touched.load(Ordering::Relaxed) {
            info!(match_id = %entry.id, "nobody joined the match: it ends");
            entry.closing.store(true, Ordering::Relaxed);
            let _ = entry.tx.send(Command::Shutdown).await;
        }
    }));
}

async fn list_matches(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
) -> Response {
    let client = state.client(peer.as_deref(), &headers);
    if let Err(r) = state.clients.take_lobby(client, Instant::now()) {
        return state.refuse(client, r);
    }
    Json(state.registry.list()).into_response()
}

async fn get_match(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Response {
    let client = state.client(peer.as_deref(), &headers);
    if let Err(r) = state.clients.take_lobby(client, Instant::now()) {
        return state.refuse(client, r);
    }
    match state.registry.get(&id) {
        Some(m) => Json(m.summary()).into_response(),
        None => error(StatusCode::NOT_FOUND, "no such match"),
    }
}

/// Query of the WebSocket URL.
#[derive(Debug, Deserialize)]
pub struct WsQuery {
    /// `player` or `spectator`.
    pub role: Option<String>,
    /// Display name.
    pub name: Option<String>,
}

async fn websocket(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    Path(id): Path<String>,
    Query(q): Query<WsQuery>,
    ws: WebSocketUpgrade,
) -> Response {
    if state.shutdown.is_cancelled() {
        return error(
            StatusCode::SERVICE_UNAVAILABLE,
            "the server is shutting down",
        );
    }
    let client = state.client(peer.as_deref(), &headers);
    if !state.config.edge.allowed_origins.allows(&headers) {
        let r = Refusal {
            limit: Limit::Origin,
            retry_after: None,
        };
        return state.refuse(client, r);
    }
    let Some(entry) = state.registry.get(&id) else {
        return error(StatusCode::NOT_FOUND, "no such match");
    };
    let role = match q.role.as_deref() {
        None => None,
        Some("player") => Some(Role::Player),
        Some("spectator") => Some(Role::Spectator),
        Some(_) => return error(StatusCode::BAD_REQUEST, "role must be player or spectator"),
    };
    if q.name.as_ref().is_some_and(|n| n.len() > MAX_NAME_BYTES) {
        return error(StatusCode::BAD_REQUEST, "name too long");
    }
    let Ok(permit) = state.connections.clone().try_acquire_owned() else {
        let before = state.metrics.connections_refused.inc();
        // A flood would write a line per attempt: the first refusal and every 1000th warn.
        if before % 1000 == 0 {
            warn!(
                refused_total = before + 1,
                limit = state.config.max_connections,
                "connection limit reached"
            );
        } else {
            tracing::debug!(
                limit = state.config.max_connections,
                "connection limit reached"
            );
        }
        return error(StatusCode::SERVICE_UNAVAILABLE, "the server is full");
    };
    let slot = match state.clients.websocket(client, Instant::now()) {
        Ok(s) => s,
        Err(r) => return state.refuse(client, r),
    };
    entry.touched.store(true, Ordering::Relaxed);
    entry.session_opened();
    if entry.host != Some(client) {
        entry.claimed.store(true, Ordering::Relaxed);
    }
    let metrics = state.metrics.clone();
    let join_timeout = state.config.edge.join_timeout;
    let requested = session::Requested { role, name: q.name };
    ws.read_buffer_size(WS_READ_BUFFER_BYTES)
        .max_message_size(TRANSPORT_FRAME_LIMIT)
        .max_frame_size(TRANSPORT_FRAME_LIMIT)
        .on_upgrade(move |socket| async move {
            let halves = transport::ws::split(socket);
            let kind = transport::Kind::Ws;
            session::run(
                halves,
                kind,
                entry,
                requested,
                metrics,
                join_timeout,
                permit,
            )
            .await;
            drop(slot);
        })
}

/// `GET /api/transport`: `{"webtransport": null}` or `{"webtransport": {"port", "path",
/// "certificateHashes"}}` (the hashes a browser pins with `serverCertificateHashes`).
async fn transports(State(state): State<AppState>) -> Response {
    Json(serde_json::json!({ "webtransport": state.webtransport.get() })).into_response()
}

async fn readyz(State(state): State<AppState>) -> Response {
    if state.shutdown.is_cancelled() {
        error(StatusCode::SERVICE_UNAVAILABLE, "shutting down")
    } else {
        "ready".into_response()
    }
}

async fn metrics(State(state): State<AppState>) -> Response {
    let mut out = String::new();
    if let Err(e) = prometheus_client::encoding::text::encode(&mut out, &state.prometheus) {
        return error(StatusCode::INTERNAL_SERVER_ERROR, &format!("metrics: {e}"));
    }
    let mut resp = out.into_response();
    resp.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/openmetrics-text; version=1.0.0; charset=utf-8"),
    );
    resp
}

/// Serve until `shutdown` resolves; then refuse new matches and joins, end every match (each
/// finishes its tick, kicks its clients and writes its replay), and return.
///
/// # Errors
/// If serving fails (the listener breaks).
pub async fn run(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> anyhow::Result<()> {
    run_with(listener, None, state, shutdown).await
}

/// As [`run`], also accepting WebTransport sessions on `wt` (until shutdown starts; its
/// sessions are drained with the WebSocket ones).
///
/// # Errors
/// If serving fails (the listener breaks).
pub async fn run_with(
    listener: TcpListener,
    wt: Option<transport::wt::WtListener>,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> anyhow::Result<()> {
    let wt_task = wt.map(|wt| {
        let _ = state.webtransport.set(wt.info());
        tokio::spawn(transport::wt::serve(wt, state.clone()))
    });
    let router = app(state.clone());
    let st = state.clone();
    let stop = async move {
        shutdown.await;
        info!("shutdown: refusing new joins, ending matches");
        st.shutdown.cancel();
        for tx in st.registry.senders() {
            let _ = tx.send(Command::Shutdown).await;
        }
        st.tasks.close();
        st.tasks.wait().await;
        info!("shutdown: every match ended and wrote its replay");
    };
    edge::serve::serve(listener, router, state.clients.clone(), stop).await;
    if let Some(t) = wt_task {
        // It stops accepting as soon as shutdown starts.
        let _ = t.await;
    }
    // The HTTP server's graceful shutdown does not track upgraded WebSocket connections: without
    // this wait the process could exit before the session writers have sent their Kick. Every
    // session holds a place of the connection limit until it has closed, so having them all back
    // means every client was told (each writer gives up on a peer that does not read after 5 s).
    let places = state.config.max_connections;
    match tokio::time::timeout(
        SESSION_DRAIN_TIMEOUT,
        state.connections.acquire_many(places),
    )
    .await
    {
        Ok(_) => info!("shutdown: every session closed"),
        Err(_) => warn!(
            open = places as usize - state.connections.available_permits(),
            "shutdown: sessions still open after the drain timeout"
        ),
    }
    Ok(())
}
