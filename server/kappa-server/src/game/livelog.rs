//! The spectators' input log (SPEC §4.6): what a browser needs to re-simulate the live match
//! locally — the config, every join, leave and button change at its tick, each random draw's key
//! at the tick of its draw (never earlier: the seed itself is never sent, so a spectator can
//! compute nothing it will not see in the snapshots anyway) and the state hashes of the
//! snapshots. Players never get it.
//!
//! [`LiveLog`] accumulates the log as the world steps ([`LiveLog::note_step`],
//! [`LiveLog::note_hash`]); every [`LOG_INTERVAL_TICKS`], [`Game::send_match_log`] encodes the
//! new stretch once into chunks of at most `MAX_SERVER_MESSAGE_BYTES` (the first from tick 0 with
//! the config), keeps the encoded chunks (the items themselves are dropped once encoded) and
//! queues for each spectator the chunks after the last one it was sent: the new ones for the
//! spectators that keep up, a newcomer's catch-up from tick 0 at most [`CATCH_UP_MESSAGES`] per
//! interval (so a long match's log arrives over several intervals), and never more than its
//! control queue takes. Every spectator is at a chunk boundary, so its log has no gaps, and
//! serving any of them costs a reference count per message, never an encoding.

use std::collections::HashMap;

use bytes::Bytes;
use kappa_proto::consts::{LOG_KEY_BYTES, MAX_SERVER_MESSAGE_BYTES};
use kappa_proto::msg::Role;
use kappa_proto::{
    List, LogConfig, LogHash, LogKey, LogOp, LogRecord, MatchLog, ServerMsg, SurfaceCode,
};
use kappa_sim::{Event, Input, MatchConfig, RevealedKey};
use tracing::warn;

use super::Game;
use super::wire::wire_tick;
use crate::command::ConnId;

/// Ticks between two MatchLog sends (500 ms at 60 Hz).
pub(super) const LOG_INTERVAL_TICKS: u64 = 30;

/// The most catch-up messages queued for one spectator per interval (≈ 19 kB; the control queue
/// holds 64).
pub(super) const CATCH_UP_MESSAGES: usize = 16;

/// The log stops growing past this many bytes, encoded (about 9 days of an 8-bot match at
/// 0.5 kB/s): spectators then get no more MatchLog, the match goes on.
pub(super) const MAX_LOG_BYTES: usize = 1 << 28;

/// Bytes of a chunk besides its items: type, from, to, flags, config, the three counts.
const CHUNK_BASE_BYTES: usize = 1 + 4 + 4 + 1 + 14 + 2 + 1 + 1;
const KEY_BYTES: usize = 9 + LOG_KEY_BYTES;
const HASH_BYTES: usize = 12;

fn record_bytes(r: &LogRecord) -> usize {
    match r.op {
        LogOp::Buttons(_) => 6,
        LogOp::Join | LogOp::Leave => 5,
    }
}

/// The match's log so far and what each spectator has been sent.
pub(super) struct LiveLog {
    config: LogConfig,
    records: Vec<LogRecord>,
    keys: Vec<LogKey>,
    hashes: Vec<LogHash>,
    /// The buttons last logged per slot (`None`: not in the match).
    held: [Option<u8>; 16],
    /// The end (`to`) of the stretch each spectator has been sent.
    sent: HashMap<ConnId, u32>,
    /// The encoded chunks of ticks `0..last_send`, in order, each with its `to`.
    chunks: Vec<(u32, Bytes)>,
    /// Their bytes.
    chunk_bytes: usize,
    /// The tick the log covers up to (exclusive): the world's tick after the last step.
    end: u32,
    /// `end` at the last send (where the spectators that keep up start).
    last_send: u32,
    full: bool,
}

impl LiveLog {
    pub(super) fn new(config: &MatchConfig) -> Self {
        let flags = u8::from(config.pvp)
            | u8::from(config.friendly_fire) << 1
            | u8::from(config.waves) << 2;
        Self {
            config: LogConfig {
                surface: SurfaceCode::new(config.surface.code()).unwrap_or(SurfaceCode::TORUS),
                flags,
                lives: config.lives,
                integrator: config.free_motion.code(),
                round_ticks: config.round_ticks,
                score_limit: config.score_limit,
            },
            records: Vec::new(),
            keys: Vec::new(),
            hashes: Vec::new(),
            held: [None; 16],
            sent: HashMap::new(),
            chunks: Vec::new(),
            chunk_bytes: 0,
            end: 0,
            last_send: 0,
            full: false,
        }
    }

    /// The step of `tick` was made: `events` as the world returned them (its joins and leaves
    /// come first), with `inputs` and the keys the joins and the step drew.
    pub(super) fn note_step(
        &mut self,
        tick: u64,
        events: &[Event],
        inputs: &[Input],
        keys: &[RevealedKey],
    ) {
        if self.full {
            return;
        }
        let t = wire_tick(tick);
        for e in events {
            let (player, op) = match e {
                Event::PlayerJoined { player } => (*player, LogOp::Join),
                Event::PlayerLeft { player } => (*player, LogOp::Leave),
                _ => continue,
            };
            self.held[player.index()] = (op == LogOp::Join).then_some(0);
            self.records.push(LogRecord {
                tick: t,
                slot: player.get(),
                op,
            });
        }
        for i in inputs {
            let b = i.buttons.bits();
            let held = &mut self.held[i.player.index()];
            if held.is_some_and(|h| h != b) {
                *held = Some(b);
                self.records.push(LogRecord {
                    tick: t,
                    slot: i.player.get(),
                    op: LogOp::Buttons(b),
                });
            }
        }
        for k in keys {
            self.keys.push(LogKey {
                tick: wire_tick(k.tick),
                kind: k.id.kind.code(),
                n: u32::try_from(k.id.n).unwrap_or(u32::MAX),
                key: k.key,
            });
        }
        self.end = t.saturating_add(1);
        if self.bytes() >= MAX_LOG_BYTES {
            warn!(
                bytes = self.bytes(),
                "match log full: spectators get no more of it"
            );
            self.full = true;
        }
    }

