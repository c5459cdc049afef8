//! The soak's command-line settings: [`SoakArgs`] (`kappa-soak --help`, every threshold a flag
//! with its default), [`SurfaceChoice`] and [`parse_duration`] for its durations.

use std::path::PathBuf;
use std::time::Duration;

use kappa_geom::SurfaceKind;

/// Parse `500ms`, `60s`, `10m`, `1h` or a plain number of seconds.
///
/// # Errors
/// A text that is none of these.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let s = s.trim();
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix("us") {
        (n, 1e-6)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = s.strip_suffix('m') {
        (n, 60.0)
    } else if let Some(n) = s.strip_suffix('h') {
        (n, 3600.0)
    } else {
        (s, 1.0)
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("not a duration: {s:?} (e.g. 500ms, 60s, 10m)"))?;
    if !(v >= 0.0) || !v.is_finite() {
        return Err(format!("not a duration: {s:?}"));
    }
    Ok(Duration::from_secs_f64(v * scale))
}

/// Which transport the bots use (`--transport`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TransportChoice {
    /// WebSocket.
    Ws,
    /// WebTransport.
    Wt,
    /// Alternating, bot by bot.
    Both,
}

impl TransportChoice {
    /// The transport of the `n`th bot.
    #[must_use]
    pub fn of(self, n: u32) -> crate::conn::Transport {
        use crate::conn::Transport;
        match self {
            Self::Ws => Transport::Ws,
            Self::Wt => Transport::Wt,
            Self::Both if n.is_multiple_of(2) => Transport::Ws,
            Self::Both => Transport::Wt,
        }
    }

    /// Whether any bot uses WebTransport.
    #[must_use]
    pub fn any_wt(self) -> bool {
        self != Self::Ws
    }
}

/// Which surfaces the matches are played on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SurfaceChoice {
    /// κ = 0.
    Torus,
    /// κ = +1.
    Elliptic,
    /// κ = −1.
    Genus2,
    /// Round robin over the three.
    All,
}

impl SurfaceChoice {
    /// The surface of match `i`.
    #[must_use]
    pub fn of(self, i: usize) -> SurfaceKind {
        match self {
            Self::Torus => SurfaceKind::Torus,
            Self::Elliptic => SurfaceKind::Elliptic,
            Self::Genus2 => SurfaceKind::Genus2,
            Self::All => SurfaceKind::ALL[i % 3],
        }
    }
}

/// `kappa-soak` options (`kappa-soak --help`). Every threshold is a flag with its default.
#[derive(Clone, Debug, clap::Parser)]
#[command(
    name = "kappa-soak",
    version,
    about = "Bounded load and soak test of kappa-server with headless bots; writes report.json and chart.svg, exits 1 when a threshold fails."
)]
pub struct SoakArgs {
    /// Matches to create.
    #[arg(long, default_value_t = 3)]
    pub matches: u32,
    /// Player bots per match (1..=16).
    #[arg(long, default_value_t = 4)]
    pub bots_per_match: u32,
    /// Spectator bots in all (spread over the matches).
    #[arg(long, default_value_t = 0)]
    pub spectators: u32,
    /// How long the load runs (e.g. 60s, 10m).
    #[arg(long, default_value = "60s", value_parser = parse_duration)]
    pub duration: Duration,
    /// Surface of the matches (all: round robin).
    #[arg(long, value_enum, default_value_t = SurfaceChoice::All)]
    pub surface: SurfaceChoice,
    /// Target a running server (e.g. http://127.0.0.1:8080) instead of starting one. Then RSS,
    /// SIGTERM and the panic scan are skipped, and desyncs are checked only with --replay-dir.
    #[arg(long)]
    pub server: Option<String>,
    /// The kappa-server binary (default: next to kappa-soak in target/).
    #[arg(long)]
    pub server_bin: Option<PathBuf>,
    /// Extra arguments for the child server (repeat: --server-arg=--snapshot-rate --server-arg=20).
    #[arg(long = "server-arg", allow_hyphen_values = true)]
    pub server_args: Vec<String>,
    /// With --server: the server's replay directory (shared volume); its matches' replays appear
    /// there once they end (when empty, after the server's --empty-match-timeout).
    #[arg(long)]
    pub replay_dir: Option<PathBuf>,
    /// With --server and --replay-dir: how long to wait for the replays.
    #[arg(long, default_value = "90s", value_parser = parse_duration)]
    pub replay_wait: Duration,
    /// Where report.json, chart.svg and server.log go.
    #[arg(long, default_value = "target/soak")]
    pub out: PathBuf,
    /// Nice value for kappa-soak's own threads (the bots) once the child server runs (0: leave
    /// them as they are). The load generator shares the machine with the server it measures;
    /// at the default the scheduler runs the server first, as a machine of its own would.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(i32).range(0..=19))]
    pub bots_nice: i32,
    /// Time excluded from the RSS growth (allocator arenas, snapshot histories and per-client
    /// buffers filling up as the waves grow). Default: a quarter of --duration, at least 15 s
    /// (a 25-match run plateaus after ~2.5 minutes).
    #[arg(long, value_parser = parse_duration)]
    pub warmup: Option<Duration>,
    /// Interval of the /metrics and RSS samples.
    #[arg(long, default_value = "1s", value_parser = parse_duration)]
    pub sample_every: Duration,
    /// Lives per player in the created matches (1..=9).
    #[arg(long, default_value_t = 9)]
    pub lives: u8,
    /// PvP matches (the bots' bullets hit each other): rounds end at the last ship standing or
    /// at `--round-seconds` (no score limit). Co-op rounds end only when every bot is out.
    #[arg(long)]
    pub pvp: bool,
    /// With --pvp: the round time limit, seconds (0: none; default the server's, 180 s). Short
    /// rounds make a soak span round boundaries (results phase, fresh wave, lives restored).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=3600))]
    pub round_seconds: Option<u32>,
    /// Inputs go for the estimated server tick plus this many ticks.
    #[arg(long, default_value_t = crate::client::DEFAULT_LEAD_TICKS)]
    pub lead_ticks: u32,
    /// A bot counts a stall after this long without a snapshot.
    #[arg(long, default_value = "1s", value_parser = parse_duration)]
    pub stall_after: Duration,
    /// A reference farther than this from the previous one's prediction is a jump, units.
    #[arg(long, default_value_t = crate::checks::DEFAULT_JUMP_BOUND)]
    pub jump_bound: f64,
    /// The bots' transport: `ws`, `wt` (WebTransport; the child server gets `--wt-listen`), or
    /// `both` (every other bot on each).
    #[arg(long, value_enum, default_value_t = TransportChoice::Ws)]
    pub transport: TransportChoice,
    /// Interval between two bot connections (spreads the join burst).
    #[arg(long, default_value = "5ms", value_parser = parse_duration)]
    pub connect_every: Duration,

