//! Every client's snapshot of an interval (SPEC §4.2): the baseline each one needs (the
//! snapshot queued just ahead of it, else the newest the writer took or the client
//! acknowledged, else a keyframe; over datagrams only the newest acknowledged), each distinct delta encoded once and shared, and the
//! spectators' batches released on their write phase. In a match with a spectator delay the
//! players get the live publisher's snapshots and the spectators the mirror's ([`Audience`]).

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::Ordering;

use bytes::Bytes;
use kappa_net::Publisher;
use kappa_proto::msg::Role;
use tracing::warn;

use super::Game;
use super::wire::wire_tick;
use crate::mailbox::{Plan, SnapshotSlot};

/// Whose snapshot a [`Game::send_snapshots`] queues.
pub(super) enum Audience<'a> {
    /// Every client, from the live publisher (no spectator delay).
    All,
    /// The players, from the live publisher (a delayed match).
    Players,
    /// The spectators, from the mirror's publisher (a delayed match).
    Spectators(&'a Publisher),
}

impl Game {
    /// Queue the newest snapshot of the `audience`'s publisher (with `hash` when it carries the
    /// state hash) for its clients, after the `before` messages (the interval's events and
    /// roster).
    pub(super) fn send_snapshots(
        &mut self,
        audience: Audience<'_>,
        hash: Option<u64>,
        before: &[Bytes],
    ) {
        let mut cache: HashMap<(Option<u64>, u32), Arc<Vec<Bytes>>> = HashMap::new();
        let (publisher, only) = match audience {
            Audience::All => (&self.publisher, None),
            Audience::Players => (&self.publisher, Some(Role::Player)),
            Audience::Spectators(p) => (p, Some(Role::Spectator)),
        };
        let latest = publisher.latest().map(|t| t.tick);
        // The snapshot's index: a batched client completes its batch when the index plus its
        // phase ends a batch. Whatever their phase, the spectators that keep up have the same
        // baseline, the previous snapshot (queued ahead in their batch, or the last of the
        // batch they wrote), so each delta is encoded once for all of them (SPEC §4.2).
        let index = latest.unwrap_or(0) / self.interval;
        for c in self.clients.values_mut() {
            if only.is_some_and(|r| r != c.role) {
                continue;
            }
            let input_ack = c
                .slot
                .and_then(|s| self.slots[usize::from(s)].as_ref())
                .map_or(0, |s| wire_tick(s.input_ack));
            let outbox = &c.link.outbox;
            // A newcomer's catch-up goes ahead of the interval's events (which may already
            // hold the next round's start).
            let own: Vec<Bytes>;
            let before = if c.catch_up.is_empty() {
                before
            } else {
                own = std::mem::take(&mut c.catch_up)
                    .into_iter()
                    .chain(before.iter().cloned())
                    .collect();
                &own
            };
            let batch = outbox.batch() as u64;
            let ends = (index + c.phase / self.interval) % batch == batch - 1;
            let later = c.phase % self.interval;
            let release = ends && later == 0;
            if ends
                && later > 0
                && let Some(due) = self.deferred.get_mut(later as usize)
            {
                due.push(outbox.clone());
            }
            // The baseline: the newest snapshot known to reach the client before this one —
            // the one queued just ahead of it, else the last one the writer took (TCP delivers
            // in order) or the last acknowledged; a keyframe when it asked for one or the
            // baseline left the history.
            // Over datagrams only an acknowledged snapshot is known to have arrived.
            let plan = outbox.plan();
            let known = match plan {
                _ if outbox.acked_only => outbox.acked.load(Ordering::Acquire),
                Plan::Chain(t) => t,
                Plan::Append | Plan::Replace => outbox
                    .sent
                    .load(Ordering::Acquire)
                    .max(outbox.acked.load(Ordering::Acquire)),
            };
            let wants_keyframe = outbox.wants_keyframe.swap(false, Ordering::AcqRel);
            let baseline = (known != 0).then_some(known).filter(|b| {
                !wants_keyframe && Some(*b) != latest && publisher.table_at(*b).is_some()
            });
            let parts = cache.entry((baseline, input_ack)).or_insert_with(|| {
                match publisher.encode(baseline, hash, input_ack) {
                    Ok(parts) => Arc::new(parts.into_iter().map(Bytes::from).collect()),
                    Err(e) => {
                        warn!(error = %e, "snapshot encoding failed");
                        Arc::new(Vec::new())
                    }
                }
            });
            if parts.is_empty() {
                let queued = outbox.push_controls(before, release);
                self.metrics.bytes_out.inc_by(queued);
                continue;
            }
            let bytes: u64 = parts.iter().map(|p| p.len() as u64).sum();
            let (queued, dropped) = outbox.offer(
                before,
                SnapshotSlot {
                    tick: latest.unwrap_or(0),
                    parts: parts.clone(),
                },
                plan,
                release,
            );
            self.metrics.bytes_out.inc_by(bytes + queued);
            // A whole batch was never taken: the writer is stuck in a send (a client that
            // stopped reading), and the newer snapshot replaces the older ones.
            if dropped > 0 {
                self.metrics.snapshots_dropped.inc_by(dropped);
            }
        }
    }
}
