//! A spectator's live log as bytes ("KLIVELOG", written by the client's
//! `client/src/replay/live-log.ts`, whose header comment is the format's home) and its
//! re-simulation in a revealed-key world.
//!
//! - [`LiveLog`]: the config, the ticks covered (`to`), the input records, the draw keys with
//!   the ticks that drew them and the server's state hashes; [`LiveLog::to_bytes`] writes the
//!   client's bytes (tests and golden vectors), [`parse`] reads them (never panics; the fuzz
//!   target `live_log` of `fuzz/`), checking that the log is in order.
//! - [`LiveLog::play`]: the re-simulation driver: a [`Playback`] started without a seed
//!   ([`Playback::start_revealed`]) that reveals every key before the tick that drew it, checking
//!   every logged hash. [`LiveLog::replay`] is the log as a seedless [`Replay`] (records, `to`
//!   as its ticks, hashes), the form the viewer's engine re-runs.
//!
//! A log cut at any `to` is a whole log: records and keys have tick < `to`, hashes tick ≤ `to`.

use core::fmt;

use kappa_geom::SurfaceKind;

use crate::bytes::{Reader, Truncated};
use crate::config::{MAX_LIVES, MAX_PLAYERS, MatchConfig};
use crate::input::{Buttons, PlayerId};
use crate::integrate::Integrator;
use crate::playback::Playback;
use crate::replay::{
    Action, MAX_REPLAY_TICKS, OP_BUTTONS, OP_JOIN, OP_LEAVE, Record, Replay, config_flags, flags_of,
};
use crate::rng::{KeyId, KeyKind, NeedsKey, RevealedKey};
use crate::world::{ConfigError, World};

/// The first 8 bytes.
pub const MAGIC: [u8; 8] = *b"KLIVELOG";
/// The version written and read.
pub const VERSION: u16 = 1;
/// Magic, version, config (12 bytes) and `to`.
const HEADER_BYTES: usize = 8 + 2 + 12 + 4;

/// The smallest record, key and hash entry.
const MIN_RECORD: usize = 5;
const KEY_BYTES: usize = 41;
const HASH_BYTES: usize = 12;

/// A spectator's log of a live match up to tick `to` (see the module map).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LiveLog {
    /// The match options.
    pub config: MatchConfig,
    /// Ticks covered: a re-simulation can step ticks `0..to`.
    pub to: u64,
    /// The input changes, tick order, each tick < `to`.
    pub records: Vec<Record>,
    /// The draw keys with the ticks that drew them, tick order, each tick < `to`.
    pub keys: Vec<RevealedKey>,
    /// `(tick, World::state_hash)` after that many steps, ascending, each tick ≤ `to`.
    pub hashes: Vec<(u64, u64)>,
}

/// Why bytes are not a live log (the byte offset where it was noticed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LiveLogError {
    /// Not "KLIVELOG".
    BadMagic,
    /// A version this code does not read.
    UnsupportedVersion(u16),
    /// The bytes end inside the header or an entry.
    Truncated {
        /// Where.
        offset: usize,
    },
    /// A value out of its range (surface, flags, lives, integrator, op, slot, buttons, key
    /// kind, a tick past `to`).
    BadField {
        /// Where.
        offset: usize,
        /// Which.
        field: &'static str,
    },
    /// Ticks out of order (records, keys non-decreasing; hashes ascending).
    OutOfOrder {
        /// Where.
        offset: usize,
    },
    /// Bytes after the hashes.
    Trailing {
        /// Where they start.
        offset: usize,
    },
}

impl fmt::Display for LiveLogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadMagic => f.write_str("not a live log (magic is not KLIVELOG)"),
            Self::UnsupportedVersion(v) => write!(f, "live log version {v} (this reads {VERSION})"),
            Self::Truncated { offset } => write!(f, "live log truncated at byte {offset}"),
            Self::BadField { offset, field } => write!(f, "live log: bad {field} at byte {offset}"),
            Self::OutOfOrder { offset } => {
                write!(f, "live log: tick out of order at byte {offset}")
            }
            Self::Trailing { offset } => write!(f, "live log: trailing bytes from byte {offset}"),
        }
    }
}

