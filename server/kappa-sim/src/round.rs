//! Rounds: the public vocabulary of a match's sequence of rounds — the phase, why a round
//! ended, a player's per-round statistics and the read-only view of the round state. The rules
//! that drive them live in `world/rounds.rs`.
//!
//! A match is a sequence of rounds numbered from 1. A round is played until every player is
//! out of lives (co-op and PvP), or, in PvP, until one player or none is left alive with at
//! least two in the round, or the time or score limit of the [`crate::MatchConfig`] is reached.
//! Then a results phase of [`crate::config::RESULTS_TICKS`] (the field drifts on: rocks,
//! bullets and ships keep flying, but nothing collides, fires, respawns or spawns), then the
//! next round: lives restored, scores and stats reset, the field cleared, every ship respawned
//! and a fresh wave 1.

use crate::entity::RockSize;

/// Where a round is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoundPhase {
    /// The round is being played.
    Playing,
    /// The round is over; its results are shown until the next round starts.
    Results,
}

impl RoundPhase {
    /// 0 playing, 1 results (the state hash's code).
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            Self::Playing => 0,
            Self::Results => 1,
        }
    }
}

/// Why a round ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoundEndReason {
    /// Every player is out of lives.
    AllOut,
    /// PvP: one player is left with lives (of at least two in the round).
    LastAlive,
    /// PvP: a player's round score reached the score limit.
    ScoreLimit,
    /// PvP: the round's time limit was reached.
    TimeLimit,
}

/// One player's statistics for the current round (reset when a round starts; frozen during the
/// results phase). Counts only grow within a round.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct RoundStats {
    /// Points this round: the sum of the player's [`crate::Event::Scored`] points.
    pub score: u32,
    /// Rocks destroyed by the player's bullets, by size (large, medium, small).
    pub rocks: [u32; 3],
    /// Other players' ships destroyed by the player's bullets.
    pub kills: u32,
    /// The player's ships destroyed (each is a [`crate::Event::Died`]).
    pub deaths: u32,
    /// Bullets fired.
    pub shots: u32,
    /// Bullets that hit a rock or a ship.
    pub hits: u32,
    /// Ticks played with a ship.
    pub ticks_alive: u32,
    /// Times the player's ship crossed a glued edge of the fundamental domain whose deck map
    /// keeps orientation.
    pub crossings: u32,
    /// Times it crossed one whose deck map reverses orientation (RP²'s rim: the ship comes
    /// back mirrored).
    pub mirrored_crossings: u32,
}

impl RoundStats {
    /// Rocks destroyed of one size.
    #[must_use]
    pub const fn rocks_of(&self, size: RockSize) -> u32 {
        self.rocks[size.index()]
    }

    /// Hits per shot, `None` before the first shot.
    #[must_use]
    pub fn accuracy(&self) -> Option<f64> {
        (self.shots > 0).then(|| f64::from(self.hits) / f64::from(self.shots))
    }
}

/// The round state, read-only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RoundView {
    /// The round number, from 1.
    pub number: u32,
    /// Playing or showing results.
    pub phase: RoundPhase,
    /// Playing: ticks played in this round (the clock runs while a player is in the match);
    /// results: ticks until the next round starts.
    pub timer: u32,
}
