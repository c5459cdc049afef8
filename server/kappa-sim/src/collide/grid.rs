//! The grid of the broad phase: a uniform grid over D's chart bounding box whose cells hold
//! target footprints as columns ([`LANES`] inline, the rest in an overflow list), filled with
//! branch-free inserts and probed with one fixed loop per cell.

use kappa_geom::Complex;

use super::Scratch;
use crate::tables::Tables;

/// Target images a grid cell holds inline; more go to [`Scratch::overflow`] (rare: a cell is a
/// footprint's diameter wide).
pub(super) const LANES: usize = 8;

/// A grid cell: up to [`LANES`] target images with their bullet footprints, as columns, so a
/// bullet tests a whole cell with one fixed, branch-free loop. Lanes at or past the cell's
/// count hold stale data and are masked off.
#[derive(Clone, Copy, Debug, Default)]
#[repr(align(64))]
pub(super) struct Cell {
    pub(super) re: [f64; LANES],
    pub(super) im: [f64; LANES],
    pub(super) rho2: [f64; LANES],
    pub(super) target: [u32; LANES],
}

impl Scratch {
    /// Put target `ti` into cell `c` if `keep`; otherwise into the discard cell, whose count
    /// stays 0 (a select, not a branch; only a full cell branches).
    #[inline]
    fn insert(&mut self, c: usize, ti: u32, centre: Complex, rho2: f64, keep: bool) {
        let discard = self.cells.len() - 1;
        // Bit arithmetic, so the compiler cannot make a branch of it.
        let c = discard ^ ((c ^ discard) & usize::from(keep).wrapping_neg());
        let k = usize::from(self.counts[c]);
        if k < LANES {
            let cell = &mut self.cells[c];
            cell.re[k] = centre.re;
            cell.im[k] = centre.im;
            cell.rho2[k] = rho2;
            cell.target[k] = ti;
        } else {
            self.overflow.push((c as u32, ti));
        }
        self.counts[c] = self.counts[c].saturating_add(u8::from(keep));
    }

    /// Build the grid over this step's targets: each image goes into every cell its bullet
    /// footprint's bounding box meets.
    pub(super) fn build_grid(&mut self, t: &Tables) {
        let n = t.grid_n;
        let len = n * n + 1;
        if self.cells.len() != len {
            self.cells.clear();
            self.cells.resize(len, Cell::default());
        }
        self.counts.clear();
        self.counts.resize(len, 0);
        self.overflow.clear();
        for ti in 0..self.targets.len() {
            let tg = self.targets[ti];
            let [x0, x1, y0, y1] = tg.cells.map(usize::from);
            let (cb, rb) = (tg.centre_bullet, tg.rho2_bullet);
            let ti = ti as u32;
            if x1 - x0 <= 1 && y1 - y0 <= 1 {
                // At most 2 × 2 cells: four inserts, the missing ones masked.
                let (dx, dy) = (x1 > x0, y1 > y0);
                let c = y0 * n + x0;
                self.insert(c, ti, cb, rb, true);
                self.insert(c + 1, ti, cb, rb, dx);
                self.insert(c + n, ti, cb, rb, dy);
                self.insert(c + n + 1, ti, cb, rb, dx & dy);
            } else {
                for iy in y0..=y1 {
                    for ix in x0..=x1 {
                        self.insert(iy * n + ix, ti, cb, rb, true);
                    }
                }
            }
        }
    }

    /// The target images of cell `c` whose bullet footprint contains `z`, as a bit mask over
    /// the cell's lanes (the overflow, if the cell has one, is not included).
    #[inline]
    pub(super) fn cell_hits(&self, c: usize, z: Complex) -> u32 {
        let cell = &self.cells[c];
        let mut m = 0u32;
        for i in 0..LANES {
            let (dx, dy) = (z.re - cell.re[i], z.im - cell.im[i]);
            m |= u32::from(dx * dx + dy * dy < cell.rho2[i]) << i;
        }
        m & ((1u32 << usize::from(self.counts[c]).min(LANES)) - 1)
    }

    /// The overflow images of cell `c` whose bullet footprint contains `z`.
    pub(super) fn overflow_hits(&self, c: usize, z: Complex, out: &mut Vec<u32>) {
        for &(oc, ti) in &self.overflow {
            let tg = &self.targets[ti as usize];
            if oc as usize == c && (z - tg.centre_bullet).norm_sqr() < tg.rho2_bullet {
                out.push(ti);
            }
        }
    }
}
