//! The host's spectator delay (SPEC §4.7): a second `World` of the match, stepped `delay`
//! ticks behind the live one with exactly the joins, leaves and inputs the live world got at
//! each tick, so that delayed spectators get the match as it was `delay` ticks ago — its
//! snapshots (its own reference [`Publisher`]), events, round results, MatchLog (keys revealed
//! at the mirror's draw ticks), Welcome and Pong ticks, and the lobby's leaderboard — and a
//! player with a spectator tab learns nothing the mirror has not reached.
//!
//! [`Mirror`] holds the mirror world and the queue of recorded ticks (at most `delay`, so its
//! memory is bounded by `delay × 60` ticks of inputs); the live tick pushes one
//! [`Mirror::record`] and, once the queue holds more than `delay`, the oldest is applied. The
//! live world's hashed ticks are queued too, and the mirror's hash at the same tick must equal
//! them: a mismatch is a determinism bug, logged and counted (`kappa_mirror_hash_mismatches`).
//! A match without a delay has no mirror at all.

use std::collections::VecDeque;

use kappa_net::Publisher;
use kappa_sim::config::TICKS_PER_SECOND;
use kappa_sim::{Buttons, Input, MatchConfig, PlayerId, World};
use tracing::{error, warn};

use super::fanout::Audience;
use super::{Game, leaders, livelog, wire};

/// A join or leave made on the live world before a step.
#[derive(Clone, Copy, Debug)]
pub(super) enum SlotOp {
    Join(PlayerId),
    Leave(PlayerId),
}

/// One live tick as the mirror replays it: the joins and leaves made before its step, then
/// the step's inputs.
struct Recorded {
    ops: Vec<SlotOp>,
    inputs: Vec<Input>,
}

/// The lagged copy of the match (see the module map).
pub(super) struct Mirror {
    pub(super) world: World,
    pub(super) publisher: Publisher,
    /// Ticks behind the live world.
    delay: u64,
    /// The live ticks not yet applied, oldest first (at most `delay`).
    queue: VecDeque<Recorded>,
    /// Joins and leaves on the live world since its last step.
    ops: Vec<SlotOp>,
    /// The live world's `(tick, hash)` of its hashed ticks the mirror has not reached.
    live_hashes: VecDeque<(u64, u64)>,
    /// The mirror's wire events since its last snapshot.
    pub(super) pending_events: Vec<kappa_proto::msg::Event>,
    /// The mirror's last round results while its results phase lasts (as `Game::results`).
    pub(super) results: Vec<kappa_proto::msg::Event>,
    /// The roster changed since the spectators' last snapshot.
    pub(super) roster_dirty: bool,
    /// The buttons of the mirror's last step, by slot (what its snapshots show held).
    pub(super) held: [Buttons; 16],
    /// The lobby's leaderboard from the mirror's scores.
    board: leaders::Board,
}

impl Mirror {
    /// A mirror of a match of `config` and `seed`, `delay` ticks (> 0) behind it.
    pub(super) fn new(config: MatchConfig, seed: u64, delay: u64, interval: u64) -> Self {
        Self {
            world: World::new(config, seed),
            publisher: Publisher::new(config.surface, interval),
            delay,
            queue: VecDeque::with_capacity(usize::try_from(delay).unwrap_or(0).min(1 << 14)),
            ops: Vec::new(),
            live_hashes: VecDeque::new(),
            pending_events: Vec::new(),
            results: Vec::new(),
            roster_dirty: true,
            held: [Buttons::NONE; 16],
            board: leaders::Board::default(),
        }
    }

    /// The mirror's tick (the live tick less the delay, or 0 in the first `delay` ticks).
    pub(super) fn tick(&self) -> u64 {
        self.world.tick()
    }

    /// Ticks until the mirror takes its first step (0 once it has).
    pub(super) fn ticks_to_start(&self) -> u64 {
        if self.world.tick() > 0 {
            0
        } else {
            self.delay - self.queue.len() as u64
        }
    }

    /// A join or leave was made on the live world (before its next step).
    pub(super) fn note(&mut self, op: SlotOp) {
        self.ops.push(op);
    }

    /// The live world hashed `tick` to `hash`.
    pub(super) fn note_live_hash(&mut self, tick: u64, hash: u64) {
        self.live_hashes.push_back((tick, hash));
    }