impl std::error::Error for LiveLogError {}

/// Why a re-simulation of a live log stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LivePlayError {
    /// The config makes no world.
    Config(ConfigError),
    /// A draw's key is not in the log.
    NeedsKey(NeedsKey),
    /// The state after `tick` steps differs from the logged hash.
    Diverged {
        /// After this many steps.
        tick: u64,
        /// The server's.
        logged: u64,
        /// The re-run's.
        computed: u64,
    },
}

impl fmt::Display for LivePlayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Config(e) => write!(f, "live log config: {e}"),
            Self::NeedsKey(e) => write!(f, "live log incomplete: {e}"),
            Self::Diverged {
                tick,
                logged,
                computed,
            } => write!(
                f,
                "diverged at tick {tick}: logged {logged:016x}, computed {computed:016x}"
            ),
        }
    }
}

impl std::error::Error for LivePlayError {}

/// A finished re-simulation: the world at `to` and how many logged hashes it matched.
#[derive(Debug)]
pub struct LivePlayed {
    /// The world after `to` steps.
    pub world: World,
    /// Logged hashes compared (all equal).
    pub checks: usize,
}

/// The log's counted sections, on the crate's byte reader.
trait Counted {
    /// A count of entries of at least `min` bytes each: refused if the rest cannot hold them,
    /// so a count never makes the parser allocate more than the input's length.
    fn count(&mut self, min: usize) -> Result<usize, LiveLogError>;
}

impl Counted for Reader<'_> {
    fn count(&mut self, min: usize) -> Result<usize, LiveLogError> {
        let at = self.pos;
        let n = self.u32()? as usize;
        if n.saturating_mul(min) > self.remaining() {
            return Err(LiveLogError::Truncated { offset: at });
        }
        Ok(n)
    }
}

impl From<Truncated> for LiveLogError {
    fn from(t: Truncated) -> Self {
        Self::Truncated { offset: t.offset }
    }
}

fn bad(offset: usize, field: &'static str) -> LiveLogError {
    LiveLogError::BadField { offset, field }
}

fn config(r: &mut Reader<'_>) -> Result<MatchConfig, LiveLogError> {
    let at = r.pos;
    let surface = SurfaceKind::from_code(r.u8()?).ok_or(bad(at, "surface"))?;
    let (pvp, friendly_fire, waves) = flags_of(r.u8()?).ok_or(bad(at + 1, "flags"))?;
    let lives = r.u8()?;
    if !(1..=MAX_LIVES).contains(&lives) {
        return Err(bad(at + 2, "lives"));
    }
    let free_motion = Integrator::from_code(r.u8()?).ok_or(bad(at + 3, "integrator"))?;
    Ok(MatchConfig {
        surface,
        pvp,
        friendly_fire,
        waves,
        lives,
        free_motion,
        round_ticks: r.u32()?,
        score_limit: r.u32()?,
    })
}

