//! The soak's report: the figures as JSON (`report.json`), the threshold checks, and a
//! hand-written SVG chart of tick time and server RSS over time (`chart.svg`).

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

/// One point of the time series (one `/metrics` scrape).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct SamplePoint {
    /// Seconds since the load started.
    pub t_s: f64,
    /// Server RSS, bytes (`None`: unknown, e.g. an external server).
    pub rss_bytes: Option<u64>,
    /// Tick-time median over the interval since the previous sample, µs.
    pub tick_p50_us: Option<f64>,
    /// Tick-time 99th percentile over the interval, µs.
    pub tick_p99_us: Option<f64>,
    /// Tick CPU-time 99th percentile over the interval, µs.
    #[serde(default)]
    pub tick_cpu_p99_us: Option<f64>,
    /// Ticks observed in the interval (all matches).
    pub ticks: f64,
    /// Overruns so far.
    pub overruns: f64,
    /// Bytes sent so far.
    pub bytes_out: f64,
    /// Snapshots dropped so far.
    pub snapshots_dropped: f64,
    /// Late inputs so far.
    pub inputs_late: f64,
    /// Cores the server used over the interval (`None`: external server).
    pub server_cores: Option<f64>,
    /// Cores kappa-soak itself (the bots) used.
    pub soak_cores: Option<f64>,
    /// Cores everything else on the machine used (other work competing for the CPU).
    pub other_cores: Option<f64>,
    /// Server threads runnable but waiting for a CPU, in cores (seconds per second, summed over
    /// its threads): > 0 means the machine preempted the server.
    #[serde(default)]
    pub server_wait_cores: Option<f64>,
    /// CPU time the hypervisor took from this machine over the interval (`steal` in
    /// `/proc/stat`, all CPUs), seconds.
    #[serde(default)]
    pub steal_s: Option<f64>,
}

/// Whole-machine stalls: sample intervals in which the stall probe (a thread of kappa-soak
/// that sleeps 1 ms at a time, at nice 0) woke more than half a tick period late, or the hypervisor
/// took at least [`HOST_STALL_STEAL_S`] of CPU (`steal` in `/proc/stat`). While the machine
/// does not run, no tick of any match can start on time; the overruns of such an interval and
/// the next are counted here as well as in the total.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct HostStalls {
    /// Sample intervals with a stall.
    pub intervals: u64,
    /// Gaps the probe saw (over the run), and the longest, ms.
    #[serde(default)]
    pub probe_gaps: u64,
    /// The longest gap the probe saw, ms.
    #[serde(default)]
    pub max_gap_ms: f64,
    /// The most CPU taken in one interval, ms.
    pub max_steal_ms: f64,
    /// CPU taken over the whole run, ms.
    pub total_steal_ms: f64,
    /// Overruns in stall intervals (and the interval after each).
    pub overruns_during: u64,
}

/// Two jiffies of `steal` (20 ms) in one sample interval: more than a tick period. (Single
/// jiffies come and go in a quarter of the seconds on this kind of VM without any tick late.)
pub const HOST_STALL_STEAL_S: f64 = 0.02;

impl HostStalls {
    /// From the samples (cumulative overruns, per-interval steal) and the probe's gaps
    /// (`(start, length)`, seconds since the load started, as the samples' `t_s`).
    #[must_use]
    pub fn from_samples(samples: &[SamplePoint], gaps: &[(f64, f64)]) -> Self {
        let mut out = Self {
            probe_gaps: gaps.len() as u64,
            max_gap_ms: gaps.iter().map(|g| g.1 * 1e3).fold(0.0, f64::max),
            ..Self::default()
        };
        let mut prev_overruns = 0.0;
        let mut prev_stalled = false;
        let mut prev_t = f64::NEG_INFINITY;
        for p in samples {
            let steal = p.steal_s.unwrap_or(0.0);
            // A gap that ended in this interval.
            let gap = gaps
                .iter()
                .any(|&(at, len)| at + len > prev_t && at + len <= p.t_s);
            let stalled = gap || steal >= HOST_STALL_STEAL_S;
            prev_t = p.t_s;
            out.total_steal_ms += steal * 1e3;
            if stalled {
                out.intervals += 1;
                out.max_steal_ms = out.max_steal_ms.max(steal * 1e3);
            }
            let new = (p.overruns - prev_overruns).max(0.0);
            if stalled || prev_stalled {
                out.overruns_during += new as u64;
            }
            prev_overruns = p.overruns;
            prev_stalled = stalled;
        }
        out
    }
}

