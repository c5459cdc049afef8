//! The sample events of `proto.json`'s valid `Events` case and the statistics of the sample
//! `Standing` (frozen sample data, like the other cases' tables).

use kappa_proto::{EntityKind, Event, RoundEnd, RoundStats};

/// The statistics of the sample `Standing`.
pub(crate) const STATS: RoundStats = RoundStats {
    score: 1_250,
    rocks: [3, 5, 8],
    kills: 2,
    deaths: 1,
    shots: 140,
    hits: 18,
    ticks_alive: 5_400,
    crossings: 12,
    mirrored_crossings: 4,
};

/// The events of the valid `Events` case: every kind, with edge values.
pub(crate) const EVENTS: [Event; 14] = [
    Event::Spawn {
        id: 57,
        kind: EntityKind::Bullet,
    },
    Event::Spawn {
        id: 1,
        kind: EntityKind::Ship,
    },
    Event::Destroy { id: u32::MAX },
    Event::Split {
        parent: 9,
        a: 185,
        b: 186,
    },
    Event::Death { slot: 3, by: 0xFF },
    Event::Death { slot: 0, by: 15 },
    Event::Score {
        slot: 15,
        score: 99_999,
    },
    Event::Wave { number: 65_535 },
    Event::Spawn {
        id: 200,
        kind: EntityKind::Rock,
    },
    Event::RoundEnded {
        round: 3,
        reason: RoundEnd::LastAlive,
        winner: 5,
        next_in_ticks: 300,
    },
    Event::Standing {
        round: 3,
        rank: 1,
        slot: 5,
        stats: STATS,
    },
    Event::Standing {
        round: 3,
        rank: 2,
        slot: 0,
        stats: RoundStats {
            score: 0,
            rocks: [0, 0, 0],
            kills: 0,
            deaths: 3,
            shots: 0,
            hits: 0,
            ticks_alive: u32::MAX,
            crossings: 0,
            mirrored_crossings: 0,
        },
    },
    Event::RoundEnded {
        round: 65_535,
        reason: RoundEnd::TimeLimit,
        winner: 0xFF,
        next_in_ticks: 0,
    },
    Event::RoundStarted { round: 4 },
];
