//! A client's [`Outbox`]: the snapshots and control messages the match has queued for one
//! client and the writer has not taken yet, and what the match reads back about the client
//! (the newest snapshot taken, the newest acknowledged, a keyframe request).
//!
//! - [`Outbox::plan`] then [`Outbox::offer`]: the match queues a snapshot (and the control
//!   messages due before it) where the plan said, which fixes its delta baseline.
//! - [`Outbox::push_control`], [`Outbox::push_controls`], [`Outbox::release`]: control
//!   messages alone, and the release of a batch the match put off to a later tick.
//! - [`Outbox::take`]: the writer's side, everything pending in one go.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::task::Poll;

use bytes::Bytes;
use futures_util::task::AtomicWaker;

#[cfg(doc)]
use kappa_proto::consts::SPECTATOR_BATCH;

use crate::config::CONTROL_QUEUE_MESSAGES;

/// One snapshot for one client.
#[derive(Clone, Debug, Default)]
pub struct SnapshotSlot {
    /// The snapshot's tick.
    pub tick: u64,
    /// The encoded parts (shared by every client with the same baseline).
    pub parts: Arc<Vec<Bytes>>,
}

/// One client's mailbox from the match, and what the match reads back about the client.
///
/// It holds the snapshots the writer has not taken yet (at most [`OUTBOX_BATCHES`] batches: a
/// slow reader skips older ones instead of queueing them) and a short queue of control messages
/// (events, rosters, pongs). The match fills it under one lock and wakes the writer when a batch
/// is complete (every interval for a player, every [`SPECTATOR_BATCH`] intervals for a
/// spectator, SPEC §4.2); the writer takes everything in one go and sends it in one write.
/// With thousands of spectators, each of them costs the match and the writer a few cache lines
/// per interval, not a channel per kind of message, and the kernel one send per batch.
#[derive(Debug)]
pub struct Outbox {
    pending: Mutex<Pending>,
    waker: AtomicWaker,
    /// Snapshots per write: 1 for a player, [`SPECTATOR_BATCH`] for a spectator.
    batch: usize,
    /// The tick of the newest snapshot the writer took (0: none yet), stored under the lock as
    /// it takes it. The writer sends what it takes in order, and the WebSocket runs over TCP,
    /// which delivers in order: a snapshot taken later arrives after it, so it is a valid delta
    /// baseline without waiting for the client's Ack (or the write's completion).
    pub sent: AtomicU64,
    /// The newest snapshot tick the client acknowledged (0: none yet), written by the session
    /// directly: acknowledgements need no trip through the match's command queue.
    pub acked: AtomicU64,
    /// The client asked for a keyframe (`Ack 0`, e.g. after a CRC mismatch).
    pub wants_keyframe: AtomicBool,
    /// Snapshots go as datagrams (WebTransport), which may be lost or reordered: a delta's
    /// baseline must be one the client acknowledged, never one merely taken or queued ahead.
    pub acked_only: bool,
}

/// What waits in an [`Outbox`] for the writer.
#[derive(Debug, Default)]
pub struct Pending {
    /// Events, rosters, pongs, oldest first: at most [`CONTROL_QUEUE_MESSAGES`]; when full,
    /// new ones are dropped for this client.
    pub control: VecDeque<Bytes>,
    /// The snapshots not yet taken by the writer, oldest first, each with the number of
    /// `control` messages queued ahead of it (they are written before it: an interval's events
    /// just before its snapshot, SPEC §4.5). Each one's baseline is the one before it or one
    /// the writer took earlier.
    pub snapshots: VecDeque<(usize, SnapshotSlot)>,
    /// A batch is complete: the writer may take everything.
    ready: bool,
}

impl Pending {
    fn is_empty(&self) -> bool {
        self.control.is_empty() && self.snapshots.is_empty()
    }
}

/// Where the next snapshot for a client goes, decided before it is encoded (its baseline
/// depends on it): see [`Outbox::plan`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plan {
    /// Queue it after the untaken snapshot of this tick, and encode it against that one: it
    /// is written after it, in the same write or a later one.
    Chain(u64),
    /// Queue it: no snapshot waits. Encode it against what the client is known to have (the
    /// newest snapshot taken by the writer, or acknowledged).
    Append,
    /// [`OUTBOX_BATCHES`] whole batches wait untaken (the writer is stuck in a send: a client
    /// that stopped reading): replace them by this one, encoded against what the client is
    /// known to have — never against a snapshot that is dropped.
    Replace,
}

