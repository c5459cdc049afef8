//! The real `kappa-server` binary as a child process on 127.0.0.1 (or, for the link bench, on
//! a namespace's address inside that namespace): a free port, a temporary data directory,
//! stdout and stderr in a log file, RSS read from `/proc/PID/status`, SIGTERM. The soak and the
//! fault tests use it so that memory and signals are the real ones.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{ExitStatus, Stdio};
use std::time::Duration;

use anyhow::{Context, bail};
use tokio::process::{Child, Command};

/// How long a started server may take to answer `/healthz`.
pub const START_TIMEOUT: Duration = Duration::from_secs(20);
/// Ports tried when the chosen free port is taken in between (another process bound it).
const START_ATTEMPTS: usize = 3;

/// Settings of a child server.
#[derive(Clone, Debug)]
pub struct ServerOptions {
    /// The `kappa-server` binary.
    pub binary: PathBuf,
    /// Its `--data-dir`; `None`: a fresh directory under the system temp dir, removed on drop.
    pub data_dir: Option<PathBuf>,
    /// Where its stdout and stderr go; `None`: `server.log` in the data directory.
    pub log: Option<PathBuf>,
    /// More arguments (e.g. `--max-connections 16`).
    pub args: Vec<String>,
    /// `RUST_LOG` for it (default `info`).
    pub rust_log: String,
    /// Run it inside this network namespace (`ip netns exec NS …`; the link bench).
    pub netns: Option<String>,
    /// The address it binds (default 127.0.0.1; inside `netns`, that namespace's address).
    pub ip: std::net::IpAddr,
}

impl ServerOptions {
    /// Defaults for `binary`.
    #[must_use]
    pub fn new(binary: PathBuf) -> Self {
        Self {
            binary,
            data_dir: None,
            log: None,
            args: Vec::new(),
            rust_log: "info".into(),
            netns: None,
            ip: std::net::IpAddr::from([127, 0, 0, 1]),
        }
    }
}

/// A running child server. Dropping it kills the process (SIGKILL) if it still runs, and removes
/// a data directory it made.
pub struct ServerProcess {
    child: Child,
    /// Where it listens (127.0.0.1 unless [`ServerOptions::ip`] said otherwise).
    pub addr: SocketAddr,
    /// Its `--data-dir` (replays).
    pub data_dir: PathBuf,
    /// Its log file.
    pub log: PathBuf,
    pid: u32,
    owns_data_dir: bool,
    exit: Option<ExitStatus>,
}

/// Find the `kappa-server` binary: `explicit` if given, else next to the running executable
/// (`target/<profile>/kappa-server` beside `target/<profile>/kappa-soak`), or one directory up
/// (test executables live in `target/<profile>/deps/`).
///
/// # Errors
/// When no such file exists (build it: `cargo build --release -p kappa-server`).
pub fn find_server_binary(explicit: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(p) = explicit {
        if p.is_file() {
            return Ok(p.to_owned());
        }
        bail!("--server-bin {}: no such file", p.display());
    }
    let exe = std::env::current_exe().context("the running executable's path")?;
    let name = format!("kappa-server{}", std::env::consts::EXE_SUFFIX);
    let mut dir = exe.parent();
    for _ in 0..2 {
        let Some(d) = dir else { break };
        let candidate = d.join(&name);
        if candidate.is_file() {
            return Ok(candidate);
        }
        dir = d.parent();
    }
    bail!(
        "no kappa-server binary next to {} — build it first (cargo build --release -p kappa-server) \
         or pass --server-bin",
        exe.display()
    )
}

/// A fresh directory under the system temp dir.
fn temp_dir() -> anyhow::Result<PathBuf> {
    let mut b = [0u8; 8];
    getrandom::fill(&mut b).context("random bytes for a temp dir name")?;
    let dir = std::env::temp_dir().join(format!(
        "kappa-soak-{}-{:016x}",
        std::process::id(),
        u64::from_le_bytes(b)
    ));
    std::fs::create_dir_all(&dir).with_context(|| format!("create {}", dir.display()))?;
    Ok(dir)
}

