//! The soak's thresholds: each figure of the report against its `--max-*` flag (and the round
//! boundaries against `--min-rounds`) ([`Check`]); the
//! child server's memory, panics, exit code and replays only when the soak started it.

use super::SoakArgs;
use crate::report::{Check, Report};
use crate::verify::SeenHashes;

/// The checks of `report`: `verify_ok` when every replay was re-run, `seen` the hashes each
/// match's bots saw, `child_server` when the soak started the server.
pub(super) fn checks(
    report: &Report,
    args: &SoakArgs,
    verify_ok: bool,
    seen: &[SeenHashes],
    child_server: bool,
) -> Vec<Check> {
    let f = |v: u64| Some(v as f64);
    let mut checks = vec![
        Check::at_most(
            "tick p99 (µs)",
            report.tick.p99_us,
            args.max_tick_p99.as_secs_f64() * 1e6,
        ),
        // A tick cannot start while the hypervisor holds the machine: those overruns are the
        // host's (reported above with the stalls), the rest are the server's.
        Check::at_most(
            "overruns outside host stalls",
            f(report
                .overruns
                .saturating_sub(report.host_stalls.overruns_during)),
            args.max_overruns as f64,
        ),
        Check::at_most(
            "desyncs",
            verify_ok.then_some(report.desyncs as f64),
            args.max_desyncs as f64,
        ),
        Check::at_most(
            "disconnects",
            f(report.disconnects),
            args.max_disconnects as f64,
        ),
        Check::at_most(
            "protocol errors",
            f(report.protocol_errors),
            args.max_protocol_errors as f64,
        ),
        Check::at_most(
            "snapshot errors",
            f(report.snapshot_errors),
            args.max_snapshot_errors as f64,
        ),
        Check::at_most("stalls", f(report.stalls), args.max_stalls as f64),
        Check::at_most("jumps", f(report.jumps), args.max_jumps as f64),
        Check::at_most(
            "hashes checked ≥ 1 per match (missing)",
            Some(seen.iter().filter(|s| s.by_tick.is_empty()).count() as f64),
            0.0,
        ),
    ];
    if args.min_rounds > 0 {
        checks.push(Check::at_least(
            "rounds ended in a match's re-run, fewest (at least)",
            verify_ok
                .then_some(report.replays.rounds_ended_min)
                .flatten()
                .map(|v| v as f64),
            args.min_rounds as f64,
        ));
    }
    if child_server {
        checks.push(Check::at_most(
            "RSS growth after warm-up (%)",
            report.rss.growth_percent,
            args.max_rss_growth,
        ));
        checks.push(Check::at_most(
            "panics",
            f(report.panics),
            args.max_panics as f64,
        ));
        checks.push(Check::at_most(
            "server exit code after SIGTERM",
            report.server_exit_code.map(f64::from),
            0.0,
        ));
        checks.push(Check::at_most(
            "replays missing",
            Some((report.replays.expected - report.replays.verified) as f64),
            0.0,
        ));
    }
    checks
}
