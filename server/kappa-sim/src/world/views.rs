//! Read access: the entities in id order, one by id, per kind, and their views.

use kappa_geom::Twist;

use super::World;
use crate::config::{BULLET_RADIUS, SHIP_RADIUS};
use crate::entity::{Bullet, EntityId, EntityKind, EntityView, Rock, Ship};
use crate::input::PlayerId;

impl World {
    /// Every entity, in id order.
    pub fn entities(&self) -> impl Iterator<Item = EntityView> + '_ {
        let (mut i, mut j, mut l) = (0, 0, 0);
        core::iter::from_fn(move || {
            let ids = [
                self.ships.get(i).map(|s| s.id),
                self.rocks.get(j).map(|r| r.id),
                self.bullets.get(l).map(|b| b.id),
            ];
            let (which, _) = ids
                .iter()
                .enumerate()
                .filter_map(|(w, id)| id.map(|id| (w, id)))
                .min_by_key(|(_, id)| *id)?;
            Some(match which {
                0 => {
                    i += 1;
                    self.ship_view(&self.ships[i - 1])
                }
                1 => {
                    j += 1;
                    rock_view(&self.rocks[j - 1])
                }
                _ => {
                    l += 1;
                    bullet_view(&self.bullets[l - 1])
                }
            })
        })
    }

    /// One entity by id (binary search).
    #[must_use]
    pub fn entity(&self, id: EntityId) -> Option<EntityView> {
        if let Ok(i) = self.ships.binary_search_by_key(&id, |s| s.id) {
            return Some(self.ship_view(&self.ships[i]));
        }
        if let Ok(i) = self.rocks.binary_search_by_key(&id, |r| r.id) {
            return Some(rock_view(&self.rocks[i]));
        }
        self.bullets
            .binary_search_by_key(&id, |b| b.id)
            .ok()
            .map(|i| bullet_view(&self.bullets[i]))
    }

    /// The rocks, in id order.
    pub fn rocks(&self) -> impl Iterator<Item = EntityView> + '_ {
        self.rocks.iter().map(rock_view)
    }

    /// The ships, in id order.
    pub fn ships(&self) -> impl Iterator<Item = EntityView> + '_ {
        self.ships.iter().map(|s| self.ship_view(s))
    }

    /// The bullets, in id order.
    pub fn bullets(&self) -> impl Iterator<Item = EntityView> + '_ {
        self.bullets.iter().map(bullet_view)
    }

    /// A player's ship, if alive.
    #[must_use]
    pub fn ship_of(&self, player: PlayerId) -> Option<EntityView> {
        self.ships
            .iter()
            .find(|s| s.owner == player)
            .map(|s| self.ship_view(s))
    }

    /// `(ships, rocks, bullets)` counts.
    #[must_use]
    pub fn counts(&self) -> (usize, usize, usize) {
        (self.ships.len(), self.rocks.len(), self.bullets.len())
    }

    fn ship_view(&self, s: &Ship) -> EntityView {
        let p = self.players[s.owner.index()];
        EntityView {
            id: s.id,
            kind: EntityKind::Ship,
            pose: s.pose,
            velocity: Twist::new(s.turn_rate, s.vel),
            radius: SHIP_RADIUS,
            owner: Some(s.owner),
            lives: p.map_or(0, |p| p.lives),
            score: p.map_or(0, |p| p.stats.score),
            invulnerable_ticks: s.invulnerable,
        }
    }
}

fn rock_view(r: &Rock) -> EntityView {
    EntityView {
        id: r.id,
        kind: EntityKind::Rock(r.size),
        pose: r.pose,
        velocity: Twist::new(0.0, r.vel),
        radius: r.size.radius(),
        owner: None,
        lives: 0,
        score: 0,
        invulnerable_ticks: 0,
    }
}

fn bullet_view(b: &Bullet) -> EntityView {
    EntityView {
        id: b.id,
        kind: EntityKind::Bullet,
        pose: b.pose,
        velocity: Twist::new(0.0, b.vel),
        radius: BULLET_RADIUS,
        owner: Some(b.owner),
        lives: 0,
        score: 0,
        invulnerable_ticks: 0,
    }
}
