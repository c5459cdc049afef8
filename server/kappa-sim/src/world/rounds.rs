//! The round rules (see [`crate::round`] for the vocabulary): after a played step, whether the
//! round is over and, if so, its standings and the results phase; in a results phase, its clock
//! and then the next round's fresh start (field cleared, lives, scores and stats restored,
//! wave 1, every ship respawned).

use super::World;
use crate::config::RESULTS_TICKS;
use crate::event::{DestroyCause, Event};
use crate::input::PlayerId;
use crate::round::{RoundEndReason, RoundPhase, RoundStats};

impl World {
    /// After a played step: run the round clock (while anyone is in the match) and end the
    /// round if a rule says so.
    pub(super) fn round_rules(&mut self) {
        let (mut present, mut alive, mut top) = (0u32, 0u32, 0u32);
        let mut survivor = None;
        for (i, p) in self.players.iter().enumerate() {
            let Some(p) = p else { continue };
            present += 1;
            top = top.max(p.stats.score);
            if p.lives > 0 {
                alive += 1;
                survivor = PlayerId::new(i as u8);
            }
        }
        if present == 0 {
            return;
        }
        self.round.timer = self.round.timer.saturating_add(1);
        let cfg = &self.config;
        let reason = if alive == 0 {
            RoundEndReason::AllOut
        } else if !cfg.pvp {
            return;
        } else if present >= 2 && alive == 1 {
            RoundEndReason::LastAlive
        } else if cfg.score_limit > 0 && top >= cfg.score_limit {
            RoundEndReason::ScoreLimit
        } else if cfg.round_ticks > 0 && self.round.timer >= cfg.round_ticks {
            RoundEndReason::TimeLimit
        } else {
            return;
        };
        let winner = (reason == RoundEndReason::LastAlive)
            .then_some(survivor)
            .flatten();
        self.end_round(reason, winner);
    }

    /// The round is over: the results phase starts and the standings are reported.
    fn end_round(&mut self, reason: RoundEndReason, survivor: Option<PlayerId>) {
        let mut standings: Vec<(PlayerId, RoundStats)> = self
            .players
            .iter()
            .enumerate()
            .filter_map(|(i, p)| Some((PlayerId::new(i as u8)?, p.as_ref()?.stats)))
            .collect();
        // Best first: score, then kills, then fewer deaths, then the lower id (a total order,
        // so the standings are deterministic).
        standings.sort_by(|(pa, a), (pb, b)| {
            b.score
                .cmp(&a.score)
                .then(b.kills.cmp(&a.kills))
                .then(a.deaths.cmp(&b.deaths))
                .then(pa.cmp(pb))
        });
        let round = self.round.number;
        self.events.push(Event::RoundEnded {
            round,
            reason,
            winner: survivor.or_else(|| standings.first().map(|s| s.0)),
            // At most MAX_PLAYERS (16) players.
            players: standings.len() as u8,
        });
        for (rank, (player, stats)) in standings.into_iter().enumerate() {
            self.events.push(Event::Standing {
                round,
                rank: rank as u8 + 1,
                player,
                stats,
            });
        }
        self.round.phase = RoundPhase::Results;
        self.round.timer = u32::from(RESULTS_TICKS);
    }

    /// A results-phase step: count down, then start the next round.
    pub(super) fn results_clock(&mut self) {
        self.round.timer = self.round.timer.saturating_sub(1);
        if self.round.timer == 0 {
            self.start_round();
        }
    }

    /// The next round: clear the field, restore every player, respawn every ship, start wave 1.
    fn start_round(&mut self) {
        for id in self.ships.iter().map(|s| s.id).chain(
            self.rocks
                .iter()
                .map(|r| r.id)
                .chain(self.bullets.iter().map(|b| b.id)),
        ) {
            self.events.push(Event::Destroyed {
                id,
                cause: DestroyCause::RoundOver,
            });
        }
        self.ships.clear();
        self.rocks.clear();
        self.bullets.clear();
        self.wave = 0;
        self.wave_timer = 0;
        self.round.number += 1;
        self.round.phase = RoundPhase::Playing;
        self.round.timer = 0;
        self.events.push(Event::RoundStarted {
            round: self.round.number,
        });
        let lives = self.config.lives;
        for p in self.players.iter_mut().flatten() {
            p.lives = lives;
            p.stats = RoundStats::default();
            p.ship = None;
            p.respawn_in = 0;
        }
        // The wave first, on the empty field (its rocks keep a clearance from ships, which a
        // field full of fresh ships may not leave), then every ship at the safest of its
        // candidate places, invulnerable for a while.
        self.waves();
        for i in 0..self.players.len() {
            if self.players[i].is_some() {
                let id = PlayerId::new(i as u8).expect("slot index < MAX_PLAYERS");
                self.spawn_ship(id);
            }
        }
    }
}
