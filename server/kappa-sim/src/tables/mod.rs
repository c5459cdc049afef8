//! The per-surface tables of the step, built once per surface from the kernel's public data:
//! the side tests of D ([`SideTests`], used by the reduction fast path and the broad phase) and
//! the broad phase's candidate, image-normal, radius-class and grid tables.
//!
//! - this file: [`Tables`], [`tables`] (one lazily built value per surface), the radius classes
//!   and the table look-ups.
//! - [`sides`]: [`SideTests`], every side test of D in one branch-free pass.
//! - [`build`]: building the tables (vertices of D, separating sides, pulled-back
//!   normals, grid size).

use std::sync::LazyLock;

use kappa_geom::{Complex, DVec3, SurfaceKind};

use crate::config::{ROCK_RADIUS, SHIP_RADIUS};

mod build;
mod sides;

pub(crate) use sides::SideTests;

/// Relative slack of the conservative tests (pruning, chart circles): far above round-off, far
/// below any distance that matters.
pub(crate) const SLACK: f64 = 1e-9;

/// The most sides a fundamental domain has (the octagon's 8).
pub(crate) const MAX_SIDES: usize = 8;
/// The most neighbours (tiles around D) a surface has (the octagon's 48).
pub(crate) const MAX_NEIGHBOURS: usize = 64;

/// The radius classes of targets: three rock sizes and the ship.
pub(crate) const CLASSES: usize = 4;
pub(crate) const SHIP_CLASS: usize = 3;

pub(crate) fn class_radius(class: usize) -> f64 {
    if class == SHIP_CLASS {
        SHIP_RADIUS
    } else {
        ROCK_RADIUS[class]
    }
}

/// Per radius class: the side-test threshold and the chart radii `tan_κ(R/2)` of the footprints
/// against ship probes and against bullet probes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClassData {
    pub(crate) near_threshold: f64,
    /// An image beyond a side line by more than R cannot touch D: `sin_κ R` (+ slack).
    pub(crate) far_threshold: f64,
    pub(crate) p_ship: f64,
    pub(crate) p_bullet: f64,
}

/// The tables of one surface (built once, from its public data).
#[derive(Debug)]
pub(crate) struct Tables {
    /// Candidate neighbour indices for each side mask: `cand[cand_start[m]..cand_start[m+1]]`.
    pub(crate) cand_start: Vec<u16>,
    pub(crate) cand: Vec<u8>,
    /// Per neighbour g, for each side i of D whose line the tile gD crosses, the normal `m`
    /// with `n_i·X(g·z) = m·X(z)`: the side tests of an image, straight from the body's own
    /// model point. A side whose line has all of gD on D's side is left out: an image in gD
    /// passes its test anyway. Flat: g's normals are
    /// `image_normals[image_start[g]..image_start[g+1]]`.
    pub(crate) image_start: Vec<u16>,
    pub(crate) image_normals: Vec<DVec3>,
    /// The side tests of D (also the reduction fast path's).
    pub(crate) sides: SideTests,
    pub(crate) classes: [ClassData; CLASSES],
    pub(crate) grid_half: f64,
    pub(crate) grid_n: usize,
    /// `tan_κ(r_q/2)` for a ship's grid query, `r_q = SHIP_RADIUS − BULLET_RADIUS`.
    pub(crate) p_ship_query: f64,
    pub(crate) inv_cell: f64,
}

static TABLES: [LazyLock<Tables>; 3] = [
    LazyLock::new(|| Tables::build(SurfaceKind::Torus.surface())),
    LazyLock::new(|| Tables::build(SurfaceKind::Elliptic.surface())),
    LazyLock::new(|| Tables::build(SurfaceKind::Genus2.surface())),
];

/// The tables of `kind`.
pub(crate) fn tables(kind: SurfaceKind) -> &'static Tables {
    match kind {
        SurfaceKind::Torus => &TABLES[0],
        SurfaceKind::Elliptic => &TABLES[1],
        SurfaceKind::Genus2 => &TABLES[2],
    }
}

impl Tables {
    /// The neighbours whose images a body near the sides `mask` may have in reach of D.
    #[inline]
    pub(crate) fn candidates(&self, mask: usize) -> &[u8] {
        let a = usize::from(self.cand_start[mask]);
        let b = usize::from(self.cand_start[mask + 1]);
        &self.cand[a..b]
    }

    /// The grid column (or row) of chart coordinate `x`, unclamped.
    #[inline]
    pub(crate) fn cell_coord(&self, x: f64) -> isize {
        ((x + self.grid_half) * self.inv_cell) as isize
    }

    /// The grid cell of chart point `z` (clamped to the grid).
    #[inline]
    pub(crate) fn cell_of(&self, z: Complex) -> usize {
        let n = self.grid_n as isize;
        let ix = self.cell_coord(z.re).clamp(0, n - 1);
        let iy = self.cell_coord(z.im).clamp(0, n - 1);
        (iy * n + ix) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use build::vertices;

    #[test]
    fn tables_shape() {
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            let t = tables(kind);
            let nv = vertices(s).len();
            assert_eq!(
                nv,
                match kind {
                    SurfaceKind::Torus => 4,
                    SurfaceKind::Elliptic => 0,
                    SurfaceKind::Genus2 => 8,
                }
            );
            // With no side near, no candidate; with all near, all neighbours.
            assert!(t.candidates(0).is_empty(), "{kind}: mask 0 has candidates");
            let all = (1usize << s.sides.len()) - 1;
            assert_eq!(t.candidates(all).len(), s.neighbours.len());
            assert!(t.grid_n >= 4 && t.grid_n <= 64, "{kind}: grid {}", t.grid_n);
        }
        // Near one octagon side only: the edge tile and a few vertex tiles, not 48.
        let t = tables(SurfaceKind::Genus2);
        assert!(t.candidates(1).len() <= 8, "{:?}", t.candidates(1));
    }
}
