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
//!    [`LANES`] images as columns (more spill to a short overflow list).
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

use std::sync::LazyLock;

use kappa_geom::surface::TORUS_HALF_SIDE;
use kappa_geom::{Complex, Isometry, Kappa, Surface, SurfaceKind, distance_to_image};

use crate::config::{BULLET_RADIUS, PROBE_MAX_RADIUS, ROCK_RADIUS, SHIP_RADIUS};
use crate::entity::{Bullet, Rock, Ship};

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

/// Relative slack of the conservative tests (pruning, chart circles): far above round-off, far
/// below any distance that matters.
const SLACK: f64 = 1e-9;

/// The most sides a fundamental domain has (the octagon's 8).
const MAX_SIDES: usize = 8;
/// The most neighbours (tiles around D) a surface has (the octagon's 48).
const MAX_NEIGHBOURS: usize = 64;
/// Sides tested per block of [`Tables::sides_above`] (one block for the torus and RP², two
/// for the octagon).
const SIDE_LANES: usize = 4;

/// The radius classes of targets: three rock sizes and the ship.
const CLASSES: usize = 4;
const SHIP_CLASS: usize = 3;

fn class_radius(class: usize) -> f64 {
    if class == SHIP_CLASS {
        SHIP_RADIUS
    } else {
        ROCK_RADIUS[class]
    }
}

/// Per radius class: the side-test threshold and the chart radii `tan_κ(R/2)` of the footprints
/// against ship probes and against bullet probes.
#[derive(Clone, Copy, Debug)]
struct ClassData {
    near_threshold: f64,
    /// An image beyond a side line by more than R cannot touch D: `sin_κ R` (+ slack).
    far_threshold: f64,
    p_ship: f64,
    p_bullet: f64,
}

/// The per-surface tables of the broad phase (built once).
#[derive(Debug)]
pub(crate) struct Tables {
    /// Candidate neighbour indices for each side mask: `cand[cand_start[m]..cand_start[m+1]]`.
    cand_start: Vec<u16>,
    cand: Vec<u8>,
    /// Per neighbour g, for each side i of D whose line the tile gD crosses, the normal `m`
    /// with `n_i·X(g·z) = m·X(z)`: the side tests of an image, straight from the body's own
    /// model point. A side whose line has all of gD on D's side is left out: an image in gD
    /// passes its test anyway. Flat: g's normals are
    /// `image_normals[image_start[g]..image_start[g+1]]`.
    image_start: Vec<u16>,
    image_normals: Vec<[f64; 3]>,
    /// The side normals of D as columns in blocks of [`SIDE_LANES`]
    /// (`side_cols[b][a][l]` = component a of side `b·SIDE_LANES + l`), the last block padded;
    /// `side_mask` masks the padding off.
    side_cols: [[[f64; SIDE_LANES]; 3]; MAX_SIDES / SIDE_LANES],
    side_blocks: usize,
    side_mask: u32,
    classes: [ClassData; CLASSES],
    grid_half: f64,
    grid_n: usize,
    /// `tan_κ(r_q/2)` for a ship's grid query, `r_q = SHIP_RADIUS − BULLET_RADIUS`.
    p_ship_query: f64,
    inv_cell: f64,
}

static TABLES: [LazyLock<Tables>; 3] = [
    LazyLock::new(|| Tables::build(SurfaceKind::Torus.surface())),
    LazyLock::new(|| Tables::build(SurfaceKind::Elliptic.surface())),
    LazyLock::new(|| Tables::build(SurfaceKind::Genus2.surface())),
];

pub(crate) fn tables(kind: SurfaceKind) -> &'static Tables {
    match kind {
        SurfaceKind::Torus => &TABLES[0],
        SurfaceKind::Elliptic => &TABLES[1],
        SurfaceKind::Genus2 => &TABLES[2],
    }
}

