//! The players' display names in a replay (format version 4): a [`PlayerName`] is one name
//! record (`REPLAY.md`: "Name records"), the rule a name follows ([`clean_name`], which the
//! recorder applies and the parser checks), and who was called what at a tick
//! ([`Replay::name_at`]) or at the end ([`Replay::roster`]). Names do not touch the simulation:
//! a re-run ignores them, and the state hash does not cover them.

use super::{Action, Replay};
use crate::config::MAX_PLAYERS;
use crate::input::PlayerId;

/// The longest name a record holds, in UTF-8 bytes (the game's own limit, `MAX_NAME_BYTES` of
/// the protocol, is below it; a longer name is cut at a character boundary by the recorder).
pub const MAX_NAME_BYTES: usize = 64;

/// A name record: from `tick` on (until a later one), `player` is called `name`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PlayerName {
    /// The tick of the record (the join's, for the name the recorder writes with a join).
    pub tick: u64,
    /// How many input records come before it in the file: where it sits among
    /// [`Replay::records`] (so that encoding gives back the file's exact bytes).
    pub at: usize,
    /// The player (present at that point of the file).
    pub player: PlayerId,
    /// 1…[`MAX_NAME_BYTES`] bytes of UTF-8 without control characters.
    pub name: String,
}

/// `name` as a record can hold it: control characters dropped, cut to [`MAX_NAME_BYTES`] at
/// a character boundary; `None` if nothing is left.
#[must_use]
pub fn clean_name(name: &str) -> Option<String> {
    let mut out = String::with_capacity(name.len().min(MAX_NAME_BYTES));
    for c in name.chars().filter(|c| !c.is_control()) {
        if out.len() + c.len_utf8() > MAX_NAME_BYTES {
            break;
        }
        out.push(c);
    }
    (!out.is_empty()).then_some(out)
}

/// Whether `name` follows the record's rule (what [`clean_name`] gives).
pub(super) fn valid_name(name: &str) -> bool {
    (1..=MAX_NAME_BYTES).contains(&name.len()) && !name.chars().any(char::is_control)
}

impl Replay {
    /// The name of the last player to join slot `player` up to `tick` (after the records of
    /// that tick; they may have left since): the last name recorded for them up to then;
    /// `None` if the slot was never joined by then or its player has no name (a version 3
    /// file).
    #[must_use]
    pub fn name_at(&self, player: PlayerId, tick: u64) -> Option<&str> {
        let upto = self.records.partition_point(|r| r.tick <= tick);
        let joined = self.records[..upto]
            .iter()
            .rposition(|r| r.action == Action::Join(player))?;
        self.names
            .iter()
            .take_while(|n| n.tick <= tick)
            .filter(|n| n.player == player && n.at > joined)
            .last()
            .map(|n| n.name.as_str())
    }

    /// Every slot that was ever joined, ascending, with the name of its last player as of the
    /// replay's end (`None`: no name recorded, as in a version 3 file).
    #[must_use]
    pub fn roster(&self) -> Vec<(PlayerId, Option<&str>)> {
        let mut joined = [false; MAX_PLAYERS as usize];
        for r in &self.records {
            if let Action::Join(p) = r.action {
                joined[p.index()] = true;
            }
        }
        (0..MAX_PLAYERS)
            .filter_map(PlayerId::new)
            .filter(|p| joined[p.index()])
            .map(|p| (p, self.name_at(p, u64::MAX)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::Record;

    #[test]
    fn names_are_cleaned_to_what_a_record_holds() {
        assert_eq!(clean_name("Ann").as_deref(), Some("Ann"));
        assert_eq!(clean_name("A\u{0}n\nn\u{7f}").as_deref(), Some("Ann"));
        assert_eq!(clean_name("\t\r"), None);
        assert_eq!(clean_name(""), None);
        let long = "é".repeat(40); // 80 bytes
        let cut = clean_name(&long).expect("a name");
        assert_eq!(cut.len(), 64);
        assert!(valid_name(&cut));
        assert!(!valid_name(&long));
        assert!(!valid_name("a\u{1b}[31m"));
    }

    #[test]
    fn a_slot_joined_again_does_not_inherit_the_old_name() {
        let p = PlayerId::new(2).expect("a slot");
        let rec = |tick, action| Record { tick, action };
        let name = |tick, at, name: &str| PlayerName {
            tick,
            at,
            player: p,
            name: name.into(),
        };
        let r = Replay {
            config: crate::MatchConfig::new(kappa_geom::SurfaceKind::Torus),
            seed: 1,
            ticks: 100,
            records: vec![
                rec(0, Action::Join(p)),
                rec(10, Action::Leave(p)),
                rec(20, Action::Join(p)),
                rec(30, Action::Leave(p)),
                rec(40, Action::Join(p)),
            ],
            hashes: Vec::new(),
            complete: false,
            names: vec![name(0, 1, "Ann"), name(5, 1, "Anna"), name(20, 3, "Bob")],
        };
        assert_eq!(r.name_at(p, 0), Some("Ann"));
        assert_eq!(r.name_at(p, 9), Some("Anna"));
        assert_eq!(r.name_at(p, 25), Some("Bob"));
        assert_eq!(r.name_at(p, 45), None, "the third player has no name");
        assert_eq!(r.name_at(PlayerId::new(3).expect("a slot"), 45), None);
        assert_eq!(r.roster(), vec![(p, None)]);
    }
}
