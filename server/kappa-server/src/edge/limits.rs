//! The per-client table: each client's token buckets (match creation, lobby reads) and counts
//! (HTTP connections, WebSocket sessions), the refusal they lead to (429 with `Retry-After` and a
//! JSON error naming the limit), and the refusal log's own limit (no log flood).
//!
//! Memory is bounded: an entry that holds nothing (no connection open, buckets full, no recent
//! log line) is forgotten at the next sweep, which loses nothing; past [`MAX_CLIENTS`] busy
//! entries, new clients share one overflow entry.

use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use axum::Json;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use tracing::{debug, warn};

use super::bucket::{Bucket, Rate};
use super::settings::EdgeConfig;
use crate::metrics::{LimitLabel, Metrics};

/// Clients tracked at once before new ones share the overflow entry.
pub const MAX_CLIENTS: usize = 100_000;
/// How often idle entries are swept.
const SWEEP_INTERVAL: Duration = Duration::from_secs(30);
/// How often a full table is swept.
const FULL_SWEEP_INTERVAL: Duration = Duration::from_secs(1);
/// One refusal line per client per this long at most.
const LOG_INTERVAL_PER_CLIENT: Duration = Duration::from_secs(60);
/// Refusal lines in all: 20 at once, then one a second.
const LOG_RATE: Rate = Rate::new(20, 60);
/// The key clients beyond [`MAX_CLIENTS`] share.
const OVERFLOW: IpAddr = IpAddr::V4(Ipv4Addr::UNSPECIFIED);

/// A limit at the edge (the `limit` of the JSON error and of `kappa_http_refused_total`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Limit {
    /// Match creation rate (`--create-burst`, `--create-per-minute`).
    MatchCreation,
    /// Matches hosted that nobody else joined (`--max-open-matches-per-client`).
    OpenMatches,
    /// Lobby reads (`--lobby-burst`, `--lobby-per-minute`).
    LobbyPolling,
    /// Simultaneous HTTP connections (`--max-connections-per-client`).
    Connections,
    /// Simultaneous WebSocket sessions (`--max-websockets-per-client`).
    Websockets,
    /// The page's origin is not allowed (`--allowed-origin`; 403).
    Origin,
    /// The request head did not arrive within `--header-read-timeout` (connection cut).
    HeaderTimeout,
    /// The request was not done within `--request-timeout` (408).
    RequestTimeout,
    /// The body is over the API's limit (413).
    BodySize,
}

impl Limit {
    /// Its name in errors and metrics.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::MatchCreation => "match_creation",
            Self::OpenMatches => "open_matches",
            Self::LobbyPolling => "lobby_polling",
            Self::Connections => "connections_per_client",
            Self::Websockets => "websockets_per_client",
            Self::Origin => "origin",
            Self::HeaderTimeout => "header_timeout",
            Self::RequestTimeout => "request_timeout",
            Self::BodySize => "body_size",
        }
    }

    const fn text(self) -> &'static str {
        match self {
            Self::MatchCreation => "too many matches created from your address; wait a little",
            Self::OpenMatches => {
                "your address already hosts as many matches nobody has joined as it may"
            }
            Self::LobbyPolling => "the lobby is read too often from your address",
            Self::Connections => "too many connections from your address",
            Self::Websockets => "too many game sessions from your address",
            Self::Origin => "this page's origin may not open game sessions here",
            Self::HeaderTimeout => "the request head took too long",
            Self::RequestTimeout => "the request took too long",
            Self::BodySize => "the request body is too large",
        }
    }
}

/// A refused request: which limit, and when to try again (`None`: do not, as is).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Refusal {
    /// The limit.
    pub limit: Limit,
    /// `Retry-After`.
    pub retry_after: Option<Duration>,
}

impl Refusal {
    /// The status it is answered with.
    #[must_use]
    pub const fn status(&self) -> StatusCode {
        match self.limit {
            Limit::Origin => StatusCode::FORBIDDEN,
            Limit::RequestTimeout | Limit::HeaderTimeout => StatusCode::REQUEST_TIMEOUT,
            Limit::BodySize => StatusCode::PAYLOAD_TOO_LARGE,
            _ => StatusCode::TOO_MANY_REQUESTS,
        }
    }