#[inline]
fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The vertices of D: intersections `X ∝ n_i × n_j` of two side lines that lie in D.
fn vertices(s: &Surface) -> Vec<Complex> {
    let k = s.kappa.value();
    let mut out: Vec<Complex> = Vec::new();
    for (i, a) in s.sides.iter().enumerate() {
        for b in &s.sides[i + 1..] {
            let (n, m) = (a.normal, b.normal);
            let x = [
                n[1] * m[2] - n[2] * m[1],
                n[2] * m[0] - n[0] * m[2],
                n[0] * m[1] - n[1] * m[0],
            ];
            let q = x[0] * x[0] + k * (x[1] * x[1] + x[2] * x[2]);
            if !(q > 1e-12) {
                continue; // parallel (torus) or ideal
            }
            let t = x[0].signum() / q.sqrt();
            let x = [x[0] * t, x[1] * t, x[2] * t];
            let z = kappa_geom::c(x[1], x[2]).scale(1.0 / (1.0 + x[0]));
            if s.side_excess(z) <= 1e-9 && !out.iter().any(|v| (*v - z).abs() < 1e-9) {
                out.push(z);
            }
        }
    }
    out
}

/// `P(0) = β/ᾱ = βα/|α|²` with one division: for culling only (the exact tests use
/// [`Isometry::position`], as the baseline does).
#[inline]
fn fast_position(p: Isometry) -> Complex {
    (p.beta * p.alpha).scale(1.0 / p.alpha.norm_sqr())
}

/// The chart circle of the geodesic disk of radius R around chart point c, from `p = tan_κ(R/2)`
/// (§4): centre `c(1+κp²)/D`, radius `p(1+κ|c|²)/D`, `D = 1 − κ²p²|c|²`. `None` when `D ≤ 0`
/// (κ > 0: the disk contains ∞, so it is far from D).
#[inline]
fn chart_circle(k: f64, p: f64, c: Complex) -> Option<(Complex, f64)> {
    let c2 = c.norm_sqr();
    let d = 1.0 - k * k * p * p * c2;
    if !(d > 0.0) {
        return None;
    }
    let inv = 1.0 / d;
    Some((c.scale((1.0 + k * p * p) * inv), p * (1.0 + k * c2) * inv))
}

/// The vector m with `rows[a]·m = rhs[a]` (Cramer's rule; the rows are the model points of 0,
/// 0.3 and 0.3i, well conditioned).
fn solve3(rows: [[f64; 3]; 3], rhs: [f64; 3]) -> [f64; 3] {
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(rows);
    core::array::from_fn(|col| {
        let mut m = rows;
        for (row, r) in m.iter_mut().zip(rhs) {
            row[col] = r;
        }
        det3(m) / d
    })
}

/// [`chart_circle`] for two radii at once around the position `P(0) = βα/|α|²` of a pose,
/// with one division for both and none for the position: in terms of `A = |α|²`, `B = |β|²`,
/// the centre is `βα(1+κp²)/Dₚ` and the radius `p(A+κB)/Dₚ` with `Dₚ = A − κ²p²B`.
#[inline]
fn pose_chart_circles(
    k: f64,
    p1: f64,
    p2: f64,
    pose: Isometry,
) -> Option<((Complex, f64), (Complex, f64))> {
    let a = pose.alpha.norm_sqr();
    let b = pose.beta.norm_sqr();
    let k2b = k * k * b;
    let d1 = a - k2b * p1 * p1;
    let d2 = a - k2b * p2 * p2;
    if !(d1 > 0.0 && d2 > 0.0) {
        return None; // κ > 0 and the disk contains ∞ (or α = 0: the position is ∞)
    }
    let inv = 1.0 / (d1 * d2);
    let (i1, i2) = (d2 * inv, d1 * inv);
    let w = a + k * b;
    let c = pose.beta * pose.alpha;
    Some((
        (c.scale((1.0 + k * p1 * p1) * i1), p1 * w * i1),
        (c.scale((1.0 + k * p2 * p2) * i2), p2 * w * i2),
    ))
}

