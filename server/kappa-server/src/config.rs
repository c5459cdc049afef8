//! Server settings (command line) and the limits that are the server's own. Protocol limits live
//! in `kappa_proto::consts` and are used from there.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// The most matches one server runs at once.
pub const MAX_MATCHES: usize = 256;
/// A match with nobody connected ends after this long.
pub const DEFAULT_EMPTY_MATCH_TIMEOUT: Duration = Duration::from_secs(60);
/// A connection must send `Join` within this long of the upgrade.
pub const JOIN_TIMEOUT: Duration = Duration::from_secs(10);
/// Inputs further ahead of the server's tick than this are ignored (2 s at 60 Hz).
pub const MAX_INPUT_LEAD_TICKS: u64 = 120;
/// Events/roster/pong messages a client may have queued before new ones are dropped for it.
pub const CONTROL_QUEUE_MESSAGES: usize = 64;
/// Snapshot tables kept for deltas (4 s at 30 Hz); an older baseline gets a keyframe.
pub const SNAPSHOT_HISTORY: usize = 120;
/// Kernel send buffer per connection, bytes (`--socket-send-buffer`; Linux doubles it for its
/// bookkeeping). It bounds what a client that stops reading can hold queued in the kernel: 64 KiB
/// is ~2 s of a 30 Hz stream of ~1 KB snapshots, after which the match's one-snapshot slot takes
/// over and the client gets the newest state instead of a backlog. With the kernel's autotuning
/// the backlog could grow to `tcp_wmem`'s maximum (4 MiB, minutes of stale snapshots) per client.
/// A healthy client needs far less: 1200-byte parts at 30 Hz is 36 KB/s, so even a 500 ms
/// round trip keeps under 18 KB in flight.
pub const DEFAULT_SOCKET_SEND_BUFFER_BYTES: u32 = 64 * 1024;
/// The WebSocket layer's read buffer per connection, bytes. Every read first zero-fills the free
/// part of this buffer (tungstenite's `read_buffer_size`, 128 KiB by default): with the default,
/// each 11-byte `Ack` cost a 128 KiB memset, a third of the server's time at 1000 spectators, and
/// the buffers 128 KiB of memory per connection. Client messages are at most
/// `MAX_CLIENT_MESSAGE_BYTES` (1 KiB); a larger frame reserves its own room.
pub const WS_READ_BUFFER_BYTES: usize = 4 * 1024;
/// Largest JSON body of the HTTP API, bytes.
pub const MAX_HTTP_BODY_BYTES: usize = 4 * 1024;

/// Settings from the command line (`kappa-server --help`).
#[derive(Clone, Debug)]
pub struct ServerConfig {
    /// Where to listen, e.g. `127.0.0.1:8080`.
    pub bind: SocketAddr,
    /// The built client to serve at `/` (e.g. `client/dist`); `None` serves only the API.
    pub static_dir: Option<PathBuf>,
    /// Where matches append their replay files as they run (`<id>.kreplay`).
    pub data_dir: PathBuf,
    /// How many replay files and bytes the data directory keeps (`--replay-keep`,
    /// `--replay-max-bytes`).
    pub replay_retention: crate::replays::Retention,
    /// Snapshots per second sent to each client (a divisor of the 60 Hz tick: 60, 30, 20, 15, …).
    pub snapshot_rate: u16,
    /// How long a match with nobody connected lives on.
    pub empty_match_timeout: Duration,
    /// The most simultaneous WebSocket connections.
    pub max_connections: u32,
    /// The public edge: per-client limits, timeouts, trusted proxies, allowed origins.
    pub edge: crate::edge::EdgeConfig,
}

impl Default for ServerConfig {
    fn default() -> Self {
        Self {
            bind: SocketAddr::from(([127, 0, 0, 1], 8080)),
            static_dir: None,
            data_dir: PathBuf::from("data/replays"),
            replay_retention: crate::replays::Retention::default(),
            snapshot_rate: kappa_proto::consts::DEFAULT_SNAPSHOT_RATE,
            empty_match_timeout: DEFAULT_EMPTY_MATCH_TIMEOUT,
            max_connections: kappa_proto::consts::MAX_CONNECTIONS,
            edge: crate::edge::EdgeConfig::default(),
        }
    }
}

/// Threads of the runtime the matches run on (`--match-threads`). One keeps up with dozens of
/// matches: a standard match's tick takes ~10 µs, its snapshot offers ~0.3 µs per client.
pub const DEFAULT_MATCH_THREADS: usize = 1;
