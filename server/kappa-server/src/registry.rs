//! The live matches: created over HTTP, looked up by id or join code, chosen by quick play
//! (the fullest open public one), removed when their task ends.

use std::collections::BTreeMap;
use std::net::IpAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use kappa_geom::SurfaceKind;
use kappa_sim::MatchConfig;
use serde::Serialize;
use tokio::sync::mpsc;

use crate::command::Command;
use crate::game::{Leader, Occupancy};
use crate::random::random_bytes;

/// Characters of a join code: Crockford's base32 without I, L, O, U, easy to read aloud.
const CODE_ALPHABET: &[u8; 32] = b"0123456789ABCDEFGHJKMNPQRSTVWXYZ";
/// Length of a join code (30 bits: collisions among ≤ 256 live matches are retried).
const CODE_LEN: usize = 6;
/// A player quick play sent to a match holds its slot this long, or until a session opens on
/// the match, whichever comes first (the join timeout plus the time to load the page).
pub const HAND_OUT_HOLD: Duration = Duration::from_secs(15);

/// One live match as the registry knows it.
pub struct MatchEntry {
    /// Unguessable id (16 hex digits), used in URLs.
    pub id: String,
    /// Short join code (6 characters).
    pub code: String,
    /// Options it was created with.
    pub config: MatchConfig,
    /// Player slots.
    pub max_players: u8,
    /// When it was created.
    pub created: Instant,
    /// Commands to the match task.
    pub tx: mpsc::Sender<Command>,
    /// Counts published by the match task.
    pub occupancy: Arc<Mutex<Occupancy>>,
    /// The client that created it over HTTP (its per-client key), if any.
    pub host: Option<IpAddr>,
    /// Set when a client other than the host opened a session on it: it no longer counts among
    /// the host's open matches.
    pub claimed: AtomicBool,
    /// Set when anybody opened a session on it (or quick play sent somebody to it): it is not
    /// reclaimed as never joined.
    pub touched: AtomicBool,
    /// Unlisted: not in [`Registry::list`], never chosen by [`Registry::fullest_open`].
    pub private: bool,
    /// How far behind the live match its spectators watch, seconds (0: live).
    pub spectator_delay_seconds: u32,
    /// Set once the match is told to end (nobody joined it): quick play passes it by.
    pub closing: AtomicBool,
    /// When quick play sent players here who have not opened a session yet (oldest first).
    pub handed_out: Mutex<Vec<Instant>>,
}

/// Why [`Registry::insert_hosted`] made no match.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InsertRefused {
    /// The server runs [`crate::config::MAX_MATCHES`].
    Full,
    /// The host already has as many open matches as it may.
    HostCap,
}

/// What the lobby shows of a match.
#[derive(Clone, Debug, Serialize)]
pub struct MatchSummary {
    /// Id for URLs.
    pub id: String,
    /// Join code.
    pub code: String,
    /// `torus`, `elliptic` or `genus2`.
    pub surface: &'static str,
    /// Connected players.
    pub players: u32,
    /// Player slots.
    pub max_players: u8,
    /// Connected spectators.
    pub spectators: u32,
    /// Seconds since creation.
    pub age_seconds: u64,
    /// PvP on.
    pub pvp: bool,
    /// Friendly fire on.
    pub friendly_fire: bool,
    /// Unlisted (only ever shown by `GET /api/matches/{id or code}`).
    pub private: bool,
    /// PvP round time limit, seconds (0: none).
    pub round_seconds: u32,
    /// PvP round score limit, points (0: none).
    pub score_limit: u32,
    /// The round's best scores, best first: at most [`crate::game::LEADERS`] players with a
    /// score above 0 (`{"name", "score"}`). With a spectator delay, the scores as the
    /// spectators see them (that many seconds ago), never the live ones.
    pub leaders: Vec<Leader>,
    /// How far behind the live match spectators watch it, seconds (0: live).
    pub spectator_delay_seconds: u32,
    /// Seconds until a delayed match starts for its spectators (0 once it has).
    pub spectator_starts_in_seconds: u32,
    /// The round's best score (0 while nobody has scored).
    pub top_score: u32,
}

impl MatchEntry {
    /// The lobby view.
    pub fn summary(&self) -> MatchSummary {
        // A poisoned lock only means a match task panicked while storing a few integers and an
        // `Arc`; the lock is held for that clone alone.
        let occ = self
            .occupancy
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone();
        MatchSummary {
            id: self.id.clone(),
            code: self.code.clone(),
            surface: self.config.surface.as_str(),
            players: occ.players,
            max_players: self.max_players,
            spectators: occ.spectators,
            age_seconds: self.created.elapsed().as_secs(),
            pvp: self.config.pvp,
            friendly_fire: self.config.friendly_fire,
            private: self.private,
            round_seconds: self.config.round_ticks / kappa_sim::config::TICKS_PER_SECOND,
            score_limit: self.config.score_limit,
            top_score: occ.leaders.first().map_or(0, |l| l.score),
            leaders: occ.leaders.to_vec(),
            spectator_delay_seconds: self.spectator_delay_seconds,
            spectator_starts_in_seconds: u32::try_from(
                occ.spectator_wait_ticks
                    .div_ceil(u64::from(kappa_sim::config::TICKS_PER_SECOND)),
            )
            .unwrap_or(u32::MAX),
        }
    }

