//! [`ReplayIndex`]: what `GET /api/replays` lists, kept in memory. Built on start by a scan of
//! the data directory (which never rewrites a file: one without its end frame is listed as
//! interrupted); a match registers its replay when it starts ([`ReplayIndex::begin`]: not
//! listed, never removed while written) and lists it when it ends. Retention keeps at most
//! `keep` files and `max_bytes` of them, removing the oldest listed ones first.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use kappa_sim::World;
use kappa_sim::config::TICKS_PER_SECOND;
use kappa_sim::replay::{Replay, parse_prefix};
use tracing::{info, warn};

use super::{
    PlayerResult, ReplayMeta, Status, meta_path, replay_path, rfc3339, unix_seconds, valid_id,
};

/// The longest file without a sidecar (an interrupted one) whose scores the listing takes
/// from a re-run: 30 minutes of match (measured with `kappa-sim replay`, release build: a
/// 10-minute match of 4 bots re-runs in 0.12–0.22 s, of 8 bots in 0.3 s; only files a crash
/// left, or whose sidecar is gone, pay it, once, when the index is built).
pub const MAX_RESCORE_TICKS: u64 = 30 * 60 * TICKS_PER_SECOND as u64;

/// Default of `--replay-keep`.
pub const DEFAULT_REPLAY_KEEP: usize = 200;
/// Default of `--replay-max-bytes` (256 MiB).
pub const DEFAULT_REPLAY_MAX_BYTES: u64 = 256 << 20;

/// The retention bounds.
#[derive(Clone, Copy, Debug)]
pub struct Retention {
    /// Most listed files kept.
    pub keep: usize,
    /// Most bytes of listed files kept.
    pub max_bytes: u64,
}

impl Default for Retention {
    fn default() -> Self {
        Self {
            keep: DEFAULT_REPLAY_KEEP,
            max_bytes: DEFAULT_REPLAY_MAX_BYTES,
        }
    }
}

#[derive(Default)]
struct Inner {
    /// Listed replays by id.
    listed: BTreeMap<String, ReplayMeta>,
    /// Replays being written (not listed, never removed).
    writing: BTreeSet<String>,
}

/// The replays of one data directory.
pub struct ReplayIndex {
    dir: PathBuf,
    retention: Retention,
    inner: Mutex<Inner>,
}

