//! [`Recorder`]: drives a world (call its `join`, `leave` and `step` instead of the world's),
//! records every input change and the players' names ([`Recorder::join_named`],
//! [`Recorder::rename`]), closes a check frame (the records since the last one and the
//! state hash) every [`FRAME_TICKS`], and yields the file's bytes as they are made
//! ([`Recorder::take_bytes`]), so the file can be appended to as the match runs.

use super::codec::{FrameWriter, put_header};
use super::{Action, FRAME_CHECK, FRAME_END, FRAME_TICKS, PlayerName, Record, Replay, clean_name};
use crate::config::MAX_PLAYERS;
use crate::entity::EntityId;
use crate::event::Event;
use crate::input::{Buttons, Input, PlayerId};
use crate::world::{PlayerError, World};

/// Records a match while driving its world. The server keeps one per live match.
///
/// The bytes [`Recorder::take_bytes`] returns, concatenated from the start, are always a valid
/// (interrupted, then after [`Recorder::end`] complete) replay file, and equal
/// `self.replay().to_bytes()`.
#[derive(Clone, Debug)]
pub struct Recorder {
    replay: Replay,
    held: [Option<Buttons>; MAX_PLAYERS as usize],
    writer: FrameWriter,
    /// Records already in a frame.
    framed: usize,
    /// Names already in a frame.
    names_framed: usize,
    /// Bytes made and not yet taken: the header, then whole frames.
    out: Vec<u8>,
}

impl Recorder {
    /// Start recording a fresh world (tick 0, no players, no entities); `None` otherwise,
    /// since a replay starts from the config and seed alone.
    #[must_use]
    pub fn start(world: &World) -> Option<Self> {
        let fresh = world.tick() == 0
            && world.players().next().is_none()
            && world.entities().next().is_none();
        fresh.then(|| {
            let mut out = Vec::with_capacity(256);
            put_header(&mut out, world.config(), world.seed());
            Self {
                replay: Replay {
                    config: *world.config(),
                    seed: world.seed(),
                    ticks: 0,
                    records: Vec::new(),
                    hashes: Vec::new(),
                    complete: false,
                    names: Vec::new(),
                },
                held: [None; MAX_PLAYERS as usize],
                writer: FrameWriter::default(),
                framed: 0,
                names_framed: 0,
                out,
            }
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

    /// [`World::join`], recorded with the player's display name (cleaned by [`clean_name`]; a
    /// name with nothing left is not recorded), in the same frame as the join, so a file cut
    /// later keeps it.
    ///
    /// # Errors
    /// As [`World::join`] (nothing is recorded then).
    pub fn join_named(
        &mut self,
        world: &mut World,
        player: PlayerId,
        name: &str,
    ) -> Result<Option<EntityId>, PlayerError> {
        let id = self.join(world, player)?;
        self.rename(world, player, name)?;
        Ok(id)
    }

    /// Record that present `player` is called `name` from this tick on (a rejoin under
    /// another name); cleaned as by [`Recorder::join_named`].
    ///
    /// # Errors
    /// [`PlayerError::NotJoined`] for an absent player (nothing is recorded).
    pub fn rename(
        &mut self,
        world: &World,
        player: PlayerId,
        name: &str,
    ) -> Result<(), PlayerError> {
        if self.held[player.index()].is_none() {
            return Err(PlayerError::NotJoined(player));
        }
        if let Some(name) = clean_name(name) {
            self.replay.names.push(PlayerName {
                tick: world.tick(),
                at: self.replay.records.len(),
                player,
                name,
            });
        }
        Ok(())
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
    /// After a step that reaches a multiple of [`FRAME_TICKS`], a check frame is closed (one
    /// [`World::state_hash`] a second).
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
        world.step(inputs);
        let world: &'w World = world;
        self.replay.ticks = tick + 1;
        if self.replay.ticks.is_multiple_of(FRAME_TICKS) && !self.replay.complete {
            self.close(FRAME_CHECK, world.state_hash());
        }
        world.events()
    }

    fn push(&mut self, tick: u64, action: Action) {
        self.replay.records.push(Record { tick, action });
    }

    fn close(&mut self, kind: u8, hash: u64) {
        let ticks = self.replay.ticks;
        self.writer.frame(
            &mut self.out,
            kind,
            ticks,
            hash,
            &self.replay.records[self.framed..],
            self.framed,
            &self.replay.names[self.names_framed..],
        );
        self.framed = self.replay.records.len();
        self.names_framed = self.replay.names.len();
        self.replay.hashes.push((ticks, hash));
    }

    /// The match ended normally: close the end frame (the last records and `world`'s final
    /// state hash; `world` is the recorded one). Later calls do nothing; so do later `step`s'
    /// frames, which a complete replay cannot hold.
    pub fn end(&mut self, world: &World) {
        if !self.replay.complete {
            self.close(FRAME_END, world.state_hash());
            self.replay.complete = true;
        }
    }

    /// The bytes made since the last call (the header, then whole frames): append them to the
    /// file. Empty between frames.
    #[must_use]
    pub fn take_bytes(&mut self) -> Vec<u8> {
        core::mem::take(&mut self.out)
    }

    /// The recording so far (interrupted until [`Recorder::end`]).
    #[must_use]
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// [`Recorder::end`] and the whole recording.
    #[must_use]
    pub fn finish(mut self, world: &World) -> Replay {
        self.end(world);
        self.replay
    }
}
