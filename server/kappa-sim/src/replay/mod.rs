//! Replays: the match config, the seed, every player's per-tick inputs (with joins and leaves)
//! and a state hash about once a second, in the append-only binary format of `REPLAY.md`
//! (version 4: a header, then frames, each checksummed, the last one an end frame when the
//! match ended normally; the players' display names ride with their joins). A file cut
//! anywhere parses up to its last complete frame, as an interrupted replay, names and all.
//!
//! ## Layout
//! - this file: the constants, [`Action`], [`Record`], [`Replay`] and its re-run
//!   ([`Replay::play`], which checks every recorded hash).
//! - `error`: [`ReplayError`] (with [`Field`], [`Inconsistency`]) and [`PlayError`].
//! - `codec`: the bytes: [`parse`] / [`parse_prefix`] (never panic; the fuzz entry point) and
//!   the frame encoder shared by [`Replay::to_bytes`] and the [`Recorder`]'s stream.
//! - `recorder`: [`Recorder`], which drives a world, records it and yields the bytes to append
//!   to the file as the match runs ([`Recorder::take_bytes`]).
//! - `names`: [`PlayerName`] (a name record), [`MAX_NAME_BYTES`], the name rule and who was
//!   called what when ([`Replay::name_at`], [`Replay::roster`]).

mod codec;
mod error;
mod names;
mod recorder;

pub use codec::parse_prefix;
pub(crate) use codec::{OP_BUTTONS, OP_JOIN, OP_LEAVE, config_flags, flags_of};
pub use error::{Field, Inconsistency, PlayError, ReplayError};
pub use names::{MAX_NAME_BYTES, PlayerName, clean_name};
pub use recorder::Recorder;

use crate::config::MatchConfig;
use crate::event::Event;
use crate::input::{Buttons, PlayerId};
use crate::world::{ConfigError, World};

/// The file's first 8 bytes.
pub const MAGIC: [u8; 8] = *b"KSREPLAY";
/// The format version this code writes. Version 4 (this one) adds name records to version 3's
/// frames with state hashes (a crash loses at most a frame); version 3 files (no names, same
/// rules) are still read ([`OLDEST_READ_VERSION`]); version 2 (one block written at the
/// match's end, same rules) and version 1 (before rounds) are refused
/// ([`ReplayError::UnsupportedVersion`]).
pub const FORMAT_VERSION: u16 = 4;
/// The oldest format version this code reads: 3 (frames without name records).
pub const OLDEST_READ_VERSION: u16 = 3;
/// The longest replay accepted, in ticks (24 h at 60 Hz): a bound on the work a file can ask
/// for.
pub const MAX_REPLAY_TICKS: u64 = 24 * 60 * 60 * 60;
/// Header size: magic 8, version 2, surface 1, flags 1, lives 1, integrator 1, seed 8, round
/// time limit 4, round score limit 4, and the XXH3-64 of those 30 bytes, 8.
pub const HEADER_BYTES: usize = 38;
/// A checksum's size (XXH3-64): after the header and after every frame.
pub const CHECKSUM_BYTES: usize = 8;
/// The largest frame content accepted (a second of 16 players changing every input every tick
/// is under 6 kB).
pub const MAX_FRAME_BYTES: u32 = 1 << 20;
/// The [`Recorder`] closes a check frame every this many ticks (one second at 60 Hz).
pub const FRAME_TICKS: u64 = 60;
/// Frame kind: the records since the last frame and the state hash after `tick` steps.
pub const FRAME_CHECK: u8 = 1;
/// Frame kind: the last records and the final state hash; the match ended normally.
pub const FRAME_END: u8 = 2;

/// What a record does, applied before the step of its tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Action {
    /// The player joins.
    Join(PlayerId),
    /// The player leaves.
    Leave(PlayerId),
    /// From this tick on the player holds these buttons (until the next such record).
    Buttons(PlayerId, Buttons),
}

/// One change of the inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Record {
    /// The tick before whose step it applies (`ticks` itself: after the last step).
    pub tick: u64,
    /// The change.
    pub action: Action,
}

/// A recorded match, whole or interrupted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Replay {
    /// The match options.
    pub config: MatchConfig,
    /// The PRNG seed.
    pub seed: u64,
    /// How many ticks were stepped (an interrupted replay: up to its last complete frame).
    pub ticks: u64,
    /// The input changes, in order (ticks non-decreasing).
    pub records: Vec<Record>,
    /// `(tick, World::state_hash)` checks, ascending: after that many steps and before the
    /// records of that tick, except the last one of a complete replay, which is the final hash
    /// (after every record).
    pub hashes: Vec<(u64, u64)>,
    /// The match ended normally (the file has its end frame); `false`: interrupted.
    pub complete: bool,
    /// The players' display names, in file order (each from its tick on; the recorder writes
    /// one with every join). Empty for a version 3 file.
    pub names: Vec<PlayerName>,
}