/// A port that was free a moment ago on 127.0.0.1.
fn free_port() -> anyhow::Result<u16> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").context("bind 127.0.0.1:0")?;
    Ok(l.local_addr()?.port())
}

/// The resident set size of process `pid`, bytes (`VmRSS` of `/proc/PID/status`); `None` when
/// the process is gone or the platform has no `/proc`.
#[must_use]
pub fn rss_bytes(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU time of process `pid` (user + system), seconds (`/proc/PID/stat`, in `USER_HZ` = 100
/// ticks per second, which Linux fixes for user space on every architecture we run on).
#[must_use]
pub fn cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name is in parentheses and may hold spaces: fields start after the last ')'.
    let rest = &stat[stat.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // After the name: state is field 3, utime 14 and stime 15 (1-based) → indices 11, 12.
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Time the threads of process `pid` spent runnable but waiting for a CPU, seconds summed over
/// its threads (`/proc/PID/task/*/schedstat`, field 2): preemption by other work on the machine,
/// which a tick's wall time includes and its CPU time does not.
#[must_use]
pub fn runqueue_wait_seconds(pid: u32) -> Option<f64> {
    let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).ok()?;
    let mut ns = 0u64;
    for t in tasks.flatten() {
        let Ok(text) = std::fs::read_to_string(t.path().join("schedstat")) else {
            continue;
        };
        ns += text
            .split_whitespace()
            .nth(1)
            .and_then(|v| v.parse::<u64>().ok())
            .unwrap_or(0);
    }
    // Nanoseconds summed over threads; f64 is exact far beyond any run.
    Some(ns as f64 * 1e-9)
}

/// The whole machine's busy CPU time, seconds summed over cores (`/proc/stat`: every state but
/// idle and iowait).
#[must_use]
pub fn host_busy_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().next()?.strip_prefix("cpu ")?;
    let v: Vec<f64> = line
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    let total: f64 = v.iter().take(8).sum();
    let idle = v.get(3)? + v.get(4).copied().unwrap_or(0.0);
    Some((total - idle) / 100.0)
}

/// CPU time the hypervisor took from this machine since boot (`steal`, all CPUs), seconds.
#[must_use]
pub fn host_steal_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().next()?.strip_prefix("cpu ")?;
    let steal: f64 = line.split_whitespace().nth(7)?.parse().ok()?;
    Some(steal / 100.0)
}

impl ServerProcess {
    /// Start the server and wait until `/healthz` answers.
    ///
    /// # Errors
    /// When it cannot be started, exits early, or does not answer within [`START_TIMEOUT`].
    pub async fn start(opts: ServerOptions) -> anyhow::Result<Self> {
        let (data_dir, owns_data_dir) = match &opts.data_dir {
            Some(d) => {
                std::fs::create_dir_all(d).with_context(|| format!("create {}", d.display()))?;
                (d.clone(), false)
            }
            None => (temp_dir()?, true),
        };
        let log = opts
            .log
            .clone()
            .unwrap_or_else(|| data_dir.join("server.log"));
        let mut last_err = None;
        for _ in 0..START_ATTEMPTS {
            let port = free_port()?;
            let addr = SocketAddr::from((opts.ip, port));
            let out =
                std::fs::File::create(&log).with_context(|| format!("create {}", log.display()))?;
            let err = out.try_clone()?;
            let mut command = match &opts.netns {
                None => Command::new(&opts.binary),
                Some(ns) => {
                    // `ip netns exec` execs the binary: the child's pid is the server's.
                    let mut c = Command::new("ip");
                    c.args(["netns", "exec", ns]).arg(&opts.binary);
                    c
                }
            };
            let mut child = command
                .arg("--bind")
                .arg(addr.to_string())
                .arg("--data-dir")
                .arg(&data_dir)
                .args(&opts.args)
                .env("RUST_LOG", &opts.rust_log)
                .stdin(Stdio::null())
                .stdout(Stdio::from(out))
                .stderr(Stdio::from(err))
                .kill_on_drop(true)
                .spawn()
                .with_context(|| format!("start {}", opts.binary.display()))?;
            let pid = child.id().context("the child's pid")?;
            match wait_healthy(&mut child, addr).await {
                Ok(()) => {
                    return Ok(Self {
                        child,
                        addr,
                        data_dir,
                        log,
                        pid,
                        owns_data_dir,
                        exit: None,
                    });
                }
                Err(e) => {
                    let _ = child.kill().await;
                    last_err = Some(e);
                }
            }
        }
        let log_text = std::fs::read_to_string(&log).unwrap_or_default();
        Err(last_err
            .unwrap_or_else(|| anyhow::anyhow!("not started"))
            .context(format!("kappa-server did not start; its log:\n{log_text}")))
    }

