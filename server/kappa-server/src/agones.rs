//! The Agones lifecycle (cargo feature `agones`, off by default): how one `kappa-server` process
//! behaves as an Agones `GameServer`. See `deploy/agones/README.md` for the cluster side.
//!
//! | when | SDK call |
//! |---|---|
//! | the socket listens | `Ready` |
//! | every [`HEALTH_PING_EVERY`], while `GET /healthz` on the server's own socket answers 200 | one `Health` ping |
//! | the match counts change | `SetLabel` `kappa-matches`, `kappa-players`, `kappa-open` (Kubernetes labels `agones.dev/sdk-kappa-…`) |
//! | a match gets its first player (or fills: `KAPPA_AGONES_ALLOCATE=full`) | `Allocate`, once |
//! | allocated, and every match it hosted has ended and written its replay | ends the session: the server drains as on SIGTERM |
//! | `run` has returned (every replay flushed, every session closed) | `Shutdown` |
//!
//! SIGTERM (what Agones sends when it deletes the pod) drains as without Agones; `Shutdown` follows
//! the drain. The SDK server's address comes from the variables its sidecar injects
//! (`AGONES_SDK_GRPC_PORT`, optionally `AGONES_SDK_GRPC_HOST`, default `http://localhost`).
//!
//! Settings, from the environment (the Fleet sets them):
//! - `KAPPA_AGONES`: `auto` (default: on when `AGONES_SDK_GRPC_PORT` is set, so the same binary
//!   runs outside a cluster), `on`, `off`.
//! - `KAPPA_AGONES_ALLOCATE`: `first-player` (default), `full`, `never` — when to self-`Allocate`.
//! - `KAPPA_AGONES_MATCHES_PER_SERVER`: matches after which `kappa-open` turns `false` (default 16).
//! - `KAPPA_AGONES_ALLOCATED_IDLE_SECONDS`: an allocated server that never got a match ends its
//!   session after this long (default 120).

use std::future::Future;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use kappa_server::AppState;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::sync::mpsc::error::TrySendError;
use tokio::task::JoinHandle;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;
use tracing::{debug, info, warn};

/// Agones' health model as the Fleet declares it (`health.periodSeconds`,
/// `health.failureThreshold` in deploy/agones/fleet.yaml; tests/agones/validate.sh checks that they
/// agree): a ping is due every period, and the server is `Unhealthy` after this many missed ones.
pub(crate) const HEALTH_PERIOD: Duration = Duration::from_secs(5);
/// See [`HEALTH_PERIOD`].
pub(crate) const HEALTH_FAILURE_THRESHOLD: u32 = 3;
/// Pings go out more often than the period, so one late ping is never a missed period.
pub(crate) const HEALTH_PING_EVERY: Duration = Duration::from_secs(2);
const _: () = assert!(HEALTH_PING_EVERY.as_millis() * 2 <= HEALTH_PERIOD.as_millis());
/// How long the self-probe of `GET /healthz` may take.
const PROBE_TIMEOUT: Duration = Duration::from_secs(1);
/// How often the match counts are read.
const WATCH_EVERY: Duration = Duration::from_millis(250);
/// The longest wait for a background task or for `Shutdown` at exit (well inside the pod's
/// termination grace period).
const FINISH_TIMEOUT: Duration = Duration::from_secs(3);
/// Pause before the `GameServer` watch is re-opened after it broke.
const REWATCH_AFTER: Duration = Duration::from_secs(1);

/// `SetLabel` keys. The sidecar prefixes them with `agones.dev/sdk-`, so the label keys are
/// `agones.dev/sdk-kappa-matches` etc.; a key with a `/` of its own would be no valid label key.
pub(crate) const LABEL_MATCHES: &str = "kappa-matches";
/// Connected players (bots included) over all matches.
pub(crate) const LABEL_PLAYERS: &str = "kappa-players";
/// `true` while the server takes more matches (the lobby's allocation selector packs onto it).
pub(crate) const LABEL_OPEN: &str = "kappa-open";

/// When the server allocates itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum AllocatePolicy {
    /// When any match has a player: a `Ready` server is never scaled down under a match.
    FirstPlayer,
    /// When any match has all its player slots taken.
    Full,
    /// Never: only the lobby allocates (`GameServerAllocation`).
    Never,
}

