//! Collision resolution: this step's contacts (found by [`crate::collide`], in resolution
//! order) become destroyed bodies, deaths, rock splits and points. A body already dead this
//! step takes no further part; spawn invulnerability and the PvP and friendly-fire options
//! decide which contacts count. The round stats of hits, rocks, kills, deaths and score are
//! counted here, where the events are made.

use super::World;
use crate::collide::{Bodies, Hit};
use crate::config::{KILL_POINTS, RESPAWN_TICKS, ROCK_POINTS};
use crate::entity::Rock;
use crate::event::{DestroyCause, Event, Killer};
use crate::input::PlayerId;

impl World {
    pub(super) fn collide(&mut self) {
        let mut sc = core::mem::take(&mut self.scratch);
        sc.collide.detect(
            self.collision_mode,
            self.surface,
            &Bodies {
                ships: &self.ships,
                rocks: &self.rocks,
                bullets: &self.bullets,
            },
        );
        if sc.collide.hits.is_empty() {
            self.scratch = sc;
            return;
        }
        sc.dead_ships.clear();
        sc.dead_ships.resize(self.ships.len(), false);
        sc.dead_rocks.clear();
        sc.dead_rocks.resize(self.rocks.len(), false);
        sc.dead_bullets.clear();
        sc.dead_bullets.resize(self.bullets.len(), false);
        sc.new_rocks.clear();
        for hit in &sc.collide.hits {
            match *hit {
                Hit::BulletRock { bullet, rock } => {
                    let (bi, ri) = (bullet as usize, rock as usize);
                    if sc.dead_bullets[bi] || sc.dead_rocks[ri] {
                        continue;
                    }
                    sc.dead_bullets[bi] = true;
                    sc.dead_rocks[ri] = true;
                    let b = self.bullets[bi];
                    self.events.push(Event::Destroyed {
                        id: b.id,
                        cause: DestroyCause::Hit,
                    });
                    self.split_rock(ri, &mut sc.new_rocks);
                    let size = self.rocks[ri].size.index();
                    if let Some(p) = self.players[b.owner.index()].as_mut() {
                        p.stats.hits += 1;
                        p.stats.rocks[size] += 1;
                    }
                    self.award(b.owner, ROCK_POINTS[size]);
                }
                Hit::BulletShip { bullet, ship } => {
                    let (bi, si) = (bullet as usize, ship as usize);
                    let (b, s) = (self.bullets[bi], self.ships[si]);
                    let allowed = if b.owner == s.owner {
                        self.config.friendly_fire
                    } else {
                        self.config.pvp
                    };
                    if sc.dead_bullets[bi] || sc.dead_ships[si] || s.invulnerable > 0 || !allowed {
                        continue;
                    }
                    sc.dead_bullets[bi] = true;
                    sc.dead_ships[si] = true;
                    self.events.push(Event::Destroyed {
                        id: b.id,
                        cause: DestroyCause::Hit,
                    });
                    if let Some(p) = self.players[b.owner.index()].as_mut() {
                        p.stats.hits += 1;
                        if b.owner != s.owner {
                            p.stats.kills += 1;
                        }
                    }
                    self.kill_ship(
                        si,
                        Killer::Bullet {
                            bullet: b.id,
                            owner: b.owner,
                        },
                    );
                    if b.owner != s.owner {
                        self.award(b.owner, KILL_POINTS);
                    }
                }
                Hit::ShipRock { ship, rock } => {
                    let (si, ri) = (ship as usize, rock as usize);
                    if sc.dead_ships[si] || sc.dead_rocks[ri] || self.ships[si].invulnerable > 0 {
                        continue;
                    }
                    sc.dead_ships[si] = true;
                    sc.dead_rocks[ri] = true;
                    self.kill_ship(si, Killer::Rock(self.rocks[ri].id));
                    self.split_rock(ri, &mut sc.new_rocks);
                }
                Hit::ShipShip { a, b } => {
                    let (ai, bi) = (a as usize, b as usize);
                    let (sa, sb) = (self.ships[ai], self.ships[bi]);
                    if !self.config.pvp
                        || sc.dead_ships[ai]
                        || sc.dead_ships[bi]
                        || sa.invulnerable > 0
                        || sb.invulnerable > 0
                    {
                        continue;
                    }
                    sc.dead_ships[ai] = true;
                    sc.dead_ships[bi] = true;
                    self.kill_ship(ai, Killer::Ship(sb.id));
                    self.kill_ship(bi, Killer::Ship(sa.id));
                }
            }
        }
        retain_alive(&mut self.ships, &sc.dead_ships);
        retain_alive(&mut self.rocks, &sc.dead_rocks);
        retain_alive(&mut self.bullets, &sc.dead_bullets);
        self.rocks.append(&mut sc.new_rocks);
        self.scratch = sc;
    }

    fn award(&mut self, player: PlayerId, points: u32) {
        if let Some(p) = self.players[player.index()].as_mut() {
            p.stats.score = p.stats.score.saturating_add(points);
            self.events.push(Event::Scored {
                player,
                points,
                total: p.stats.score,
            });
        }
    }

    fn kill_ship(&mut self, index: usize, killer: Killer) {
        let s = self.ships[index];
        self.events.push(Event::Destroyed {
            id: s.id,
            cause: DestroyCause::Hit,
        });
        let lives_left = match self.players[s.owner.index()].as_mut() {
            Some(p) => {
                p.lives = p.lives.saturating_sub(1);
                p.stats.deaths += 1;
                p.ship = None;
                p.respawn_in = if p.lives > 0 { RESPAWN_TICKS } else { 0 };
                p.lives
            }
            None => 0,
        };
        self.events.push(Event::Died {
            player: s.owner,
            ship: s.id,
            killer,
            lives_left,
        });
    }

    /// Destroy rock `index` and queue its two children (rotated ± and sped up), if any.
    fn split_rock(&mut self, index: usize, out: &mut Vec<Rock>) {
        let r = self.rocks[index];
        self.events.push(Event::Destroyed {
            id: r.id,
            cause: DestroyCause::Hit,
        });
        let Some(size) = r.size.smaller() else {
            return;
        };
        let a = self.make_rock(size, r.pose, r.vel * self.derived.split[0]);
        let b = self.make_rock(size, r.pose, r.vel * self.derived.split[1]);
        // Spawned events were pushed by make_rock; the split event names the pair.
        let n = self.events.len();
        self.events.insert(
            n - 2,
            Event::Split {
                parent: r.id,
                children: [a.id, b.id],
            },
        );
        out.push(a);
        out.push(b);
    }
}

fn retain_alive<T>(v: &mut Vec<T>, dead: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        let keep = !dead[i];
        i += 1;
        keep
    });
}