    /// `Retry-After` in whole seconds (at least 1).
    #[must_use]
    pub fn retry_after_seconds(&self) -> Option<u64> {
        self.retry_after
            .map(|d| d.as_secs() + u64::from(d.subsec_nanos() > 0))
            .map(|s| s.max(1))
    }
}

impl IntoResponse for Refusal {
    fn into_response(self) -> Response {
        let secs = self.retry_after_seconds();
        let body = serde_json::json!({
            "error": self.limit.text(),
            "limit": self.limit.name(),
            "retry_after_seconds": secs,
        });
        let mut resp = (self.status(), Json(body)).into_response();
        if let Some(s) = secs {
            resp.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        resp
    }
}

/// What the table knows of one client.
#[derive(Debug)]
struct Client {
    create: Bucket,
    lobby: Bucket,
    http: u32,
    websockets: u32,
    logged: Option<Instant>,
}

impl Client {
    fn new(config: &EdgeConfig, now: Instant) -> Self {
        Self {
            create: Bucket::full(config.create_rate, now),
            lobby: Bucket::full(config.lobby_rate, now),
            http: 0,
            websockets: 0,
            logged: None,
        }
    }

    fn is_idle(&self, config: &EdgeConfig, now: Instant) -> bool {
        self.http == 0
            && self.websockets == 0
            && self.create.is_full(config.create_rate, now)
            && self.lobby.is_full(config.lobby_rate, now)
            && self
                .logged
                .is_none_or(|t| now.saturating_duration_since(t) >= LOG_INTERVAL_PER_CLIENT)
    }
}

struct Table {
    clients: HashMap<IpAddr, Client>,
    swept: Instant,
    log: Bucket,
}

/// Every client's limits.
pub struct Clients {
    config: EdgeConfig,
    metrics: Metrics,
    table: Mutex<Table>,
}

/// Which count a [`Slot`] holds a place in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Count {
    Http,
    Websockets,
}

/// A place in a client's count of connections or sessions, given back on drop.
pub struct Slot {
    clients: Arc<Clients>,
    key: IpAddr,
    count: Count,
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut t = self.clients.lock();
        if let Some(c) = t.clients.get_mut(&self.key) {
            match self.count {
                Count::Http => c.http = c.http.saturating_sub(1),
                Count::Websockets => c.websockets = c.websockets.saturating_sub(1),
            }
        }
    }
}

/// What [`Clients::connection`] decided.
pub enum Admission {
    /// Serve it.
    Serve(Slot),
    /// Over the limit: answer every request 429 and close (the slot still counts it).
    Refuse(Slot, Refusal),
    /// Far over the limit: close at once.
    Drop,
}

impl Clients {
    /// An empty table for `config`'s limits; refusals are counted in `metrics`.
    #[must_use]
    pub fn new(config: EdgeConfig, metrics: Metrics) -> Arc<Self> {
        let now = Instant::now();
        Arc::new(Self {
            config,
            metrics,
            table: Mutex::new(Table {
                clients: HashMap::new(),
                swept: now,
                log: Bucket::full(LOG_RATE, now),
            }),
        })
    }

    /// The settings.
    #[must_use]
    pub fn config(&self) -> &EdgeConfig {
        &self.config
    }

    fn lock(&self) -> MutexGuard<'_, Table> {
        // Held only for map updates that cannot panic half-way.
        self.table.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Clients tracked now.
    #[must_use]
    pub fn len(&self) -> usize {
        self.lock().clients.len()
    }

    /// Whether no client is tracked.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Run `f` on `key`'s entry (made if new; swept first when due); also the key the entry is
    /// under (the overflow key when the table is full).
    fn with<R>(&self, key: IpAddr, now: Instant, f: impl FnOnce(&mut Client) -> R) -> (IpAddr, R) {
        let mut t = self.lock();
        let since = now.saturating_duration_since(t.swept);
        // A full table is swept sooner, but still at most once a second: a sweep walks every
        // entry, and a table full of busy clients must not cost that on every request.
        if since >= SWEEP_INTERVAL
            || (t.clients.len() >= MAX_CLIENTS && since >= FULL_SWEEP_INTERVAL)
        {
            let config = &self.config;
            t.clients.retain(|_, c| !c.is_idle(config, now));
            t.swept = now;
        }
        let key = if t.clients.len() >= MAX_CLIENTS && !t.clients.contains_key(&key) {
            OVERFLOW
        } else {
            key
        };
        let c = t
            .clients
            .entry(key)
            .or_insert_with(|| Client::new(&self.config, now));
        (key, f(c))
    }

