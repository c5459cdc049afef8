//! Replays: the match config, the seed and every player's per-tick inputs (with joins and
//! leaves), in the compact binary format of `REPLAY.md`, a [`Recorder`] that drives a world and
//! records it, and a parser that never panics ([`parse`], the fuzz entry point).

use core::fmt;

use kappa_geom::SurfaceKind;
use xxhash_rust::xxh3::xxh3_64;

use crate::config::{MAX_LIVES, MAX_PLAYERS, MatchConfig};
use crate::entity::EntityId;
use crate::event::Event;
use crate::input::{Buttons, Input, PlayerId};
use crate::integrate::Integrator;
use crate::world::{ConfigError, PlayerError, World};

/// The file's first 8 bytes.
pub const MAGIC: [u8; 8] = *b"KSREPLAY";
/// The format version this code writes and reads. Version 2 added the PvP round limits to the
/// header and came with the round rules; version 1 files were recorded under the rules before
/// rounds and cannot be re-run identically, so they are refused
/// ([`ReplayError::UnsupportedVersion`]).
pub const FORMAT_VERSION: u16 = 2;
/// The longest replay accepted, in ticks (24 h at 60 Hz): a bound on the work a file can ask
/// for.
pub const MAX_REPLAY_TICKS: u64 = 24 * 60 * 60 * 60;
/// Header size: magic 8, version 2, surface 1, flags 1, lives 1, integrator 1, seed 8, round
/// time limit 4, round score limit 4.
pub const HEADER_BYTES: usize = 30;
/// Trailer size: the XXH3-64 checksum of everything before it.
pub const CHECKSUM_BYTES: usize = 8;
/// The smallest record: one tick-delta byte and one op byte.
const MIN_RECORD_BYTES: usize = 2;

const FLAG_PVP: u8 = 1;
const FLAG_FRIENDLY_FIRE: u8 = 2;
const FLAG_WAVES: u8 = 4;

const OP_JOIN: u8 = 0;
const OP_LEAVE: u8 = 1;
const OP_BUTTONS: u8 = 2;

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

/// A whole recorded match.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Replay {
    /// The match options.
    pub config: MatchConfig,
    /// The PRNG seed.
    pub seed: u64,
    /// How many ticks were stepped.
    pub ticks: u64,
    /// The input changes, in order (ticks non-decreasing).
    pub records: Vec<Record>,
}

/// A header field or record part, for [`ReplayError::BadField`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// Surface code (0 torus, 1 elliptic, 2 genus2).
    Surface,
    /// Flag byte (undefined bits set).
    Flags,
    /// Lives (outside `1..=MAX_LIVES`).
    Lives,
    /// Integrator code (0…3).
    Integrator,
    /// Tick count (over [`MAX_REPLAY_TICKS`]).
    Ticks,
    /// Record count (more than three per player and tick).
    RecordCount,
    /// A varint (over 10 bytes, over 64 bits, or not in its shortest form).
    Varint,
    /// A record's op (unknown kind).
    Op,
    /// A record's player (not below `MAX_PLAYERS`).
    Player,
    /// A record's buttons (undefined bits set).
    Buttons,
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Surface => "surface code",
            Self::Flags => "flag byte",
            Self::Lives => "lives",
            Self::Integrator => "integrator code",
            Self::Ticks => "tick count",
            Self::RecordCount => "record count",
            Self::Varint => "varint",
            Self::Op => "record op",
            Self::Player => "player id",
            Self::Buttons => "buttons",
        })
    }
}

/// A record that does not fit the match so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inconsistency {
    /// Its tick is past the replay's tick count.
    AfterEnd,
    /// A join of a player already in the match.
    JoinTwice,
    /// A leave or buttons of a player not in the match.
    AbsentPlayer,
}

impl fmt::Display for Inconsistency {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::AfterEnd => "record after the last tick",
            Self::JoinTwice => "join of a player already in the match",
            Self::AbsentPlayer => "input or leave of a player not in the match",
        })
    }
}

