//! The match messages built from simulation values (SPEC §4.1, §4.5), one home for the server
//! and the replay viewer: the `Welcome` of a match ([`welcome`]), the translation of
//! `kappa_sim::Event`s to wire events ([`wire_event`]) and an interval's events cut into
//! `Events` messages of at most `MAX_SERVER_MESSAGE_BYTES` ([`events_messages`]).

use kappa_proto::consts::{
    DEATH_BY_ROCK, MAX_SERVER_MESSAGE_BYTES, OPTION_FRIENDLY_FIRE, OPTION_PVP, PROTOCOL_VERSION,
    ROUND_NO_WINNER, SPECTATOR_SLOT,
};
use kappa_proto::error::EncodeError;
use kappa_proto::list::List;
use kappa_proto::msg::{self, Role, ServerMsg, Token, Welcome};
use kappa_sim::config::{RESULTS_TICKS, TICKS_PER_SECOND};
use kappa_sim::{EntityKind, Event, Killer, MatchConfig, RoundEndReason, RoundStats};

use crate::quant::surface_code;
use crate::wire::{shapes, wire_constants};

/// Type, tick and count of an `Events` message.
const EVENTS_HEADER_BYTES: usize = 7;

/// What a `Welcome` says besides the match config.
#[derive(Clone, Copy, Debug)]
pub struct WelcomeFor {
    /// The role granted.
    pub role: Role,
    /// The player's slot (`None`: a spectator).
    pub slot: Option<u8>,
    /// The rejoin token (zero for spectators).
    pub token: Token,
    /// The match's current tick.
    pub tick: u64,
    /// Snapshots per second.
    pub snapshot_rate: u16,
    /// Player slots of the match.
    pub max_players: u8,
}

/// The encoded `Welcome` of a match played under `config`.
///
/// # Errors
/// If a value cannot be encoded (out-of-range settings: a bug of the caller).
pub fn welcome(config: &MatchConfig, w: &WelcomeFor) -> Result<Vec<u8>, EncodeError> {
    let shapes = shapes();
    let shape_lists: Vec<List<'_, [i8; 2]>> = shapes
        .iter()
        .map(|s| List::from_slice(s.as_slice()))
        .collect();
    let constants = wire_constants();
    let mut options = 0;
    if config.pvp {
        options |= OPTION_PVP;
    }
    if config.friendly_fire {
        options |= OPTION_FRIENDLY_FIRE;
    }
    ServerMsg::Welcome(Welcome {
        version: PROTOCOL_VERSION,
        role: w.role,
        slot: w.slot.unwrap_or(SPECTATOR_SLOT),
        token: w.token,
        tick: wire_tick(w.tick),
        surface: surface_code(config.surface),
        tick_rate: TICKS_PER_SECOND as u16,
        snapshot_rate: w.snapshot_rate,
        max_players: w.max_players,
        options,
        constants: List::from_slice(&constants),
        shapes: List::from_slice(&shape_lists),
    })
    .encode_vec()
}

/// `events` in `Events` messages of tick `tick`, each at most `MAX_SERVER_MESSAGE_BYTES`, in
/// order (none for no events).
///
/// # Errors
/// If an event cannot be encoded (a bug of the caller).
pub fn events_messages(events: &[msg::Event], tick: u64) -> Result<Vec<Vec<u8>>, EncodeError> {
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
        let m = ServerMsg::Events {
            tick: wire_tick(tick),
            events: List::from_slice(chunk),
        };
        out.push(m.encode_vec()?);
    }
    Ok(out)
}

/// Ticks on the wire are u32 (2.2 years at 60 Hz; saturating).
#[must_use]
pub fn wire_tick(t: u64) -> u32 {
    u32::try_from(t).unwrap_or(u32::MAX)
}

/// The wire event of a simulation event (`None`: joins and leaves, which the roster and the
/// snapshots tell).
#[must_use]
pub fn wire_event(e: &Event) -> Option<msg::Event> {
    use msg::{EntityKind as K, Event as W};
    Some(match *e {
        Event::Spawned { id, kind, .. } => W::Spawn {
            id: id.0,
            kind: match kind {
                EntityKind::Ship => K::Ship,
                EntityKind::Rock(_) => K::Rock,
                EntityKind::Bullet => K::Bullet,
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
                Killer::Bullet { owner, .. } => owner.get(),
                // Rammed a rock or a ship: no shooter to credit.
                Killer::Rock(_) | Killer::Ship(_) => DEATH_BY_ROCK,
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
                RoundEndReason::AllOut => msg::RoundEnd::AllOut,
                RoundEndReason::LastAlive => msg::RoundEnd::LastAlive,
                RoundEndReason::ScoreLimit => msg::RoundEnd::ScoreLimit,
                RoundEndReason::TimeLimit => msg::RoundEnd::TimeLimit,
            },
            winner: winner.map_or(ROUND_NO_WINNER, |p| p.get()),
            // The results phase starts with the event: it lasts RESULTS_TICKS.
            next_in_ticks: RESULTS_TICKS,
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

fn wire_stats(s: &RoundStats) -> msg::RoundStats {
    msg::RoundStats {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn many_events_are_cut_into_messages_that_fit() {
        let events: Vec<msg::Event> = (0..2000).map(|id| msg::Event::Destroy { id }).collect();
        let parts = events_messages(&events, 42).unwrap();
        assert!(parts.len() > 1);
        let mut seen = 0;
        for p in &parts {
            assert!(p.len() <= MAX_SERVER_MESSAGE_BYTES);
            match ServerMsg::decode(p).unwrap() {
                ServerMsg::Events { tick, events } => {
                    assert_eq!(tick, 42);
                    seen += events.iter().count();
                }
                other => panic!("not Events: {other:?}"),
            }
        }
        assert_eq!(seen, events.len());
        assert!(events_messages(&[], 1).unwrap().is_empty());
    }

    #[test]
    fn a_welcome_decodes_with_the_config() {
        let config = MatchConfig {
            pvp: true,
            ..MatchConfig::default()
        };
        let bytes = welcome(
            &config,
            &WelcomeFor {
                role: Role::Spectator,
                slot: None,
                token: [0; 16],
                tick: 7,
                snapshot_rate: 30,
                max_players: 8,
            },
        )
        .unwrap();
        match ServerMsg::decode(&bytes).unwrap() {
            ServerMsg::Welcome(w) => {
                assert_eq!(w.tick, 7);
                assert_eq!(w.slot, SPECTATOR_SLOT);
                assert_eq!(w.options, OPTION_PVP);
                assert_eq!(w.surface, surface_code(config.surface));
            }
            other => panic!("not a Welcome: {other:?}"),
        }
    }
}
