//! Players and spawning: join and leave (a player out of lives stays in as a watcher until the
//! next round), the player views, respawns, and the area-uniform
//! safe-place sampling that ships (and, in [`super::waves`], rocks) spawn by.

use core::f64::consts::PI;

use kappa_geom::{Complex, Isometry, Parity, c};

use super::{Player, PlayerError, World};
use crate::config::{INVULNERABLE_TICKS, SAFE_RESPAWN_CLEARANCE, SHIP_RADIUS, SPAWN_CANDIDATES};
use crate::entity::{EntityId, EntityKind, PlayerView, Ship};
use crate::event::{DestroyCause, Event};
use crate::input::{Buttons, PlayerId};
use crate::rng::KeyKind;
use crate::round::{RoundPhase, RoundStats};

impl World {
    /// A player joins with full lives and fresh round stats. While a round is played their ship
    /// spawns at once at a safe place, invulnerable for a while, and its id is returned; during
    /// a results phase nothing spawns (`Ok(None)`) and the ship comes with the next round.
    ///
    /// # Errors
    /// [`PlayerError::AlreadyJoined`] if the slot is taken.
    pub fn join(&mut self, player: PlayerId) -> Result<Option<EntityId>, PlayerError> {
        self.begin_mutation();
        if self.players[player.index()].is_some() {
            return Err(PlayerError::AlreadyJoined(player));
        }
        self.players[player.index()] = Some(Player {
            lives: self.config.lives,
            stats: RoundStats::default(),
            ship: None,
            respawn_in: 0,
            buttons: Buttons::NONE,
        });
        self.events.push(Event::PlayerJoined { player });
        Ok((self.round.phase == RoundPhase::Playing).then(|| self.spawn_ship(player)))
    }

    /// A player leaves; their ship and bullets are removed.
    ///
    /// # Errors
    /// [`PlayerError::NotJoined`] if the slot is empty.
    pub fn leave(&mut self, player: PlayerId) -> Result<(), PlayerError> {
        self.begin_mutation();
        if self.players[player.index()].take().is_none() {
            return Err(PlayerError::NotJoined(player));
        }
        let events = &mut self.events;
        self.ships.retain(|s| {
            let keep = s.owner != player;
            if !keep {
                events.push(Event::Destroyed {
                    id: s.id,
                    cause: DestroyCause::Left,
                });
            }
            keep
        });
        self.bullets.retain(|b| {
            let keep = b.owner != player;
            if !keep {
                events.push(Event::Destroyed {
                    id: b.id,
                    cause: DestroyCause::Left,
                });
            }
            keep
        });
        self.events.push(Event::PlayerLeft { player });
        Ok(())
    }

    /// Whether the slot is taken.
    #[must_use]
    pub fn has_player(&self, player: PlayerId) -> bool {
        self.players[player.index()].is_some()
    }

    /// The players, in id order.
    pub fn players(&self) -> impl Iterator<Item = PlayerView> + '_ {
        self.players.iter().enumerate().filter_map(|(i, p)| {
            let p = p.as_ref()?;
            Some(PlayerView {
                id: PlayerId::new(i as u8)?,
                lives: p.lives,
                score: p.stats.score,
                ship: p.ship,
                respawn_in: p.respawn_in,
                stats: p.stats,
            })
        })
    }

    /// One player.
    #[must_use]
    pub fn player(&self, player: PlayerId) -> Option<PlayerView> {
        self.players().find(|p| p.id == player)
    }

    pub(super) fn respawn(&mut self) {
        for i in 0..self.players.len() {
            let Some(p) = self.players[i].as_mut() else {
                continue;
            };
            if p.ship.is_some() || p.lives == 0 {
                continue;
            }
            p.respawn_in = p.respawn_in.saturating_sub(1);
            if p.respawn_in == 0 {
                let id = PlayerId::new(i as u8).expect("slot index < MAX_PLAYERS");
                self.spawn_ship(id);
            }
        }
    }

    pub(super) fn spawn_ship(&mut self, player: PlayerId) -> EntityId {
        let k = self.kappa();
        self.begin_draw(KeyKind::Spawn);
        let z = self
            .find_place(
                |w, z| {
                    let rocks = w.rocks.iter().map(|r| {
                        w.surface.distance_reduced(z, r.pose.position()) - r.size.radius()
                    });
                    let ships = w
                        .ships
                        .iter()
                        .map(|s| w.surface.distance_reduced(z, s.pose.position()) - SHIP_RADIUS);
                    rocks.chain(ships).fold(f64::INFINITY, f64::min) - SHIP_RADIUS
                },
                SAFE_RESPAWN_CLEARANCE,
            )
            .map_or(Complex::ZERO, |(z, _)| z);
        let heading = self.rng.range(-PI, PI);
        let pose = Isometry::from_pose(k, z, heading, Parity::Even);
        let id = self.alloc_id();
        self.events.push(Event::Spawned {
            id,
            kind: EntityKind::Ship,
            owner: Some(player),
        });
        self.ships.push(Ship {
            id,
            owner: player,
            pose,
            vel: Complex::ZERO,
            turn_rate: 0.0,
            cooldown: 0,
            invulnerable: INVULNERABLE_TICKS,
        });
        if let Some(p) = self.players[player.index()].as_mut() {
            p.ship = Some(id);
            p.respawn_in = 0;
        }
        id
    }

    /// Sample up to [`SPAWN_CANDIDATES`] area-uniform points of D; return the first whose
    /// `clearance(z)` reaches `want`, else the best one; `None` only if sampling failed.
    pub(super) fn find_place(
        &mut self,
        clearance: impl Fn(&Self, Complex) -> f64,
        want: f64,
    ) -> Option<(Complex, f64)> {
        let mut best: Option<(Complex, f64)> = None;
        for _ in 0..SPAWN_CANDIDATES {
            let Some(z) = self.sample_point() else {
                continue;
            };
            let d = clearance(self, z);
            if best.is_none_or(|(_, bd)| d > bd) {
                best = Some((z, d));
            }
            if d >= want {
                break;
            }
        }
        best
    }

    /// An area-uniform point of D by rejection (box, then domain, then `λ²/λ²_max`).
    fn sample_point(&mut self) -> Option<Complex> {
        let (h, lmax) = (self.surface.chart_box_half, self.derived.lambda_max);
        for _ in 0..1000 {
            let z = c(self.rng.range(-h, h), self.rng.range(-h, h));
            if !self.surface.contains(z) {
                continue;
            }
            let l = self.kappa().lambda(z) / lmax;
            if self.rng.unit() < l * l {
                return Some(z);
            }
        }
        None
    }
}