    /// The state hash after `tick` steps (a snapshot's).
    pub(super) fn note_hash(&mut self, tick: u64, hash: u64) {
        if !self.full {
            self.hashes.push(LogHash {
                tick: wire_tick(tick),
                hash,
            });
        }
    }

    /// The index ranges of the items of positions `from..to` (a hash at tick h has position
    /// h − 1, so that a chunk `from..to` holds the hashes `from < h ≤ to`).
    fn ranges(&self, from: u32, to: u32) -> [std::ops::Range<usize>; 3] {
        let rec = self.records.partition_point(|x| x.tick < from)
            ..self.records.partition_point(|x| x.tick < to);
        let key = self.keys.partition_point(|x| x.tick < from)
            ..self.keys.partition_point(|x| x.tick < to);
        let hash = self.hashes.partition_point(|x| x.tick <= from)
            ..self.hashes.partition_point(|x| x.tick <= to);
        [rec, key, hash]
    }

    /// The largest `b` in `from+1..=to` whose chunk `from..b` fits one message (`from + 1`
    /// even if that tick alone does not: it is then sent without its overflow, with a warning).
    fn chunk_end(&self, from: u32, to: u32) -> u32 {
        let mut size = CHUNK_BASE_BYTES;
        let [rec, key, hash] = self.ranges(from, to);
        let (mut ri, mut ki, mut hi) = (rec.start, key.start, hash.start);
        let mut end = from;
        while end < to {
            // The items of position `end`.
            let mut add = 0;
            while ri < rec.end && self.records[ri].tick == end {
                add += record_bytes(&self.records[ri]);
                ri += 1;
            }
            while ki < key.end && self.keys[ki].tick == end {
                add += KEY_BYTES;
                ki += 1;
            }
            while hi < hash.end && self.hashes[hi].tick == end + 1 {
                add += HASH_BYTES;
                hi += 1;
            }
            if size + add > MAX_SERVER_MESSAGE_BYTES && end > from {
                return end;
            }
            size += add;
            end += 1;
            // Skip the ticks without items at once.
            let next = [
                self.records.get(ri).map(|x| x.tick),
                self.keys.get(ki).map(|x| x.tick),
                self.hashes.get(hi).map(|x| x.tick.saturating_sub(1)),
            ]
            .into_iter()
            .flatten()
            .min()
            .unwrap_or(to);
            end = end.max(next.min(to));
        }
        to
    }

    /// The messages of `from..to` (the first with the config if `config`), in order.
    fn encode(&self, mut from: u32, to: u32, mut config: bool, max: usize) -> Vec<(u32, Bytes)> {
        let mut out = Vec::new();
        while from < to && out.len() < max {
            let end = self.chunk_end(from, to);
            let [rec, key, hash] = self.ranges(from, end);
            let msg = ServerMsg::MatchLog(MatchLog {
                from,
                to: end,
                config: config.then_some(self.config),
                records: List::from_slice(&self.records[rec]),
                keys: List::from_slice(&self.keys[key]),
                hashes: List::from_slice(&self.hashes[hash]),
            });
            match msg.encode_vec() {
                Ok(b) => out.push((end, Bytes::from(b))),
                Err(e) => {
                    warn!(error = %e, from, to = end, "match log chunk not encodable, skipped");
                    out.push((end, Bytes::new()));
                }
            }
            config = false;
            from = end;
        }
        out.retain(|(_, b)| !b.is_empty());
        out
    }
}

impl LiveLog {
    /// The log's size: its encoded chunks and, roughly, what waits to be encoded.
    fn bytes(&self) -> usize {
        self.chunk_bytes
            + self.records.len() * 6
            + self.keys.len() * KEY_BYTES
            + self.hashes.len() * HASH_BYTES
    }

    /// Encode ticks `last_send..end` into the kept chunks and drop the encoded items.
    fn seal(&mut self) {
        let (last, end) = (self.last_send, self.end);
        if end <= last {
            return;
        }
        let fresh = self.encode(last, end, last == 0, usize::MAX);
        self.chunk_bytes += fresh.iter().map(|(_, b)| b.len()).sum::<usize>();
        self.chunks.extend(fresh);
        let [rec, key, hash] = self.ranges(last, end);
        self.records.drain(..rec.end);
        self.keys.drain(..key.end);
        self.hashes.drain(..hash.end);
        self.last_send = end;
    }
}

impl Game {
    /// Queue each spectator's MatchLog messages: the chunks after its last one (SPEC §4.6).
    pub(super) fn send_match_log(&mut self) {
        let log = &mut self.live_log;
        log.seal();
        log.sent.retain(|c, _| self.clients.contains_key(c));
        for (conn, c) in &self.clients {
            if c.role != Role::Spectator {
                continue;
            }
            let from = log.sent.get(conn).copied().unwrap_or(0);
            let first = log.chunks.partition_point(|(to, _)| *to <= from);
            let mut to = from;
            for (chunk_end, m) in log.chunks.iter().skip(first).take(CATCH_UP_MESSAGES) {
                if !c.link.outbox.push_control(m.clone()) {
                    break;
                }
                self.metrics.bytes_out.inc_by(m.len() as u64);
                to = *chunk_end;
            }
            if to > from {
                log.sent.insert(*conn, to);
            }
        }
    }
}