impl Tables {
    fn build(s: &Surface) -> Self {
        assert!(
            s.sides.len() <= MAX_SIDES,
            "{} sides: raise MAX_SIDES",
            s.sides.len()
        );
        assert!(
            s.neighbours.len() <= MAX_NEIGHBOURS,
            "{} neighbours: raise MAX_NEIGHBOURS",
            s.neighbours.len()
        );
        let k = s.kappa;
        let verts = vertices(s);
        // Sides whose lines separate D from g⁻¹D (all of g⁻¹D's vertices and centre beyond).
        let sep: Vec<u16> = s
            .neighbours
            .iter()
            .map(|g| {
                let gi = g.inverse();
                let mut points: Vec<[f64; 3]> =
                    verts.iter().map(|v| k.embed(gi.apply(k, *v))).collect();
                points.push(gi.embed_position(k));
                let mut mask = 0u16;
                for (j, side) in s.sides.iter().enumerate() {
                    if points.iter().all(|x| dot3(side.normal, *x) >= -1e-9) {
                        mask |= 1 << j;
                    }
                }
                mask
            })
            .collect();
        // X(g·z) = M_g X(z) is linear in X(z); solve m·X(z_a) = n·X(g z_a) on three points.
        let basis = [
            Complex::ZERO,
            kappa_geom::c(0.3, 0.0),
            kappa_geom::c(0.0, 0.3),
        ];
        let xb: Vec<[f64; 3]> = basis.iter().map(|z| k.embed(*z)).collect();
        let mut image_normals = Vec::with_capacity(s.neighbours.len() * s.sides.len());
        let mut image_start = Vec::with_capacity(s.neighbours.len() + 1);
        for g in &s.neighbours {
            image_start.push(u16::try_from(image_normals.len()).expect("≤ 48 × 8 normals"));
            // gD's vertices: n·X has the sign of a linear function on the Klein polygon, so
            // they decide on which side of a line the whole tile lies (RP²'s disk has none:
            // keep its side).
            let tile: Vec<[f64; 3]> = verts.iter().map(|v| k.embed(g.apply(k, *v))).collect();
            for side in &s.sides {
                if !tile.is_empty() && tile.iter().all(|x| dot3(side.normal, *x) <= 1e-9) {
                    continue;
                }
                let rhs: [f64; 3] = core::array::from_fn(|a| {
                    // Through the pose g·M_z: fine where g(z) = ∞ (RP²'s J(0)).
                    let image = g.compose(k, Isometry::translation_to(k, basis[a]));
                    dot3(side.normal, image.embed_position(k))
                });
                image_normals.push(solve3([xb[0], xb[1], xb[2]], rhs));
            }
        }
        image_start.push(u16::try_from(image_normals.len()).expect("≤ 48 × 8 normals"));
        let masks = 1usize << s.sides.len();
        let mut cand_start = Vec::with_capacity(masks + 1);
        let mut cand = Vec::new();
        for m in 0..masks {
            cand_start.push(u16::try_from(cand.len()).expect("≤ 256 masks × 48 neighbours"));
            for (i, sm) in sep.iter().enumerate() {
                if usize::from(*sm) & !m == 0 {
                    cand.push(u8::try_from(i).expect("at most 48 neighbours"));
                }
            }
        }
        cand_start.push(u16::try_from(cand.len()).expect("≤ 256 masks × 48 neighbours"));

        let classes = core::array::from_fn(|cl| {
            let r = class_radius(cl);
            let reach = r + PROBE_MAX_RADIUS;
            ClassData {
                near_threshold: -k.sin(reach) * (1.0 + SLACK) - 1e-12,
                far_threshold: k.sin(reach) * (1.0 + SLACK) + 1e-12,
                p_ship: k.chart_radius(reach) * (1.0 + SLACK),
                p_bullet: k.chart_radius(r + BULLET_RADIUS) * (1.0 + SLACK),
            }
        });
        let grid_half = match s.kind {
            SurfaceKind::Torus => TORUS_HALF_SIDE,
            _ => s.chart_circumradius,
        } * (1.0 + SLACK)
            // A ship's query disk (radius 0.05) may leave D's box; 0.06 chart units cover it
            // wherever λ ≥ 5/6 (everywhere in D and its RP² ghosts' reach).
            + 0.06;
        // The largest footprint radius over D: at the centre for κ ≤ 0 (λ smallest there), at
        // the rim for κ > 0.
        let p_max = k.chart_radius(ROCK_RADIUS[0] + BULLET_RADIUS);
        let edge = kappa_geom::c(s.chart_circumradius, 0.0);
        let rho = [Complex::ZERO, edge]
            .iter()
            .filter_map(|z| chart_circle(k.value(), p_max, *z).map(|(_, r)| r))
            .fold(0.0_f64, f64::max);
        // Cells at least a footprint's diameter wide: a footprint meets at most 2 × 2 cells,
        // which the grid fills without a branch (a larger one, if any, takes a slow path).
        let cells = (2.0 * grid_half / (2.0 * rho * (1.0 + SLACK))).floor();
        let grid_n = if (1.0..=64.0).contains(&cells) {
            cells as usize
        } else {
            64
        };
        Self {
            cand_start,
            cand,
            image_start,
            image_normals,
            side_cols: core::array::from_fn(|b| {
                core::array::from_fn(|a| {
                    core::array::from_fn(|l| {
                        s.sides
                            .get(b * SIDE_LANES + l)
                            .map_or(0.0, |side| side.normal[a])
                    })
                })
            }),
            side_blocks: s.sides.len().div_ceil(SIDE_LANES),
            side_mask: (1u32 << s.sides.len()) - 1,
            classes,
            grid_half,
            grid_n,
            p_ship_query: k.chart_radius(SHIP_RADIUS - BULLET_RADIUS) * (1.0 + SLACK),
            inv_cell: grid_n as f64 / (2.0 * grid_half),
        }
    }

