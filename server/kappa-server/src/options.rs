//! The bodies of the match API: what `POST /api/matches` and `POST /api/quickplay` take and
//! answer, and the check that turns a request into a [`MatchConfig`] (or a 400's text).

use kappa_geom::SurfaceKind;
use kappa_proto::consts::MAX_PLAYERS_PER_MATCH;
use kappa_sim::MatchConfig;
use kappa_sim::config::{DEFAULT_ROUND_TICKS, DEFAULT_SCORE_LIMIT, TICKS_PER_SECOND};
use serde::{Deserialize, Serialize};

use crate::registry::MatchEntry;

/// The longest round a host may pick, seconds (one hour).
pub const MAX_ROUND_SECONDS: u32 = 3600;
/// The highest score limit a host may pick, points.
pub const MAX_SCORE_LIMIT: u32 = 1_000_000;
/// Player slots of a match when the request names none (and of every quick-play match).
pub const DEFAULT_MAX_PLAYERS: u8 = 8;
/// The longest spectator delay a host may pick, seconds.
pub const MAX_SPECTATOR_DELAY_SECONDS: u32 = 120;

/// `POST /api/matches` body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreateMatch {
    /// `torus`, `elliptic` or `genus2`.
    pub surface: String,
    /// 1..=16; default 8.
    #[serde(default)]
    pub max_players: Option<u8>,
    /// Match options.
    #[serde(default)]
    pub options: MatchOptions,
}

/// Options of a new match.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatchOptions {
    /// Bullets hit other players.
    #[serde(default)]
    pub pvp: bool,
    /// A ship's own bullets hit it.
    #[serde(default)]
    pub friendly_fire: bool,
    /// Lives per player, 1..=9; default 3.
    #[serde(default)]
    pub lives: Option<u8>,
    /// Waves of rocks (default on); off gives a calm field to explore the geometry in.
    #[serde(default)]
    pub rocks: Option<bool>,
    /// House bots taking the first slots (0..=max_players; default 0).
    #[serde(default)]
    pub bots: u8,
    /// Unlisted: not in `GET /api/matches`, never chosen by quick play; joined by code or link.
    #[serde(default)]
    pub private: bool,
    /// PvP round time limit, seconds, `0..=MAX_ROUND_SECONDS` (0: none); default the sim's
    /// ([`DEFAULT_ROUND_TICKS`]). Ignored in co-op.
    #[serde(default)]
    pub round_seconds: Option<u32>,
    /// PvP round score limit, points, `0..=MAX_SCORE_LIMIT` (0: none); default the sim's
    /// ([`DEFAULT_SCORE_LIMIT`]). Ignored in co-op.
    #[serde(default)]
    pub score_limit: Option<u32>,
    /// Spectators watch the match this many seconds late, `0..=MAX_SPECTATOR_DELAY_SECONDS`
    /// (default 0: live), so that in PvP a spectator cannot help a player (SPEC §4.7).
    #[serde(default)]
    pub spectator_delay_seconds: u32,
}

/// `POST /api/quickplay` body (optional as a whole).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuickPlay {
    /// Only matches on this surface (`torus`, `elliptic` or `genus2`); any when absent.
    #[serde(default)]
    pub surface: Option<String>,
}

/// A checked request: everything needed to start the match.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hosting {
    /// The simulation's options.
    pub config: MatchConfig,
    /// Player slots.
    pub max_players: u8,
    /// House bots.
    pub bots: u8,
    /// Unlisted.
    pub private: bool,
    /// Spectators watch this many seconds late (0: live).
    pub spectator_delay_seconds: u32,
}

impl Hosting {
    /// What quick play hosts on `surface`: the defaults (rocks on, co-op, 8 slots, public).
    #[must_use]
    pub const fn quick(surface: SurfaceKind) -> Self {
        Self {
            config: MatchConfig::new(surface),
            max_players: DEFAULT_MAX_PLAYERS,
            bots: 0,
            private: false,
            spectator_delay_seconds: 0,
        }
    }
}

/// Parse a surface name, with the 400 text on failure.
///
/// # Errors
/// The name is not one of the three surfaces.
pub fn parse_surface(name: &str) -> Result<SurfaceKind, String> {
    name.parse().map_err(|e| format!("{e}"))
}

