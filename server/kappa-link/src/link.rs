//! [`Link`]: two namespaces joined by the emulated link. Setting up, in order:
//! 1. stale namespaces of dead runs are removed ([`crate::netns::remove_stale`]);
//! 2. namespaces A and B are created (or the two given are used);
//! 3. a TUN device per side is opened in this process' namespace and moved into its side's
//!    namespace (`ip link set DEV netns NS`; the fd stays valid), given [`ADDR_A`] / [`ADDR_B`]
//!    on the /30 [`PREFIX_LEN`] (the connected route makes each side reach the other through
//!    its TUN device) and brought up;
//! 4. one forwarder thread per direction starts ([`crate::forward`]).
//!
//! Dropping the link stops the threads, closes the devices (which removes them) and deletes the
//! namespaces it created. A watchdog stops forwarding at the maximum run time.

use std::net::Ipv4Addr;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tun_rs::{DeviceBuilder, SyncDevice};

use crate::forward::{Counters, Direction, DirectionStats};
use crate::netns::{self, Netns};
use crate::shape::{DelayLine, Shape};

/// Side A's address (the server's side in the benches).
pub const ADDR_A: Ipv4Addr = Ipv4Addr::new(10, 77, 0, 1);
/// Side B's address.
pub const ADDR_B: Ipv4Addr = Ipv4Addr::new(10, 77, 0, 2);
/// The prefix of the link's private network.
pub const PREFIX_LEN: u8 = 30;
/// The TUN devices' MTU: Ethernet's.
pub const MTU: u16 = 1500;
/// The default maximum run time of a link.
pub const DEFAULT_MAX_RUN: Duration = Duration::from_secs(600);

/// How to build a link.
#[derive(Clone, Debug)]
pub struct LinkConfig {
    /// What happens to packets from A to B.
    pub a_to_b: Shape,
    /// From B to A.
    pub b_to_a: Shape,
    /// Seed of the loss and jitter draws (each direction derives its own).
    pub seed: u64,
    /// Use these two existing namespaces (kept on drop) instead of creating two.
    pub namespaces: Option<(String, String)>,
    /// Forwarding stops after this long (the namespaces go when the link is dropped).
    pub max_run: Duration,
}

impl LinkConfig {
    /// The same `shape` both ways: a round trip of twice its delay.
    #[must_use]
    pub fn symmetric(shape: Shape, seed: u64) -> Self {
        Self {
            a_to_b: shape,
            b_to_a: shape,
            seed,
            namespaces: None,
            max_run: DEFAULT_MAX_RUN,
        }
    }
}

/// What the two directions did so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// A → B.
    pub a_to_b: DirectionStats,
    /// B → A.
    pub b_to_a: DirectionStats,
}

/// Why the link could not be built.
#[derive(Debug)]
pub enum LinkError {
    /// Not root, or no `/dev/net/tun`: the link cannot exist on this machine.
    Unsupported(String),
    /// A step of the setup failed.
    Setup(std::io::Error),
}

impl std::fmt::Display for LinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unsupported(why) => write!(f, "no link emulator here: {why}"),
            Self::Setup(e) => write!(f, "link setup: {e}"),
        }
    }
}

impl std::error::Error for LinkError {}

impl From<std::io::Error> for LinkError {
    fn from(e: std::io::Error) -> Self {
        Self::Setup(e)
    }
}

/// `Err` with the reason when this process cannot build a link (not root, no TUN device).
///
/// # Errors
/// [`LinkError::Unsupported`] with the reason.
pub fn check_supported() -> Result<(), LinkError> {
    if !rustix::process::geteuid().is_root() {
        return Err(LinkError::Unsupported("not running as root".into()));
    }
    if std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open("/dev/net/tun")
        .is_err()
    {
        return Err(LinkError::Unsupported(
            "/dev/net/tun cannot be opened".into(),
        ));
    }
    Ok(())
}

/// Links made by this process (for unique names).
static SERIAL: AtomicU32 = AtomicU32::new(0);

/// The stop flag with a condition variable, so that the watchdog wakes on a stop too.
type StopSignal = Arc<(Mutex<bool>, Condvar)>;

/// The emulated link; see the module comment.
pub struct Link {
    stop: Arc<AtomicBool>,
    wake: StopSignal,
    threads: Vec<JoinHandle<()>>,
    counters: [Arc<Counters>; 2],
    devices: Vec<Arc<SyncDevice>>,
    a: Netns,
    b: Netns,
}