/// Why bytes are not a valid replay. Offsets are byte offsets into the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayError {
    /// The input does not start with [`MAGIC`]: not a replay file.
    NotAReplay,
    /// A replay of a format version this code does not read.
    UnsupportedVersion(u16),
    /// The input ends in the middle of the item at `offset`.
    Truncated {
        /// Where the incomplete item starts.
        offset: usize,
    },
    /// A value out of range.
    BadField {
        /// Where it starts.
        offset: usize,
        /// Which field.
        field: Field,
    },
    /// Record number `index` does not fit the match.
    Inconsistent {
        /// Where the record starts.
        offset: usize,
        /// Its index.
        index: usize,
        /// How.
        what: Inconsistency,
    },
    /// Bytes after the checksum.
    TrailingBytes {
        /// Where the extra bytes start.
        offset: usize,
    },
    /// The checksum does not match: the file is corrupt.
    Checksum {
        /// As stored.
        stored: u64,
        /// As computed.
        computed: u64,
    },
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotAReplay => write!(f, "not a kappa-sim replay (bad magic)"),
            Self::UnsupportedVersion(v) if *v < FORMAT_VERSION => write!(
                f,
                "replay format version {v} was recorded under older game rules (before rounds) \
                 and cannot be re-run identically by this build (it reads version {FORMAT_VERSION})"
            ),
            Self::UnsupportedVersion(v) => write!(
                f,
                "unsupported replay format version {v} (this build reads {FORMAT_VERSION})"
            ),
            Self::Truncated { offset } => write!(f, "replay truncated at byte {offset}"),
            Self::BadField { offset, field } => write!(f, "bad {field} at byte {offset}"),
            Self::Inconsistent {
                offset,
                index,
                what,
            } => write!(f, "record {index} at byte {offset}: {what}"),
            Self::TrailingBytes { offset } => {
                write!(f, "unexpected bytes after the checksum at byte {offset}")
            }
            Self::Checksum { stored, computed } => write!(
                f,
                "checksum mismatch (stored {stored:016x}, computed {computed:016x}): corrupt file"
            ),
        }
    }
}

impl std::error::Error for ReplayError {}