impl CreateMatch {
    /// Check the request and build the match's settings.
    ///
    /// # Errors
    /// The text of the 400 answer naming the first option out of range.
    pub fn hosting(&self) -> Result<Hosting, String> {
        let surface = parse_surface(&self.surface)?;
        let max_players = self.max_players.unwrap_or(DEFAULT_MAX_PLAYERS);
        if max_players == 0 || usize::from(max_players) > MAX_PLAYERS_PER_MATCH {
            return Err(format!("max_players must be 1..={MAX_PLAYERS_PER_MATCH}"));
        }
        let o = &self.options;
        let round_ticks = match o.round_seconds {
            None => DEFAULT_ROUND_TICKS,
            Some(s) if s <= MAX_ROUND_SECONDS => s * TICKS_PER_SECOND,
            Some(_) => {
                return Err(format!(
                    "round_seconds must be 0..={MAX_ROUND_SECONDS} (0: no time limit)"
                ));
            }
        };
        let score_limit = match o.score_limit {
            None => DEFAULT_SCORE_LIMIT,
            Some(s) if s <= MAX_SCORE_LIMIT => s,
            Some(_) => {
                return Err(format!(
                    "score_limit must be 0..={MAX_SCORE_LIMIT} (0: no score limit)"
                ));
            }
        };
        let config = MatchConfig {
            pvp: o.pvp,
            friendly_fire: o.friendly_fire,
            lives: o.lives.unwrap_or(3),
            waves: o.rocks.unwrap_or(true),
            round_ticks,
            score_limit,
            ..MatchConfig::new(surface)
        };
        if !config.is_valid() {
            return Err("lives must be 1..=9".to_owned());
        }
        if o.bots > max_players {
            return Err("bots must be 0..=max_players".to_owned());
        }
        if o.spectator_delay_seconds > MAX_SPECTATOR_DELAY_SECONDS {
            return Err(format!(
                "spectator_delay_seconds must be 0..={MAX_SPECTATOR_DELAY_SECONDS} (0: live)"
            ));
        }
        Ok(Hosting {
            config,
            max_players,
            bots: o.bots,
            private: o.private,
            spectator_delay_seconds: o.spectator_delay_seconds,
        })
    }
}

/// `POST /api/matches` and `POST /api/quickplay` answer.
#[derive(Debug, Serialize, Deserialize)]
pub struct Created {
    /// Id for URLs.
    pub id: String,
    /// Short join code.
    pub code: String,
    /// Page that joins as a player.
    pub join_url: String,
    /// Page that spectates.
    pub spectate_url: String,
    /// The WebSocket path.
    pub ws_url: String,
    /// `torus`, `elliptic` or `genus2`.
    #[serde(default)]
    pub surface: String,
    /// Unlisted (share the code or `join_url`).
    #[serde(default)]
    pub private: bool,
}

impl Created {
    /// The answer naming `entry`.
    #[must_use]
    pub fn of(entry: &MatchEntry) -> Self {
        Self {
            join_url: format!("/?match={}&role=player", entry.id),
            spectate_url: format!("/?match={}&role=spectator", entry.id),
            ws_url: format!("/ws/{}", entry.id),
            id: entry.id.clone(),
            code: entry.code.clone(),
            surface: entry.config.surface.as_str().to_owned(),
            private: entry.private,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(options: serde_json::Value) -> Result<Hosting, String> {
        let body = serde_json::json!({"surface": "genus2", "options": options});
        serde_json::from_value::<CreateMatch>(body)
            .expect("parses")
            .hosting()
    }

    #[test]
    fn defaults_are_the_sims() {
        let h = req(serde_json::json!({})).expect("valid");
        assert_eq!(h.config, MatchConfig::new(SurfaceKind::Genus2));
        assert_eq!(h.max_players, DEFAULT_MAX_PLAYERS);
        assert!(!h.private);
        assert_eq!(Hosting::quick(SurfaceKind::Genus2), h);
    }

    #[test]
    fn round_limits_reach_the_config() {
        let h = req(serde_json::json!({"pvp": true, "round_seconds": 90, "score_limit": 1500, "private": true}))
            .expect("valid");
        assert_eq!(h.config.round_ticks, 90 * 60);
        assert_eq!(h.config.score_limit, 1500);
        assert!(h.private && h.config.pvp);
        let none = req(serde_json::json!({"round_seconds": 0, "score_limit": 0})).expect("valid");
        assert_eq!((none.config.round_ticks, none.config.score_limit), (0, 0));
    }

    #[test]
    fn out_of_range_is_named() {
        let e = req(serde_json::json!({"round_seconds": 3601})).expect_err("too long");
        assert!(e.contains("round_seconds"), "{e}");
        let e = req(serde_json::json!({"score_limit": 1_000_001})).expect_err("too high");
        assert!(e.contains("score_limit"), "{e}");
        let e = req(serde_json::json!({"lives": 0})).expect_err("no lives");
        assert!(e.contains("lives"), "{e}");
        let e = req(serde_json::json!({"spectator_delay_seconds": 121})).expect_err("too late");
        assert!(
            e.contains("spectator_delay_seconds") && e.contains("0..=120"),
            "{e}"
        );
    }

    #[test]
    fn the_spectator_delay_reaches_the_hosting() {
        let h =
            req(serde_json::json!({"pvp": true, "spectator_delay_seconds": 120})).expect("valid");
        assert_eq!(h.spectator_delay_seconds, 120);
        assert_eq!(
            req(serde_json::json!({}))
                .expect("valid")
                .spectator_delay_seconds,
            0
        );
    }
}
