//! The soak's report: the figures as JSON (`report.json`), the threshold checks, and a
//! hand-written SVG chart of tick time and server RSS over time (`chart.svg`).
//!
//! - this file: [`Report`] (the whole `report.json`), [`RunInfo`] (what was run) and
//!   [`Check`] (one threshold).
//! - [`figures`]: the figures it holds — the time series ([`SamplePoint`]), [`HostStalls`],
//!   [`TickFigures`], [`CpuFigures`], [`RssFigures`], [`ReplayFigures`], [`BotTotals`].
//! - [`summary`]: [`Report::summary`], the few human-readable lines `kappa-soak` prints.
//! - [`chart`]: [`chart_svg`], the hand-written SVG chart.
//! - [`link_chart`]: [`link_chart::link_chart_svg`], the link bench's chart (a figure against
//!   the loss, a panel per transport), drawn with the same helpers.

pub mod chart;
pub mod figures;
pub mod link_chart;
pub mod summary;

use serde::{Deserialize, Serialize};

pub use chart::chart_svg;
pub use figures::{
    BotTotals, CpuFigures, HOST_STALL_STEAL_S, HostStalls, ReplayFigures, RssFigures, SamplePoint,
    TickFigures,
};

/// One threshold: the figure, its limit (an upper bound, or a lower one for [`Check::at_least`]),
/// whether it passed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// The measured value (`None`: could not be measured, which fails).
    pub value: Option<f64>,
    /// The limit (value ≤ limit passes).
    pub limit: f64,
    /// Whether it passed.
    pub pass: bool,
}

impl Check {
    /// `value ≤ limit`; an unmeasured value fails.
    #[must_use]
    pub fn at_most(name: &str, value: Option<f64>, limit: f64) -> Self {
        Self {
            name: name.to_owned(),
            value,
            limit,
            pass: value.is_some_and(|v| v <= limit),
        }
    }

    /// `value ≥ limit`; an unmeasured value fails.
    #[must_use]
    pub fn at_least(name: &str, value: Option<f64>, limit: f64) -> Self {
        Self {
            name: name.to_owned(),
            value,
            limit,
            pass: value.is_some_and(|v| v >= limit),
        }
    }
}

/// The whole report (`report.json`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Report {
    /// What was run.
    pub run: RunInfo,
    /// Tick time.
    pub tick: TickFigures,
    /// Ticks that started more than a period late.
    pub overruns: u64,
    /// Whole-machine stalls and the overruns in them.
    #[serde(default)]
    pub host_stalls: HostStalls,
    /// Snapshots dropped for slow readers.
    pub snapshots_dropped: u64,
    /// Bytes the server sent (`kappa_bytes_out_total` over the run).
    pub bytes_out: u64,
    /// `bytes_out` per second per connected client.
    pub bytes_per_second_per_client: Option<f64>,
    /// What the bots received, per second per client.
    pub received_bytes_per_second_per_client: Option<f64>,
    /// Server memory.
    pub rss: RssFigures,
    /// CPU use by the server, the bots and the rest of the machine (a shared machine's other
    /// work shows up as overruns that are not the server's).
    pub cpu: CpuFigures,
    /// Sessions that ended other than by the soak's own stop or the shutdown it asked for, and
    /// connections that failed.
    pub disconnects: u64,
    /// A few of them.
    pub disconnect_examples: Vec<String>,
    /// Protocol errors the server answered (`kappa_protocol_errors_total` over the run).
    pub protocol_errors: u64,
    /// Inputs that reached the server too late (`kappa_inputs_late_total`).
    pub inputs_late: u64,
    /// Snapshots that did not decode or apply at a bot (CRC mismatches included).
    pub snapshot_errors: u64,
    /// Stalled streams seen by the bots.
    pub stalls: u64,
    /// Entity jumps seen by the bots.
    pub jumps: u64,
    /// The largest prediction-vs-new-reference distance a bot saw, units.
    pub max_jump: f64,
    /// Hashes that differ from the offline replay (or between clients).
    pub desyncs: u64,
    /// Hashes compared against the replays.
    pub hashes_checked: u64,
    /// Matches created / replays found and re-run.
    pub replays: ReplayFigures,
    /// `panicked at` lines in the server log.
    pub panics: u64,
    /// The first few of them.
    pub panic_lines: Vec<String>,
    /// The child server's exit code after SIGTERM (`None`: external server, or killed).
    pub server_exit_code: Option<i32>,
    /// Totals over the bots.
    pub bots: BotTotals,
    /// The threshold checks.
    pub checks: Vec<Check>,
    /// Whether every check passed.
    pub pass: bool,
    /// The time series behind the chart.
    pub samples: Vec<SamplePoint>,
}

/// What was run.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RunInfo {
    /// Matches the soak created.
    pub matches: u32,
    /// Player bots per match.
    pub bots_per_match: u32,
    /// Spectators in all.
    pub spectators: u32,
    /// Surfaces, in the order matches were created.
    pub surfaces: Vec<String>,
    /// Requested duration, s.
    pub duration_s: f64,
    /// Measured duration of the load, s.
    pub measured_s: f64,
    /// Warm-up excluded from the RSS growth, s.
    pub warmup_s: f64,
    /// The server's URL.
    pub server: String,
    /// Whether the soak started the server itself.
    pub child_server: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unmeasured_figure_fails_its_check() {
        assert!(!Check::at_most("x", None, 1.0).pass);
        assert!(Check::at_most("x", Some(1.0), 1.0).pass);
        assert!(!Check::at_most("x", Some(1.5), 1.0).pass);
        assert!(!Check::at_least("x", None, 1.0).pass);
        assert!(Check::at_least("x", Some(2.0), 2.0).pass);
        assert!(!Check::at_least("x", Some(1.0), 2.0).pass);
    }
}
