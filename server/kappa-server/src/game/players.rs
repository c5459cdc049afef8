//! Who plays and watches a match: joins (a new player slot, a rejoin by token that replaces
//! the old connection, a spectator with its write phase), inputs (buffered by tick; late ones
//! counted once, ones too far ahead ignored), leaves (a player's slot waits out the rejoin
//! grace) and the house bots.

use std::time::{Duration, Instant};

use kappa_proto::consts::{
    ERR_BAD_TOKEN, ERR_MATCH_FULL, KICK_REPLACED, MAX_SPECTATORS_PER_MATCH, REJOIN_GRACE_SECONDS,
    SPECTATOR_BATCH, TOKEN_BYTES,
};
use kappa_proto::msg::{Role, Token};
use kappa_sim::{Buttons, PlayerId};
use tracing::{debug, info, warn};

use super::mirror::SlotOp;
use super::{Client, Game, Slot};
use crate::command::{ConnId, Joined, Refusal};
use crate::config::MAX_INPUT_LEAD_TICKS;
use crate::mailbox::{ClientLink, kick};
use crate::random::random_bytes;

impl Game {
    /// Seat the settings' house bots in the first slots (at most `max_players`).
    pub(super) fn add_bots(&mut self) {
        let n = self.settings.bots.min(self.settings.max_players);
        for i in 0..n {
            // i < max_players ≤ 16 = MAX_PLAYERS.
            let pid = PlayerId::new(i).expect("bot slot below MAX_PLAYERS");
            let name = format!("bot {}", i + 1);
            if self
                .recorder
                .join_named(&mut self.world, pid, &name)
                .is_ok()
            {
                self.note_slot(SlotOp::Join(pid));
                self.slots[usize::from(i)] = Some(Slot::new(
                    random_bytes::<TOKEN_BYTES>(),
                    name,
                    None,
                    Some(kappa_sim::bot::Bot::new(pid)),
                ));
            }
        }
        self.roster_dirty = n > 0;
    }

    /// Connection `conn` joins as `role` under `name` (already validated), with a rejoin
    /// `token` or none (a new slot); the match reaches it through `link`. A player gets a
    /// free slot or, with a token, its old slot back (a connection still holding it is
    /// kicked with `KICK_REPLACED`); a spectator a write phase. Answers the encoded
    /// `Welcome`, or why not (`ERR_BAD_TOKEN`, `ERR_MATCH_FULL`).
    pub fn join(
        &mut self,
        conn: ConnId,
        role: Role,
        name: &str,
        token: Option<Token>,
        link: ClientLink,
    ) -> Result<Joined, Refusal> {
        let result = match role {
            Role::Spectator => self.join_spectator(),
            Role::Player => self.join_player(conn, name, token),
        };
        let (slot, token) = result.inspect_err(|r| {
            debug!(match_id = %self.settings.id, conn, ?role, code = r.code, "join refused");
        })?;
        let welcome = self.welcome(role, slot, token);
        let mut phase = 0;
        if role == Role::Spectator {
            self.spectators += 1;
            phase = self.next_phase;
            self.next_phase = (self.next_phase + 1) % (SPECTATOR_BATCH as u64 * self.interval);
        }
        let catch_up = self.results_catch_up(role);
        self.clients.insert(
            conn,
            Client {
                role,
                slot,
                link,
                phase,
                catch_up,
            },
        );
        self.roster_dirty = true;
        self.empty_since = None;
        info!(match_id = %self.settings.id, conn, ?role, ?slot, "joined");
        Ok(Joined { welcome, slot })
    }

    fn join_spectator(&mut self) -> Result<(Option<u8>, Token), Refusal> {
        if self.spectators >= MAX_SPECTATORS_PER_MATCH as usize {
            return Err(Refusal {
                code: ERR_MATCH_FULL,
                text: "the match has no room for more spectators".into(),
            });
        }
        Ok((None, [0; TOKEN_BYTES]))
    }

