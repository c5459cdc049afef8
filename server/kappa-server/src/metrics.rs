//! The Prometheus metrics of the server (text exposition at `/metrics`). Names follow the
//! Prometheus conventions (base units, `_total` for counters — the encoder appends it) and are
//! listed in README.md's metrics section (its text: docs/OPERATIONS.md).

use std::sync::atomic::{AtomicU64, Ordering};

use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::registry::Registry;

/// Upper bounds of the tick-time histogram, seconds: fine steps from 10 µs to 2 ms (a tick of
/// a standard match takes 30–300 µs; the budget a soak holds p99 to is 2 ms, so 2 ms is a bound
/// and "p99 ≤ 2 ms" is exact), then coarse ones up to a whole period (16.7 ms) and beyond.
pub const TICK_SECONDS_BUCKETS: [f64; 30] = [
    10e-6, 15e-6, 20e-6, 30e-6, 40e-6, 50e-6, 75e-6, 100e-6, 150e-6, 200e-6, 300e-6, 400e-6,
    500e-6, 600e-6, 750e-6, 1e-3, 1.25e-3, 1.5e-3, 1.75e-3, 2e-3, 2.5e-3, 3e-3, 4e-3, 5e-3, 7.5e-3,
    10e-3, 16.7e-3, 25e-3, 50e-3, 100e-3,
];

/// A label naming a connection role and its transport.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct RoleLabel {
    /// `player` or `spectator`.
    pub role: &'static str,
    /// `ws` (WebSocket) or `wt` (WebTransport).
    pub transport: &'static str,
}

/// A label naming a protocol error.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct ErrorLabel {
    /// The error's SPEC name, e.g. `BAD_MESSAGE`.
    pub error: &'static str,
}

/// A label naming a limit of the edge.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct LimitLabel {
    /// `edge::Limit::name`, e.g. `match_creation`.
    pub limit: &'static str,
}

/// Every metric, cheap to clone (each is an `Arc` inside).
#[derive(Clone)]
pub struct Metrics {
    /// Matches running.
    pub matches: Gauge,
    /// Open WebSocket sessions, by role.
    pub connections: Family<RoleLabel, Gauge>,
    /// Wall time of one simulation tick, seconds.
    pub tick_seconds: Histogram,
    /// CPU time of one simulation tick (the match task's thread), seconds: the wall time less
    /// the time the thread was preempted — what the tick costs, whatever else the machine runs.
    pub tick_cpu_seconds: Histogram,
    /// The longest tick since the server started, seconds (see [`Metrics::observe_tick`]).
    pub tick_max_seconds: Gauge<f64, AtomicU64>,
    /// Ticks that started more than one tick period late.
    pub tick_overruns: Counter,
    /// Bytes sent to clients in WebSocket messages.
    pub bytes_out: Counter<u64, AtomicU64>,
    /// Snapshots not queued because a client's outbound queue was full.
    pub snapshots_dropped: Counter,
    /// Writes to clients that carried snapshots, by role (a spectator's carry a batch of
    /// `SPECTATOR_BATCH`, a player's one).
    pub snapshot_writes: Family<RoleLabel, Counter>,
    /// Snapshots written to clients, by role.
    pub snapshots_written: Family<RoleLabel, Counter>,
    /// Protocol errors answered, by error.
    pub protocol_errors: Family<ErrorLabel, Counter>,
    /// Inputs that arrived for a tick already simulated.
    pub inputs_late: Counter,
    /// Hashed ticks where a delayed match's spectator mirror differed from the live world (a
    /// determinism bug; 0 expected).
    pub mirror_hash_mismatches: Counter,
    /// Replays written to the data directory.
    pub replays_written: Counter,
    /// Replay files given up because the disk did not keep up (they stay interrupted).
    pub replays_abandoned: Counter,
    /// WebSocket upgrades refused with 503 at the connection limit.
    pub connections_refused: Counter,
    /// Requests and connections refused at the edge, by limit.
    pub http_refused: Family<LimitLabel, Counter>,
}

