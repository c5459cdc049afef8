//! The messages a match builds from its state: the `Welcome` of a join, the `Roster`, the
//! interval's `Events` (filled by size), the results of the round that ended for a client that
//! joins during the results phase (the Welcome, the events' messages and the translation of
//! simulation events to wire events are `kappa_net::messages`, shared with the replay viewer).

use bytes::Bytes;
use kappa_net::messages::{WelcomeFor, welcome};
pub(super) use kappa_net::messages::{wire_event, wire_tick};
use kappa_proto::list::List;
use kappa_proto::msg::{Role, RosterEntry, ServerMsg, Token};
use kappa_sim::RoundPhase;
use tracing::warn;

use super::Game;

impl Game {
    pub(super) fn welcome(&self, role: Role, slot: Option<u8>, token: Token) -> Bytes {
        let w = WelcomeFor {
            role,
            slot,
            token,
            tick: self.watched(role).tick(),
            snapshot_rate: self.settings.snapshot_rate,
            max_players: self.settings.max_players,
        };
        // Built from in-range values: the constants are finite and the lists short.
        Bytes::from(welcome(&self.settings.config, &w).expect("welcome is encodable"))
    }

    /// The interval's events, in messages of at most `MAX_SERVER_MESSAGE_BYTES`.
    pub(super) fn events_messages(&self, tick: u64) -> Vec<Bytes> {
        events_messages(&self.pending_events, tick)
    }

    /// For a client joining now: the results of the round that ended, with the time left until
    /// the next round, when the match is in its results phase (else nothing).
    pub(super) fn results_catch_up(&self, role: Role) -> Vec<Bytes> {
        let world = self.watched(role);
        let results = match (&self.mirror, role) {
            (Some(m), Role::Spectator) => &m.results,
            _ => &self.results,
        };
        let round = world.round();
        if round.phase != RoundPhase::Results {
            return Vec::new();
        }
        let left = u16::try_from(round.timer).unwrap_or(u16::MAX);
        let events: Vec<kappa_proto::msg::Event> = results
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
        events_messages(&events, world.tick())
    }

    /// The world a client of `role` watches: the mirror for a delayed match's spectators, else
    /// the live one.
    pub(super) fn watched(&self, role: Role) -> &kappa_sim::World {
        match (&self.mirror, role) {
            (Some(m), Role::Spectator) => &m.world,
            _ => &self.world,
        }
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
pub(super) fn events_messages(events: &[kappa_proto::msg::Event], tick: u64) -> Vec<Bytes> {
    match kappa_net::messages::events_messages(events, tick) {
        Ok(parts) => parts.into_iter().map(Bytes::from).collect(),
        Err(e) => {
            warn!(error = %e, "events encoding failed");
            Vec::new()
        }
    }
}
