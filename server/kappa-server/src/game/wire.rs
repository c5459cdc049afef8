//! The messages a match builds from its state: the `Welcome` of a join, the `Roster`, the
//! interval's `Events` (filled by size), the results of the round that ended for a client that
//! joins during the results phase, and the translation of simulation events to wire events.

use bytes::Bytes;
use kappa_proto::consts::{
    MAX_SERVER_MESSAGE_BYTES, PROTOCOL_VERSION, ROUND_NO_WINNER, SPECTATOR_SLOT,
};
use kappa_proto::list::List;
use kappa_proto::msg::{Role, RosterEntry, ServerMsg, Token, Welcome};
use kappa_sim::config::TICKS_PER_SECOND;
use kappa_sim::{Event, RoundEndReason, RoundPhase, RoundStats};
use tracing::warn;

use super::Game;

/// Type, tick and count of an `Events` message.
const EVENTS_HEADER_BYTES: usize = 7;

impl Game {
    pub(super) fn welcome(&self, role: Role, slot: Option<u8>, token: Token) -> Bytes {
        let shapes = kappa_net::shapes();
        let shape_lists: Vec<List<'_, [i8; 2]>> = shapes
            .iter()
            .map(|s| List::from_slice(s.as_slice()))
            .collect();
        let mut options = 0;
        if self.settings.config.pvp {
            options |= kappa_proto::consts::OPTION_PVP;
        }
        if self.settings.config.friendly_fire {
            options |= kappa_proto::consts::OPTION_FRIENDLY_FIRE;
        }
        let msg = ServerMsg::Welcome(Welcome {
            version: PROTOCOL_VERSION,
            role,
            slot: slot.unwrap_or(SPECTATOR_SLOT),
            token,
            tick: wire_tick(self.world.tick()),
            surface: kappa_net::surface_code(self.settings.config.surface),
            tick_rate: TICKS_PER_SECOND as u16,
            snapshot_rate: self.settings.snapshot_rate,
            max_players: self.settings.max_players,
            options,
            constants: List::from_slice(&self.wire_constants),
            shapes: List::from_slice(&shape_lists),
        });
        // Built from in-range values: the constants are finite and the lists short.
        Bytes::from(msg.encode_vec().expect("welcome is encodable"))
    }

    /// The interval's events, in messages of at most `MAX_SERVER_MESSAGE_BYTES`.
    pub(super) fn events_messages(&self, tick: u64) -> Vec<Bytes> {
        events_messages(&self.pending_events, tick)
    }

    /// For a client joining now: the results of the round that ended, with the time left until
    /// the next round, when the match is in its results phase (else nothing).
    pub(super) fn results_catch_up(&self) -> Vec<Bytes> {
        let round = self.world.round();
        if round.phase != RoundPhase::Results {
            return Vec::new();
        }
        let left = u16::try_from(round.timer).unwrap_or(u16::MAX);
        let events: Vec<kappa_proto::msg::Event> = self
            .results
            .iter()
            .map(|e| match *e {
                kappa_proto::msg::Event::RoundEnded {
                    round,
                    reason,
                    winner,
                    ..
                } => kappa_proto::msg::Event::RoundEnded {
                    round,
                    reason,
                    winner,
                    next_in_ticks: left,
                },
                other => other,
            })
            .collect();
        events_messages(&events, self.world.tick())
    }

    /// The encoded `Roster`.
    pub(super) fn roster(&self) -> Option<Bytes> {
        let spectators = self.spectators;
        let entries: Vec<RosterEntry<'_>> = self
            .slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                s.as_ref().map(|s| RosterEntry {
                    slot: i as u8,
                    connected: s.conn.is_some() || s.bot.is_some(),
                    name: &s.name,
                })
            })
            .collect();
        let msg = ServerMsg::Roster {
            spectators: u16::try_from(spectators).unwrap_or(u16::MAX),
            players: List::from_slice(&entries),
        };
        match msg.encode_vec() {
            Ok(b) => Some(Bytes::from(b)),
            Err(e) => {
                warn!(error = %e, "roster encoding failed");
                None
            }
        }
    }
}

/// Keep the wire events of a round's results (its `RoundEnded` and `Standing`s) while the
/// results phase lasts, for clients that join during it.
pub(super) fn note_results(
    results: &mut Vec<kappa_proto::msg::Event>,
    e: &kappa_proto::msg::Event,
) {
    use kappa_proto::msg::Event as W;
    match e {
        W::RoundEnded { .. } => {
            results.clear();
            results.push(*e);
        }
        W::Standing { .. } => results.push(*e),
        W::RoundStarted { .. } => results.clear(),
        _ => {}
    }
}

