//! The broad phase: every rock and ship as target images (its own, plus the ghosts through the
//! candidate neighbours of the sides it is near), then each bullet probes its grid cell and each
//! ship the cells its disk meets; survivors get the exact distance.

use kappa_geom::{Complex, Isometry, Kappa, Surface, distance_to_image};

use super::grid::LANES;
use super::{Bodies, Hit, Scratch};
use crate::chart::{chart_circle, fast_position, pose_chart_circles};
use crate::config::{BULLET_RADIUS, SHIP_RADIUS};
use crate::tables::{MAX_NEIGHBOURS, SHIP_CLASS, Tables, class_radius, tables};

/// One image of a target body.
#[derive(Clone, Copy, Debug)]
pub(super) struct Target {
    /// Index into rocks (class < 3) or ships (class 3).
    pub(super) index: u32,
    pub(super) class: u8,
    /// 0 = identity, i + 1 = `neighbours[i]`.
    pub(super) deck: u8,
    /// The footprint circle against ship probes.
    pub(super) centre_ship: Complex,
    pub(super) rho2_ship: f64,
    /// The footprint circle against bullet probes (also the grid footprint).
    pub(super) centre_bullet: Complex,
    pub(super) rho2_bullet: f64,
    /// Cell range, inclusive.
    pub(super) cells: [u16; 4],
}

/// A body near a side of D (its images through neighbours may reach D).
#[derive(Clone, Copy, Debug)]
pub(super) struct Near {
    pub(super) index: u32,
    pub(super) class: u8,
    /// The sides it is near, one bit each.
    pub(super) mask: u16,
}

/// The distance from probe position `zp` to the image `deck` of the target at `zt`, exactly as
/// [`Surface::distance_reduced`] computes that image's term.
#[inline]
fn image_distance(k: Kappa, s: &Surface, zp: Complex, deck: u8, zt: Complex) -> f64 {
    if deck == 0 {
        k.distance(zp, zt)
    } else {
        distance_to_image(k, zp, s.neighbours[usize::from(deck) - 1], zt)
    }
}

impl Scratch {
    /// Push body `index`'s own image; if it is near a side of D, note it for
    /// [`Scratch::push_ghosts`] (a list, not a branch: near or not is a coin toss).
    #[inline]
    fn push_target(&mut self, t: &Tables, k: Kappa, index: u32, class: usize, pose: Isometry) {
        let cd = t.classes[class];
        let x = pose.embed_position(k);
        let mask = t.sides.above(x, cd.near_threshold);
        self.push_image(t, k, index, class, 0, pose);
        self.near.push(Near {
            index,
            class: class as u8,
            mask: mask as u16,
        });
        // Keep the entry only if some side is near.
        self.near.truncate(self.near.len() - usize::from(mask == 0));
    }

    /// Push the images through the neighbours of one near body.
    fn push_ghosts(&mut self, t: &Tables, s: &Surface, near: Near, pose: Isometry) {
        let k = s.kappa;
        let (index, class, mask) = (near.index, usize::from(near.class), usize::from(near.mask));
        let cd = t.classes[class];
        let x = pose.embed_position(k);
        // Only images within R of every side's half-plane can reach a probe in D (the test of
        // `Surface::ghosts`), evaluated on X(c) through the pulled-back normals. The passing
        // neighbours are listed first (no branch on the test), then pushed.
        let mut pass = [0u8; MAX_NEIGHBOURS];
        let mut n = 0;
        for &g in t.candidates(mask) {
            let g0 = usize::from(t.image_start[usize::from(g)]);
            let g1 = usize::from(t.image_start[usize::from(g) + 1]);
            let worst = t.image_normals[g0..g1]
                .iter()
                .fold(f64::NEG_INFINITY, |w, m| w.max(m.dot(x)));
            pass[n] = g;
            n += usize::from(worst <= cd.far_threshold);
        }
        for &g in &pass[..n] {
            let q = s.neighbours[usize::from(g)].mul_raw(k, pose);
            self.push_image(t, k, index, class, g + 1, q);
        }
    }

    #[inline]
    fn push_image(
        &mut self,
        t: &Tables,
        k: Kappa,
        index: u32,
        class: usize,
        deck: u8,
        pose: Isometry,
    ) {
        let cd = t.classes[class];
        let Some(((cs, rs), (cb, rb))) =
            pose_chart_circles(k.value(), cd.p_ship, cd.p_bullet, pose)
        else {
            return;
        };
        let n = t.grid_n as isize;
        let x0 = t.cell_coord(cb.re - rb);
        let x1 = t.cell_coord(cb.re + rb);
        let y0 = t.cell_coord(cb.im - rb);
        let y1 = t.cell_coord(cb.im + rb);
        if x1 < 0 || y1 < 0 || x0 >= n || y0 >= n {
            return; // entirely outside D's box: no probe can be inside it
        }
        let cl = |v: isize| v.clamp(0, n - 1) as u16;
        self.targets.push(Target {
            index,
            class: class as u8,
            deck,
            centre_ship: cs,
            rho2_ship: rs * rs,
            centre_bullet: cb,
            rho2_bullet: rb * rb,
            cells: [cl(x0), cl(x1), cl(y0), cl(y1)],
        });
    }