    /// Take a match-creation token.
    ///
    /// # Errors
    /// The refusal, with the time until a token is back.
    pub fn take_create(&self, key: IpAddr, now: Instant) -> Result<(), Refusal> {
        let rate = self.config.create_rate;
        self.with(key, now, |c| c.create.try_take(rate, now))
            .1
            .map_err(|wait| Refusal {
                limit: Limit::MatchCreation,
                retry_after: Some(wait),
            })
    }

    /// Take a lobby-read token.
    ///
    /// # Errors
    /// The refusal, with the time until a token is back.
    pub fn take_lobby(&self, key: IpAddr, now: Instant) -> Result<(), Refusal> {
        let rate = self.config.lobby_rate;
        self.with(key, now, |c| c.lobby.try_take(rate, now))
            .1
            .map_err(|wait| Refusal {
                limit: Limit::LobbyPolling,
                retry_after: Some(wait),
            })
    }

    /// Admit a new HTTP connection from `key`.
    pub fn connection(self: &Arc<Self>, key: IpAddr, now: Instant) -> Admission {
        let cap = self.config.max_connections_per_client;
        let (key, n) = self.with(key, now, |c| {
            c.http += 1;
            c.http
        });
        let slot = Slot {
            clients: self.clone(),
            key,
            count: Count::Http,
        };
        if cap == 0 || n <= cap {
            Admission::Serve(slot)
        } else if n <= cap.saturating_mul(2) {
            let refusal = Refusal {
                limit: Limit::Connections,
                retry_after: Some(Duration::from_secs(1)),
            };
            Admission::Refuse(slot, refusal)
        } else {
            Admission::Drop
        }
    }

    /// A place among `key`'s WebSocket sessions.
    ///
    /// # Errors
    /// The refusal when the client has as many as it may.
    pub fn websocket(self: &Arc<Self>, key: IpAddr, now: Instant) -> Result<Slot, Refusal> {
        let cap = self.config.max_websockets_per_client;
        let (key, ok) = self.with(key, now, |c| {
            let ok = cap == 0 || c.websockets < cap;
            if ok {
                c.websockets += 1;
            }
            ok
        });
        if ok {
            Ok(Slot {
                clients: self.clone(),
                key,
                count: Count::Websockets,
            })
        } else {
            Err(Refusal {
                limit: Limit::Websockets,
                retry_after: Some(Duration::from_secs(5)),
            })
        }
    }