    fn join_player(
        &mut self,
        conn: ConnId,
        name: &str,
        token: Option<Token>,
    ) -> Result<(Option<u8>, Token), Refusal> {
        if let Some(token) = token {
            let found = self
                .slots
                .iter()
                .position(|s| s.as_ref().is_some_and(|s| s.token == token));
            let Some(i) = found else {
                return Err(Refusal {
                    code: ERR_BAD_TOKEN,
                    text: "unknown or expired rejoin token".into(),
                });
            };
            // `found` indexes a slot that is Some.
            let slot = self.slots[i].as_mut().expect("found slot is occupied");
            if let Some(old) = slot.conn.replace(conn)
                && let Some(c) = self.clients.remove(&old)
            {
                kick(
                    &c.link,
                    KICK_REPLACED,
                    "your slot was rejoined from another connection",
                );
            }
            slot.dropped_at = None;
            if slot.name != name {
                // The replay follows the new name (the world still holds the slot's player).
                let pid = PlayerId::new(i as u8).expect("slot index below MAX_PLAYERS");
                if let Err(e) = self.recorder.rename(&self.world, pid, name) {
                    debug!(match_id = %self.settings.id, slot = i, error = %e, "rename not recorded");
                }
                slot.name = name.to_owned();
            }
            let token = slot.token;
            return Ok((Some(i as u8), token));
        }
        let free = (0..usize::from(self.settings.max_players)).find(|&i| self.slots[i].is_none());
        let Some(i) = free else {
            return Err(Refusal {
                code: ERR_MATCH_FULL,
                text: "no free player slot".into(),
            });
        };
        // i < max_players ≤ 16 = MAX_PLAYERS.
        let pid = PlayerId::new(i as u8).expect("slot index below MAX_PLAYERS");
        if let Err(e) = self.recorder.join_named(&mut self.world, pid, name) {
            warn!(match_id = %self.settings.id, slot = i, error = %e, "world refused a free slot");
            return Err(Refusal {
                code: ERR_MATCH_FULL,
                text: "no free player slot".into(),
            });
        }
        self.note_slot(SlotOp::Join(pid));
        let token = random_bytes::<TOKEN_BYTES>();
        self.slots[i] = Some(Slot::new(token, name.to_owned(), Some(conn), None));
        Ok((Some(i as u8), token))
    }

    /// A join or leave was made on the live world: the mirror, if any, makes it at its tick.
    fn note_slot(&mut self, op: SlotOp) {
        if let Some(m) = self.mirror.as_mut() {
            m.note(op);
        }
    }

    /// Connection `conn`'s buttons for ticks `tick − buttons.len() + 1 ..= tick`, oldest first.
    /// Each is kept for its tick if that tick is still to come and at most
    /// `MAX_INPUT_LEAD_TICKS` ahead; one for a tick already stepped and never applied is late,
    /// counted once (`kappa_inputs_late`). Ignored from a spectator or an unknown connection.
    pub fn input(&mut self, conn: ConnId, tick: u32, buttons: &[u8]) {
        let Some(slot) = self.clients.get(&conn).and_then(|c| c.slot) else {
            return;
        };
        let Some(s) = self.slots[usize::from(slot)].as_mut() else {
            return;
        };
        let now = self.world.tick();
        let newest = u64::from(tick);
        let n = buttons.len() as u64;
        for (i, &b) in buttons.iter().enumerate() {
            let Some(t) = (newest + 1 + i as u64).checked_sub(n) else {
                continue;
            };
            if t <= now {
                // Already stepped. Repeats of applied inputs are expected; an input never
                // applied arrived too late: counted once.
                if t > s.input_ack && t > s.late_counted {
                    s.late_counted = t;
                    self.metrics.inputs_late.inc();
                }
                continue;
            }
            if t > now + MAX_INPUT_LEAD_TICKS {
                continue;
            }
            s.inputs.insert(t, Buttons::from_bits_truncate(b));
        }
    }

    /// Connection `conn` ended at `now`. A player's slot keeps its ship, released buttons,
    /// for `REJOIN_GRACE_SECONDS` (unless another connection already took it over); when the
    /// last client leaves, the empty-match timeout starts.
    pub fn leave(&mut self, now: Instant, conn: ConnId) {
        let Some(c) = self.clients.remove(&conn) else {
            return;
        };
        if c.role == Role::Spectator {
            self.spectators = self.spectators.saturating_sub(1);
        }
        if let Some(slot) = c.slot
            && let Some(s) = self.slots[usize::from(slot)].as_mut()
            && s.conn == Some(conn)
        {
            s.conn = None;
            s.dropped_at = Some(now);
            s.inputs.clear();
            s.held = Buttons::NONE;
        }
        info!(match_id = %self.settings.id, conn, role = ?c.role, slot = ?c.slot, "left");
        self.roster_dirty = true;
        if self.clients.is_empty() {
            self.empty_since = Some(now);
        }
    }

    /// Free the slots whose grace period is over at `now` (their ship leaves the world).
    pub(super) fn expire_slots(&mut self, now: Instant) {
        let grace = Duration::from_secs(u64::from(REJOIN_GRACE_SECONDS));
        for i in 0..self.slots.len() {
            let expired = self.slots[i]
                .as_ref()
                .and_then(|s| s.dropped_at)
                .is_some_and(|t| now.saturating_duration_since(t) >= grace);
            if expired {
                self.slots[i] = None;
                // i < 16.
                let pid = PlayerId::new(i as u8).expect("slot index below MAX_PLAYERS");
                match self.recorder.leave(&mut self.world, pid) {
                    Ok(()) => self.note_slot(SlotOp::Leave(pid)),
                    Err(e) => {
                        warn!(match_id = %self.settings.id, slot = i, error = %e, "leave failed");
                    }
                }
                self.roster_dirty = true;
                info!(match_id = %self.settings.id, slot = i, "slot freed after the rejoin grace");
            }
        }
    }
}
