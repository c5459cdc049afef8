//! The edge's settings (flags of `kappa-server`) and their defaults: every per-client limit and
//! every timeout at the HTTP edge. docs/OPERATIONS.md lists them and how to tune them.

use std::time::Duration;

use super::bucket::Rate;
use super::client_ip::TrustedProxies;
use super::origin::AllowedOrigins;

/// `POST /api/matches` per client: 5 at once, then one every 6 s.
pub const DEFAULT_CREATE_RATE: Rate = Rate::new(5, 10);
/// Lobby reads (`GET /api/matches`, `GET /api/matches/{id}`) per client: 30 at once, then two a
/// second (the lobby page polls every 2 s; this leaves room for a few tabs or a shared address).
pub const DEFAULT_LOBBY_RATE: Rate = Rate::new(30, 120);
/// Matches a client may host that nobody else has connected to (of `MAX_MATCHES` = 256).
pub const DEFAULT_MAX_OPEN_MATCHES_PER_CLIENT: u32 = 4;
/// Simultaneous HTTP connections per client (a browser opens at most 6 per host; WebSockets,
/// once upgraded, count apart). Beyond it a connection is answered 429 and closed; beyond twice
/// it, closed at once.
pub const DEFAULT_MAX_CONNECTIONS_PER_CLIENT: u32 = 32;
/// Simultaneous WebSocket sessions per client (of `--max-connections`).
pub const DEFAULT_MAX_WEBSOCKETS_PER_CLIENT: u32 = 64;
/// A match whose host never connected (nobody did) ends after this long.
pub const DEFAULT_UNJOINED_MATCH_TIMEOUT: Duration = Duration::from_secs(15);
/// A request's head must arrive within this long; also how long an idle keep-alive connection
/// stays open (hyper starts the same timer while it waits for the next request).
pub const DEFAULT_HEADER_READ_TIMEOUT: Duration = Duration::from_secs(10);
/// A request must be answered (its body read, the handler done) within this long, or 408.
pub const DEFAULT_REQUEST_TIMEOUT: Duration = Duration::from_secs(10);

/// The edge's settings.
#[derive(Clone, Debug)]
pub struct EdgeConfig {
    /// Proxies whose `X-Forwarded-For` names the client (`--trusted-proxy`).
    pub trusted_proxies: TrustedProxies,
    /// Page origins allowed to open WebSockets (`--allowed-origin`).
    pub allowed_origins: AllowedOrigins,
    /// Match creation per client (`--create-burst`, `--create-per-minute`).
    pub create_rate: Rate,
    /// Lobby reads per client (`--lobby-burst`, `--lobby-per-minute`).
    pub lobby_rate: Rate,
    /// `--max-open-matches-per-client`; 0: no limit.
    pub max_open_matches_per_client: u32,
    /// `--max-connections-per-client`; 0: no limit.
    pub max_connections_per_client: u32,
    /// `--max-websockets-per-client`; 0: no limit.
    pub max_websockets_per_client: u32,
    /// `--unjoined-match-timeout`.
    pub unjoined_match_timeout: Duration,
    /// `--header-read-timeout`.
    pub header_read_timeout: Duration,
    /// `--request-timeout`.
    pub request_timeout: Duration,
    /// `--join-timeout`: a WebSocket must send `Join` within this long of the upgrade.
    pub join_timeout: Duration,
}

impl Default for EdgeConfig {
    fn default() -> Self {
        Self {
            trusted_proxies: TrustedProxies::default(),
            allowed_origins: AllowedOrigins::default(),
            create_rate: DEFAULT_CREATE_RATE,
            lobby_rate: DEFAULT_LOBBY_RATE,
            max_open_matches_per_client: DEFAULT_MAX_OPEN_MATCHES_PER_CLIENT,
            max_connections_per_client: DEFAULT_MAX_CONNECTIONS_PER_CLIENT,
            max_websockets_per_client: DEFAULT_MAX_WEBSOCKETS_PER_CLIENT,
            unjoined_match_timeout: DEFAULT_UNJOINED_MATCH_TIMEOUT,
            header_read_timeout: DEFAULT_HEADER_READ_TIMEOUT,
            request_timeout: DEFAULT_REQUEST_TIMEOUT,
            join_timeout: crate::config::JOIN_TIMEOUT,
        }
    }
}

impl EdgeConfig {
    /// Every per-client limit off (load tests from one address: the soak).
    #[must_use]
    pub fn without_client_limits(self) -> Self {
        Self {
            create_rate: Rate::new(0, 0),
            lobby_rate: Rate::new(0, 0),
            max_open_matches_per_client: 0,
            max_connections_per_client: 0,
            max_websockets_per_client: 0,
            ..self
        }
    }
}
