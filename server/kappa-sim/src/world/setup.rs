//! Scenario set-up: placing a ship, a rock or a bullet directly, for tests, benchmarks and
//! scripted scenarios. Not recorded in replays.

use kappa_geom::{Complex, Isometry};

use super::World;
use crate::entity::{EntityId, RockSize};
use crate::input::PlayerId;

impl World {
    /// Put a player's ship at `pose` (reduced first) with body velocity `velocity` and
    /// `invulnerable_ticks`. For tests and scripted scenarios: not recorded in replays.
    /// Returns the ship's id, or `None` if the player has no ship.
    pub fn set_ship_state(
        &mut self,
        player: PlayerId,
        pose: Isometry,
        velocity: Complex,
        invulnerable_ticks: u16,
    ) -> Option<EntityId> {
        let pose = self.reduce(pose, pose);
        let ship = self.ships.iter_mut().find(|s| s.owner == player)?;
        ship.pose = pose;
        ship.vel = velocity;
        ship.invulnerable = invulnerable_ticks;
        Some(ship.id)
    }

    /// Add a rock (reduced first). For tests, benchmarks and scenarios: not recorded in replays.
    pub fn spawn_rock(&mut self, size: RockSize, pose: Isometry, velocity: Complex) -> EntityId {
        self.begin_mutation();
        let pose = self.reduce(pose, pose);
        let rock = self.make_rock(size, pose, velocity);
        self.rocks.push(rock);
        rock.id
    }

    /// Add a bullet of `owner` that may still travel `range` (reduced first); `None` if the
    /// owner is not in the match. For tests, benchmarks and scenarios: not recorded in replays.
    pub fn spawn_bullet(
        &mut self,
        owner: PlayerId,
        pose: Isometry,
        velocity: Complex,
        range: f64,
    ) -> Option<EntityId> {
        self.begin_mutation();
        if !self.has_player(owner) {
            return None;
        }
        let pose = self.reduce(pose, pose);
        let b = self.make_bullet(owner, pose, velocity, range);
        self.bullets.push(b);
        Some(b.id)
    }
}