impl Metrics {
    /// Create the metrics and register them in `registry`.
    pub fn register(registry: &mut Registry) -> Self {
        let m = Self {
            matches: Gauge::default(),
            connections: Family::default(),
            tick_seconds: Histogram::new(TICK_SECONDS_BUCKETS),
            tick_cpu_seconds: Histogram::new(TICK_SECONDS_BUCKETS),
            tick_max_seconds: Gauge::default(),
            tick_overruns: Counter::default(),
            bytes_out: Counter::default(),
            snapshots_dropped: Counter::default(),
            snapshot_writes: Family::default(),
            snapshots_written: Family::default(),
            protocol_errors: Family::default(),
            inputs_late: Counter::default(),
            mirror_hash_mismatches: Counter::default(),
            replays_written: Counter::default(),
            replays_abandoned: Counter::default(),
            connections_refused: Counter::default(),
            http_refused: Family::default(),
        };
        registry.register("kappa_matches", "Matches running", m.matches.clone());
        registry.register(
            "kappa_connections",
            "Open WebSocket sessions by role",
            m.connections.clone(),
        );
        registry.register(
            "kappa_tick_seconds",
            "Wall time of one simulation tick",
            m.tick_seconds.clone(),
        );
        registry.register(
            "kappa_tick_cpu_seconds",
            "CPU time of one simulation tick (its thread's, preemption excluded)",
            m.tick_cpu_seconds.clone(),
        );
        registry.register(
            "kappa_tick_max_seconds",
            "The longest simulation tick since the server started",
            m.tick_max_seconds.clone(),
        );
        registry.register(
            "kappa_tick_overruns",
            "Ticks started more than one period late",
            m.tick_overruns.clone(),
        );
        registry.register(
            "kappa_bytes_out",
            "Bytes sent to clients",
            m.bytes_out.clone(),
        );
        registry.register(
            "kappa_snapshots_dropped",
            "Snapshots dropped for a full client queue",
            m.snapshots_dropped.clone(),
        );
        registry.register(
            "kappa_snapshot_writes",
            "Writes to clients that carried snapshots, by role",
            m.snapshot_writes.clone(),
        );
        registry.register(
            "kappa_snapshots_written",
            "Snapshots written to clients, by role",
            m.snapshots_written.clone(),
        );
        registry.register(
            "kappa_protocol_errors",
            "Protocol errors answered, by error",
            m.protocol_errors.clone(),
        );
        registry.register(
            "kappa_inputs_late",
            "Inputs that arrived for a tick already simulated",
            m.inputs_late.clone(),
        );
        registry.register(
            "kappa_mirror_hash_mismatches",
            "Hashed ticks where a delayed match's spectator mirror differed from the live world",
            m.mirror_hash_mismatches.clone(),
        );
        registry.register(
            "kappa_replays_written",
            "Replay files written",
            m.replays_written.clone(),
        );
        registry.register(
            "kappa_replays_abandoned",
            "Replay files given up because the disk did not keep up (left interrupted)",
            m.replays_abandoned.clone(),
        );
        registry.register(
            "kappa_connections_refused",
            "WebSocket upgrades refused at the connection limit (HTTP 503)",
            m.connections_refused.clone(),
        );
        registry.register(
            "kappa_http_refused",
            "Requests and connections refused at the edge (429, 403, 408, 413 or cut), by limit",
            m.http_refused.clone(),
        );
        m
    }

    /// Record one tick's wall time (histogram and running maximum) and, when known, its thread
    /// CPU time.
    pub fn observe_tick(&self, seconds: f64, cpu_seconds: Option<f64>) {
        self.tick_seconds.observe(seconds);
        if let Some(c) = cpu_seconds {
            self.tick_cpu_seconds.observe(c);
        }
        // The gauge stores the f64's bits; for non-negative floats the bit patterns order as the
        // values do, so an atomic integer max is a float max (no lost update between matches).
        if seconds >= 0.0 {
            self.tick_max_seconds
                .inner()
                .fetch_max(seconds.to_bits(), Ordering::Relaxed);
        }
    }
}

/// The calling thread's CPU time, seconds (`None` where the platform has no such clock). A
/// match tick runs within one poll of its task, so on one thread: the difference of two readings
/// around it is the tick's CPU time.
#[must_use]
pub fn thread_cpu_seconds() -> Option<f64> {
    #[cfg(target_os = "linux")]
    {
        let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
        // Seconds and nanoseconds of a thread's CPU time: exact in an f64 for centuries.
        Some(t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9)
    }
    #[cfg(not(target_os = "linux"))]
    {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_max_is_a_float_max() {
        let mut r = Registry::default();
        let m = Metrics::register(&mut r);
        for s in [3e-4, 1.2e-3, 5e-5, 0.0] {
            m.observe_tick(s, Some(s / 2.0));
        }
        assert_eq!(m.tick_max_seconds.get(), 1.2e-3);
        assert!(TICK_SECONDS_BUCKETS.windows(2).all(|w| w[0] < w[1]));
        assert!(TICK_SECONDS_BUCKETS.contains(&2e-3));
    }
}