/// Parse a live log's bytes. Never panics, whatever the bytes; allocates at most in proportion
/// to their length. `parse(&log.to_bytes())` is `log` for every log in order.
///
/// # Errors
/// A [`LiveLogError`] saying what is wrong and where.
pub fn parse(data: &[u8]) -> Result<LiveLog, LiveLogError> {
    let mut r = Reader { data, pos: 0 };
    if r.bytes(8).map_err(|_| LiveLogError::BadMagic)? != MAGIC {
        return Err(LiveLogError::BadMagic);
    }
    let v = r.bytes(2)?;
    let version = u16::from_le_bytes([v[0], v[1]]);
    if version != VERSION {
        return Err(LiveLogError::UnsupportedVersion(version));
    }
    let config = config(&mut r)?;
    let at = r.pos;
    let to = u64::from(r.u32()?);
    if to > MAX_REPLAY_TICKS {
        return Err(bad(at, "to"));
    }
    let n = r.count(MIN_RECORD)?;
    let mut records = Vec::with_capacity(n);
    let mut last = 0;
    for _ in 0..n {
        let at = r.pos;
        let tick = u64::from(r.u32()?);
        if tick >= to {
            return Err(bad(at, "record tick"));
        }
        if tick < last {
            return Err(LiveLogError::OutOfOrder { offset: at });
        }
        last = tick;
        let op = r.u8()?;
        if op & 0x30 != 0 {
            return Err(bad(at + 4, "op"));
        }
        let p = PlayerId::new(op & 0x0f)
            .filter(|p| p.get() < MAX_PLAYERS)
            .ok_or(bad(at + 4, "slot"))?;
        let action = match op >> 6 {
            OP_JOIN => Action::Join(p),
            OP_LEAVE => Action::Leave(p),
            OP_BUTTONS => {
                let b = r.u8()?;
                Action::Buttons(p, Buttons::from_bits(b).ok_or(bad(at + 5, "buttons"))?)
            }
            _ => return Err(bad(at + 4, "op")),
        };
        records.push(Record { tick, action });
    }
    let n = r.count(KEY_BYTES)?;
    let mut keys = Vec::with_capacity(n);
    let mut last = 0;
    for _ in 0..n {
        let at = r.pos;
        let tick = u64::from(r.u32()?);
        if tick >= to {
            return Err(bad(at, "key tick"));
        }
        if tick < last {
            return Err(LiveLogError::OutOfOrder { offset: at });
        }
        last = tick;
        let kind = KeyKind::from_code(r.u8()?).ok_or(bad(at + 4, "key kind"))?;
        let n = u64::from(r.u32()?);
        let mut key = [0u8; 32];
        key.copy_from_slice(r.bytes(32)?);
        keys.push(RevealedKey {
            tick,
            id: KeyId { kind, n },
            key,
        });
    }
    let n = r.count(HASH_BYTES)?;
    let mut hashes = Vec::with_capacity(n);
    for i in 0..n {
        let at = r.pos;
        let tick = u64::from(r.u32()?);
        if tick > to {
            return Err(bad(at, "hash tick"));
        }
        if i > 0 && hashes.last().is_some_and(|&(t, _)| tick <= t) {
            return Err(LiveLogError::OutOfOrder { offset: at });
        }
        hashes.push((tick, r.u64()?));
    }
    if r.pos != data.len() {
        return Err(LiveLogError::Trailing { offset: r.pos });
    }
    Ok(LiveLog {
        config,
        to,
        records,
        keys,
        hashes,
    })
}

/// A tick as the format's u32 (the parser refuses larger ones; a log that holds one was built
/// wrong, and its bytes would not parse).
fn tick32(t: u64) -> [u8; 4] {
    u32::try_from(t).unwrap_or(u32::MAX).to_le_bytes()
}

impl LiveLog {
    /// Parse (see [`parse`]).
    ///
    /// # Errors
    /// As [`parse`].
    pub fn from_bytes(data: &[u8]) -> Result<Self, LiveLogError> {
        parse(data)
    }