/// `events` in `Events` messages of at most `MAX_SERVER_MESSAGE_BYTES` each, in order.
fn events_messages(events: &[kappa_proto::msg::Event], tick: u64) -> Vec<Bytes> {
    let mut out = Vec::new();
    let mut rest = events;
    while !rest.is_empty() {
        let mut room = MAX_SERVER_MESSAGE_BYTES - EVENTS_HEADER_BYTES;
        let n = rest
            .iter()
            .take_while(|e| {
                let fits = e.wire_len() <= room;
                room = room.saturating_sub(e.wire_len());
                fits
            })
            .count()
            .max(1);
        let (chunk, tail) = rest.split_at(n);
        rest = tail;
        let msg = ServerMsg::Events {
            tick: wire_tick(tick),
            events: List::from_slice(chunk),
        };
        match msg.encode_vec() {
            Ok(bytes) => out.push(Bytes::from(bytes)),
            Err(e) => warn!(error = %e, "events encoding failed"),
        }
    }
    out
}

/// Ticks on the wire are u32 (2.2 years at 60 Hz).
pub(super) fn wire_tick(t: u64) -> u32 {
    u32::try_from(t).unwrap_or(u32::MAX)
}

pub(super) fn wire_event(e: &Event) -> Option<kappa_proto::msg::Event> {
    use kappa_proto::msg::{EntityKind as K, Event as W};
    Some(match *e {
        Event::Spawned { id, kind, .. } => W::Spawn {
            id: id.0,
            kind: match kind {
                kappa_sim::EntityKind::Ship => K::Ship,
                kappa_sim::EntityKind::Rock(_) => K::Rock,
                kappa_sim::EntityKind::Bullet => K::Bullet,
            },
        },
        Event::Destroyed { id, .. } => W::Destroy { id: id.0 },
        Event::Split { parent, children } => W::Split {
            parent: parent.0,
            a: children[0].0,
            b: children[1].0,
        },
        Event::Died { player, killer, .. } => W::Death {
            slot: player.get(),
            by: match killer {
                kappa_sim::Killer::Bullet { owner, .. } => owner.get(),
                // Rammed a rock or a ship: no shooter to credit.
                kappa_sim::Killer::Rock(_) | kappa_sim::Killer::Ship(_) => {
                    kappa_proto::consts::DEATH_BY_ROCK
                }
            },
        },
        Event::Scored { player, total, .. } => W::Score {
            slot: player.get(),
            score: total,
        },
        Event::WaveStarted { wave } => W::Wave {
            number: u16::try_from(wave).unwrap_or(u16::MAX),
        },
        Event::RoundStarted { round } => W::RoundStarted {
            round: wire_round(round),
        },
        Event::RoundEnded {
            round,
            reason,
            winner,
            ..
        } => W::RoundEnded {
            round: wire_round(round),
            reason: match reason {
                RoundEndReason::AllOut => kappa_proto::msg::RoundEnd::AllOut,
                RoundEndReason::LastAlive => kappa_proto::msg::RoundEnd::LastAlive,
                RoundEndReason::ScoreLimit => kappa_proto::msg::RoundEnd::ScoreLimit,
                RoundEndReason::TimeLimit => kappa_proto::msg::RoundEnd::TimeLimit,
            },
            winner: winner.map_or(ROUND_NO_WINNER, |p| p.get()),
            // The results phase starts with the event: it lasts RESULTS_TICKS.
            next_in_ticks: kappa_sim::config::RESULTS_TICKS,
        },
        Event::Standing {
            round,
            rank,
            player,
            stats,
        } => W::Standing {
            round: wire_round(round),
            rank,
            slot: player.get(),
            stats: wire_stats(&stats),
        },
        Event::PlayerJoined { .. } | Event::PlayerLeft { .. } => return None,
    })
}

/// Round numbers on the wire are u16 (saturating: 65 535 rounds).
fn wire_round(round: u32) -> u16 {
    u16::try_from(round).unwrap_or(u16::MAX)
}

fn wire_stats(s: &RoundStats) -> kappa_proto::msg::RoundStats {
    kappa_proto::msg::RoundStats {
        score: s.score,
        rocks: s.rocks,
        kills: s.kills,
        deaths: s.deaths,
        shots: s.shots,
        hits: s.hits,
        ticks_alive: s.ticks_alive,
        crossings: s.crossings,
        mirrored_crossings: s.mirrored_crossings,
    }
}