/// Tick-time figures over the whole run (all matches), from the server's histogram.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct TickFigures {
    /// Ticks measured.
    pub count: u64,
    /// Median, µs (interpolated in its bucket).
    pub p50_us: Option<f64>,
    /// 99th percentile, µs.
    pub p99_us: Option<f64>,
    /// Maximum, µs (`kappa_tick_max_seconds`; else the bound of the highest bucket used).
    pub max_us: Option<f64>,
    /// Mean, µs.
    pub mean_us: Option<f64>,
    /// Fraction of ticks within the p99 threshold (exact when the threshold is a bucket bound).
    pub within_limit: Option<f64>,
    /// Median of the tick's thread CPU time, µs (`kappa_tick_cpu_seconds`: preemption excluded).
    #[serde(default)]
    pub cpu_p50_us: Option<f64>,
    /// 99th percentile of the tick's thread CPU time, µs.
    #[serde(default)]
    pub cpu_p99_us: Option<f64>,
    /// Upper bound of the longest tick CPU time (its bucket's bound), µs.
    #[serde(default)]
    pub cpu_max_bound_us: Option<f64>,
}

/// Where the machine's CPU went during the load (means over the samples, cores).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct CpuFigures {
    /// The server.
    pub server_cores: Option<f64>,
    /// kappa-soak (the bots).
    pub soak_cores: Option<f64>,
    /// Everything else on the machine.
    pub other_cores: Option<f64>,
    /// The busiest sample interval of everything else.
    pub other_cores_max: Option<f64>,
    /// Server threads waiting for a CPU (runqueue), cores.
    #[serde(default)]
    pub server_wait_cores: Option<f64>,
    /// Cores of the machine.
    pub cores: usize,
    /// The bots' nice value (`--bots-nice`; 0: not reniced).
    #[serde(default)]
    pub bots_nice: i32,
}

/// Server memory.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct RssFigures {
    /// At the first sample (matches created, bots connecting), bytes.
    pub start_bytes: Option<u64>,
    /// At the end of the warm-up, bytes.
    pub warm_bytes: Option<u64>,
    /// At the last sample, bytes.
    pub end_bytes: Option<u64>,
    /// The largest sample, bytes.
    pub peak_bytes: Option<u64>,
    /// `(end − warm) / warm`, percent.
    pub growth_percent: Option<f64>,
}

/// One threshold: the figure, its limit, whether it passed.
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

/// The replays the run's matches wrote: how many were expected, found and re-run, and the ticks re-run.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct ReplayFigures {
    /// Matches created (each must write one).
    pub expected: u64,
    /// Replay files found and re-run.
    pub verified: u64,
    /// Ticks re-run in all.
    pub ticks: u64,
}

/// Totals over the bots.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct BotTotals {
    /// Sessions started.
    pub sessions: u64,
    /// Tables applied.
    pub tables: u64,
    /// Keyframes among them.
    pub keyframes: u64,
    /// `Ack 0` sent.
    pub keyframe_requests: u64,
    /// `Input` messages sent.
    pub input_messages: u64,
    /// Input ticks scheduled.
    pub input_ticks: u64,
    /// Ticks with FIRE held.
    pub fire_ticks: u64,
    /// The longest ping round trip, ms.
    pub max_rtt_ms: f64,
    /// The longest gap between two tables at one bot, ms.
    pub longest_gap_ms: f64,
    /// The players' scores added up at the end.
    pub total_score: u64,
}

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

/// Chart geometry.
const WIDTH: f64 = 960.0;
const PANEL_HEIGHT: f64 = 240.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 30.0;
const TOP: f64 = 40.0;
const GAP: f64 = 70.0;