    /// The bytes the client's `LiveLog.toBytes` writes for this log.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let c = &self.config;
        let mut out = Vec::with_capacity(
            HEADER_BYTES + 12 + self.records.len() * 6 + self.keys.len() * KEY_BYTES,
        );
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.push(c.surface.code());
        out.push(config_flags(c));
        out.push(c.lives);
        out.push(c.free_motion.code());
        out.extend_from_slice(&c.round_ticks.to_le_bytes());
        out.extend_from_slice(&c.score_limit.to_le_bytes());
        out.extend_from_slice(&tick32(self.to));
        out.extend_from_slice(&tick32(self.records.len() as u64));
        for r in &self.records {
            out.extend_from_slice(&tick32(r.tick));
            match r.action {
                Action::Join(p) => out.push(OP_JOIN << 6 | p.get()),
                Action::Leave(p) => out.push(OP_LEAVE << 6 | p.get()),
                Action::Buttons(p, b) => {
                    out.push(OP_BUTTONS << 6 | p.get());
                    out.push(b.bits());
                }
            }
        }
        out.extend_from_slice(&tick32(self.keys.len() as u64));
        for k in &self.keys {
            out.extend_from_slice(&tick32(k.tick));
            out.push(k.id.kind.code());
            out.extend_from_slice(&tick32(k.id.n));
            out.extend_from_slice(&k.key);
        }
        out.extend_from_slice(&tick32(self.hashes.len() as u64));
        for &(t, h) in &self.hashes {
            out.extend_from_slice(&tick32(t));
            out.extend_from_slice(&h.to_le_bytes());
        }
        out
    }

    /// The log as a seedless, interrupted [`Replay`] of `to` ticks (seed 0: a revealed-key
    /// world never reads it), to re-run with [`Playback::start_revealed`] and
    /// [`Playback::step_keyed`] over [`LiveLog::keys`].
    #[must_use]
    pub fn replay(&self) -> Replay {
        Replay {
            config: self.config,
            seed: 0,
            ticks: self.to,
            records: self.records.clone(),
            hashes: self.hashes.clone(),
            complete: false,
            names: Vec::new(),
        }
    }

    /// The log a spectator of `replay`'s match would hold at its last tick: its records before
    /// that tick, the keys each step drew (by re-running it seeded) and its check hashes (a
    /// complete replay's final hash, taken after the records past the last step, left out).
    /// For tests and benchmarks of the re-simulation.
    ///
    /// # Errors
    /// A config that makes no world.
    pub fn of_replay(replay: &Replay) -> Result<Self, ConfigError> {
        let mut p = Playback::start(replay)?;
        let mut keys = Vec::new();
        while p.step(replay).is_some() {
            keys.extend_from_slice(p.world().drawn_keys());
        }
        let checks = match (replay.complete, replay.hashes.split_last()) {
            (true, Some((_, rest))) => rest,
            _ => &replay.hashes[..],
        };
        Ok(Self {
            config: replay.config,
            to: replay.ticks,
            records: replay
                .records
                .iter()
                .copied()
                .filter(|r| r.tick < replay.ticks)
                .collect(),
            keys,
            hashes: checks.to_vec(),
        })
    }

    /// The log as it stood at `to` (what a spectator holds then): the records and keys before
    /// `to`, the hashes up to it.
    #[must_use]
    pub fn prefix(&self, to: u64) -> Self {
        Self {
            config: self.config,
            to,
            records: self
                .records
                .iter()
                .copied()
                .filter(|r| r.tick < to)
                .collect(),
            keys: self.keys.iter().copied().filter(|k| k.tick < to).collect(),
            hashes: self.hashes.iter().copied().filter(|h| h.0 <= to).collect(),
        }
    }

    /// Whether `self` is `earlier` with more ticks: the same config, and `earlier`'s records,
    /// keys and hashes are its first ones (what a spectator's next chunks make).
    #[must_use]
    pub fn extends(&self, earlier: &Self) -> bool {
        self.config == earlier.config
            && self.to >= earlier.to
            && self.records.starts_with(&earlier.records)
            && self.keys.starts_with(&earlier.keys)
            && self.hashes.starts_with(&earlier.hashes)
    }

    /// Re-simulate the log from tick 0 with only its keys (never a seed), checking every
    /// logged hash.
    ///
    /// # Errors
    /// [`LivePlayError`]: the first logged hash that differs, a key the log lacks, or a
    /// config that makes no world.
    pub fn play(&self) -> Result<LivePlayed, LivePlayError> {
        let replay = self.replay();
        let mut p = Playback::start_revealed(self.config).map_err(LivePlayError::Config)?;
        let mut next = 0;
        let mut checks = 0;
        loop {
            let tick = p.world().tick();
            if let Some(f) = p.world().fault() {
                return Err(LivePlayError::NeedsKey(f));
            }
            while let Some(&(t, logged)) = self.hashes.get(next).filter(|h| h.0 <= tick) {
                next += 1;
                let computed = p.world().state_hash();
                if t == tick && computed != logged {
                    return Err(LivePlayError::Diverged {
                        tick,
                        logged,
                        computed,
                    });
                }
                checks += 1;
            }
            if p.step_keyed(&replay, &self.keys).is_none() {
                break;
            }
        }
        if let Some(f) = p.world().fault() {
            return Err(LivePlayError::NeedsKey(f));
        }
        Ok(LivePlayed {
            world: p.into_world(),
            checks,
        })
    }
}

#[cfg(test)]
#[path = "livelog_tests.rs"]
mod tests;