fn open_side(ns: &Netns, dev: &str, addr: Ipv4Addr) -> std::io::Result<Arc<SyncDevice>> {
    let device = DeviceBuilder::new()
        .name(dev)
        .mtu(MTU)
        .packet_information(false)
        .build_sync()?;
    device.set_nonblocking(true)?;
    netns::ip(&["link", "set", dev, "netns", ns.name()])?;
    ns.ip(&["addr", "add", &format!("{addr}/{PREFIX_LEN}"), "dev", dev])?;
    ns.ip(&["link", "set", dev, "up"])?;
    Ok(Arc::new(device))
}

impl Link {
    /// Build the link and start forwarding.
    ///
    /// # Errors
    /// [`LinkError::Unsupported`] (not root, no TUN) or [`LinkError::Setup`] (a step failed;
    /// what was made so far is removed again).
    pub fn start(config: &LinkConfig) -> Result<Self, LinkError> {
        check_supported()?;
        let _ = netns::remove_stale();
        let pid = std::process::id();
        let n = SERIAL.fetch_add(1, Ordering::Relaxed);
        let (a, b) = match &config.namespaces {
            Some((a, b)) => (Netns::existing(a), Netns::existing(b)),
            None => {
                let a = Netns::create(&format!("{}{pid}-{n}-a", netns::PREFIX))?;
                let b = Netns::create(&format!("{}{pid}-{n}-b", netns::PREFIX))?;
                (a, b)
            }
        };
        let dev_a = open_side(&a, &format!("kl{pid}x{n}a"), ADDR_A)?;
        let dev_b = open_side(&b, &format!("kl{pid}x{n}b"), ADDR_B)?;
        let epoch = Instant::now();
        let stop = Arc::new(AtomicBool::new(false));
        let counters = [Arc::new(Counters::default()), Arc::new(Counters::default())];
        let mut link = Self {
            stop: stop.clone(),
            wake: Arc::new((Mutex::new(false), Condvar::new())),
            threads: Vec::new(),
            counters: counters.clone(),
            devices: vec![dev_a.clone(), dev_b.clone()],
            a,
            b,
        };
        let directions = [
            (dev_a.clone(), dev_b.clone(), config.a_to_b, "a>b"),
            (dev_b, dev_a, config.b_to_a, "b>a"),
        ];
        for (i, (src, dst, shape, name)) in directions.into_iter().enumerate() {
            let seed = config
                .seed
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(i as u64);
            let dir = Direction {
                src,
                dst,
                line: DelayLine::new(shape, seed),
                epoch,
                stop: stop.clone(),
                counters: counters[i].clone(),
            };
            link.threads.push(dir.spawn(format!("kappa-link {name}"))?);
        }
        let wake = link.wake.clone();
        let max_run = config.max_run;
        link.threads.push(
            std::thread::Builder::new()
                .name("kappa-link watchdog".into())
                .spawn(move || {
                    let (lock, cvar) = &*wake;
                    let deadline = Instant::now() + max_run;
                    // A poisoned lock only means another thread panicked: stop anyway.
                    let mut stopped = lock.lock().unwrap_or_else(|e| e.into_inner());
                    while !*stopped {
                        let left = deadline.saturating_duration_since(Instant::now());
                        if left.is_zero() {
                            break;
                        }
                        stopped = cvar
                            .wait_timeout(stopped, left)
                            .map(|(g, _)| g)
                            .unwrap_or_else(|e| e.into_inner().0);
                    }
                    if !*stopped {
                        eprintln!(
                            "kappa-link: maximum run time {max_run:?} reached, forwarding stops"
                        );
                    }
                    stop.store(true, Ordering::Relaxed);
                })?,
        );
        Ok(link)
    }

    /// Side A's namespace (address [`ADDR_A`]).
    #[must_use]
    pub fn a(&self) -> &Netns {
        &self.a
    }

    /// Side B's namespace (address [`ADDR_B`]).
    #[must_use]
    pub fn b(&self) -> &Netns {
        &self.b
    }

    /// Whether forwarding has stopped (the maximum run time passed).
    #[must_use]
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The counters so far.
    #[must_use]
    pub fn stats(&self) -> LinkStats {
        LinkStats {
            a_to_b: self.counters[0].read(),
            b_to_a: self.counters[1].read(),
        }
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        {
            let (lock, cvar) = &*self.wake;
            *lock.lock().unwrap_or_else(|e| e.into_inner()) = true;
            cvar.notify_all();
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        // Closing the last fd of a TUN device removes it; then the namespaces go (field drop).
        self.devices.clear();
    }
}