#[derive(Clone, Copy, Debug)]
struct Settings {
    allocate: AllocatePolicy,
    matches_per_server: usize,
    allocated_idle: Duration,
}

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok().filter(|v| !v.trim().is_empty())
}

impl Settings {
    /// `None` when the Agones integration is off.
    fn from_env() -> anyhow::Result<Option<Self>> {
        let on = match env("KAPPA_AGONES").as_deref().map(str::trim) {
            None | Some("auto") => env("AGONES_SDK_GRPC_PORT").is_some(),
            Some("on" | "1" | "true") => true,
            Some("off" | "0" | "false") => false,
            Some(v) => bail!("KAPPA_AGONES={v}: want auto, on or off"),
        };
        if !on {
            return Ok(None);
        }
        let allocate = match env("KAPPA_AGONES_ALLOCATE").as_deref().map(str::trim) {
            None | Some("first-player") => AllocatePolicy::FirstPlayer,
            Some("full") => AllocatePolicy::Full,
            Some("never") => AllocatePolicy::Never,
            Some(v) => bail!("KAPPA_AGONES_ALLOCATE={v}: want first-player, full or never"),
        };
        let number = |name: &str, default: u64| -> anyhow::Result<u64> {
            env(name).map_or(Ok(default), |v| {
                v.trim()
                    .parse()
                    .with_context(|| format!("{name}={v}: want a whole number"))
            })
        };
        let matches_per_server = number("KAPPA_AGONES_MATCHES_PER_SERVER", 16)?;
        if matches_per_server == 0 || matches_per_server > kappa_server::config::MAX_MATCHES as u64
        {
            bail!(
                "KAPPA_AGONES_MATCHES_PER_SERVER must be 1..={}",
                kappa_server::config::MAX_MATCHES
            );
        }
        Ok(Some(Self {
            allocate,
            matches_per_server: matches_per_server as usize,
            allocated_idle: Duration::from_secs(number(
                "KAPPA_AGONES_ALLOCATED_IDLE_SECONDS",
                120,
            )?),
        }))
    }
}

/// The lifecycle: inert when the integration is off.
pub(crate) struct Agones(Option<Live>);

struct Live {
    sdk: agones::Sdk,
    /// Cancelled when an allocated server's session is over (it then drains and exits).
    session_over: CancellationToken,
    /// Stops the background tasks before `Shutdown`.
    stop: CancellationToken,
    tasks: Vec<JoinHandle<()>>,
}

impl Agones {
    /// Connect to the SDK server and mark the game server `Ready` (call once the socket at `addr`
    /// listens), then start the health pings and the match watcher.
    ///
    /// # Errors
    /// When the settings are invalid, or the integration is on and the SDK server cannot be
    /// reached (the SDK gives up after 30 s) or refuses `Ready`.
    pub(crate) async fn start(state: &AppState, addr: SocketAddr) -> anyhow::Result<Self> {
        let Some(settings) = Settings::from_env()? else {
            debug!("agones: off (no AGONES_SDK_GRPC_PORT)");
            return Ok(Self(None));
        };
        let mut sdk = agones::Sdk::new_with_host(None, None, None).await.context(
            "connect to the Agones SDK server (AGONES_SDK_GRPC_HOST, AGONES_SDK_GRPC_PORT)",
        )?;
        sdk.ready().await.context("Agones SDK: Ready")?;
        info!(
            ?settings,
            health_period_seconds = HEALTH_PERIOD.as_secs(),
            health_failure_threshold = HEALTH_FAILURE_THRESHOLD,
            "agones: Ready"
        );
        let session_over = CancellationToken::new();
        let stop = CancellationToken::new();
        let allocated = Arc::new(AtomicBool::new(false));
        let tasks = vec![
            tokio::spawn(health(sdk.clone(), state.clone(), addr, stop.clone())),
            tokio::spawn(watch_gameserver(
                sdk.clone(),
                allocated.clone(),
                stop.clone(),
            )),
            tokio::spawn(watch_matches(
                sdk.clone(),
                state.clone(),
                settings,
                allocated,
                session_over.clone(),
                stop.clone(),
            )),
        ];
        Ok(Self(Some(Live {
            sdk,
            session_over,
            stop,
            tasks,
        })))
    }