    /// The live world stepped with `inputs`: queue the tick and, once the queue is longer than
    /// the delay, apply the oldest one to the mirror. Returns that step's inputs (its events
    /// and keys are then the mirror world's).
    pub(super) fn record(&mut self, inputs: &[Input]) -> Option<Vec<Input>> {
        self.queue.push_back(Recorded {
            ops: std::mem::take(&mut self.ops),
            inputs: inputs.to_vec(),
        });
        if self.queue.len() as u64 <= self.delay {
            return None;
        }
        let r = self.queue.pop_front()?;
        for op in &r.ops {
            let result = match *op {
                SlotOp::Join(p) => self.world.join(p).map(drop),
                SlotOp::Leave(p) => self.world.leave(p),
            };
            if let Err(e) = result {
                // The live world accepted it: the mirror's state is not the live one's.
                error!(error = %e, tick = self.world.tick(), "the spectators' mirror refused a join or leave");
            }
        }
        self.held = [Buttons::NONE; 16];
        for i in &r.inputs {
            self.held[i.player.index()] = i.buttons;
        }
        let events = self.world.step(&r.inputs);
        for e in events.iter().filter_map(wire::wire_event) {
            wire::note_results(&mut self.results, &e);
            self.pending_events.push(e);
        }
        Some(r.inputs)
    }

    /// The mirror hashed `tick` to `hash`: compare with the live world's hash of that tick.
    /// Returns `false` on a mismatch (logged).
    pub(super) fn check_hash(&mut self, tick: u64, hash: u64) -> bool {
        while self.live_hashes.front().is_some_and(|&(t, _)| t < tick) {
            self.live_hashes.pop_front();
        }
        match self.live_hashes.front() {
            Some(&(t, live)) if t == tick => {
                self.live_hashes.pop_front();
                if live != hash {
                    error!(
                        tick,
                        live = format!("{live:016x}"),
                        mirror = format!("{hash:016x}"),
                        "the spectators' mirror diverged from the live world (a determinism bug)"
                    );
                    return false;
                }
                true
            }
            _ => {
                warn!(tick, "no live hash to check the mirror's against");
                true
            }
        }
    }

    /// The lobby's leaderboard from the mirror's round scores, naming slot `i` by `name(i)`.
    pub(super) fn leaders<'a>(
        &mut self,
        name: impl Fn(usize) -> &'a str,
    ) -> std::sync::Arc<[leaders::Leader]> {
        let key = leaders::top(self.world.players().map(|p| (p.id.index(), p.score)));
        self.board.update(key, name)
    }
}

/// The delay in ticks for `seconds`.
pub(super) fn delay_ticks(seconds: u32) -> u64 {
    u64::from(seconds) * u64::from(TICKS_PER_SECOND)
}

impl Game {
    /// The mirror's part of a live tick whose step took `inputs`: queue them and, once the
    /// delay is reached, step the mirror with the oldest tick and send the spectators what it
    /// made: its events, the roster, its snapshot (hash checked against the live world's) and
    /// its MatchLog.
    pub(super) fn step_mirror(&mut self, inputs: &[Input]) {
        // Out of `self` for the tick, so that the fan-out can read its publisher.
        let Some(mut m) = self.mirror.take() else {
            return;
        };
        if let Some(applied) = m.record(inputs) {
            let tick = m.world.tick() - 1;
            self.live_log
                .note_step(tick, m.world.events(), &applied, m.world.drawn_keys());
            let slots = &self.slots;
            self.leaders = m.leaders(|i| {
                slots
                    .get(i)
                    .and_then(Option::as_ref)
                    .map_or("player", |s| s.name.as_str())
            });
            let now = m.world.tick();
            self.release_deferred(now);
            if now.is_multiple_of(self.interval) {
                let mut before = wire::events_messages(&m.pending_events, now);
                m.pending_events.clear();
                if m.roster_dirty {
                    m.roster_dirty = false;
                    before.extend(self.roster());
                }
                m.publisher.publish(now, &m.world, &m.held);
                let hash = now
                    .is_multiple_of(u64::from(TICKS_PER_SECOND))
                    .then(|| m.world.state_hash());
                if let Some(h) = hash {
                    if !m.check_hash(now, h) {
                        self.metrics.mirror_hash_mismatches.inc();
                    }
                    self.live_log.note_hash(now, h);
                }
                self.send_snapshots(Audience::Spectators(&m.publisher), hash, &before);
            }
            if now.is_multiple_of(livelog::LOG_INTERVAL_TICKS) && self.spectators > 0 {
                self.send_match_log();
            }
        }
        self.mirror = Some(m);
    }
}