/// Parse a replay file, complete or interrupted (up to its last complete frame; a torn last
/// frame is left out). Never panics, whatever the bytes; allocates at most in proportion to
/// the input's length. For consistent replays, `parse(b)?.to_bytes()` is `b` without its torn
/// tail. This is the fuzz target.
///
/// # Errors
/// A [`ReplayError`] saying what is wrong and where.
pub fn parse(data: &[u8]) -> Result<Replay, ReplayError> {
    parse_prefix(data).map(|(r, _)| r)
}

impl Replay {
    /// Parse (see [`parse`]).
    ///
    /// # Errors
    /// As [`parse`].
    pub fn from_bytes(data: &[u8]) -> Result<Self, ReplayError> {
        parse(data)
    }

    /// The file bytes (`REPLAY.md`): the header, a check frame per entry of `hashes` (the last
    /// entry of a complete replay is its end frame) holding the records before its tick. An
    /// interrupted replay's records at or after its `ticks` are not written (a parsed one has
    /// none); a complete one without hashes gets an end frame with hash 0, which
    /// [`Replay::play`] will report; [`Replay::rehash`] fills in the true ones.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        codec::encode(self)
    }

    /// Replace `hashes` by those a [`Recorder`] would have written (every [`FRAME_TICKS`]
    /// and the final one) and mark the replay complete: for hand-built replays.
    ///
    /// # Errors
    /// [`ConfigError`] for an invalid config.
    pub fn rehash(&mut self) -> Result<(), ConfigError> {
        let mut plain = Self {
            hashes: Vec::new(),
            complete: false,
            records: core::mem::take(&mut self.records),
            names: Vec::new(),
            ..*self
        };
        let mut hashes = Vec::new();
        let world = plain.play_with(|w, _| {
            if w.tick().is_multiple_of(FRAME_TICKS) {
                hashes.push((w.tick(), w.state_hash()));
            }
        });
        self.records = core::mem::take(&mut plain.records);
        let world = match world {
            Ok(w) => w,
            Err(PlayError::Config(e)) => return Err(e),
            Err(PlayError::Diverged { .. }) => unreachable!("no hashes to differ from"),
        };
        hashes.push((self.ticks, world.state_hash()));
        self.hashes = hashes;
        self.complete = true;
        Ok(())
    }

    /// Re-run the match, check every recorded hash, and return the final world (of an
    /// interrupted replay: at its last frame).
    ///
    /// # Errors
    /// [`PlayError::Diverged`] at the first hash that differs; [`PlayError::Config`] for a
    /// hand-built replay with an invalid config.
    pub fn play(&self) -> Result<World, PlayError> {
        self.play_with(|_, _| {})
    }

    /// [`Replay::play`], calling `on_step` with the world and the events after every step.
    ///
    /// # Errors
    /// As [`Replay::play`].
    pub fn play_with(&self, mut on_step: impl FnMut(&World, &[Event])) -> Result<World, PlayError> {
        let mut playback = crate::playback::Playback::start(self)?;
        let (checks, final_hash) = match (self.complete, self.hashes.split_last()) {
            (true, Some((last, rest))) => (rest, Some(last.1)),
            _ => (&self.hashes[..], None),
        };
        let mut next_check = 0;
        let mut check = |world: &World| -> Result<(), PlayError> {
            let tick = world.tick();
            while let Some(&(t, recorded)) = checks.get(next_check).filter(|c| c.0 <= tick) {
                next_check += 1;
                let computed = world.state_hash();
                if t == tick && computed != recorded {
                    return Err(PlayError::Diverged {
                        tick,
                        recorded,
                        computed,
                    });
                }
            }
            Ok(())
        };
        loop {
            check(playback.world())?;
            if playback.step(self).is_none() {
                break;
            }
            let world = playback.world();
            on_step(world, world.events());
        }
        let world = playback.into_world();
        if let Some(recorded) = final_hash {
            let computed = world.state_hash();
            if computed != recorded {
                return Err(PlayError::Diverged {
                    tick: self.ticks,
                    recorded,
                    computed,
                });
            }
        }
        Ok(world)
    }
}