    /// The base URL, `http://ADDR:PORT`.
    #[must_use]
    pub fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// The process id.
    #[must_use]
    pub fn pid(&self) -> u32 {
        self.pid
    }

    /// Its resident set size now, bytes.
    #[must_use]
    pub fn rss_bytes(&self) -> Option<u64> {
        if self.exit.is_some() {
            return None;
        }
        rss_bytes(self.pid)
    }

    /// Its CPU time so far, seconds.
    #[must_use]
    pub fn cpu_seconds(&self) -> Option<f64> {
        if self.exit.is_some() {
            return None;
        }
        cpu_seconds(self.pid)
    }

    /// Time its threads waited for a CPU so far, seconds.
    #[must_use]
    pub fn runqueue_wait_seconds(&self) -> Option<f64> {
        if self.exit.is_some() {
            return None;
        }
        runqueue_wait_seconds(self.pid)
    }

    /// Send SIGTERM (the server drains: kicks everyone, writes every replay, exits 0).
    ///
    /// # Errors
    /// When the signal cannot be sent.
    pub fn terminate(&self) -> anyhow::Result<()> {
        let pid = i32::try_from(self.pid)
            .ok()
            .and_then(rustix::process::Pid::from_raw)
            .context("the child's pid")?;
        rustix::process::kill_process(pid, rustix::process::Signal::TERM)
            .context("send SIGTERM")?;
        Ok(())
    }

    /// Wait for the process to exit, at most `timeout`; then kill it and fail.
    ///
    /// # Errors
    /// When it did not exit in time (it is then killed).
    pub async fn wait(&mut self, timeout: Duration) -> anyhow::Result<ExitStatus> {
        if let Some(s) = self.exit {
            return Ok(s);
        }
        match tokio::time::timeout(timeout, self.child.wait()).await {
            Ok(r) => {
                let s = r.context("wait for kappa-server")?;
                self.exit = Some(s);
                Ok(s)
            }
            Err(_) => {
                let _ = self.child.kill().await;
                bail!("kappa-server did not exit within {timeout:?} (killed)")
            }
        }
    }

    /// Kill it with SIGKILL (a crash: nothing is flushed or closed) and reap it.
    ///
    /// # Errors
    /// When the signal cannot be sent or the process not reaped.
    pub async fn kill(&mut self) -> anyhow::Result<ExitStatus> {
        if let Some(s) = self.exit {
            return Ok(s);
        }
        self.child.kill().await.context("SIGKILL kappa-server")?;
        let s = self.child.wait().await.context("reap kappa-server")?;
        self.exit = Some(s);
        Ok(s)
    }

    /// Whether it has exited (without waiting).
    pub fn has_exited(&mut self) -> bool {
        if self.exit.is_none()
            && let Ok(Some(s)) = self.child.try_wait()
        {
            self.exit = Some(s);
        }
        self.exit.is_some()
    }

    /// The log so far.
    #[must_use]
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// The replay files in the data directory.
    #[must_use]
    pub fn replays(&self) -> Vec<PathBuf> {
        list_replays(&self.data_dir)
    }
}

/// The `*.kreplay` files in `dir`, sorted.
#[must_use]
pub fn list_replays(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "kreplay"))
        .collect();
    v.sort();
    v
}

/// Lines of a server log that report a panic.
#[must_use]
pub fn panics_in(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.contains("panicked at"))
        .map(str::to_owned)
        .collect()
}

impl Drop for ServerProcess {
    fn drop(&mut self) {
        // kill_on_drop ends the process; the directory goes if we made it (after the log was
        // read: callers copy what they keep).
        let _ = self.child.start_kill();
        if self.owns_data_dir {
            let _ = std::fs::remove_dir_all(&self.data_dir);
        }
    }
}

