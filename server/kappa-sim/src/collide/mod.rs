//! Collision detection: circle–circle by surface distance (the minimum over the images
//! `{id} ∪ N`, GEOMETRY.md §7), with a broad phase, and the naive all-pairs × all-images
//! baseline it is measured (and tested) against.
//!
//! Only ship–rock, bullet–rock, bullet–ship and ship–ship pairs matter. The broad phase:
//! 1. **Targets** are the rocks and ships with their images: a body b can only touch a probe
//!    in D through the image g·b if that image's disk of radius `r_b + PROBE_MAX_RADIUS`
//!    reaches into D. Every path from b to the tile g⁻¹D crosses each side line of D that
//!    separates D from g⁻¹D, so g is a candidate only if b is within that radius of all those
//!    lines: one side test per side gives a bit mask, and a table built once per surface lists
//!    the candidates for each mask (a body near one octagon side has ~5 of the 48, most have 0).
//! 2. Each target image goes into a uniform grid over D's chart bounding box, in every cell its
//!    **chart footprint** (the geodesic disk of radius `r_b + BULLET_RADIUS`, an exact chart
//!    circle, §4) overlaps. A cell is as wide as the largest footprint over D, so a footprint
//!    meets at most 2 × 2 cells and goes in with four branch-free inserts; a cell holds
//!    [`LANES`](grid::LANES) images as columns (more spill to a short overflow list).
//! 3. Each **bullet** tests the whole cell it lies in with one fixed loop of chart-circle tests
//!    (a bit mask, no branch per entry); each **ship** scans the cells its own disk meets. The
//!    few survivors get the exact distance, computed by the same function as the baseline's
//!    (`Kappa::distance` for the identity, `distance_to_image` otherwise), so both find
//!    bit-identical hit sets.
//!
//! The standard match is small (≈ 80 target images, 128 bullets), so the branch predictor, not
//! arithmetic, sets the pace: the grid is built and probed without data-dependent branches
//! where it can be (`cargo bench -p kappa-sim --bench tick`; the `tick_runs` example gives
//! quick A/B figures).
//!
//! - this file: [`CollisionMode`], the [`Hit`] list and its order, the reused [`Scratch`] and
//!   [`Scratch::detect`].
//! - [`broad`]: the targets (own images and ghost candidates) and the two probes.
//! - [`grid`]: the uniform grid of target footprints, filled and probed branch-free.
//! - [`naive`]: the all-pairs × all-images baseline.
//!
//! The per-surface tables come from [`crate::tables`], the chart circles from [`crate::chart`].

mod broad;
mod grid;
mod naive;
#[cfg(test)]
mod tests;

use kappa_geom::Surface;

use crate::entity::{Bullet, Rock, Ship};
use broad::{Near, Target};
use grid::Cell;

/// How the step finds collisions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CollisionMode {
    /// The grid broad phase (the default).
    #[default]
    BroadPhase,
    /// All pairs × all images, for the benchmark baseline and the equivalence test.
    Naive,
}

/// A contact between two bodies, by their indices in the id-ordered entity vectors. The order
/// of the variants is the resolution order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Hit {
    BulletRock { bullet: u32, rock: u32 },
    BulletShip { bullet: u32, ship: u32 },
    ShipRock { ship: u32, rock: u32 },
    ShipShip { a: u32, b: u32 },
}

/// Reused buffers of the broad phase (derived per step; not part of the state).
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    targets: Vec<Target>,
    near: Vec<Near>,
    /// `n² + 1` cells: the last one takes the grid's discarded inserts.
    cells: Vec<Cell>,
    /// Target images per cell (saturating; above [`LANES`](grid::LANES) the rest are in `overflow`).
    counts: Vec<u8>,
    /// `(cell, target)` of the images that did not fit their cell.
    overflow: Vec<(u32, u32)>,
    /// Per target: the last ship probe that tested it.
    seen: Vec<u32>,
    pub(crate) hits: Vec<Hit>,
}

impl Clone for Scratch {
    /// A clone keeps the capacities (not the contents), so a cloned world steps without
    /// allocating, like the original.
    fn clone(&self) -> Self {
        Self {
            targets: Vec::with_capacity(self.targets.capacity()),
            near: Vec::with_capacity(self.near.capacity()),
            cells: Vec::with_capacity(self.cells.capacity()),
            counts: Vec::with_capacity(self.counts.capacity()),
            overflow: Vec::with_capacity(self.overflow.capacity()),
            seen: Vec::with_capacity(self.seen.capacity()),
            hits: Vec::with_capacity(self.hits.capacity()),
        }
    }
}

/// The bodies of one step, in id order.
pub(crate) struct Bodies<'a> {
    pub(crate) ships: &'a [Ship],
    pub(crate) rocks: &'a [Rock],
    pub(crate) bullets: &'a [Bullet],
}

impl Scratch {
    /// Find every contact of this step into `self.hits`, sorted and without duplicates.
    pub(crate) fn detect(&mut self, mode: CollisionMode, s: &Surface, bodies: &Bodies<'_>) {
        self.hits.clear();
        match mode {
            CollisionMode::BroadPhase => self.detect_broad(s, bodies),
            CollisionMode::Naive => self.detect_naive(s, bodies),
        }
        self.hits.sort_unstable();
        self.hits.dedup();
    }
}