    /// Only redraw `chart.svg` in --out from an existing report.json (no run).
    #[arg(long)]
    pub render_chart: Option<PathBuf>,

    /// Threshold: tick-time p99 (all matches, whole run).
    #[arg(long, default_value = "2ms", value_parser = parse_duration)]
    pub max_tick_p99: Duration,
    /// Threshold: ticks started more than a period late, outside the sample intervals in which
    /// the machine stalled (the stall probe, or `steal` ≥ 20 ms; the report gives both counts).
    #[arg(long, default_value_t = 0)]
    pub max_overruns: u64,
    /// Threshold: desyncs (hashes that differ from the offline replay).
    #[arg(long, default_value_t = 0)]
    pub max_desyncs: u64,
    /// Threshold: server RSS growth from the end of the warm-up to the end, percent.
    #[arg(long, default_value_t = 5.0)]
    pub max_rss_growth: f64,
    /// Threshold: panics in the server log.
    #[arg(long, default_value_t = 0)]
    pub max_panics: u64,
    /// Threshold: unexpected disconnects (and failed connections).
    #[arg(long, default_value_t = 0)]
    pub max_disconnects: u64,
    /// Threshold: protocol errors answered by the server.
    #[arg(long, default_value_t = 0)]
    pub max_protocol_errors: u64,
    /// Threshold: snapshots that did not decode or apply at a bot.
    #[arg(long, default_value_t = 0)]
    pub max_snapshot_errors: u64,
    /// Threshold: stalled streams.
    #[arg(long, default_value_t = 0)]
    pub max_stalls: u64,
    /// Threshold: entity jumps.
    #[arg(long, default_value_t = 0)]
    pub max_jumps: u64,
    /// Threshold: rounds that must end in every match's replay re-run, at least (0: no check).
    #[arg(long, default_value_t = 0)]
    pub min_rounds: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn durations() {
        assert_eq!(parse_duration("60s"), Ok(Duration::from_secs(60)));
        assert_eq!(parse_duration("10m"), Ok(Duration::from_secs(600)));
        assert_eq!(parse_duration("2ms"), Ok(Duration::from_millis(2)));
        assert_eq!(parse_duration("1.5"), Ok(Duration::from_millis(1500)));
        assert!(parse_duration("soon").is_err());
        assert!(parse_duration("-1s").is_err());
    }

    #[test]
    fn cli_defaults_are_the_documented_thresholds() {
        let a = SoakArgs::try_parse_from(["kappa-soak"]).expect("defaults parse");
        assert_eq!(a.max_tick_p99, Duration::from_millis(2));
        assert_eq!(a.max_overruns, 0);
        assert_eq!(a.max_desyncs, 0);
        assert_eq!(a.max_rss_growth, 5.0);
        assert_eq!(a.max_panics, 0);
        assert_eq!(a.max_disconnects, 0);
        let a = SoakArgs::try_parse_from([
            "kappa-soak",
            "--matches",
            "25",
            "--bots-per-match",
            "8",
            "--spectators",
            "8",
            "--duration",
            "10m",
            "--surface",
            "genus2",
            "--server-arg=--snapshot-rate",
            "--server-arg=20",
        ])
        .expect("parses");
        assert_eq!(a.duration, Duration::from_secs(600));
        assert_eq!(a.surface.of(1), SurfaceKind::Genus2);
        assert_eq!(a.server_args, ["--snapshot-rate", "20"]);
        assert_eq!(SurfaceChoice::All.of(4), SurfaceKind::Elliptic);
    }
}