/// Batches an [`Outbox`] holds before the next snapshot replaces them. One batch more than the
/// write needs: a writer that runs late by less than a batch period (a burst of catch-up ticks
/// after the host stalled the process, a busy core) loses nothing; a writer stuck in a send
/// (a client that stopped reading) still costs at most this many.
pub const OUTBOX_BATCHES: usize = 2;

impl Outbox {
    /// An outbox that hands the writer `batch` snapshots per write (at least 1).
    #[must_use]
    pub fn new(batch: usize) -> Self {
        Self {
            pending: Mutex::default(),
            waker: AtomicWaker::new(),
            batch: batch.max(1),
            sent: AtomicU64::new(0),
            acked: AtomicU64::new(0),
            wants_keyframe: AtomicBool::new(false),
            acked_only: false,
        }
    }

    /// As [`Outbox::new`], for a client whose snapshots go as datagrams: deltas only against
    /// what it acknowledged ([`Outbox::acked_only`]).
    #[must_use]
    pub fn for_datagrams(batch: usize) -> Self {
        Self {
            acked_only: true,
            ..Self::new(batch)
        }
    }

    /// Snapshots per write.
    #[must_use]
    pub fn batch(&self) -> usize {
        self.batch
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Pending> {
        // Never poisoned: the lock guards queue pushes and swaps, which do not panic.
        self.pending.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Queue a control message; `false` (dropped) when the queue is full. A player's writer
    /// sends it at once; a spectator's with its next batch of snapshots.
    pub fn push_control(&self, msg: Bytes) -> bool {
        let mut p = self.lock();
        if p.control.len() >= CONTROL_QUEUE_MESSAGES {
            return false;
        }
        p.control.push_back(msg);
        let wake = self.batch == 1;
        p.ready |= wake;
        drop(p);
        if wake {
            self.waker.wake();
        }
        true
    }

    /// Queue `control` messages (as many as fit) and, when `release`, wake the writer for
    /// everything queued. Returns the bytes queued.
    pub fn push_controls(&self, control: &[Bytes], release: bool) -> u64 {
        let mut p = self.lock();
        let bytes = Self::queue_control(&mut p, control);
        p.ready |= release;
        drop(p);
        if release {
            self.waker.wake();
        }
        bytes
    }

    fn queue_control(p: &mut Pending, control: &[Bytes]) -> u64 {
        let room = CONTROL_QUEUE_MESSAGES.saturating_sub(p.control.len());
        let mut bytes = 0;
        for m in control.iter().take(room) {
            bytes += m.len() as u64;
            p.control.push_back(m.clone());
        }
        bytes
    }

    /// Where the next snapshot goes (and so which baseline it needs). Only the match offers
    /// snapshots, so until its [`Outbox::offer`] the queue can only lose its snapshots to the
    /// writer — and what the writer takes is written before anything taken later, so the plan
    /// stays valid: a `Chain` baseline that was taken meanwhile is in flight ahead of the new
    /// snapshot, and a `Replace` finds nothing left to replace.
    #[must_use]
    pub fn plan(&self) -> Plan {
        let p = self.lock();
        match p.snapshots.back() {
            None => Plan::Append,
            Some(_) if p.snapshots.len() >= OUTBOX_BATCHES * self.batch => Plan::Replace,
            Some((_, last)) => Plan::Chain(last.tick),
        }
    }

    /// Queue `control` messages (as many as fit) and `snapshot` after them, as `plan` (from
    /// [`Outbox::plan`], just before) said; wake the writer when `release` (the batch is
    /// complete) or the queue holds more than a batch (the writer is late). Returns the bytes of the control messages
    /// queued and how many untaken snapshots were replaced (dropped).
    pub fn offer(
        &self,
        control: &[Bytes],
        snapshot: SnapshotSlot,
        plan: Plan,
        release: bool,
    ) -> (u64, u64) {
        let mut p = self.lock();
        let bytes = Self::queue_control(&mut p, control);
        let mut dropped = 0;
        if plan == Plan::Replace {
            dropped = p.snapshots.len() as u64;
            p.snapshots.clear();
            // The replaced batch was complete; the new snapshot starts a new one.
            p.ready = false;
        }
        // `Chain` and `Append` found room, and only the writer removed snapshots since.
        let at = p.control.len();
        p.snapshots.push_back((at, snapshot));
        // More than a batch waiting: the writer is late, let it take what there is.
        let wake = release || p.snapshots.len() > self.batch;
        p.ready |= wake;
        drop(p);
        if wake {
            self.waker.wake();
        }
        (bytes, dropped)
    }

    /// The batch is complete: wake the writer for everything pending (a spectator whose write
    /// the match put off to a later tick of the interval, SPEC §4.2).
    pub fn release(&self) {
        let mut p = self.lock();
        let wake = !p.is_empty();
        p.ready |= wake;
        drop(p);
        if wake {
            self.waker.wake();
        }
    }

    /// Wait until a batch is complete, then move everything pending into `into` (which must
    /// be empty; its buffers are swapped in, so none are allocated per interval) and note the
    /// newest snapshot taken in [`Outbox::sent`]. One task may wait.
    pub async fn take(&self, into: &mut Pending) {
        std::future::poll_fn(|cx| {
            let mut p = self.lock();
            if !p.ready || p.is_empty() {
                // Registered under the lock: an offer after it wakes this registration.
                self.waker.register(cx.waker());
                return Poll::Pending;
            }
            if let Some((_, last)) = p.snapshots.back() {
                self.sent.store(last.tick, Ordering::Release);
            }
            std::mem::swap(&mut *p, into);
            p.ready = false;
            into.ready = false;
            Poll::Ready(())
        })
        .await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use futures_util::FutureExt;

    fn snap(tick: u64) -> SnapshotSlot {
        SnapshotSlot {
            tick,
            parts: Arc::new(vec![Bytes::from(vec![tick as u8])]),
        }
    }

    /// (control messages ahead, tick) per snapshot of a take.
    type Taken = Vec<(usize, u64)>;

    /// What one take hands the writer: the snapshots and the control messages; `None` when
    /// nothing is ready.
    fn take_now(o: &Outbox) -> Option<(Taken, Vec<Bytes>)> {
        let mut p = Pending::default();
        o.take(&mut p).now_or_never()?;
        let snaps = p.snapshots.iter().map(|(a, s)| (*a, s.tick)).collect();
        Some((snaps, p.control.drain(..).collect()))
    }

    /// Offer as the match does: plan, then offer; returns the plan and the drops.
    fn offer(o: &Outbox, tick: u64, control: &[Bytes], release: bool) -> (Plan, u64) {
        let plan = o.plan();
        let (_, dropped) = o.offer(control, snap(tick), plan, release);
        (plan, dropped)
    }

    #[test]
    fn a_spectator_gets_pairs_each_snapshot_after_its_events() {
        let o = Outbox::new(2);
        let ev = |t: u8| Bytes::from(vec![0x83, t]);
        assert_eq!(offer(&o, 2, &[ev(2)], false), (Plan::Append, 0));
        assert!(take_now(&o).is_none(), "half a batch waits");
        // A pong between the two rides with the pair, and does not wake the writer.
        assert!(o.push_control(Bytes::from_static(&[0x84])));
        assert!(take_now(&o).is_none());
        assert_eq!(offer(&o, 4, &[ev(4)], true), (Plan::Chain(2), 0));
        let (snaps, control) = take_now(&o).expect("a whole batch");
        assert_eq!(snaps, vec![(1, 2), (3, 4)]);
        assert_eq!(control.len(), 3);
        assert_eq!(o.sent.load(Ordering::Acquire), 4);
        // The next pair starts from what was taken.
        assert_eq!(offer(&o, 6, &[], false), (Plan::Append, 0));
        assert!(take_now(&o).is_none());
    }

    #[test]
    fn a_late_writer_loses_nothing_a_stuck_one_whole_batches_never_a_baseline() {
        let o = Outbox::new(2);
        offer(&o, 2, &[], false);
        offer(&o, 4, &[], true);
        // Not taken before the next snapshots: up to OUTBOX_BATCHES batches wait, each chained
        // on the one before, and a writer that comes late takes them all.
        assert_eq!(OUTBOX_BATCHES, 2, "this test counts two batches");
        assert_eq!(offer(&o, 6, &[], false), (Plan::Chain(4), 0));
        assert_eq!(offer(&o, 8, &[], true), (Plan::Chain(6), 0));
        // Still not taken: the next snapshot replaces them (encoded against `sent`, 0 here).
        assert_eq!(offer(&o, 10, &[], false), (Plan::Replace, 4));
        assert!(
            take_now(&o).is_none(),
            "the new snapshot starts a new batch"
        );
        assert_eq!(offer(&o, 12, &[], true), (Plan::Chain(10), 0));
        assert_eq!(take_now(&o).expect("batch").0, vec![(0, 10), (0, 12)]);
        // Late by less than a batch: everything arrives, in one write.
        offer(&o, 14, &[], false);
        offer(&o, 16, &[], true);
        assert_eq!(offer(&o, 18, &[], false), (Plan::Chain(16), 0));
        assert_eq!(
            take_now(&o).expect("late batch").0,
            vec![(0, 14), (0, 16), (0, 18)]
        );
    }

    #[test]
    fn a_plan_stays_valid_when_the_writer_takes_meanwhile() {
        // A lone keyframe completed a batch (a spectator that joined on a batch's last
        // snapshot); the next snapshot chains on it, and the writer takes the keyframe before
        // the offer: the chained one goes alone after it.
        let o = Outbox::new(2);
        offer(&o, 4, &[], true);
        let plan = o.plan();
        assert_eq!(plan, Plan::Chain(4));
        assert_eq!(take_now(&o).expect("keyframe").0, vec![(0, 4)]);
        assert_eq!(o.offer(&[], snap(6), plan, false), (0, 0));
        assert!(take_now(&o).is_none());
        assert_eq!(offer(&o, 8, &[], true), (Plan::Chain(6), 0));
        assert_eq!(take_now(&o).expect("pair").0, vec![(0, 6), (0, 8)]);
        // A Replace whose batches were taken meanwhile drops nothing.
        for (tick, release) in [(10, false), (12, true), (14, false), (16, true)] {
            offer(&o, tick, &[], release);
        }
        let plan = o.plan();
        assert_eq!(plan, Plan::Replace);
        assert_eq!(
            take_now(&o).expect("two batches").0,
            vec![(0, 10), (0, 12), (0, 14), (0, 16)]
        );
        assert_eq!(o.offer(&[], snap(18), plan, false), (0, 0));
        assert_eq!(o.sent.load(Ordering::Acquire), 16);
    }

    #[test]
    fn a_put_off_batch_waits_for_its_release() {
        let o = Outbox::new(3);
        for tick in [2, 4, 6] {
            offer(&o, tick, &[], false);
        }
        assert!(take_now(&o).is_none(), "a whole batch waits for its tick");
        o.release();
        assert_eq!(
            take_now(&o).expect("released").0,
            vec![(0, 2), (0, 4), (0, 6)]
        );
        o.release();
        assert!(take_now(&o).is_none(), "nothing pending, nothing to take");
    }

    #[test]
    fn a_player_gets_every_snapshot_and_pong_at_once() {
        let o = Outbox::new(1);
        assert_eq!(offer(&o, 2, &[], true), (Plan::Append, 0));
        assert_eq!(take_now(&o).expect("snapshot").0, vec![(0, 2)]);
        assert!(o.push_control(Bytes::from_static(&[0x84])));
        assert_eq!(take_now(&o).expect("pong").1.len(), 1);
        offer(&o, 4, &[], true);
        // Not taken in time: the next one waits with it, the one after replaces both.
        assert_eq!(offer(&o, 6, &[], true), (Plan::Chain(4), 0));
        assert_eq!(offer(&o, 8, &[], true), (Plan::Replace, 2));
        assert_eq!(take_now(&o).expect("snapshot").0, vec![(0, 8)]);
    }
}
