//! # kappa-link: a userspace link emulator
//!
//! This machine's kernel has no `netem` (nor any random-drop qdisc), so tests and benches that
//! need a bad network build one here: two network namespaces, a TUN device in each, and a
//! forwarder in this process that moves IP packets between the devices with a per-direction
//! one-way delay, jitter (FIFO: it never reorders), random loss from a seeded stream and an
//! optional rate limit. It works on packets, so TCP (its retransmissions, head-of-line blocking)
//! and UDP see exactly what a real lossy link gives them.
//!
//! ```text
//!   namespace A            this process            namespace B
//!   10.77.0.1/30 ── tun ⇄ [A→B shape] [B→A shape] ⇄ tun ── 10.77.0.2/30
//! ```
//!
//! Needs root and `/dev/net/tun` ([`check_supported`] says why not). Only addresses inside the
//! namespaces it creates; everything is removed on drop, and forwarding stops at a maximum run
//! time.
//!
//! ## Layout
//! - [`shape`]: [`Shape`] (the settings) and [`DelayLine`] (the pure per-packet decision: loss,
//!   rate, delay and jitter, FIFO).
//! - [`forward`]: the forwarder thread of one direction (poll, read, decide, write when due) and
//!   its counters ([`DirectionStats`]).
//! - [`netns`]: [`Netns`] — create/delete a namespace, `ip` inside it, commands and threads in it.
//! - [`link`]: [`Link`] — the setup (namespaces, TUN devices, addresses), the watchdog, the
//!   teardown.
//! - `bin/kappa-link.rs`: the command line (a link until Ctrl-C, SIGTERM or the maximum time).

pub mod forward;
pub mod link;
pub mod netns;
pub mod shape;

pub use forward::DirectionStats;
pub use link::{
    ADDR_A, ADDR_B, DEFAULT_MAX_RUN, Link, LinkConfig, LinkError, LinkStats, PREFIX_LEN,
    check_supported,
};
pub use netns::Netns;
pub use shape::{DelayLine, Shape, Verdict};
