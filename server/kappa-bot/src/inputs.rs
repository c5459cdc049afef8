//! The input side of a player (SPEC §3): the server tick estimated from snapshot ticks, and the
//! inputs not yet acknowledged, all of which every `Input` message repeats.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use kappa_proto::consts::MAX_INPUTS_PER_MESSAGE;

/// Server ticks per second (SPEC: 60 Hz).
pub const TICK_RATE: u64 = 60;

/// Estimates the server's current tick: the newest snapshot tick seen, advanced by the local
/// clock at [`TICK_RATE`]. A snapshot only ever arrives after its tick was stepped, so the
/// estimate never runs ahead of the server; a late snapshot cannot pull it back.
#[derive(Clone, Copy, Debug)]
pub struct TickClock {
    tick: u64,
    at: Instant,
}

impl TickClock {
    /// Starting from the `Welcome`'s tick, received at `at`.
    #[must_use]
    pub const fn new(tick: u64, at: Instant) -> Self {
        Self { tick, at }
    }

    /// The estimated server tick at `now`.
    #[must_use]
    pub fn tick_at(&self, now: Instant) -> u64 {
        let dt = now.saturating_duration_since(self.at);
        // Whole ticks elapsed: nanoseconds · 60 / 10⁹ (u128: no overflow for any run).
        let n = dt.as_nanos() * u128::from(TICK_RATE) / 1_000_000_000;
        self.tick + u64::try_from(n).unwrap_or(u64::MAX / 2)
    }

    /// A snapshot of `tick` arrived at `now`.
    pub fn observe(&mut self, tick: u64, now: Instant) {
        let est = self.tick_at(now);
        if tick >= est {
            self.tick = tick;
            self.at = now;
        }
    }

    /// The duration of one tick.
    #[must_use]
    pub const fn period() -> Duration {
        Duration::from_nanos(1_000_000_000 / TICK_RATE)
    }
}

/// The inputs sent but not yet acknowledged (`input_ack` of the snapshots), one per tick,
/// contiguous, oldest first. Every `Input` message carries all of them (at most
/// [`MAX_INPUTS_PER_MESSAGE`]), so a lost or late message costs nothing.
#[derive(Clone, Debug, Default)]
pub struct InputQueue {
    pending: VecDeque<(u32, u8)>,
    /// The newest tick an input was scheduled for.
    newest: Option<u32>,
    /// Inputs dropped unacknowledged because more than [`MAX_INPUTS_PER_MESSAGE`] were pending
    /// (the server acknowledges nothing for a while: a dead ship, a stalled stream).
    pub overflowed: u64,
    /// Button bytes scratch for the message.
    scratch: Vec<u8>,
}

impl InputQueue {
    /// An empty queue.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Hold `buttons` for every tick after the newest scheduled one up to `target` (just
    /// `target` for the first call). A `target` at or before the newest adds nothing: inputs
    /// already sent are never rewritten. Returns how many inputs were added.
    pub fn schedule(&mut self, target: u32, buttons: u8) -> u32 {
        let from = match self.newest {
            Some(n) if target <= n => return 0,
            // After a long pause only the newest inputs can still arrive in time.
            Some(n) => (n + 1).max(target.saturating_sub(MAX_INPUTS_PER_MESSAGE as u32 - 1)),
            None => target,
        };
        for t in from..=target {
            self.pending.push_back((t, buttons));
        }
        self.newest = Some(target);
        while self.pending.len() > MAX_INPUTS_PER_MESSAGE {
            self.pending.pop_front();
            self.overflowed += 1;
        }
        target - from + 1
    }

    /// The server applied every input up to `tick`.
    pub fn ack(&mut self, tick: u32) {
        while self.pending.front().is_some_and(|&(t, _)| t <= tick) {
            self.pending.pop_front();
        }
    }

    /// Inputs pending.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// Whether nothing is pending.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    /// The fields of the `Input` message that carries every pending input: `(seq, tick,
    /// buttons)`; `seq` counts ticks, so it is the newest tick itself. `None` when nothing is
    /// pending.
    pub fn message(&mut self) -> Option<(u32, u32, &[u8])> {
        let &(newest, _) = self.pending.back()?;
        self.scratch.clear();
        self.scratch.extend(self.pending.iter().map(|&(_, b)| b));
        Some((newest, newest, &self.scratch))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_advances_and_never_goes_back() {
        let t0 = Instant::now();
        let mut c = TickClock::new(100, t0);
        assert_eq!(c.tick_at(t0), 100);
        assert_eq!(c.tick_at(t0 + Duration::from_millis(500)), 130);
        // A late snapshot (older than the estimate) changes nothing.
        c.observe(110, t0 + Duration::from_millis(500));
        assert_eq!(c.tick_at(t0 + Duration::from_millis(500)), 130);
        // A newer one re-anchors.
        c.observe(140, t0 + Duration::from_millis(500));
        assert_eq!(c.tick_at(t0 + Duration::from_millis(500)), 140);
    }

    #[test]
    fn queue_repeats_unacknowledged_inputs() {
        let mut q = InputQueue::new();
        assert_eq!(q.schedule(10, 4), 1);
        assert_eq!(q.schedule(12, 8), 2);
        assert_eq!(q.schedule(12, 1), 0, "scheduled inputs are never rewritten");
        let (seq, tick, b) = q.message().expect("pending");
        assert_eq!((seq, tick, b.to_vec()), (12, 12, vec![4, 8, 8]));
        q.ack(11);
        let (_, tick, b) = q.message().expect("pending");
        assert_eq!((tick, b.to_vec()), (12, vec![8]));
        q.ack(12);
        assert!(q.message().is_none());
    }

    #[test]
    fn queue_is_bounded_by_the_message_limit() {
        let mut q = InputQueue::new();
        q.schedule(0, 0);
        for t in 1..100 {
            q.schedule(t, 0);
        }
        assert_eq!(q.len(), MAX_INPUTS_PER_MESSAGE);
        assert_eq!(q.overflowed, 100 - MAX_INPUTS_PER_MESSAGE as u64);
        // A jump far ahead keeps only what one message can carry.
        q.schedule(1000, 2);
        let (_, tick, b) = q.message().expect("pending");
        assert_eq!(tick, 1000);
        assert_eq!(b.len(), MAX_INPUTS_PER_MESSAGE);
        // tick ≥ count − 1 holds (SPEC §3).
        assert!(tick as usize + 1 >= b.len());
    }
}