    /// The sides j of D with `n_j·x > threshold`, one bit each: every side in one fixed,
    /// branch-free loop. Each test is `n₀x₀ + n₁x₁ + n₂x₂` in that order (as
    /// `Surface::try_reduce_pose` computes it); a NaN test is false.
    #[inline]
    pub(crate) fn sides_above(&self, x: [f64; 3], threshold: f64) -> u32 {
        let mut m = 0u32;
        for (b, c) in self.side_cols[..self.side_blocks].iter().enumerate() {
            for (l, ((n0, n1), n2)) in c[0].iter().zip(&c[1]).zip(&c[2]).enumerate() {
                let d = n0 * x[0] + n1 * x[1] + n2 * x[2];
                m |= u32::from(d > threshold) << (b * SIDE_LANES + l);
            }
        }
        m & self.side_mask
    }

    #[inline]
    fn candidates(&self, mask: usize) -> &[u8] {
        let a = usize::from(self.cand_start[mask]);
        let b = usize::from(self.cand_start[mask + 1]);
        &self.cand[a..b]
    }

    #[inline]
    fn cell_coord(&self, x: f64) -> isize {
        ((x + self.grid_half) * self.inv_cell) as isize
    }

    #[inline]
    fn cell_of(&self, z: Complex) -> usize {
        let n = self.grid_n as isize;
        let ix = self.cell_coord(z.re).clamp(0, n - 1);
        let iy = self.cell_coord(z.im).clamp(0, n - 1);
        (iy * n + ix) as usize
    }
}

/// One image of a target body.
#[derive(Clone, Copy, Debug)]
struct Target {
    /// Index into rocks (class < 3) or ships (class 3).
    index: u32,
    class: u8,
    /// 0 = identity, i + 1 = `neighbours[i]`.
    deck: u8,
    /// The footprint circle against ship probes.
    centre_ship: Complex,
    rho2_ship: f64,
    /// The footprint circle against bullet probes (also the grid footprint).
    centre_bullet: Complex,
    rho2_bullet: f64,
    /// Cell range, inclusive.
    cells: [u16; 4],
}

/// Target images a grid cell holds inline; more go to [`Scratch::overflow`] (rare: a cell is a
/// footprint's diameter wide).
const LANES: usize = 8;

/// A grid cell: up to [`LANES`] target images with their bullet footprints, as columns, so a
/// bullet tests a whole cell with one fixed, branch-free loop. Lanes at or past the cell's
/// count hold stale data and are masked off.
#[derive(Clone, Copy, Debug, Default)]
#[repr(align(64))]
struct Cell {
    re: [f64; LANES],
    im: [f64; LANES],
    rho2: [f64; LANES],
    target: [u32; LANES],
}

/// A body near a side of D (its images through neighbours may reach D).
#[derive(Clone, Copy, Debug)]
struct Near {
    index: u32,
    class: u8,
    /// The sides it is near, one bit each.
    mask: u16,
}

/// Reused buffers of the broad phase (derived per step; not part of the state).
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    targets: Vec<Target>,
    near: Vec<Near>,
    /// `n² + 1` cells: the last one takes the grid's discarded inserts.
    cells: Vec<Cell>,
    /// Target images per cell (saturating; above [`LANES`] the rest are in `overflow`).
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

/// The bodies of one step, in id order.
pub(crate) struct Bodies<'a> {
    pub(crate) ships: &'a [Ship],
    pub(crate) rocks: &'a [Rock],
    pub(crate) bullets: &'a [Bullet],
}

