//! Replays on disk: every match's `.kreplay` (format v4, `kappa-sim/REPLAY.md`) is appended to
//! as the match runs, so a crash loses at most about a second of it, and the finished and
//! interrupted ones are listed and served by the HTTP API.
//!
//! - this file: [`ReplayMeta`] (one listing entry), the id check, file names, dates.
//! - `index.rs`: [`ReplayIndex`], the in-memory index (rebuilt by a scan of the data directory
//!   on start), the matches being written (never listed, never removed), retention.
//! - `writer.rs`: [`ReplaySink`], a match's handle to its writer task (bounded queue, append,
//!   `fsync` off the game task's thread).
//! - `api.rs`: `GET /api/replays` and `GET /api/replays/{id}`.
//!
//! A complete file's entry comes from a small sidecar, `<id>.meta.json`, written when its
//! match ends: the final scores and rounds, which the file holds only implicitly (a re-run),
//! so that a start need not re-run every kept replay. An interrupted file (or one without its
//! sidecar) gets its entry from the file itself: surface, ticks, last hash, the players' names
//! (recorded with their joins), its modification time, and the scores and rounds of a re-run
//! to its last frame (up to `MAX_RESCORE_TICKS`).

pub mod api;
mod index;
mod writer;

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

pub use index::{
    DEFAULT_REPLAY_KEEP, DEFAULT_REPLAY_MAX_BYTES, MAX_RESCORE_TICKS, ReplayIndex, Retention,
};
pub use writer::{MAX_PENDING_BYTES, QUEUE_CHUNKS, ReplaySink, SinkError};

/// Whether a replay has its end frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The match ended and the file has its end frame.
    Complete,
    /// The file stops at its last complete frame (the server crashed or its disk failed).
    Interrupted,
}

/// One player of a replay's listing entry.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlayerResult {
    /// The display name (`player N` for a version 3 file, which has no names).
    pub name: String,
    /// The final score (of an interrupted file: at its last frame, by a re-run); `None` for a
    /// player who had left, or a file too long to re-run for the listing.
    pub score: Option<u32>,
}

/// One replay as `GET /api/replays` lists it (and as its sidecar stores it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayMeta {
    /// The match's registry id (also the file name: `<id>.kreplay`).
    pub id: String,
    /// `torus`, `elliptic` or `genus2`.
    pub surface: String,
    /// PvP match.
    pub pvp: bool,
    /// Complete or interrupted.
    pub status: Status,
    /// Players with their final scores.
    pub players: Vec<PlayerResult>,
    /// Ticks recorded (the end, or the last complete frame).
    pub ticks: u64,
    /// `ticks` in seconds.
    pub duration_s: f64,
    /// Rounds played (started); `None` for a file too long to re-run for the listing.
    pub rounds: Option<u32>,
    /// The final (or last recorded) state hash, 16 hex digits.
    pub hash: String,
    /// The file's size in bytes.
    pub size: u64,
    /// When the match ended (or the file was last written), Unix seconds.
    pub ended_at: u64,
    /// `ended_at` as RFC 3339 UTC.
    pub date: String,
}

impl ReplayMeta {
    /// The download name: `kappa-<surface>-<YYYY-MM-DD>-<id>.kreplay`.
    #[must_use]
    pub fn download_name(&self) -> String {
        let day = self.date.get(..10).unwrap_or("0000-00-00");
        format!("kappa-{}-{day}-{}.kreplay", self.surface, self.id)
    }
}

/// Whether `id` can name a replay: 1–64 ASCII letters, digits, `-` or `_` (so it can never
/// be a path: no `/`, `\`, `.` or NUL).
#[must_use]
pub fn valid_id(id: &str) -> bool {
    (1..=64).contains(&id.len())
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

/// `<dir>/<id>.kreplay`.
#[must_use]
pub fn replay_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(format!("{id}.kreplay"))
}

/// `<dir>/<id>.meta.json`.
fn meta_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(format!("{id}.meta.json"))
}

/// Seconds since the Unix epoch of `t` (0 before it).
fn unix_seconds(t: SystemTime) -> u64 {
    t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// RFC 3339 UTC (`2026-12-18T15:30:00Z`) of Unix seconds (the civil-from-days algorithm of
/// H. Hinnant's date library; proleptic Gregorian).
#[must_use]
pub fn rfc3339(secs: u64) -> String {
    let days = i64::try_from(secs / 86_400).unwrap_or(0);
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_that_could_be_paths_are_refused() {
        for bad in [
            "", "..", "../x", "a/b", "a\\b", "a.b", "a\0b", "%2e%2e", " a", "é",
        ] {
            assert!(!valid_id(bad), "{bad:?}");
        }
        assert!(!valid_id(&"a".repeat(65)));
        for good in ["0123456789abcdef", "loop", "test-torus_7"] {
            assert!(valid_id(good), "{good:?}");
        }
    }

    #[test]
    fn dates() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339(1_797_555_723), "2026-12-18T01:02:03Z");
    }
}
