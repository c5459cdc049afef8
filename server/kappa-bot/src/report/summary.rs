//! The report as text: [`Report::summary`], the few human-readable lines `kappa-soak` prints
//! at the end of a run (figures, each check with its limit, PASS or FAIL).

use std::fmt::Write as _;

use super::{HOST_STALL_STEAL_S, Report};

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".into(), |v| format!("{v:.digits$}"))
}

impl Report {
    /// A few human-readable lines.
    #[must_use]
    pub fn summary(&self) -> String {
        let mb = |b: Option<u64>| fmt_opt(b.map(|b| b as f64 / 1048576.0), 1);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "kappa-soak: {} matches × {} bots + {} spectators, {:.0} s ({})",
            self.run.matches,
            self.run.bots_per_match,
            self.run.spectators,
            self.run.measured_s,
            self.run.surfaces.join(",")
        );
        let _ = writeln!(
            s,
            "  tick p50 {} µs, p99 {} µs, max {} µs over {} ticks (CPU time: p50 {} µs, p99 {} µs, max ≤ {} µs); overruns {}",
            fmt_opt(self.tick.p50_us, 1),
            fmt_opt(self.tick.p99_us, 1),
            fmt_opt(self.tick.max_us, 0),
            self.tick.count,
            fmt_opt(self.tick.cpu_p50_us, 1),
            fmt_opt(self.tick.cpu_p99_us, 1),
            fmt_opt(self.tick.cpu_max_bound_us, 0),
            self.overruns
        );
        let st = &self.host_stalls;
        let _ = writeln!(
            s,
            "  host stalls (a probe woke > ½ tick late: {} gaps, max {:.0} ms; or steal ≥ {} ms, max {:.0} ms, {:.0} ms in all): {} intervals; overruns in them {}, outside them {}",
            st.probe_gaps,
            st.max_gap_ms,
            HOST_STALL_STEAL_S * 1e3,
            st.max_steal_ms,
            st.total_steal_ms,
            st.intervals,
            st.overruns_during,
            self.overruns.saturating_sub(st.overruns_during)
        );
        let _ = writeln!(
            s,
            "  RSS {} → {} (warm {}) MiB, growth {} %",
            mb(self.rss.start_bytes),
            mb(self.rss.end_bytes),
            mb(self.rss.warm_bytes),
            fmt_opt(self.rss.growth_percent, 2)
        );
        let _ = writeln!(
            s,
            "  CPU cores (of {}): server {} (+{} waiting for a CPU), bots {} (nice {}), rest of the machine {} (max {})",
            self.cpu.cores,
            fmt_opt(self.cpu.server_cores, 2),
            fmt_opt(self.cpu.server_wait_cores, 2),
            fmt_opt(self.cpu.soak_cores, 2),
            self.cpu.bots_nice,
            fmt_opt(self.cpu.other_cores, 2),
            fmt_opt(self.cpu.other_cores_max, 2)
        );
        let _ = writeln!(
            s,
            "  {} B/s per client sent ({} received); snapshots dropped {}",
            fmt_opt(self.bytes_per_second_per_client, 0),
            fmt_opt(self.received_bytes_per_second_per_client, 0),
            self.snapshots_dropped
        );
        let _ = writeln!(
            s,
            "  desyncs {} of {} hashes over {} replays ({} ticks re-run); disconnects {}; protocol errors {}; \
             snapshot errors {}; stalls {}; jumps {} (max {:.5}); panics {}; late inputs {}",
            self.desyncs,
            self.hashes_checked,
            self.replays.verified,
            self.replays.ticks,
            self.disconnects,
            self.protocol_errors,
            self.snapshot_errors,
            self.stalls,
            self.jumps,
            self.max_jump,
            self.panics,
            self.inputs_late
        );
        let _ = writeln!(
            s,
            "  rounds: {} ended in the re-runs (fewest in a match {}), {} hashes checked after a match's first round ended; the bots saw RoundEnded {} times",
            self.replays.rounds_ended,
            self.replays
                .rounds_ended_min
                .map_or_else(|| "n/a".into(), |m| m.to_string()),
            self.replays.hashes_after_round_1,
            self.bots.rounds_ended_seen
        );
        for c in &self.checks {
            let _ = writeln!(
                s,
                "  [{}] {}: {} (limit {})",
                if c.pass { "ok" } else { "FAIL" },
                c.name,
                fmt_opt(c.value, 3),
                c.limit
            );
        }
        let _ = writeln!(s, "  {}", if self.pass { "PASS" } else { "FAIL" });
        s
    }
}

#[cfg(test)]
mod tests {
    use crate::report::{ReplayFigures, Report};

    #[test]
    fn the_summary_reports_the_round_boundaries() {
        let mut r = Report {
            replays: ReplayFigures {
                expected: 3,
                verified: 3,
                ticks: 10_800,
                rounds_ended: 8,
                rounds_ended_min: Some(2),
                hashes_after_round_1: 120,
            },
            ..Report::default()
        };
        r.bots.rounds_ended_seen = 32;
        let s = r.summary();
        assert!(
            s.contains("rounds: 8 ended in the re-runs (fewest in a match 2), 120 hashes checked after a match's first round ended; the bots saw RoundEnded 32 times"),
            "{s}"
        );
    }
}