impl Scratch {
    /// Push body `index`'s own image; if it is near a side of D, note it for
    /// [`Scratch::push_ghosts`] (a list, not a branch: near or not is a coin toss).
    #[inline]
    fn push_target(&mut self, t: &Tables, k: Kappa, index: u32, class: usize, pose: Isometry) {
        let cd = t.classes[class];
        let x = pose.embed_position(k);
        let mask = t.sides_above(x, cd.near_threshold);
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
                .fold(f64::NEG_INFINITY, |w, m| w.max(dot3(*m, x)));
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
    fn build_grid(&mut self, t: &Tables) {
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
    fn cell_hits(&self, c: usize, z: Complex) -> u32 {
        let cell = &self.cells[c];
        let mut m = 0u32;
        for i in 0..LANES {
            let (dx, dy) = (z.re - cell.re[i], z.im - cell.im[i]);
            m |= u32::from(dx * dx + dy * dy < cell.rho2[i]) << i;
        }
        m & ((1u32 << usize::from(self.counts[c]).min(LANES)) - 1)
    }

    /// The overflow images of cell `c` whose bullet footprint contains `z`.
    fn overflow_hits(&self, c: usize, z: Complex, out: &mut Vec<u32>) {
        for &(oc, ti) in &self.overflow {
            let tg = &self.targets[ti as usize];
            if oc as usize == c && (z - tg.centre_bullet).norm_sqr() < tg.rho2_bullet {
                out.push(ti);
            }
        }
    }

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

    fn detect_broad(&mut self, s: &Surface, bodies: &Bodies<'_>) {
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

    fn detect_naive(&mut self, s: &Surface, bodies: &Bodies<'_>) {
        let touch = |za: Complex, zb: Complex, r: f64| s.distance_reduced(za, zb) < r;
        for (bi, b) in bodies.bullets.iter().enumerate() {
            let zp = b.pose.position();
            for (ri, r) in bodies.rocks.iter().enumerate() {
                if touch(zp, r.pose.position(), BULLET_RADIUS + r.size.radius()) {
                    self.hits.push(Hit::BulletRock {
                        bullet: bi as u32,
                        rock: ri as u32,
                    });
                }
            }
            for (si, sh) in bodies.ships.iter().enumerate() {
                if touch(zp, sh.pose.position(), BULLET_RADIUS + SHIP_RADIUS) {
                    self.hits.push(Hit::BulletShip {
                        bullet: bi as u32,
                        ship: si as u32,
                    });
                }
            }
        }
        for (si, sh) in bodies.ships.iter().enumerate() {
            let zp = sh.pose.position();
            for (ri, r) in bodies.rocks.iter().enumerate() {
                if touch(zp, r.pose.position(), SHIP_RADIUS + r.size.radius()) {
                    self.hits.push(Hit::ShipRock {
                        ship: si as u32,
                        rock: ri as u32,
                    });
                }
            }
            for (sj, other) in bodies.ships.iter().enumerate().skip(si + 1) {
                if touch(zp, other.pose.position(), 2.0 * SHIP_RADIUS) {
                    self.hits.push(Hit::ShipShip {
                        a: si as u32,
                        b: sj as u32,
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::entity::{EntityId, RockSize};
    use crate::input::PlayerId;
    use kappa_geom::{Parity, c};

    /// SplitMix64 in [0, 1).
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random pose in D, mostly within 0.3 of the boundary (where images matter), by pulling
    /// chart points toward the rim of D's box and rejecting those outside D.
    fn pose_near_edge(s: &Surface, rng: &mut Rng) -> Isometry {
        let k = s.kappa;
        let half = match s.kind {
            SurfaceKind::Torus => TORUS_HALF_SIDE,
            _ => s.chart_circumradius,
        };
        loop {
            let u = 2.0 * rng.unit() - 1.0;
            let v = 2.0 * rng.unit() - 1.0;
            // Push |u|, |v| toward 1: most points land near the sides and corners.
            let f = |t: f64| t.signum() * t.abs().powf(0.3);
            let z = c(f(u) * half, f(v) * half);
            if s.contains(z) {
                let parity = if rng.unit() < 0.5 {
                    Parity::Even
                } else {
                    Parity::Odd
                };
                return Isometry::from_pose(k, z, 6.0 * rng.unit(), parity);
            }
        }
    }

    /// Bodies with the given poses: rocks of every size in turn, ships and bullets.
    fn bodies(
        rocks: impl Iterator<Item = Isometry>,
        ships: impl Iterator<Item = Isometry>,
        bullets: impl Iterator<Item = Isometry>,
    ) -> (Vec<Rock>, Vec<Ship>, Vec<Bullet>) {
        let id = |i: usize| EntityId(i as u32 + 1);
        let owner = PlayerId::new(0).expect("0 < MAX_PLAYERS");
        let rocks = rocks
            .enumerate()
            .map(|(i, pose)| Rock {
                id: id(i),
                size: RockSize::ALL[i % 3],
                pose,
                vel: Complex::ZERO,
                step: Isometry::IDENTITY,
            })
            .collect();
        let ships = ships
            .enumerate()
            .map(|(i, pose)| Ship {
                id: id(100 + i),
                owner,
                pose,
                vel: Complex::ZERO,
                turn_rate: 0.0,
                cooldown: 0,
                invulnerable: 0,
            })
            .collect();
        let bullets = bullets
            .enumerate()
            .map(|(i, pose)| Bullet {
                id: id(200 + i),
                owner,
                pose,
                vel: Complex::ZERO,
                range_left: 1.0,
                step: Isometry::IDENTITY,
                step_len: 0.0,
            })
            .collect();
        (rocks, ships, bullets)
    }

    /// Detect with both methods, assert the same hits; return (hits, overflowing images).
    fn same_hits(
        s: &Surface,
        (rocks, ships, bullets): &(Vec<Rock>, Vec<Ship>, Vec<Bullet>),
    ) -> (usize, usize) {
        let bodies = Bodies {
            ships,
            rocks,
            bullets,
        };
        let mut a = Scratch::default();
        let mut b = Scratch::default();
        a.detect(CollisionMode::BroadPhase, s, &bodies);
        b.detect(CollisionMode::Naive, s, &bodies);
        assert_eq!(a.hits, b.hits, "{}", s.kind);
        (a.hits.len(), a.overflow.len())
    }

    /// The broad phase finds exactly the naive hit set for random bodies near edges and
    /// corners, on every surface (the grid, the candidate tables and the chart-circle tests
    /// never drop a contact).
    #[test]
    fn broad_equals_naive_near_edges() {
        let mut rng = Rng(7);
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            let mut total = 0;
            for _ in 0..150 {
                let mut pose = || pose_near_edge(s, &mut rng);
                let rocks: Vec<_> = (0..24).map(|_| pose()).collect();
                let ships: Vec<_> = (0..8).map(|_| pose()).collect();
                let bullets: Vec<_> = (0..64).map(|_| pose()).collect();
                let set = bodies(rocks.into_iter(), ships.into_iter(), bullets.into_iter());
                total += same_hits(s, &set).0;
            }
            assert!(
                total > 500,
                "{kind}: only {total} contacts: the test is too sparse"
            );
        }
    }

    /// Crowds: dozens of rocks and ships piled into one spot near a side, so that cells
    /// overflow their lanes; the broad phase still finds exactly the naive hit set.
    #[test]
    fn crowded_cells_equal_naive() {
        let mut rng = Rng(11);
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            let k = s.kappa;
            let (mut total, mut overflowed) = (0, 0);
            for _ in 0..40 {
                let centre = pose_near_edge(s, &mut rng);
                let mut near = |spread: f64| {
                    let d = c(spread * (rng.unit() - 0.5), spread * (rng.unit() - 0.5));
                    let p = centre.compose(k, Isometry::translation_to(k, d));
                    s.try_reduce_pose(p).map_or(centre, |r| r.value)
                };
                let rocks: Vec<_> = (0..40).map(|_| near(0.3)).collect();
                let ships: Vec<_> = (0..8).map(|_| near(0.4)).collect();
                let bullets: Vec<_> = (0..64).map(|_| near(0.6)).collect();
                let set = bodies(rocks.into_iter(), ships.into_iter(), bullets.into_iter());
                let (hits, over) = same_hits(s, &set);
                total += hits;
                overflowed += over;
            }
            assert!(total > 500, "{kind}: only {total} contacts");
            assert!(
                overflowed > 100,
                "{kind}: only {overflowed} overflowing images"
            );
        }
    }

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