/// "Nice" axis maximum: 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 × 10ⁿ at or above `v`.
fn nice_max(v: f64) -> f64 {
    if !(v > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(v.log10().floor());
    for m in [1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0] {
        if m * e >= v {
            return m * e;
        }
    }
    10.0 * e
}

struct Panel {
    top: f64,
    t_max: f64,
    y_max: f64,
}

impl Panel {
    fn x(&self, t: f64) -> f64 {
        LEFT + (WIDTH - LEFT - RIGHT) * (t / self.t_max).clamp(0.0, 1.0)
    }
    fn y(&self, v: f64) -> f64 {
        self.top + PANEL_HEIGHT * (1.0 - (v / self.y_max).clamp(0.0, 1.0))
    }

    fn frame(&self, out: &mut String, title: &str, unit: &str) {
        let _ = writeln!(
            out,
            r##"<text x="{LEFT}" y="{:.1}" font-size="15" font-weight="bold">{title}</text>"##,
            self.top - 12.0
        );
        for i in 0..=4 {
            let v = self.y_max * f64::from(i) / 4.0;
            let y = self.y(v);
            let _ = writeln!(
                out,
                r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{} {unit}</text>"##,
                WIDTH - RIGHT,
                LEFT - 6.0,
                y + 4.0,
                trim(v)
            );
        }
        for i in 0..=6 {
            let t = self.t_max * f64::from(i) / 6.0;
            let x = self.x(t);
            let _ = writeln!(
                out,
                r##"<text x="{x:.1}" y="{:.1}" font-size="11" text-anchor="middle">{} s</text>"##,
                self.top + PANEL_HEIGHT + 16.0,
                trim(t)
            );
        }
        let _ = writeln!(
            out,
            r##"<rect x="{LEFT}" y="{:.1}" width="{:.1}" height="{PANEL_HEIGHT}" fill="none" stroke="#444"/>"##,
            self.top,
            WIDTH - LEFT - RIGHT
        );
    }

    fn line(&self, out: &mut String, pts: &[(f64, f64)], color: &str, dash: bool) {
        if pts.is_empty() {
            return;
        }
        let mut d = String::new();
        for (i, &(t, v)) in pts.iter().enumerate() {
            let _ = write!(
                d,
                "{}{:.1},{:.1} ",
                if i == 0 { "M" } else { "L" },
                self.x(t),
                self.y(v)
            );
        }
        let _ = writeln!(
            out,
            r##"<path d="{}" fill="none" stroke="{color}" stroke-width="1.6"{}/>"##,
            d.trim_end(),
            if dash {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            }
        );
    }
}

fn trim(v: f64) -> String {
    let s = if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

fn legend(out: &mut String, x: f64, y: f64, items: &[(&str, &str, bool)]) {
    let mut x = x;
    for &(label, color, dash) in items {
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{color}" stroke-width="2"{}/><text x="{:.1}" y="{:.1}" font-size="12">{label}</text>"##,
            x + 22.0,
            if dash {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            },
            x + 27.0,
            y + 4.0
        );
        x += 40.0 + 7.0 * label.len() as f64;
    }
}

/// The SVG chart: tick time (p50, p99 per sample interval, and the p99 limit), server RSS (with
/// the end of the warm-up), and CPU (the server, the bots, the rest of the machine).
#[must_use]
pub fn chart_svg(report: &Report, p99_limit_us: f64) -> String {
    let s = &report.samples;
    // The run's own length (not rounded up: a 600 s run ends at the right edge).
    let t_max = s.last().map_or(1.0, |p| p.t_s).max(1.0);
    let p99: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.tick_p99_us.map(|v| (p.t_s, v)))
        .collect();
    let p50: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.tick_p50_us.map(|v| (p.t_s, v)))
        .collect();
    let tick_max = p99.iter().map(|&(_, v)| v).fold(p99_limit_us, f64::max);
    let rss: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.rss_bytes.map(|b| (p.t_s, b as f64 / 1048576.0)))
        .collect();
    let rss_max = rss.iter().map(|&(_, v)| v).fold(0.0, f64::max);
    let height = TOP + 3.0 * PANEL_HEIGHT + 2.0 * GAP + 60.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif">"##
    );
    let _ = writeln!(out, r##"<rect width="100%" height="100%" fill="white"/>"##);
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="20" font-size="13" text-anchor="middle">{}</text>"##,
        WIDTH / 2.0,
        xml_escape(&format!(
            "kappa-soak: {} matches × {} bots + {} spectators, {:.0} s — {}",
            report.run.matches,
            report.run.bots_per_match,
            report.run.spectators,
            report.run.measured_s,
            if report.pass { "PASS" } else { "FAIL" }
        ))
    );
    let ticks = Panel {
        top: TOP + 20.0,
        t_max,
        y_max: nice_max(tick_max * 1.1),
    };
    ticks.frame(&mut out, "Tick time per sample interval", "µs");
    ticks.line(
        &mut out,
        &[(0.0, p99_limit_us), (t_max, p99_limit_us)],
        "#c00",
        true,
    );
    let cpu99: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.tick_cpu_p99_us.map(|v| (p.t_s, v)))
        .collect();
    ticks.line(&mut out, &p50, "#1f77b4", false);
    ticks.line(&mut out, &p99, "#ff7f0e", false);
    ticks.line(&mut out, &cpu99, "#2ca02c", false);
    legend(
        &mut out,
        LEFT + 300.0,
        ticks.top - 16.0,
        &[
            ("p50", "#1f77b4", false),
            ("p99", "#ff7f0e", false),
            ("CPU-time p99", "#2ca02c", false),
            ("p99 limit", "#c00", true),
        ],
    );
    let mem = Panel {
        top: ticks.top + PANEL_HEIGHT + GAP,
        t_max,
        y_max: nice_max(rss_max * 1.15),
    };
    mem.frame(&mut out, "Server RSS", "MiB");
    if report.run.warmup_s > 0.0 {
        let x = mem.x(report.run.warmup_s);
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#888" stroke-dasharray="3 3"/><text x="{:.1}" y="{:.1}" font-size="11">warm-up</text>"##,
            mem.top,
            mem.top + PANEL_HEIGHT,
            x + 4.0,
            mem.top + 14.0
        );
    }
    mem.line(&mut out, &rss, "#2ca02c", false);
    let cpu = Panel {
        top: mem.top + PANEL_HEIGHT + GAP,
        t_max,
        y_max: report.cpu.cores.max(1) as f64,
    };
    cpu.frame(&mut out, "CPU", "cores");
    let series = |f: fn(&SamplePoint) -> Option<f64>| -> Vec<(f64, f64)> {
        s.iter().filter_map(|p| f(p).map(|v| (p.t_s, v))).collect()
    };
    cpu.line(&mut out, &series(|p| p.other_cores), "#999", false);
    cpu.line(&mut out, &series(|p| p.soak_cores), "#9467bd", false);
    cpu.line(&mut out, &series(|p| p.server_cores), "#d62728", false);
    cpu.line(&mut out, &series(|p| p.server_wait_cores), "#d62728", true);
    legend(
        &mut out,
        LEFT + 300.0,
        cpu.top - 16.0,
        &[
            ("server", "#d62728", false),
            ("server waiting for a CPU", "#d62728", true),
            ("bots", "#9467bd", false),
            ("rest of the machine", "#999", false),
        ],
    );
    if rss.is_empty() {
        let _ = writeln!(
            out,
            r##"<text x="{:.1}" y="{:.1}" font-size="13" text-anchor="middle">RSS not sampled (external server)</text>"##,
            WIDTH / 2.0,
            mem.top + PANEL_HEIGHT / 2.0
        );
    }
    out.push_str("</svg>\n");
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_is_well_formed_svg() {
        let mut r = Report::default();
        r.run.warmup_s = 5.0;
        for i in 0..30 {
            let t = f64::from(i);
            r.samples.push(SamplePoint {
                t_s: t,
                rss_bytes: Some(20_000_000 + 1000 * i as u64),
                tick_p50_us: Some(80.0 + t),
                tick_p99_us: Some(300.0 + 2.0 * t),
                ticks: 60.0,
                ..SamplePoint::default()
            });
        }
        let svg = chart_svg(&r, 2000.0);
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(
            svg.matches("<path").count(),
            4,
            "limit, p50, p99, rss (no CPU samples)"
        );
        assert!(!svg.contains("NaN"));
    }

    #[test]
    fn host_stalls_take_the_overruns_of_their_interval_and_the_next() {
        let mut t = 0.0;
        let mut p = |overruns: f64, steal: f64| {
            t += 1.0;
            SamplePoint {
                t_s: t,
                overruns,
                steal_s: Some(steal),
                ..SamplePoint::default()
            }
        };
        // Cumulative overruns 0, 0, 25, 50, 50, 53: a stall in the third interval explains
        // its 25 and the next interval's 25 catch-up ticks; the last 3 are the server's.
        let samples = [
            p(0.0, 0.0),
            p(0.0, 0.0),
            p(25.0, 0.03),
            p(50.0, 0.0),
            p(50.0, 0.0),
            p(53.0, 0.0),
        ];
        let st = HostStalls::from_samples(&samples, &[]);
        assert_eq!(st.intervals, 1);
        assert_eq!(st.overruns_during, 50);
        assert!((st.max_steal_ms - 30.0).abs() < 1e-9);
        // A steal below two jiffies is no stall; a probe gap ending in (7, 8] is.
        let quiet = [p(0.0, 0.0), p(4.0, 0.005)];
        let st = HostStalls::from_samples(&quiet, &[]);
        assert_eq!((st.intervals, st.overruns_during), (0, 0));
        let st = HostStalls::from_samples(&quiet, &[(7.95, 0.04)]);
        assert_eq!((st.intervals, st.overruns_during, st.probe_gaps), (1, 4, 1));
        assert!((st.max_gap_ms - 40.0).abs() < 1e-9);
    }

    #[test]
    fn nice_axes() {
        assert_eq!(nice_max(0.0), 1.0);
        assert_eq!(nice_max(1.3), 1.5);
        assert_eq!(nice_max(2200.0), 2500.0);
        assert_eq!(nice_max(600.0), 600.0);
        assert_eq!(nice_max(61.0), 80.0);
        assert_eq!(trim(2.50), "2.5");
        assert_eq!(trim(120.0), "120");
    }

    #[test]
    fn an_unmeasured_figure_fails_its_check() {
        assert!(!Check::at_most("x", None, 1.0).pass);
        assert!(Check::at_most("x", Some(1.0), 1.0).pass);
        assert!(!Check::at_most("x", Some(1.5), 1.0).pass);
    }
}