async fn wait_healthy(child: &mut Child, addr: SocketAddr) -> anyhow::Result<()> {
    let url = format!("http://{addr}/healthz");
    let client = reqwest::Client::builder()
        .timeout(Duration::from_secs(2))
        .build()?;
    let deadline = tokio::time::Instant::now() + START_TIMEOUT;
    while tokio::time::Instant::now() < deadline {
        if let Some(status) = child.try_wait()? {
            bail!("kappa-server exited early with {status}");
        }
        if let Ok(r) = client.get(&url).send().await
            && r.status().is_success()
        {
            return Ok(());
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    bail!("kappa-server did not answer {url} within {START_TIMEOUT:?}")
}

/// Give every thread of this process but `except` the nice value `nice` (Linux: nice is per
/// thread, so each one in `/proc/self/task` is set; threads started later inherit it from their
/// parent). Returns how many were set.
///
/// # Errors
/// When `/proc/self/task` cannot be read or a thread refuses the new value.
pub fn renice_own_threads(nice: i32, except: Option<i32>) -> std::io::Result<usize> {
    let mut n = 0;
    for entry in std::fs::read_dir("/proc/self/task")? {
        let tid = entry?
            .file_name()
            .to_str()
            .and_then(|t| t.parse::<i32>().ok())
            .filter(|t| Some(*t) != except)
            .and_then(rustix::process::Pid::from_raw);
        let Some(tid) = tid else { continue };
        match rustix::process::setpriority_process(Some(tid), nice) {
            Ok(()) => n += 1,
            // The thread ended between the listing and the call.
            Err(rustix::io::Errno::SRCH) => {}
            Err(e) => return Err(e.into()),
        }
    }
    Ok(n)
}

/// A thread that sleeps 1 ms at a time and records every wake-up later than one tick period:
/// the whole machine stalled (it keeps nice 0 and needs microseconds of CPU, so on a machine
/// with a core to spare nothing else delays it that long).
#[derive(Debug)]
pub struct StallProbe {
    stalls: std::sync::Arc<std::sync::Mutex<Vec<(std::time::Instant, Duration)>>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// The probe thread's id (to leave it out of [`renice_own_threads`]).
    pub tid: Option<i32>,
}

impl StallProbe {
    /// Start the probe; a gap of more than `threshold` between two wake-ups is a stall.
    #[must_use]
    pub fn start(threshold: Duration) -> Self {
        use std::sync::atomic::{AtomicBool, Ordering};
        let stalls = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let (tx, rx) = std::sync::mpsc::channel();
        let (st, sp) = (stalls.clone(), stop.clone());
        let spawned = std::thread::Builder::new()
            .name("stall-probe".into())
            .spawn(move || {
                let _ = tx.send(rustix::thread::gettid().as_raw_nonzero().get());
                let mut last = std::time::Instant::now();
                while !sp.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(1));
                    let now = std::time::Instant::now();
                    let gap = now - last;
                    if gap > threshold {
                        st.lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .push((last, gap));
                    }
                    last = now;
                }
            });
        let tid = spawned.ok().and_then(|_| rx.recv().ok());
        Self { stalls, stop, tid }
    }

    /// The stalls so far: when each began and how long it lasted.
    #[must_use]
    pub fn stalls(&self) -> Vec<(std::time::Instant, Duration)> {
        self.stalls
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

impl Drop for StallProbe {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_this_process_from_proc() {
        let pid = std::process::id();
        assert!(rss_bytes(pid).is_some_and(|b| b > 0));
        // Burn a little CPU so the figures are positive.
        let mut x = 0u64;
        for i in 0..20_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        assert!(x != 1);
        assert!(cpu_seconds(pid).is_some_and(|s| s >= 0.0));
        assert!(host_busy_seconds().is_some_and(|s| s > 0.0));
        assert!(runqueue_wait_seconds(pid).is_some_and(|s| s >= 0.0));
        assert!(panics_in("a\nthread 'x' panicked at src/a.rs:1:1:\nb").len() == 1);
    }
}