    /// The server's shutdown trigger: `signal` (SIGTERM, Ctrl-C), or the end of an allocated
    /// session.
    pub(crate) fn shutdown_on(
        &self,
        signal: impl Future<Output = ()> + Send + 'static,
    ) -> impl Future<Output = ()> + Send + 'static {
        let over = self.0.as_ref().map(|l| l.session_over.clone());
        async move {
            match over {
                None => signal.await,
                Some(over) => tokio::select! {
                    () = signal => {}
                    () = over.cancelled() => info!("agones: session over, draining"),
                },
            }
        }
    }

    /// After `run` has returned (every match ended and flushed its replay): stop the pings and
    /// watchers, then `Shutdown`. A failing `Shutdown` is only logged: Agones deletes a pod whose
    /// game server exited anyway.
    pub(crate) async fn finish(self) {
        let Some(mut live) = self.0 else { return };
        live.stop.cancel();
        for task in live.tasks {
            // A task stuck in a call to a sidecar that hangs must not hold up the exit.
            let abort = task.abort_handle();
            if tokio::time::timeout(FINISH_TIMEOUT, task).await.is_err() {
                abort.abort();
            }
        }
        match tokio::time::timeout(FINISH_TIMEOUT, live.sdk.shutdown()).await {
            Ok(Ok(())) => info!("agones: Shutdown"),
            Ok(Err(e)) => warn!(error = %anyhow::Error::from(e), "agones: Shutdown failed"),
            Err(_) => warn!("agones: Shutdown timed out"),
        }
    }
}

/// Sleep `d`; `false` when `stop` came first.
async fn pause(d: Duration, stop: &CancellationToken) -> bool {
    tokio::select! {
        () = stop.cancelled() => false,
        () = tokio::time::sleep(d) => true,
    }
}

/// `GET /healthz` on the server's own socket: the accept loop and the HTTP stack answer.
async fn probe(addr: SocketAddr) -> bool {
    let ip = match addr.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        IpAddr::V6(ip) if ip.is_unspecified() => IpAddr::V6(Ipv6Addr::LOCALHOST),
        ip => ip,
    };
    let target = SocketAddr::new(ip, addr.port());
    let answer = async {
        let mut s = tokio::net::TcpStream::connect(target).await?;
        s.write_all(b"GET /healthz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n")
            .await?;
        let mut head = [0u8; 12];
        s.read_exact(&mut head).await?;
        Ok::<bool, std::io::Error>(&head == b"HTTP/1.1 200")
    };
    matches!(
        tokio::time::timeout(PROBE_TIMEOUT, answer).await,
        Ok(Ok(true))
    )
}

/// One `Health` ping every [`HEALTH_PING_EVERY`] while the server answers its own `/healthz`
/// (or is draining on purpose): a wedged server stops pinging and Agones marks it `Unhealthy`.
async fn health(sdk: agones::Sdk, state: AppState, addr: SocketAddr, stop: CancellationToken) {
    let mut pings = sdk.health_check();
    let mut misses = 0u32;
    loop {
        if state.shutdown.is_cancelled() || probe(addr).await {
            misses = 0;
            match pings.try_send(()) {
                Ok(()) => {}
                // The stream is congested: this period's ping is already queued.
                Err(TrySendError::Full(())) => {}
                // The Health stream broke (the sidecar restarted): open a new one.
                Err(TrySendError::Closed(())) => {
                    warn!("agones: the Health stream closed; reopening it");
                    pings = sdk.health_check();
                    let _ = pings.try_send(());
                }
            }
        } else {
            misses += 1;
            warn!(
                misses,
                "agones: /healthz did not answer; no Health ping this time"
            );
        }
        if !pause(HEALTH_PING_EVERY, &stop).await {
            return;
        }
    }
}

/// Follows the `GameServer` record: learns when the lobby allocated it (`GameServerAllocation`).
async fn watch_gameserver(
    mut sdk: agones::Sdk,
    allocated: Arc<AtomicBool>,
    stop: CancellationToken,
) {
    loop {
        let opened = tokio::select! {
            () = stop.cancelled() => return,
            r = sdk.watch_gameserver() => r,
        };
        match opened {
            Ok(mut stream) => loop {
                let next = tokio::select! {
                    () = stop.cancelled() => return,
                    m = stream.message() => m,
                };
                match next {
                    Ok(Some(gs)) => {
                        let state = gs.status.map(|s| s.state).unwrap_or_default();
                        if state == "Allocated" && !allocated.swap(true, Ordering::AcqRel) {
                            info!("agones: the game server is Allocated");
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        debug!(error = %e, "agones: the GameServer watch broke");
                        break;
                    }
                }
            },
            Err(e) => debug!(error = %anyhow::Error::from(e), "agones: WatchGameServer failed"),
        }
        if !pause(REWATCH_AFTER, &stop).await {
            return;
        }
    }
}

/// What the labels say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Labels {
    matches: usize,
    players: u64,
    open: bool,
}

