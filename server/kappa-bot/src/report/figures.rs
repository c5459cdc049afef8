//! The figures a soak report is made of: the time series ([`SamplePoint`]), whole-machine
//! stalls ([`HostStalls`], computed from the samples and the stall probe's gaps), and the tick,
//! CPU, memory, replay and bot totals. Plain serde data; [`super::Report`] holds one of each.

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

/// The replays the run's matches wrote: how many were expected, found and re-run, and the ticks re-run.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct ReplayFigures {
    /// Matches created (each must write one).
    pub expected: u64,
    /// Replay files found and re-run.
    pub verified: u64,
    /// Ticks re-run in all.
    pub ticks: u64,
    /// Rounds that ended in the re-runs (`RoundEnded`), all matches.
    #[serde(default)]
    pub rounds_ended: u64,
    /// The fewest rounds that ended in one match's re-run (`None`: nothing re-run).
    #[serde(default)]
    pub rounds_ended_min: Option<u64>,
    /// Hashes compared after a match's first round ended.
    #[serde(default)]
    pub hashes_after_round_1: u64,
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
    /// `RoundEnded` events the bots received (each bot counts the rounds it saw end).
    #[serde(default)]
    pub rounds_ended_seen: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
