//! The Prometheus metrics of the server (text exposition at `/metrics`). Names follow the
//! Prometheus conventions (base units, `_total` for counters) and are listed in README.md.

use std::sync::atomic::AtomicU64;

use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::registry::Registry;

/// A label naming a connection role.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct RoleLabel {
    /// `player` or `spectator`.
    pub role: &'static str,
}

/// A label naming a protocol error.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct ErrorLabel {
    /// The error's SPEC name, e.g. `BAD_MESSAGE`.
    pub error: &'static str,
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
    /// Ticks that started more than one tick period late.
    pub tick_overruns: Counter,
    /// Bytes sent to clients in WebSocket messages.
    pub bytes_out: Counter<u64, AtomicU64>,
    /// Snapshots not queued because a client's outbound queue was full.
    pub snapshots_dropped: Counter,
    /// Protocol errors answered, by error.
    pub protocol_errors: Family<ErrorLabel, Counter>,
    /// Inputs that arrived for a tick already simulated.
    pub inputs_late: Counter,
    /// Replays written to the data directory.
    pub replays_written: Counter,
}

impl Metrics {
    /// Create the metrics and register them in `registry`.
    pub fn register(registry: &mut Registry) -> Self {
        let m = Self {
            matches: Gauge::default(),
            connections: Family::default(),
            // 10 µs … ~330 ms
            tick_seconds: Histogram::new(exponential_buckets(1e-5, 2.0, 16)),
            tick_overruns: Counter::default(),
            bytes_out: Counter::default(),
            snapshots_dropped: Counter::default(),
            protocol_errors: Family::default(),
            inputs_late: Counter::default(),
            replays_written: Counter::default(),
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
            "kappa_replays_written",
            "Replay files written",
            m.replays_written.clone(),
        );
        m
    }
}