/// A marker that changes whenever a match finishes (the newest finished match's id).
fn newest_finished(state: &AppState) -> Option<String> {
    // Never poisoned: the lock only guards a push and a drain.
    let f = state.finished.lock().unwrap_or_else(|e| e.into_inner());
    f.last().map(|m| m.id.clone())
}

/// Publishes the match counts as labels, self-allocates per the policy, and ends an allocated
/// session once every match it hosted has ended (each writes its replay before it leaves the
/// registry).
async fn watch_matches(
    mut sdk: agones::Sdk,
    state: AppState,
    settings: Settings,
    allocated: Arc<AtomicBool>,
    session_over: CancellationToken,
    stop: CancellationToken,
) {
    let mut published: [Option<String>; 3] = Default::default();
    let mut self_allocated = false;
    // Since the allocation: when it was seen, and whether a match has been hosted since.
    let mut allocated_at: Option<(Instant, Option<String>)> = None;
    let mut hosted = false;
    let mut saw_shutdown = false;
    loop {
        // A round every WATCH_EVERY, and one at once when the drain starts (kappa-open=false
        // before the matches end).
        tokio::select! {
            () = stop.cancelled() => return,
            () = tokio::time::sleep(WATCH_EVERY) => {}
            () = state.shutdown.cancelled(), if !saw_shutdown => saw_shutdown = true,
        }
        let list = state.registry.list();
        let players: u64 = list.iter().map(|m| u64::from(m.players)).sum();
        let draining = state.shutdown.is_cancelled() || session_over.is_cancelled();
        let labels = Labels {
            matches: list.len(),
            players,
            open: !draining && list.len() < settings.matches_per_server,
        };
        let values = [
            (LABEL_MATCHES, labels.matches.to_string()),
            (LABEL_PLAYERS, labels.players.to_string()),
            (LABEL_OPEN, labels.open.to_string()),
        ];
        for (i, (key, value)) in values.into_iter().enumerate() {
            if published[i].as_deref() == Some(value.as_str()) {
                continue;
            }
            match sdk.set_label(key, value.clone()).await {
                Ok(()) => {
                    debug!(key, %value, "agones: label set");
                    published[i] = Some(value);
                }
                // Tried again on the next round.
                Err(e) => warn!(key, error = %anyhow::Error::from(e), "agones: SetLabel failed"),
            }
        }
        if draining {
            continue;
        }
        let trigger = match settings.allocate {
            AllocatePolicy::FirstPlayer => list.iter().any(|m| m.players > 0),
            AllocatePolicy::Full => list.iter().any(|m| m.players >= u32::from(m.max_players)),
            AllocatePolicy::Never => false,
        };
        if trigger && !self_allocated {
            match sdk.allocate().await {
                Ok(()) => {
                    self_allocated = true;
                    allocated.store(true, Ordering::Release);
                    info!(policy = ?settings.allocate, matches = labels.matches, players, "agones: Allocate");
                }
                Err(e) => warn!(error = %anyhow::Error::from(e), "agones: Allocate failed"),
            }
        }
        if !allocated.load(Ordering::Acquire) {
            continue;
        }
        let (since, finished_then) =
            allocated_at.get_or_insert_with(|| (Instant::now(), newest_finished(&state)));
        hosted |= !list.is_empty() || newest_finished(&state) != *finished_then;
        let idle = !hosted && since.elapsed() >= settings.allocated_idle;
        if list.is_empty() && (hosted || idle) {
            info!(
                hosted,
                "agones: session over: every match ended and wrote its replay"
            );
            // Closed first, so that no allocation packs a match onto a server that is leaving.
            if let Err(e) = sdk.set_label(LABEL_OPEN, "false").await {
                warn!(error = %anyhow::Error::from(e), "agones: SetLabel failed");
            }
            published[2] = Some("false".into());
            session_over.cancel();
        }
    }
}
