//! The `kappa-soak` run: start `kappa-server` as a child on 127.0.0.1 (or target `--server`),
//! create the matches over HTTP, connect the bots, sample `/metrics` and the server's RSS while
//! the load runs for a bounded time, SIGTERM the server (it must drain, write every replay and
//! exit 0), re-run every replay offline against the hashes the bots saw, and check thresholds.
//!
//! `anyhow` is used here: this is the edge where a failure ends the run and is shown to a person.
//!
//! - [`args`]: [`SoakArgs`] (the command line, every threshold a flag with its default),
//!   [`SurfaceChoice`], [`parse_duration`].
//! - `server`: the child `kappa-server` (or `--server`), renicing the bots, creating the
//!   matches, SIGTERM.
//! - `bots`: connecting the bots, collecting their outcomes, disconnects and totals.
//! - `sampling`: `/metrics` scrapes, the sampling loop (tick time, counters, RSS, CPU).
//! - `replays`: re-running every match's replay against the hashes its bots saw.
//! - `thresholds`: the report's figures against the `--max-*` flags.
//! - `run`: [`run`], the phases in order and the report they make up.
//! - this file: the metric names read and [`render_chart`].

pub mod args;
mod bots;
mod replays;
mod run;
mod sampling;
pub(crate) mod server;
mod thresholds;

use anyhow::Context;

pub use args::{SoakArgs, SurfaceChoice, parse_duration};
pub use run::run;

use crate::report::Report;

/// The server's tick-time histogram.
pub const TICK_HISTOGRAM: &str = "kappa_tick_seconds";
/// The server's tick CPU-time histogram (older servers lack it).
pub const TICK_CPU_HISTOGRAM: &str = "kappa_tick_cpu_seconds";
/// The server's longest tick (a gauge; older servers lack it).
pub const TICK_MAX: &str = "kappa_tick_max_seconds";

/// Redraw `chart.svg` in `--out` from the report.json at `path`.
///
/// # Errors
/// When the report cannot be read or parsed, or the chart not written.
pub fn render_chart(path: &std::path::Path, args: &SoakArgs) -> anyhow::Result<Report> {
    let text = std::fs::read_to_string(path).with_context(|| format!("read {}", path.display()))?;
    let report: Report = serde_json::from_str(&text).context("report.json")?;
    std::fs::create_dir_all(&args.out)?;
    let svg = crate::report::chart_svg(&report, args.max_tick_p99.as_secs_f64() * 1e6);
    std::fs::write(args.out.join("chart.svg"), svg)?;
    Ok(report)
}