/// Little-endian and LEB128 helpers over a byte slice, with typed errors (the only place the
/// format's byte order is spelled).
struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn bytes(&mut self, n: usize) -> Result<&'a [u8], ReplayError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or(ReplayError::Truncated { offset: self.pos })?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8, ReplayError> {
        Ok(self.bytes(1)?[0])
    }

    fn u16(&mut self) -> Result<u16, ReplayError> {
        let b = self.bytes(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self) -> Result<u32, ReplayError> {
        let b = self.bytes(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self) -> Result<u64, ReplayError> {
        let b = self.bytes(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    /// LEB128, at most 10 bytes, no bits past 64.
    fn varint(&mut self) -> Result<u64, ReplayError> {
        let start = self.pos;
        let mut v = 0u64;
        for i in 0..10 {
            let b = self
                .u8()
                .map_err(|_| ReplayError::Truncated { offset: start })?;
            let bits = u64::from(b & 0x7f);
            if i == 9 && b > 1 {
                return Err(ReplayError::BadField {
                    offset: start,
                    field: Field::Varint,
                });
            }
            v |= bits << (7 * i);
            if b & 0x80 == 0 {
                // Canonical only (no trailing zero groups), so each replay has one encoding.
                if i > 0 && b == 0 {
                    return Err(ReplayError::BadField {
                        offset: start,
                        field: Field::Varint,
                    });
                }
                return Ok(v);
            }
        }
        Err(ReplayError::BadField {
            offset: start,
            field: Field::Varint,
        })
    }

    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

/// Parse a replay file. Never panics, whatever the bytes; allocates at most in proportion to
/// the input's length. Accepts exactly the outputs of [`Replay::to_bytes`] for consistent
/// replays (so `parse(b).map(|r| r.to_bytes()) == Ok(b)`). This is the fuzz target.
///
/// # Errors
/// A [`ReplayError`] saying what is wrong and where.
pub fn parse(data: &[u8]) -> Result<Replay, ReplayError> {
    let n = data.len().min(MAGIC.len());
    if data[..n] != MAGIC[..n] {
        return Err(ReplayError::NotAReplay);
    }
    let mut r = Reader { data, pos: 0 };
    r.bytes(MAGIC.len())?;
    let version = r.u16()?;
    if version != FORMAT_VERSION {
        return Err(ReplayError::UnsupportedVersion(version));
    }
    let bad = |offset, field| ReplayError::BadField { offset, field };
    let at = r.pos;
    let surface = SurfaceKind::from_code(r.u8()?).ok_or(bad(at, Field::Surface))?;
    let at = r.pos;
    let flags = r.u8()?;
    if flags & !(FLAG_PVP | FLAG_FRIENDLY_FIRE | FLAG_WAVES) != 0 {
        return Err(bad(at, Field::Flags));
    }
    let at = r.pos;
    let lives = r.u8()?;
    if !(1..=MAX_LIVES).contains(&lives) {
        return Err(bad(at, Field::Lives));
    }
    let at = r.pos;
    let free_motion = Integrator::from_code(r.u8()?).ok_or(bad(at, Field::Integrator))?;
    let seed = r.u64()?;
    let round_ticks = r.u32()?;
    let score_limit = r.u32()?;
    let config = MatchConfig {
        surface,
        pvp: flags & FLAG_PVP != 0,
        friendly_fire: flags & FLAG_FRIENDLY_FIRE != 0,
        lives,
        waves: flags & FLAG_WAVES != 0,
        free_motion,
        round_ticks,
        score_limit,
    };
    let at = r.pos;
    let ticks = r.varint()?;
    if ticks > MAX_REPLAY_TICKS {
        return Err(bad(at, Field::Ticks));
    }
    let at = r.pos;
    let count = r.varint()?;
    // At most a join, a leave and a buttons change per player and tick: more is absurd.
    let most = (ticks + 1) * 3 * u64::from(MAX_PLAYERS);
    if count > most {
        return Err(bad(at, Field::RecordCount));
    }
    // Never allocate more than the bytes left can hold.
    let room = r.remaining().saturating_sub(CHECKSUM_BYTES) / MIN_RECORD_BYTES;
    let count = usize::try_from(count)
        .ok()
        .filter(|&c| c <= room)
        .ok_or(ReplayError::Truncated { offset: at })?;
    let mut records = Vec::with_capacity(count);
    let mut present = [false; MAX_PLAYERS as usize];
    let mut tick = 0u64;
    for index in 0..count {
        let start = r.pos;
        let delta = r.varint()?;
        tick =
            tick.checked_add(delta)
                .filter(|&t| t <= ticks)
                .ok_or(ReplayError::Inconsistent {
                    offset: start,
                    index,
                    what: Inconsistency::AfterEnd,
                })?;
        let at = r.pos;
        let op = r.u8()?;
        let player = PlayerId::new(op & 0x3f).ok_or(bad(at, Field::Player))?;
        let here = &mut present[player.index()];
        let inconsistent = |what| ReplayError::Inconsistent {
            offset: start,
            index,
            what,
        };
        let action = match op >> 6 {
            OP_JOIN => {
                if *here {
                    return Err(inconsistent(Inconsistency::JoinTwice));
                }
                *here = true;
                Action::Join(player)
            }
            OP_LEAVE => {
                if !*here {
                    return Err(inconsistent(Inconsistency::AbsentPlayer));
                }
                *here = false;
                Action::Leave(player)
            }
            OP_BUTTONS => {
                let at = r.pos;
                let b = Buttons::from_bits(r.u8()?).ok_or(bad(at, Field::Buttons))?;
                if !*here {
                    return Err(inconsistent(Inconsistency::AbsentPlayer));
                }
                Action::Buttons(player, b)
            }
            _ => return Err(bad(at, Field::Op)),
        };
        records.push(Record { tick, action });
    }
    let body_end = r.pos;
    let stored = r.u64()?;
    if r.remaining() != 0 {
        return Err(ReplayError::TrailingBytes { offset: r.pos });
    }
    let computed = xxh3_64(&data[..body_end]);
    if stored != computed {
        return Err(ReplayError::Checksum { stored, computed });
    }
    Ok(Replay {
        config,
        seed,
        ticks,
        records,
    })
}

impl Replay {
    /// Parse (see [`parse`]).
    ///
    /// # Errors
    /// As [`parse`].
    pub fn from_bytes(data: &[u8]) -> Result<Self, ReplayError> {
        parse(data)
    }

    /// The file bytes (`REPLAY.md`).
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(HEADER_BYTES + 24 + 3 * self.records.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        let c = &self.config;
        out.push(c.surface.code());
        out.push(
            if c.pvp { FLAG_PVP } else { 0 }
                | if c.friendly_fire {
                    FLAG_FRIENDLY_FIRE
                } else {
                    0
                }
                | if c.waves { FLAG_WAVES } else { 0 },
        );
        out.push(c.lives);
        out.push(c.free_motion.code());
        out.extend_from_slice(&self.seed.to_le_bytes());
        out.extend_from_slice(&c.round_ticks.to_le_bytes());
        out.extend_from_slice(&c.score_limit.to_le_bytes());
        put_varint(&mut out, self.ticks);
        put_varint(&mut out, self.records.len() as u64);
        let mut tick = 0;
        for rec in &self.records {
            put_varint(&mut out, rec.tick.saturating_sub(tick));
            tick = rec.tick;
            match rec.action {
                Action::Join(p) => out.push(OP_JOIN << 6 | p.get()),
                Action::Leave(p) => out.push(OP_LEAVE << 6 | p.get()),
                Action::Buttons(p, b) => {
                    out.push(OP_BUTTONS << 6 | p.get());
                    out.push(b.bits());
                }
            }
        }
        let sum = xxh3_64(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Re-run the match and return the final world.
    ///
    /// # Errors
    /// [`ConfigError`] for a hand-built replay with an invalid config (parsed ones are valid).
    pub fn play(&self) -> Result<World, ConfigError> {
        self.play_with(|_, _| {})
    }

    /// Re-run the match, calling `on_step` with the world and the events after every step.
    ///
    /// # Errors
    /// As [`Replay::play`].
    pub fn play_with(
        &self,
        mut on_step: impl FnMut(&World, &[Event]),
    ) -> Result<World, ConfigError> {
        let mut playback = crate::playback::Playback::start(self)?;
        while playback.step(self).is_some() {
            let world = playback.world();
            on_step(world, world.events());
        }
        Ok(playback.into_world())
    }
}

/// Records a match while driving its world: call its `join`, `leave` and `step` instead of the
/// world's. The server can keep one per live match.
#[derive(Clone, Debug)]
pub struct Recorder {
    replay: Replay,
    held: [Option<Buttons>; MAX_PLAYERS as usize],
}

impl Recorder {
    /// Start recording a fresh world (tick 0, no players, no entities); `None` otherwise,
    /// since a replay starts from the config and seed alone.
    #[must_use]
    pub fn start(world: &World) -> Option<Self> {
        let fresh = world.tick() == 0
            && world.players().next().is_none()
            && world.entities().next().is_none();
        fresh.then(|| Self {
            replay: Replay {
                config: *world.config(),
                seed: world.seed(),
                ticks: 0,
                records: Vec::new(),
            },
            held: [None; MAX_PLAYERS as usize],
        })
    }

    /// [`World::join`], recorded.
    ///
    /// # Errors
    /// As [`World::join`] (nothing is recorded then).
    pub fn join(
        &mut self,
        world: &mut World,
        player: PlayerId,
    ) -> Result<Option<EntityId>, PlayerError> {
        let id = world.join(player)?;
        self.held[player.index()] = Some(Buttons::NONE);
        self.push(world.tick(), Action::Join(player));
        Ok(id)
    }

    /// [`World::leave`], recorded.
    ///
    /// # Errors
    /// As [`World::leave`] (nothing is recorded then).
    pub fn leave(&mut self, world: &mut World, player: PlayerId) -> Result<(), PlayerError> {
        world.leave(player)?;
        self.held[player.index()] = None;
        self.push(world.tick(), Action::Leave(player));
        Ok(())
    }

    /// [`World::step`], recorded: the buttons each present player holds in this tick (by the
    /// world's own rule: the last input for this tick, else none) are stored when they change.
    pub fn step<'w>(&mut self, world: &'w mut World, inputs: &[Input]) -> &'w [Event] {
        let tick = world.tick();
        let mut now = [Buttons::NONE; MAX_PLAYERS as usize];
        for input in inputs {
            if input.tick == tick {
                now[input.player.index()] = input.buttons;
            }
        }
        for (i, (slot, now)) in self.held.iter_mut().zip(now).enumerate() {
            if slot.is_some_and(|held| held != now) {
                *slot = Some(now);
                let p = PlayerId::new(i as u8).expect("index < MAX_PLAYERS");
                self.replay.records.push(Record {
                    tick,
                    action: Action::Buttons(p, now),
                });
            }
        }
        let events = world.step(inputs);
        self.replay.ticks = tick + 1;
        events
    }

    fn push(&mut self, tick: u64, action: Action) {
        self.replay.records.push(Record { tick, action });
    }

    /// The recording so far.
    #[must_use]
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The recording.
    #[must_use]
    pub fn finish(self) -> Replay {
        self.replay
    }
}
