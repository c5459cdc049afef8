//! Re-running a [`Replay`] one tick at a time: a [`Playback`] is the world, the buttons each
//! player holds and the next record to apply, so a viewer can step, stop, keep a copy (a
//! checkpoint: `Playback` is `Clone`) and go on. [`Replay::play_with`] is a loop over it, so
//! the replay tool and the viewer run the same code.

use crate::config::MAX_PLAYERS;
use crate::event::Event;
use crate::input::{Buttons, Input, PlayerId};
use crate::replay::{Action, Replay};
use crate::world::{ConfigError, World};

/// A replay's re-run, stopped between two steps (see the module map).
#[derive(Clone, Debug)]
pub struct Playback {
    world: World,
    held: [Buttons; MAX_PLAYERS as usize],
    /// Index of the next record of the replay to apply.
    next: usize,
}

impl Playback {
    /// At tick 0 of `replay`, before any record is applied.
    ///
    /// # Errors
    /// If the replay's config cannot make a world.
    pub fn start(replay: &Replay) -> Result<Self, ConfigError> {
        Ok(Self {
            world: World::try_new(replay.config, replay.seed)?,
            held: [Buttons::NONE; MAX_PLAYERS as usize],
            next: 0,
        })
    }

    /// The world as re-run so far.
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The buttons each player slot holds for the next step (after [`Playback::step`]: the
    /// ones its last step used), indexed by slot.
    #[must_use]
    pub fn held(&self) -> &[Buttons; MAX_PLAYERS as usize] {
        &self.held
    }

    /// Whether every tick of `replay` has been stepped.
    #[must_use]
    pub fn at_end(&self, replay: &Replay) -> bool {
        self.world.tick() >= replay.ticks
    }

    /// Apply the records of `replay` up to and including tick `tick` (joins, leaves, buttons).
    /// A hand-built replay may be inconsistent; the world refuses such changes
    /// deterministically, so they are skipped.
    fn apply_until(&mut self, replay: &Replay, tick: u64) {
        while let Some(rec) = replay.records.get(self.next).filter(|r| r.tick <= tick) {
            self.next += 1;
            match rec.action {
                Action::Join(p) => {
                    self.held[p.index()] = Buttons::NONE;
                    let _ = self.world.join(p);
                }
                Action::Leave(p) => {
                    self.held[p.index()] = Buttons::NONE;
                    let _ = self.world.leave(p);
                }
                Action::Buttons(p, b) => self.held[p.index()] = b,
            }
        }
    }

    /// One step of `replay`: apply its records of the current tick, step the world and return
    /// the step's events (joins and leaves first, as [`World::step`] returns them). At the
    /// end of the replay it only applies the records after the last step and returns `None`.
    pub fn step(&mut self, replay: &Replay) -> Option<&[Event]> {
        let tick = self.world.tick();
        self.apply_until(replay, tick);
        if tick >= replay.ticks {
            return None;
        }
        let mut inputs: Vec<Input> = Vec::with_capacity(MAX_PLAYERS as usize);
        for (i, b) in self.held.iter().enumerate() {
            if *b != Buttons::NONE {
                let player = PlayerId::new(i as u8).expect("index < MAX_PLAYERS");
                inputs.push(Input {
                    tick,
                    player,
                    buttons: *b,
                });
            }
        }
        Some(self.world.step(&inputs))
    }

    /// The world after the whole replay (the records after its last step applied).
    #[must_use]
    pub fn into_world(self) -> World {
        self.world
    }
}