    /// Count a refusal of `key`'s and log it, at most once a minute per client and a second
    /// overall.
    pub fn refused(&self, key: IpAddr, refusal: Refusal, now: Instant) {
        self.metrics
            .http_refused
            .get_or_create(&LimitLabel {
                limit: refusal.limit.name(),
            })
            .inc();
        let mut t = self.lock();
        let due = t.clients.get(&key).is_none_or(|c| {
            c.logged
                .is_none_or(|at| now.saturating_duration_since(at) >= LOG_INTERVAL_PER_CLIENT)
        });
        if due && t.log.try_take(LOG_RATE, now).is_ok() {
            if let Some(c) = t.clients.get_mut(&key) {
                c.logged = Some(now);
            }
            drop(t);
            warn!(client = %key, limit = refusal.limit.name(), "refused a client (more of its refusals this minute are not logged)");
        } else {
            drop(t);
            debug!(client = %key, limit = refusal.limit.name(), "refused a client");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prometheus_client::registry::Registry;

    fn clients(tune: impl FnOnce(&mut EdgeConfig)) -> Arc<Clients> {
        let mut config = EdgeConfig::default();
        tune(&mut config);
        Clients::new(config, Metrics::register(&mut Registry::default()))
    }

    fn ip(n: u8) -> IpAddr {
        IpAddr::V4(Ipv4Addr::new(10, 0, 0, n))
    }

    #[test]
    fn each_client_has_its_own_bucket() {
        let c = clients(|e| e.create_rate = Rate::new(2, 60));
        let t0 = Instant::now();
        assert!(c.take_create(ip(1), t0).is_ok());
        assert!(c.take_create(ip(1), t0).is_ok());
        let r = c
            .take_create(ip(1), t0)
            .expect_err("the third within a second");
        assert_eq!(r.limit, Limit::MatchCreation);
        assert_eq!(r.retry_after_seconds(), Some(1));
        assert_eq!(r.status(), StatusCode::TOO_MANY_REQUESTS);
        assert!(
            c.take_create(ip(2), t0).is_ok(),
            "another client is not affected"
        );
        assert!(c.take_create(ip(1), t0 + Duration::from_secs(1)).is_ok());
    }

    #[test]
    fn connections_serve_refuse_then_drop() {
        let c = clients(|e| e.max_connections_per_client = 2);
        let t0 = Instant::now();
        let mut held = Vec::new();
        let mut kinds = Vec::new();
        for _ in 0..5 {
            match c.connection(ip(1), t0) {
                Admission::Serve(s) => {
                    kinds.push('s');
                    held.push(s);
                }
                Admission::Refuse(s, r) => {
                    assert_eq!(r.limit, Limit::Connections);
                    kinds.push('r');
                    held.push(s);
                }
                Admission::Drop => kinds.push('d'),
            }
        }
        assert_eq!(kinds.iter().collect::<String>(), "ssrrd");
        assert!(matches!(c.connection(ip(2), t0), Admission::Serve(_)));
        held.clear();
        assert!(
            matches!(c.connection(ip(1), t0), Admission::Serve(_)),
            "places come back on drop"
        );
    }

    #[test]
    fn websockets_and_idle_expiry() {
        let c = clients(|e| e.max_websockets_per_client = 1);
        let t0 = Instant::now();
        let slot = c.websocket(ip(1), t0).expect("the first");
        assert_eq!(
            c.websocket(ip(1), t0).err().map(|r| r.limit),
            Some(Limit::Websockets)
        );
        drop(slot);
        assert!(c.websocket(ip(1), t0).is_ok());
        assert!(c.take_lobby(ip(3), t0).is_ok());
        assert_eq!(c.len(), 2);
        // Long after: both idle (buckets full, nothing open) and swept by the next access.
        let later = t0 + Duration::from_secs(3600);
        assert!(c.take_lobby(ip(4), later).is_ok());
        assert_eq!(c.len(), 1, "only the client just seen is kept");
    }

    #[test]
    fn a_full_table_of_busy_clients_puts_newcomers_in_one_overflow_entry() {
        let c = clients(|e| e.max_websockets_per_client = 1);
        let t0 = Instant::now();
        let held: Vec<Slot> = (0..MAX_CLIENTS as u32)
            .map(|i| {
                c.websocket(IpAddr::V4(Ipv4Addr::from(0x0A00_0000 + i)), t0)
                    .expect("a place")
            })
            .collect();
        assert_eq!(c.len(), MAX_CLIENTS);
        let newcomer = c
            .websocket(IpAddr::V4(Ipv4Addr::new(192, 0, 2, 1)), t0)
            .expect("a place");
        assert_eq!(newcomer.key, OVERFLOW);
        assert_eq!(
            c.len(),
            MAX_CLIENTS + 1,
            "bounded: one entry for all newcomers"
        );
        let r = c.websocket(IpAddr::V4(Ipv4Addr::new(192, 0, 2, 2)), t0);
        assert_eq!(
            r.err().map(|r| r.limit),
            Some(Limit::Websockets),
            "they share its limits"
        );
        drop(held);
        // Once the busy clients are gone, a sweep (due a second later when full) frees the table.
        let later = t0 + Duration::from_secs(2);
        assert!(
            c.take_lobby(IpAddr::V4(Ipv4Addr::new(192, 0, 2, 3)), later)
                .is_ok()
        );
        assert_eq!(
            c.len(),
            2,
            "the overflow entry (still held) and the newcomer"
        );
        drop(newcomer);
    }

    #[test]
    fn zero_means_no_limit() {
        let c = clients(|e| *e = EdgeConfig::default().without_client_limits());
        let t0 = Instant::now();
        let mut held = Vec::new();
        for _ in 0..200 {
            assert!(c.take_create(ip(1), t0).is_ok());
            assert!(c.take_lobby(ip(1), t0).is_ok());
            held.push(c.websocket(ip(1), t0).expect("no limit"));
            assert!(matches!(c.connection(ip(1), t0), Admission::Serve(_)));
        }
    }
}
