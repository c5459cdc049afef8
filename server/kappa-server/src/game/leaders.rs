//! The lobby's leaderboard of one match: the top [`LEADERS`] round scores, with the players'
//! names. The match task publishes it with the lobby counts after every tick; the names are
//! copied only when the board changes (a score, a slot's player), so an unchanged board costs a
//! comparison of a few integers and the publish an `Arc` clone.

use std::sync::Arc;

use serde::Serialize;

/// Entries on a match's board.
pub const LEADERS: usize = 3;

/// One line of the board.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Leader {
    /// The player's name (a house bot's is `bot N`).
    pub name: String,
    /// Score this round.
    pub score: u32,
}

/// The board as the match last published it, and what it was computed from.
#[derive(Debug, Default)]
pub(super) struct Board {
    /// `(slot, score)` of each line, best first.
    key: Vec<(usize, u32)>,
    /// The published lines.
    lines: Arc<[Leader]>,
}

/// The `(slot, score)` lines of the board from every player's `(slot, round score)`: scores
/// above 0, best first, of equals the lower slot, at most [`LEADERS`].
pub(super) fn top(scores: impl Iterator<Item = (usize, u32)>) -> Vec<(usize, u32)> {
    let mut all: Vec<(usize, u32)> = scores.filter(|&(_, s)| s > 0).collect();
    all.sort_unstable_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    all.truncate(LEADERS);
    all
}

impl Board {
    /// The board for `key` (from [`top`]), naming slot `i` by `name(i)`; rebuilt only when the
    /// key or a name on it changed.
    pub(super) fn update<'a>(
        &mut self,
        key: Vec<(usize, u32)>,
        name: impl Fn(usize) -> &'a str,
    ) -> Arc<[Leader]> {
        let same = key == self.key
            && self
                .lines
                .iter()
                .zip(&key)
                .all(|(l, &(slot, _))| l.name == name(slot));
        if !same {
            self.lines = key
                .iter()
                .map(|&(slot, score)| Leader {
                    name: name(slot).to_owned(),
                    score,
                })
                .collect();
            self.key = key;
        }
        self.lines.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_keeps_three_positive_scores_best_first_ties_by_slot() {
        let scores = [(0, 20), (1, 0), (2, 150), (3, 20), (4, 100), (5, 5)];
        assert_eq!(
            top(scores.into_iter()),
            vec![(2, 150), (4, 100), (0, 20)],
            "ties go to the lower slot, zero scores never show"
        );
        assert!(top([(0, 0), (1, 0)].into_iter()).is_empty());
    }

    #[test]
    fn the_board_is_rebuilt_only_when_a_score_or_a_name_changes() {
        let mut b = Board::default();
        let names = ["ann", "ben"];
        let first = b.update(vec![(1, 50), (0, 20)], |i| names[i]);
        assert_eq!(
            &*first,
            &[
                Leader {
                    name: "ben".into(),
                    score: 50
                },
                Leader {
                    name: "ann".into(),
                    score: 20
                }
            ]
        );
        let again = b.update(vec![(1, 50), (0, 20)], |i| names[i]);
        assert!(Arc::ptr_eq(&first, &again), "unchanged: the same lines");
        let renamed = ["ann", "cat"];
        let third = b.update(vec![(1, 50), (0, 20)], |i| renamed[i]);
        assert_eq!(third[0].name, "cat", "a new player in the slot is named");
        let scored = b.update(vec![(0, 70), (1, 50)], |i| renamed[i]);
        assert_eq!((scored[0].score, scored[0].name.as_str()), (70, "ann"));
    }

    /// A co-op match of three house bots with one life each: the board the lobby reads follows
    /// the world's round scores, names the bots, and is empty again once the next round starts.
    #[test]
    fn the_published_board_follows_the_round_scores_and_resets_with_the_round() {
        use kappa_geom::SurfaceKind;
        use kappa_sim::MatchConfig;

        use crate::game::{Game, MatchSettings};
        use crate::metrics::Metrics;

        let mut config = MatchConfig::new(SurfaceKind::Torus);
        config.lives = 1;
        let settings = MatchSettings {
            id: "leaders".into(),
            config,
            max_players: 3,
            snapshot_rate: 30,
            empty_timeout: std::time::Duration::from_secs(3600),
            data_dir: "replays".into(),
            seed: 11,
            bots: 3,
            spectator_delay_seconds: 0,
        };
        let metrics = Metrics::register(&mut prometheus_client::registry::Registry::default());
        let t0 = std::time::Instant::now();
        let mut g = Game::new(settings, metrics, t0);
        let mut best_seen = 0;
        // Bots shoot rocks (points) and the rocks get them (one life): round 2 within minutes.
        for _ in 0..(60 * 600) {
            g.step(t0);
            let occ = g.occupancy();
            let want = top(g.world.players().map(|p| (p.id.index(), p.score)));
            let got: Vec<(String, u32)> = occ
                .leaders
                .iter()
                .map(|l| (l.name.clone(), l.score))
                .collect();
            let want: Vec<(String, u32)> = want
                .iter()
                .map(|&(slot, score)| (format!("bot {}", slot + 1), score))
                .collect();
            assert_eq!(got, want, "tick {}", g.tick());
            if g.world.round().number == 2 {
                assert!(best_seen > 0, "somebody scored in round 1");
                assert!(
                    occ.leaders.is_empty(),
                    "scores reset with the round: {:?}",
                    occ.leaders
                );
                return;
            }
            best_seen = best_seen.max(occ.leaders.first().map_or(0, |l| l.score));
        }
        panic!("round 2 never started (best score seen {best_seen})");
    }
}
