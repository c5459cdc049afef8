//! What the fan-out and players benches share: the server as `kappa-server --match-threads 1`
//! runs it, pinned to one core, and the cheap raw clients that load it from another.
//!
//! ## Layout
//! - this file: the CPUs ([`SERVER_CPU`], [`CLIENT_CPU`]), pinning, [`Probe`] (a thread's CPU
//!   time and run-queue wait), [`cpu_busy`] (a CPU's busy time, to see other processes on the
//!   server's core), the `--transport ws|wt|both` argument, [`log_to_stderr`].
//! - [`server`]: [`server::BenchServer`] — the connections' runtime and the match runtime on
//!   [`SERVER_CPU`], WebSocket and WebTransport listeners, the metrics read back.
//! - [`clients`]: around each raw client of a level — [`clients::Connector`] and
//!   [`clients::spawn_client`] connect it over either transport, report whether it did and run
//!   it; [`clients::Ends`], [`clients::UdpDrops`] and the notes under a level's row.
//! - [`wire`]: the raw clients' wire — WebSocket frames by hand, the WebTransport session over
//!   one shared client endpoint, snapshot headers and part reassembly.

pub(crate) mod clients;
pub(crate) mod server;
pub(crate) mod wire;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use kappa_server::metrics::thread_cpu_seconds;

/// The server's threads (connections and match) share this CPU.
pub(crate) const SERVER_CPU: usize = 0;
/// The clients' thread.
pub(crate) const CLIENT_CPU: usize = 1;
/// A client thread using at least this share of its core is the limit of the level
/// ("client-bound"), not the server.
pub(crate) const CLIENT_BOUND_SHARE: f64 = 0.95;

/// A single-threaded runtime for the calling thread, which stays on `cpu`.
pub(crate) fn pinned_runtime(cpu: usize) -> tokio::runtime::Runtime {
    pin_to_cpu(cpu);
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime")
}

/// Keep the calling thread on `cpu` (when the machine has it), so that "one core" is one core.
pub(crate) fn pin_to_cpu(cpu: usize) {
    let cpus = std::thread::available_parallelism().map_or(1, usize::from);
    if cpu >= cpus {
        return;
    }
    let mut set = rustix::thread::CpuSet::new();
    set.set(cpu);
    if let Err(e) = rustix::thread::sched_setaffinity(None, &set) {
        eprintln!("cannot pin a thread to CPU {cpu}: {e}");
    }
}

/// A thread's CPU time and run-queue wait, seconds, readable from another thread: the thread
/// stores its readings here every 50 ms (f64 bits). The wait (time runnable but not running,
/// from `/proc/thread-self/schedstat`) shows when another thread or process held the core.
#[derive(Default)]
pub(crate) struct Probe {
    cpu: AtomicU64,
    wait: AtomicU64,
}

impl Probe {
    /// `(cpu, wait)` seconds at the last reading.
    pub(crate) fn read(&self) -> (f64, f64) {
        (
            f64::from_bits(self.cpu.load(Ordering::Relaxed)),
            f64::from_bits(self.wait.load(Ordering::Relaxed)),
        )
    }

    /// Read the calling thread's clocks every 50 ms, forever (spawn it on the thread's runtime).
    pub(crate) async fn run(self: Arc<Self>) {
        loop {
            if let Some(s) = thread_cpu_seconds() {
                self.cpu.store(s.to_bits(), Ordering::Relaxed);
            }
            let wait = std::fs::read_to_string("/proc/thread-self/schedstat")
                .ok()
                .and_then(|t| t.split_whitespace().nth(1)?.parse::<u64>().ok());
            if let Some(ns) = wait {
                self.wait
                    .store((ns as f64 * 1e-9).to_bits(), Ordering::Relaxed);
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

/// CPU `cpu`'s busy time so far, seconds (`/proc/stat`: everything but idle and iowait, at
/// 100 ticks a second); `None` where it cannot be read. Less the server threads' CPU time it
/// is what other processes (and interrupts) took of the server's core.
pub(crate) fn cpu_busy(cpu: usize) -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let name = format!("cpu{cpu}");
    let line = stat
        .lines()
        .find(|l| l.split_whitespace().next() == Some(name.as_str()))?;
    let v: Vec<f64> = line
        .split_whitespace()
        .skip(1)
        .filter_map(|x| x.parse().ok())
        .collect();
    // user nice system idle iowait irq softirq steal …
    let busy: f64 = v.iter().take(8).sum::<f64>() - v.get(3)? - v.get(4).unwrap_or(&0.0);
    Some(busy / 100.0)
}

/// A transport the benches load the server over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Transport {
    /// WebSocket over TCP.
    Ws,
    /// WebTransport datagrams over QUIC.
    Wt,
}

impl Transport {
    /// `ws` or `wt`.
    pub(crate) fn label(self) -> &'static str {
        match self {
            Self::Ws => "ws",
            Self::Wt => "wt",
        }
    }

    /// The long name, for table titles.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::Ws => "WebSocket",
            Self::Wt => "WebTransport (datagrams)",
        }
    }
}

/// The command line: `--transport ws|wt|both` (default both) and the levels (numbers; `default`
/// when none is given).
pub(crate) fn args(default: &[usize]) -> (Vec<Transport>, Vec<usize>) {
    let mut transports = vec![Transport::Ws, Transport::Wt];
    let mut levels = Vec::new();
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let value = if a == "--transport" {
            it.next()
        } else {
            a.strip_prefix("--transport=").map(str::to_owned)
        };
        if let Some(v) = value {
            transports = match v.as_str() {
                "ws" => vec![Transport::Ws],
                "wt" => vec![Transport::Wt],
                "both" => vec![Transport::Ws, Transport::Wt],
                other => {
                    eprintln!("--transport must be ws, wt or both, not {other:?}");
                    std::process::exit(2);
                }
            };
        } else if let Ok(n) = a.parse() {
            levels.push(n);
        }
    }
    if levels.is_empty() {
        levels = default.to_vec();
    }
    (transports, levels)
}

/// The server's logs on stderr, filtered by `RUST_LOG`, when it is set (else none: the
/// benches' output is their table).
pub(crate) fn log_to_stderr() {
    if std::env::var_os("RUST_LOG").is_some() {
        tracing_subscriber::fmt()
            .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
            .with_writer(std::io::stderr)
            .init();
    }
}

/// Read `name` from the environment as a number, else `default`.
pub(crate) fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Datagrams the kernel dropped at the UDP socket bound to 127.0.0.1:`port` (its receive
/// buffer was full: the reader did not keep up), from `/proc/net/udp`; `None` if not found.
pub(crate) fn udp_drops(port: u16) -> Option<u64> {
    let table = std::fs::read_to_string("/proc/net/udp").ok()?;
    let local = format!("0100007F:{port:04X}");
    table.lines().skip(1).find_map(|l| {
        let f: Vec<&str> = l.split_whitespace().collect();
        (f.get(1) == Some(&local.as_str()))
            .then(|| f.last()?.parse().ok())
            .flatten()
    })
}
