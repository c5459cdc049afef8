//! The link bench's command line: [`LinkBenchArgs`] (`kappa-bench-link --help`), the grid's
//! axes as comma-separated lists (each also a filter: `--rtt 100ms --loss 0.02`), [`Transport`]
//! and [`BrowserMode`].

use std::path::PathBuf;
use std::time::Duration;

use crate::soak::{SurfaceChoice, parse_duration};

/// How the bots reach the server.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Transport {
    /// WebSocket over TCP.
    Ws,
    /// WebTransport over HTTP/3 (QUIC over UDP): snapshots and inputs as datagrams.
    Wt,
}

impl Transport {
    /// Its short name (`ws`, `wt`).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ws => "ws",
            Self::Wt => "wt",
        }
    }

    /// The bots' connection of this transport.
    #[must_use]
    pub fn conn(self) -> crate::conn::Transport {
        match self {
            Self::Ws => crate::conn::Transport::Ws,
            Self::Wt => crate::conn::Transport::Wt,
        }
    }
}

/// Whether each cell has a headless Chromium player too.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BrowserMode {
    /// Bots only (a quick grid).
    Off,
    /// One Chromium player per cell (tests/e2e/link-player.mts; costs about a core).
    On,
}

/// `kappa-bench-link` options.
#[derive(Clone, Debug, clap::Parser)]
#[command(
    name = "kappa-bench-link",
    version,
    about = "Plays a standard match over the emulated link (kappa-link) for each cell of the grid round trip × loss × jitter × transport; prints a table and writes report.json and gap-p99.svg. Needs root and /dev/net/tun."
)]
pub struct LinkBenchArgs {
    /// Round trips (half each way).
    #[arg(long, value_delimiter = ',', value_parser = parse_duration, default_value = "20ms,100ms,200ms")]
    pub rtt: Vec<Duration>,
    /// Loss probabilities per packet and direction.
    #[arg(long, value_delimiter = ',', default_value = "0,0.01,0.02,0.05")]
    pub loss: Vec<f64>,
    /// Jitter of each one-way delay (uniform ±, FIFO).
    #[arg(long, value_delimiter = ',', value_parser = parse_duration, default_value = "0ms,10ms")]
    pub jitter: Vec<Duration>,
    /// Transports.
    #[arg(long, value_delimiter = ',', default_value = "ws,wt")]
    pub transport: Vec<Transport>,
    /// Play time per cell (after the bots connected).
    #[arg(long, value_parser = parse_duration, default_value = "8s")]
    pub duration: Duration,
    /// Player bots in the match.
    #[arg(long, default_value_t = 4)]
    pub players: u32,
    /// Spectator bots.
    #[arg(long, default_value_t = 4)]
    pub spectators: u32,
    /// The match's surface.
    #[arg(long, value_enum, default_value_t = SurfaceChoice::Torus)]
    pub surface: SurfaceChoice,
    /// Seed of the link's loss and jitter draws (each cell adds its index).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The `kappa-server` binary (default: next to this one).
    #[arg(long)]
    pub server_bin: Option<PathBuf>,
    /// One headless Chromium player per cell besides the bots (on SwiftShader: about a core).
    #[arg(long, value_enum, default_value_t = BrowserMode::On)]
    pub browser: BrowserMode,
    /// The browser player's script (relative paths: from the current directory).
    #[arg(long, default_value = "tests/e2e/link-player.mts")]
    pub browser_script: PathBuf,
    /// The built client the server serves to the browser player.
    #[arg(long, default_value = "client/dist")]
    pub static_dir: PathBuf,
    /// Where report.json, gap-p99.svg and the server logs go.
    #[arg(long, default_value = "target/bench-link")]
    pub out: PathBuf,
}