    pub(super) fn detect_broad(&mut self, s: &Surface, bodies: &Bodies<'_>) {
        let t = tables(s.kind);
        let k = s.kappa;
        self.targets.clear();
        self.near.clear();
        for (i, r) in bodies.rocks.iter().enumerate() {
            self.push_target(t, k, i as u32, r.size.index(), r.pose);
        }
        for (i, sh) in bodies.ships.iter().enumerate() {
            self.push_target(t, k, i as u32, SHIP_CLASS, sh.pose);
        }
        for ni in 0..self.near.len() {
            let near = self.near[ni];
            let pose = if usize::from(near.class) == SHIP_CLASS {
                bodies.ships[near.index as usize].pose
            } else {
                bodies.rocks[near.index as usize].pose
            };
            self.push_ghosts(t, s, near, pose);
        }
        self.build_grid(t);
        // Exact positions, as the baseline computes them, only for the exact tests.
        let target_position = |tg: &Target| {
            if usize::from(tg.class) == SHIP_CLASS {
                bodies.ships[tg.index as usize].pose.position()
            } else {
                bodies.rocks[tg.index as usize].pose.position()
            }
        };
        let mut extra: Vec<u32> = Vec::new();
        for (bi, b) in bodies.bullets.iter().enumerate() {
            let zf = fast_position(b.pose);
            let c = t.cell_of(zf);
            let mut m = self.cell_hits(c, zf);
            if usize::from(self.counts[c]) > LANES {
                self.overflow_hits(c, zf, &mut extra);
            }
            if m == 0 && extra.is_empty() {
                continue;
            }
            let cell = &self.cells[c];
            let candidates = core::iter::from_fn(|| {
                if m != 0 {
                    let lane = m.trailing_zeros() as usize;
                    m &= m - 1;
                    Some(cell.target[lane])
                } else {
                    extra.pop()
                }
            });
            for ti in candidates {
                let tg = &self.targets[ti as usize];
                let is_ship = usize::from(tg.class) == SHIP_CLASS;
                let rt = class_radius(usize::from(tg.class));
                let (zp, zt) = (b.pose.position(), target_position(tg));
                if image_distance(k, s, zp, tg.deck, zt) < BULLET_RADIUS + rt {
                    self.hits.push(if is_ship {
                        Hit::BulletShip {
                            bullet: bi as u32,
                            ship: tg.index,
                        }
                    } else {
                        Hit::BulletRock {
                            bullet: bi as u32,
                            rock: tg.index,
                        }
                    });
                }
            }
        }
        // A ship within r_t + SHIP_RADIUS of a target image has, on the geodesic toward it
        // and within SHIP_RADIUS − BULLET_RADIUS of itself, a point within r_t + BULLET_RADIUS
        // of the image — inside the image's (bullet) footprint: so a ship scans every cell its
        // own disk of that radius meets. A target seen in two cells is tested once.
        self.seen.clear();
        self.seen.resize(self.targets.len(), u32::MAX);
        for (si, sh) in bodies.ships.iter().enumerate() {
            let zf = fast_position(sh.pose);
            let Some((qc, qr)) = chart_circle(k.value(), t.p_ship_query, zf) else {
                continue;
            };
            let n = t.grid_n as isize;
            let cl = |v: f64| t.cell_coord(v).clamp(0, n - 1) as usize;
            for iy in cl(qc.im - qr)..=cl(qc.im + qr) {
                for ix in cl(qc.re - qr)..=cl(qc.re + qr) {
                    let c = iy * t.grid_n + ix;
                    let count = usize::from(self.counts[c]);
                    let inline = self.cells[c].target.into_iter().take(count.min(LANES));
                    let spilled: &[(u32, u32)] = if count > LANES { &self.overflow } else { &[] };
                    let spilled = spilled
                        .iter()
                        .filter(|&&(oc, _)| oc as usize == c)
                        .map(|&(_, ti)| ti);
                    for ti in inline.chain(spilled) {
                        let ti = ti as usize;
                        if self.seen[ti] == si as u32 {
                            continue;
                        }
                        self.seen[ti] = si as u32;
                        let tg = &self.targets[ti];
                        let is_ship = usize::from(tg.class) == SHIP_CLASS;
                        if is_ship && tg.index as usize <= si {
                            continue; // each ship pair once, from the lower id; never itself
                        }
                        if (zf - tg.centre_ship).norm_sqr() >= tg.rho2_ship {
                            continue;
                        }
                        let rt = class_radius(usize::from(tg.class));
                        let (zp, zt) = (sh.pose.position(), target_position(tg));
                        if image_distance(k, s, zp, tg.deck, zt) < SHIP_RADIUS + rt {
                            self.hits.push(if is_ship {
                                Hit::ShipShip {
                                    a: si as u32,
                                    b: tg.index,
                                }
                            } else {
                                Hit::ShipRock {
                                    ship: si as u32,
                                    rock: tg.index,
                                }
                            });
                        }
                    }
                }
            }
        }
    }
}
