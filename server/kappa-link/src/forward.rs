//! The forwarder: one thread per direction reads IP packets from one TUN device, asks that
//! direction's [`DelayLine`] what happens to each, keeps the ones in flight in a FIFO (release
//! times are in order, see `shape`) and writes each to the other TUN device when it is due.
//!
//! The thread sleeps in poll(2) until the next packet is due or the source is readable, at most
//! [`POLL_SLICE`] so that it sees a stop; timers are the kernel's (nanosecond timeouts, the
//! thread's timer slack of about 50 µs). Counters are atomics read by [`crate::Link::stats`].

use std::collections::VecDeque;
use std::io::ErrorKind;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustix::event::{PollFd, PollFlags, Timespec};
use tun_rs::SyncDevice;

use crate::shape::{DelayLine, Drop, Verdict};

/// The longest a forwarder thread sleeps before it looks at the stop flag.
pub const POLL_SLICE: Duration = Duration::from_millis(20);
/// The largest packet read from a TUN device (its MTU is lower; offloads are off).
const MAX_PACKET: usize = 65_536;

/// What one direction did, counted while it runs.
#[derive(Debug, Default)]
pub(crate) struct Counters {
    arrived: AtomicU64,
    lost: AtomicU64,
    queue_dropped: AtomicU64,
    delivered: AtomicU64,
    bytes_delivered: AtomicU64,
    write_errors: AtomicU64,
}

/// A copy of one direction's counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DirectionStats {
    /// Packets read from the source device.
    pub arrived: u64,
    /// Dropped by the loss draw.
    pub lost: u64,
    /// Dropped by the rate limiter's full queue.
    pub queue_dropped: u64,
    /// Written to the other device.
    pub delivered: u64,
    /// Their bytes (IP headers included).
    pub bytes_delivered: u64,
    /// Writes that failed (the packet is lost).
    pub write_errors: u64,
}

impl Counters {
    pub(crate) fn read(&self) -> DirectionStats {
        let r = |a: &AtomicU64| a.load(Ordering::Relaxed);
        DirectionStats {
            arrived: r(&self.arrived),
            lost: r(&self.lost),
            queue_dropped: r(&self.queue_dropped),
            delivered: r(&self.delivered),
            bytes_delivered: r(&self.bytes_delivered),
            write_errors: r(&self.write_errors),
        }
    }
}

/// One direction: from `src` through `line` to `dst`, until `stop`.
pub(crate) struct Direction {
    pub(crate) src: Arc<SyncDevice>,
    pub(crate) dst: Arc<SyncDevice>,
    pub(crate) line: DelayLine,
    pub(crate) epoch: Instant,
    pub(crate) stop: Arc<AtomicBool>,
    pub(crate) counters: Arc<Counters>,
}

impl Direction {
    /// Start its thread.
    pub(crate) fn spawn(self, name: String) -> std::io::Result<JoinHandle<()>> {
        std::thread::Builder::new()
            .name(name)
            .spawn(move || self.run())
    }

    fn deliver_due(&self, queue: &mut VecDeque<(Duration, Vec<u8>)>) {
        let now = self.epoch.elapsed();
        while queue.front().is_some_and(|(at, _)| *at <= now) {
            // The front exists: checked on the line above.
            let Some((_, packet)) = queue.pop_front() else {
                break;
            };
            match self.dst.send(&packet) {
                Ok(_) => {
                    self.counters.delivered.fetch_add(1, Ordering::Relaxed);
                    self.counters
                        .bytes_delivered
                        .fetch_add(packet.len() as u64, Ordering::Relaxed);
                }
                Err(_) => {
                    self.counters.write_errors.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
    }

    fn run(mut self) {
        let mut queue: VecDeque<(Duration, Vec<u8>)> = VecDeque::new();
        let mut buf = vec![0u8; MAX_PACKET];
        while !self.stop.load(Ordering::Relaxed) {
            self.deliver_due(&mut queue);
            let now = self.epoch.elapsed();
            let wait = queue
                .front()
                .map_or(POLL_SLICE, |(at, _)| at.saturating_sub(now))
                .min(POLL_SLICE);
            let timeout = Timespec {
                tv_sec: 0,
                // Below POLL_SLICE, far below a second.
                tv_nsec: i64::from(wait.subsec_nanos()),
            };
            let mut fds = [PollFd::new(&*self.src, PollFlags::IN)];
            if rustix::event::poll(&mut fds, Some(&timeout)).is_err() {
                continue;
            }
            loop {
                match self.src.recv(&mut buf) {
                    Ok(n) => {
                        self.counters.arrived.fetch_add(1, Ordering::Relaxed);
                        match self.line.admit(self.epoch.elapsed(), n) {
                            Verdict::Release(at) => queue.push_back((at, buf[..n].to_vec())),
                            Verdict::Dropped(Drop::Loss) => {
                                self.counters.lost.fetch_add(1, Ordering::Relaxed);
                            }
                            Verdict::Dropped(Drop::Queue) => {
                                self.counters.queue_dropped.fetch_add(1, Ordering::Relaxed);
                            }
                        }
                    }
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    // The device went away or failed: wait a little (no busy loop on an error
                    // poll keeps reporting) and poll again; the stop flag ends the thread.
                    Err(_) => {
                        std::thread::sleep(Duration::from_millis(1));
                        break;
                    }
                }
            }
        }
    }
}