    fn hand_outs(&self) -> std::sync::MutexGuard<'_, Vec<Instant>> {
        // Held only for a push, a retain or a removal.
        self.handed_out.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Players connected (bots included) plus the players quick play sent here within
    /// [`HAND_OUT_HOLD`] who have not opened a session yet.
    pub fn claimed_slots(&self, now: Instant) -> u32 {
        let players = self
            .occupancy
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .players;
        let mut h = self.hand_outs();
        h.retain(|&t| now.saturating_duration_since(t) < HAND_OUT_HOLD);
        players + u32::try_from(h.len()).unwrap_or(u32::MAX)
    }

    /// Quick play sent a player here at `now`: hold a slot for it.
    pub fn hand_out(&self, now: Instant) {
        self.hand_outs().push(now);
        self.touched.store(true, Ordering::Relaxed);
    }

    /// A session opened on the match: it takes the place of the oldest hand-out, if any.
    pub fn session_opened(&self) {
        let mut h = self.hand_outs();
        if !h.is_empty() {
            h.remove(0);
        }
    }
}

fn open_hosted(map: &BTreeMap<String, Arc<MatchEntry>>, host: IpAddr) -> usize {
    map.values()
        .filter(|m| m.host == Some(host) && !m.claimed.load(Ordering::Relaxed))
        .count()
}

/// All live matches, in id order.
#[derive(Default)]
pub struct Registry {
    matches: Mutex<BTreeMap<String, Arc<MatchEntry>>>,
}

impl Registry {
    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, Arc<MatchEntry>>> {
        // Held only for map operations that cannot panic half-way.
        self.matches.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Number of live matches.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether there are no matches.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Insert a match built by `make(id, code)`, with a fresh id and code. `None` when the server
    /// already runs [`crate::config::MAX_MATCHES`].
    pub fn insert_with(
        &self,
        make: impl FnOnce(String, String) -> MatchEntry,
    ) -> Option<Arc<MatchEntry>> {
        self.insert_hosted(None, make).ok()
    }

    /// As [`Self::insert_with`]; with `host_cap = Some((host, cap))` (`cap > 0`), also refused when
    /// `host` already has `cap` open matches ([`Self::open_hosted_by`]), checked under the same
    /// lock as the insert.
    ///
    /// # Errors
    /// [`InsertRefused`]: the server is full, or the host is at its cap.
    pub fn insert_hosted(
        &self,
        host_cap: Option<(IpAddr, u32)>,
        make: impl FnOnce(String, String) -> MatchEntry,
    ) -> Result<Arc<MatchEntry>, InsertRefused> {
        let mut map = self.lock();
        if map.len() >= crate::config::MAX_MATCHES {
            return Err(InsertRefused::Full);
        }
        if let Some((host, cap)) = host_cap
            && cap > 0
            && open_hosted(&map, host) >= cap as usize
        {
            return Err(InsertRefused::HostCap);
        }
        let (id, code) = loop {
            let id: String = random_bytes::<8>()
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            let code: String = random_bytes::<CODE_LEN>()
                .iter()
                .map(|b| char::from(CODE_ALPHABET[usize::from(b & 31)]))
                .collect();
            if !map.contains_key(&id) && !map.values().any(|m| m.code == code) {
                break (id, code);
            }
        };
        let entry = Arc::new(make(id.clone(), code));
        map.insert(id, entry.clone());
        Ok(entry)
    }

    /// Matches `host` created that no other client has opened a session on.
    pub fn open_hosted_by(&self, host: IpAddr) -> usize {
        open_hosted(&self.lock(), host)
    }

    /// Look a match up by id or by join code (case-insensitive).
    pub fn get(&self, key: &str) -> Option<Arc<MatchEntry>> {
        let map = self.lock();
        if let Some(m) = map.get(key) {
            return Some(m.clone());
        }
        let upper = key.to_ascii_uppercase();
        map.values().find(|m| m.code == upper).cloned()
    }

    /// Remove a match (its task has ended).
    pub fn remove(&self, id: &str) {
        self.lock().remove(id);
    }

    /// The lobby: every public match, in id order.
    pub fn list(&self) -> Vec<MatchSummary> {
        self.lock()
            .values()
            .filter(|m| !m.private)
            .map(|m| m.summary())
            .collect()
    }

    /// Quick play's choice: the public match (on `surface`, if given) with the most claimed
    /// slots ([`MatchEntry::claimed_slots`]) that still has a free one and is not closing; of
    /// equals, the oldest. `None` if there is none.
    pub fn fullest_open(
        &self,
        surface: Option<SurfaceKind>,
        now: Instant,
    ) -> Option<Arc<MatchEntry>> {
        self.lock()
            .values()
            .filter(|m| !m.private && !m.closing.load(Ordering::Relaxed))
            .filter(|m| surface.is_none_or(|s| m.config.surface == s))
            .map(|m| (m.claimed_slots(now), m))
            .filter(|(claimed, m)| *claimed < u32::from(m.max_players))
            .max_by(|(a, m), (b, n)| a.cmp(b).then(n.created.cmp(&m.created)))
            .map(|(_, m)| m.clone())
    }

    /// Every match's command sender (to broadcast shutdown).
    pub fn senders(&self) -> Vec<mpsc::Sender<Command>> {
        self.lock().values().map(|m| m.tx.clone()).collect()
    }
}
