//! Properties of rounds under random inputs, joins and leaves, over many rounds on every
//! surface: lives never exceed the config, phases alternate (each change announced by its
//! event, round numbers counting up by one), the round clock runs as specified, and every
//! player's stats only grow within a round and freeze in its results phase.

use kappa_geom::SurfaceKind;
use kappa_sim::config::RESULTS_TICKS;
use kappa_sim::{
    Buttons, Event, Input, MatchConfig, PlayerId, RoundPhase, RoundStats, RoundView, World,
};
use proptest::prelude::*;

const PLAYERS: u8 = 4;

fn fields(s: &RoundStats) -> [u32; 11] {
    [
        s.score,
        s.rocks[0],
        s.rocks[1],
        s.rocks[2],
        s.kills,
        s.deaths,
        s.shots,
        s.hits,
        s.ticks_alive,
        s.crossings,
        s.mirrored_crossings,
    ]
}

/// One tick of the script: each player's buttons (low 4 bits) and, rarely, a join or a leave.
fn run(kind: SurfaceKind, pvp: bool, lives: u8, round_ticks: u32, script: &[u32]) -> u32 {
    let config = MatchConfig {
        pvp,
        friendly_fire: pvp,
        lives,
        round_ticks,
        ..MatchConfig::new(kind)
    };
    let mut w = World::new(config, u64::from(script[0]));
    for p in 0..PLAYERS {
        w.join(PlayerId::new(p).expect("< MAX_PLAYERS"))
            .expect("free");
    }
    let mut last: RoundView = w.round();
    // Ticks played in the current round (frozen in its results phase).
    let mut played = 0;
    let mut stats: [Option<RoundStats>; PLAYERS as usize] = [None; PLAYERS as usize];
    let mut inputs = Vec::new();
    for (t, &r) in script.iter().enumerate() {
        // Rarely, a player leaves or (re)joins (between steps, as the server does).
        if r >> 24 == 0 {
            let p = PlayerId::new(((r >> 20) & 3) as u8).expect("< 4");
            if w.has_player(p) {
                w.leave(p).expect("present");
                stats[p.index()] = None;
            } else {
                let ship = w.join(p).expect("free");
                assert_eq!(ship.is_some(), w.round().phase == RoundPhase::Playing);
                let v = w.player(p).expect("joined");
                assert_eq!(v.lives, lives, "a joiner has full lives");
            }
        }
        inputs.clear();
        for p in 0..PLAYERS {
            let bits = ((r >> (4 * p)) & 15) as u8;
            inputs.push(Input {
                tick: t as u64,
                player: PlayerId::new(p).expect("< 4"),
                buttons: Buttons::from_bits_truncate(bits),
            });
        }
        let events = w.step(&inputs).to_vec();
        let now = w.round();
        let ended = events
            .iter()
            .filter(|e| matches!(e, Event::RoundEnded { .. }))
            .count();
        let started: Vec<u32> = events
            .iter()
            .filter_map(|e| match e {
                Event::RoundStarted { round } => Some(*round),
                _ => None,
            })
            .collect();
        match (last.phase, now.phase) {
            (RoundPhase::Playing, RoundPhase::Playing) => {
                assert_eq!(now.number, last.number);
                assert!(ended == 0 && (started.is_empty() || t == 0));
                assert!(now.timer == last.timer || now.timer == last.timer + 1);
            }
            (RoundPhase::Playing, RoundPhase::Results) => {
                assert_eq!(now.number, last.number);
                assert_eq!((ended, now.timer), (1, u32::from(RESULTS_TICKS)));
            }
            (RoundPhase::Results, RoundPhase::Results) => {
                assert_eq!(now.number, last.number);
                assert_eq!(ended, 0);
                assert_eq!(now.timer + 1, last.timer);
            }
            (RoundPhase::Results, RoundPhase::Playing) => {
                assert_eq!(started, vec![last.number + 1]);
                assert_eq!((now.number, now.timer), (last.number + 1, 0));
            }
        }
        let new_round = now.number != last.number;
        match (last.phase, now.phase) {
            (_, RoundPhase::Playing) => played = now.timer,
            // The round's last tick was played (and counted) in the step that ended it.
            (RoundPhase::Playing, RoundPhase::Results) => played = last.timer + 1,
            (RoundPhase::Results, RoundPhase::Results) => {}
        }
        for v in w.players() {
            assert!(v.lives <= lives, "lives ≤ config");
            assert_eq!(v.score, v.stats.score);
            let f = fields(&v.stats);
            if let Some(before) = stats[v.id.index()].filter(|_| !new_round) {
                let b = fields(&before);
                assert!(f.iter().zip(b).all(|(x, y)| *x >= y), "{b:?} → {f:?}");
                if now.phase == RoundPhase::Results && last.phase == RoundPhase::Results {
                    assert_eq!(f, b, "frozen in the results phase");
                }
            }
            assert!(
                v.stats.ticks_alive <= played,
                "alive longer than the round was played"
            );
            stats[v.id.index()] = Some(v.stats);
        }
        last = now;
    }
    last.number
}

fn kinds() -> impl Strategy<Value = SurfaceKind> {
    prop_oneof![
        Just(SurfaceKind::Torus),
        Just(SurfaceKind::Elliptic),
        Just(SurfaceKind::Genus2),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Random inputs (held for 8 ticks at a time), joins and leaves over 3000 ticks: with one
    /// or two lives and a short PvP time limit a case crosses several round boundaries.
    #[test]
    fn rounds_under_random_inputs(
        kind in kinds(),
        pvp in any::<bool>(),
        lives in 1u8..=2,
        round_ticks in prop_oneof![Just(0u32), 200u32..600],
        seeds in proptest::collection::vec(any::<u32>(), 375),
    ) {
        let script: Vec<u32> = seeds.iter().flat_map(|&s| {
            // The buttons are held for 8 ticks; a join or leave may come on the first.
            (0..8).map(move |i| if i == 0 { s } else { s | 0xff00_0000 })
        }).collect();
        let rounds = run(kind, pvp, lives, round_ticks, &script);
        prop_assert!(rounds >= 1);
    }
}

/// The property run is not vacuous: a fixed script of the same shape crosses several rounds.
#[test]
fn the_random_script_crosses_round_boundaries() {
    let script: Vec<u32> = (0..3000u32)
        .map(|t| t.wrapping_mul(2_654_435_761) | 0xff00_0000)
        .collect();
    for kind in SurfaceKind::ALL {
        assert!(run(kind, true, 1, 300, &script) >= 3, "{kind}");
    }
}