impl ReplayIndex {
    /// An index of `dir` (created if missing), filled by a scan of its `*.kreplay` files;
    /// retention applied. Files that are not replays of this build are skipped with a warning
    /// (and left alone).
    #[must_use]
    pub fn open(dir: &Path, retention: Retention) -> Self {
        let index = Self {
            dir: dir.to_owned(),
            retention,
            inner: Mutex::new(Inner::default()),
        };
        if let Err(e) = std::fs::create_dir_all(dir) {
            warn!(dir = %dir.display(), error = %e, "replay directory not created");
        }
        let mut found = 0;
        let mut interrupted = 0;
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                let name = e.file_name();
                let Some(id) = name.to_str().and_then(|n| n.strip_suffix(".kreplay")) else {
                    continue;
                };
                if !valid_id(id) {
                    continue;
                }
                if let Some(meta) = index.read_meta(id) {
                    found += 1;
                    interrupted += usize::from(meta.status == Status::Interrupted);
                    index.lock().listed.insert(id.to_owned(), meta);
                }
            }
        }
        info!(dir = %dir.display(), replays = found, interrupted, "replay index scanned");
        index.retain();
        index
    }

    /// The directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        // Never poisoned: no code panics while holding it.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The entry of file `<id>.kreplay`: its sidecar if the file is complete and has one, else
    /// derived from the file. `None` (with a warning) if it is not a readable replay.
    fn read_meta(&self, id: &str) -> Option<ReplayMeta> {
        let path = replay_path(&self.dir, id);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) => {
                warn!(path = %path.display(), error = %e, "replay unreadable");
                return None;
            }
        };
        let (replay, _) = match parse_prefix(&bytes) {
            Ok(r) => r,
            Err(e) => {
                warn!(path = %path.display(), error = %e, "not a replay of this build: not listed");
                return None;
            }
        };
        let size = bytes.len() as u64;
        if replay.complete
            && let Some(mut meta) = std::fs::read(meta_path(&self.dir, id))
                .ok()
                .and_then(|b| serde_json::from_slice::<ReplayMeta>(&b).ok())
                .filter(|m| m.id == id)
        {
            meta.size = size;
            return Some(meta);
        }
        let ended_at = std::fs::metadata(&path)
            .and_then(|m| m.modified())
            .map_or(0, unix_seconds);
        let rerun = rescore(&replay, &path);
        let players = replay
            .roster()
            .into_iter()
            .map(|(p, name)| PlayerResult {
                name: name.map_or_else(|| format!("player {}", p.get() + 1), str::to_owned),
                score: rerun.as_ref().and_then(|w| w.player(p)).map(|v| v.score),
            })
            .collect();
        Some(ReplayMeta {
            id: id.to_owned(),
            surface: replay.config.surface.to_string(),
            pvp: replay.config.pvp,
            status: if replay.complete {
                Status::Complete
            } else {
                Status::Interrupted
            },
            players,
            ticks: replay.ticks,
            duration_s: replay.ticks as f64 / f64::from(TICKS_PER_SECOND),
            rounds: rerun.as_ref().map(|w| w.round().number),
            hash: format!("{:016x}", replay.hashes.last().map_or(0, |h| h.1)),
            size,
            ended_at,
            date: rfc3339(ended_at),
        })
    }

    /// A match starts writing `<id>.kreplay`: not listed (nor removed) until [`Self::end`].
    pub fn begin(&self, id: &str) {
        let mut g = self.lock();
        g.listed.remove(id);
        g.writing.insert(id.to_owned());
    }

    /// The match's file is finished: list `meta` (write its sidecar) if the writer completed
    /// it, else (`None`: the writer failed) whatever the file holds, as the scan would. Then
    /// apply retention. Blocking file I/O: call from a blocking context.
    pub fn end(&self, id: &str, meta: Option<ReplayMeta>) {
        let meta = match meta {
            Some(m) => {
                match serde_json::to_vec(&m) {
                    Ok(json) => {
                        let tmp = self.dir.join(format!("{id}.meta.json.tmp"));
                        let written = std::fs::write(&tmp, json)
                            .and_then(|()| std::fs::rename(&tmp, meta_path(&self.dir, id)));
                        if let Err(e) = written {
                            warn!(match_id = %id, error = %e, "replay sidecar not written");
                        }
                    }
                    Err(e) => warn!(match_id = %id, error = %e, "replay sidecar not encoded"),
                }
                Some(m)
            }
            None => self.read_meta(id),
        };
        {
            let mut g = self.lock();
            g.writing.remove(id);
            if let Some(m) = meta {
                g.listed.insert(id.to_owned(), m);
            }
        }
        self.retain();
    }

    /// Remove the oldest listed files (and sidecars) beyond the retention bounds.
    fn retain(&self) {
        let doomed: Vec<String> = {
            let mut g = self.lock();
            let mut by_age: Vec<(u64, String, u64)> = g
                .listed
                .values()
                .map(|m| (m.ended_at, m.id.clone(), m.size))
                .collect();
            by_age.sort();
            let mut count = by_age.len();
            let mut bytes: u64 = by_age.iter().map(|e| e.2).sum();
            let mut doomed = Vec::new();
            for (_, id, size) in by_age {
                if count <= self.retention.keep && bytes <= self.retention.max_bytes {
                    break;
                }
                count -= 1;
                bytes -= size;
                g.listed.remove(&id);
                doomed.push(id);
            }
            doomed
        };
        for id in doomed {
            let path = replay_path(&self.dir, &id);
            match std::fs::remove_file(&path) {
                Ok(()) => info!(path = %path.display(), "replay removed (retention)"),
                Err(e) => warn!(path = %path.display(), error = %e, "replay not removed"),
            }
            let _ = std::fs::remove_file(meta_path(&self.dir, &id));
        }
    }

    /// Listed replays, newest first: page `page` (from 0) of `limit`, and the total.
    #[must_use]
    pub fn page(&self, page: usize, limit: usize) -> (Vec<ReplayMeta>, usize) {
        let g = self.lock();
        let mut all: Vec<&ReplayMeta> = g.listed.values().collect();
        all.sort_by(|a, b| b.ended_at.cmp(&a.ended_at).then_with(|| a.id.cmp(&b.id)));
        let total = all.len();
        let items = all
            .into_iter()
            .skip(page.saturating_mul(limit))
            .take(limit)
            .cloned()
            .collect();
        (items, total)
    }

    /// A listed replay's entry and path (`None`: not listed, or still being written).
    #[must_use]
    pub fn get(&self, id: &str) -> Option<(ReplayMeta, PathBuf)> {
        let g = self.lock();
        g.listed
            .get(id)
            .map(|m| (m.clone(), replay_path(&self.dir, id)))
    }

    /// Whether `id` is being written.
    #[must_use]
    pub fn is_writing(&self, id: &str) -> bool {
        self.lock().writing.contains(id)
    }
}

/// The world at the end of `replay`'s re-run, for the scores and rounds of a file without a
/// sidecar; `None` (no scores) past [`MAX_RESCORE_TICKS`] or if it does not re-run to its
/// recorded hashes (logged).
fn rescore(replay: &Replay, path: &Path) -> Option<World> {
    if replay.ticks > MAX_RESCORE_TICKS {
        return None;
    }
    replay
        .play()
        .inspect_err(
            |e| warn!(path = %path.display(), error = %e, "replay does not re-run: no scores"),
        )
        .ok()
}
