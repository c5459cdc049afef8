//! The messages a match builds from its state: the `Welcome` of a join, the `Roster`, the
//! interval's `Events`, and the translation of simulation events to wire events.

use bytes::Bytes;
use kappa_proto::consts::{PROTOCOL_VERSION, SPECTATOR_SLOT};
use kappa_proto::list::List;
use kappa_proto::msg::{Role, RosterEntry, ServerMsg, Token, Welcome};
use kappa_sim::Event;
use kappa_sim::config::TICKS_PER_SECOND;
use tracing::warn;

use super::Game;

/// Events per `Events` message: the largest event is 13 bytes, so 80 of them stay well inside
/// `MAX_SERVER_MESSAGE_BYTES` (1200).
const MAX_EVENTS_PER_MESSAGE: usize = 80;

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

    /// The interval's events, in messages of at most [`MAX_EVENTS_PER_MESSAGE`].
    pub(super) fn events_messages(&self, tick: u64) -> Vec<Bytes> {
        let mut out = Vec::new();
        for chunk in self.pending_events.chunks(MAX_EVENTS_PER_MESSAGE) {
            let msg = ServerMsg::Events {
                tick: wire_tick(tick),
                events: List::from_slice(chunk),
            };
            if let Ok(bytes) = msg.encode_vec() {
                out.push(Bytes::from(bytes));
            }
        }
        out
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
        Event::PlayerJoined { .. } | Event::PlayerLeft { .. } => return None,
        // round events reach the wire with the protocol change of #12
        Event::RoundEnded { .. } | Event::Standing { .. } | Event::RoundStarted { .. } => {
            return None;
        }
    })
}
