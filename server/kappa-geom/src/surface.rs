//! The three closed surfaces, as data (GEOMETRY.md §7).
//!
//! A surface is a fundamental domain D around the chart origin (a Dirichlet domain of 0) whose
//! sides are glued by deck isometries. One [`Surface`] type holds, for each side, its unit normal
//! in the model (so that `n·X(z)` is `sin_κ` of the signed distance, positive beyond the side) and
//! the pairing that maps D onto the tile across it, plus the neighbour set N (the deck elements of
//! the tiles that touch D). Every algorithm below — reduction, ghosts, distance, interpolation — is
//! written once against that data.

use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, SQRT_2};
use core::fmt;
use core::str::FromStr;
use std::sync::LazyLock;

use glam::DVec3;

use crate::complex::{Complex, c};
use crate::isometry::{Isometry, Parity, distance_to_image};
use crate::kappa::Kappa;
use crate::lie::log;

/// A point counts as beyond a side when `sin_κ(signed distance) > REDUCE_TOLERANCE` (§7.3).
pub const REDUCE_TOLERANCE: f64 = 1e-12;
/// A reduction that needs more steps than this is refused (the point is absurdly far out; one game
/// tick needs at most 4, a point 20 units out on the octagon 17).
pub const MAX_REDUCE_STEPS: u32 = 10_000;
/// Half the side of the flat torus' square, `s = 2^{−3/4}`: corners at chart radius `2^{−1/4}`,
/// the octagon's (§7.1).
pub const TORUS_HALF_SIDE: f64 = 0.594_603_557_501_360_5;

/// Which of the three closed surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SurfaceKind {
    /// The flat torus, κ = 0: a square with opposite sides glued.
    Torus,
    /// The elliptic plane RP², κ = +1: a disk with antipodal rim points glued (non-orientable).
    Elliptic,
    /// The genus-2 surface, κ = −1: a regular octagon with angles π/4, opposite sides glued.
    Genus2,
}

impl SurfaceKind {
    /// All three, in a fixed order.
    pub const ALL: [Self; 3] = [Self::Torus, Self::Elliptic, Self::Genus2];

    /// The wire and CLI name: `torus`, `elliptic`, `genus2`.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Torus => "torus",
            Self::Elliptic => "elliptic",
            Self::Genus2 => "genus2",
        }
    }

    /// The curvature this surface is played in: 0, +1, −1.
    #[must_use]
    pub const fn kappa(self) -> Kappa {
        match self {
            Self::Torus => Kappa::FLAT,
            Self::Elliptic => Kappa::ELLIPTIC,
            Self::Genus2 => Kappa::HYPERBOLIC,
        }
    }

    /// The surface's data (built once).
    #[must_use]
    pub fn surface(self) -> &'static Surface {
        match self {
            Self::Torus => &TORUS,
            Self::Elliptic => &ELLIPTIC,
            Self::Genus2 => &GENUS2,
        }
    }
}

impl fmt::Display for SurfaceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The byte codes of the surfaces, written once: the wire protocol's `Welcome.surface`
/// (`kappa-proto`'s `SurfaceCode`) and the replay format both use them.
impl SurfaceKind {
    /// The byte code: 0 torus, 1 elliptic, 2 genus2 (the index in [`SurfaceKind::ALL`]).
    #[inline]
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            Self::Torus => 0,
            Self::Elliptic => 1,
            Self::Genus2 => 2,
        }
    }

    /// The surface of a byte code; `None` for 3 and above.
    #[inline]
    #[must_use]
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Self::Torus),
            1 => Some(Self::Elliptic),
            2 => Some(Self::Genus2),
            _ => None,
        }
    }
}

/// The error of parsing a [`SurfaceKind`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownSurface(pub String);

impl fmt::Display for UnknownSurface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown surface {:?} (expected torus, elliptic or genus2)",
            self.0
        )
    }
}

impl std::error::Error for UnknownSurface {}

impl FromStr for SurfaceKind {
    type Err = UnknownSurface;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "torus" => Ok(Self::Torus),
            "elliptic" => Ok(Self::Elliptic),
            "genus2" => Ok(Self::Genus2),
            other => Err(UnknownSurface(other.to_owned())),
        }
    }
}

/// One side of the fundamental domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    /// Unit normal in the model: `n·X(z) = sin_κ(signed distance to the side)`, > 0 beyond it.
    pub normal: DVec3,
    /// The deck element that maps D onto the tile across this side.
    pub pairing: Isometry,
    /// Its inverse: what a point beyond this side is mapped back by.
    pub pairing_inv: Isometry,
}

impl Side {
    #[inline]
    fn test(&self, x: DVec3) -> f64 {
        // `n₀x₀ + n₁x₁ + n₂x₂`, in that order (the sim's side tests repeat it bit for bit).
        self.normal.dot(x)
    }
}

/// Why a reduction failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReduceError {
    /// The input has a NaN or an infinity (or is outside the chart for κ < 0).
    NotFinite,
    /// More than [`MAX_REDUCE_STEPS`] steps: the point is absurdly far from the domain.
    TooFar,
}

impl fmt::Display for ReduceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => f.write_str("point is not a finite chart point"),
            Self::TooFar => write!(
                f,
                "point is too far from the domain (more than {MAX_REDUCE_STEPS} reduction steps)"
            ),
        }
    }
}

impl std::error::Error for ReduceError {}

/// A result of reduction: the reduced value and the deck element `h` applied (`value = h·input`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reduced<T> {
    /// The reduced point or pose, inside D.
    pub value: T,
    /// The deck element applied on the left; its parity says whether the body came back mirrored.
    pub deck: Isometry,
}

/// A closed surface: fundamental domain, gluing, neighbour set and constants (§7).
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Which surface.
    pub kind: SurfaceKind,
    /// Its curvature.
    pub kappa: Kappa,
    /// The sides of D with their pairings.
    pub sides: Vec<Side>,
    /// The neighbour set N: deck elements g whose tiles g·D touch D, in a fixed order (torus 8,
    /// RP² 1, octagon 48). `{id} ∪ N` are the images checked for distances and ghosts.
    pub neighbours: Vec<Isometry>,
    /// Euler characteristic χ (0, 1, −2).
    pub chi: i32,
    /// Metric area (`4√2`, `2π`, `4π`); Gauss–Bonnet: `κ·area = 2πχ`.
    pub area: f64,
    /// Metric distance from 0 to the farthest point of D (a corner; RP²: the rim).
    pub circumradius: f64,
    /// Metric distance from 0 to the nearest point of the boundary of D.
    pub inradius: f64,
    /// Chart radius of the farthest point of D (§8's ρ, used to map one surface onto another).
    pub chart_circumradius: f64,
    /// Half the side of the chart square `|x|, |y| ≤ h` around 0 that holds D, what a sampler
    /// or a grid over D covers: the torus' half side `2^{−3/4}` (its square is D itself), else
    /// [`Surface::chart_circumradius`].
    pub chart_box_half: f64,
    /// `tan_κ(inradius/2)²`: points with `|z|²` below this are inside D, no side test needed.
    inner_chart_radius_sq: f64,
}

static TORUS: LazyLock<Surface> = LazyLock::new(Surface::build_torus);
static ELLIPTIC: LazyLock<Surface> = LazyLock::new(|| Surface::build_elliptic(Kappa::ELLIPTIC));
static GENUS2: LazyLock<Surface> = LazyLock::new(|| Surface::build_genus2(Kappa::HYPERBOLIC));

impl Surface {
    /// The surface of `kind` scaled to curvature `k` (§1 scaling: lengths ×1/√|κ|): the elliptic
    /// plane for any κ > 0, the genus-2 surface for any κ < 0, the torus for κ = 0 only.
    /// `None` when the sign of κ does not fit the kind.
    #[must_use]
    pub fn with_kappa(kind: SurfaceKind, k: Kappa) -> Option<Self> {
        let kv = k.value();
        match kind {
            SurfaceKind::Torus if kv == 0.0 => Some(Self::build_torus()),
            SurfaceKind::Elliptic if kv > 0.0 => Some(Self::build_elliptic(k)),
            SurfaceKind::Genus2 if kv < 0.0 => Some(Self::build_genus2(k)),
            _ => None,
        }
    }

    #[expect(
        clippy::too_many_arguments,
        reason = "private constructor listing every constant once"
    )]
    fn finish(
        kind: SurfaceKind,
        kappa: Kappa,
        sides: Vec<Side>,
        neighbours: Vec<Isometry>,
        chi: i32,
        area: f64,
        circumradius: f64,
        inradius: f64,
        chart_box_half: Option<f64>,
    ) -> Self {
        let rin = kappa.chart_radius(inradius);
        let chart_circumradius = kappa.chart_radius(circumradius);
        Self {
            kind,
            kappa,
            sides,
            neighbours,
            chi,
            area,
            circumradius,
            inradius,
            chart_circumradius,
            chart_box_half: chart_box_half.unwrap_or(chart_circumradius),
            inner_chart_radius_sq: rin * rin,
        }
    }

    fn side(kappa: Kappa, normal: DVec3, pairing: Isometry) -> Side {
        let pairing = pairing.renormalized(kappa);
        Side {
            normal,
            pairing,
            pairing_inv: pairing.inverse(),
        }
    }

    fn build_torus() -> Self {
        let k = Kappa::FLAT;
        let s = TORUS_HALF_SIDE;
        let translate = |v: Complex| Isometry::new(Complex::ONE, v);
        let sides = (0..4)
            .map(|j| {
                let (cs, sn) = quarter_turn(j);
                // n·X = 2x·cos + 2y·sin − 2s = 2·(signed chart distance) = metric distance.
                Self::side(
                    k,
                    DVec3::new(-2.0 * s, cs, sn),
                    translate(c(2.0 * s * cs, 2.0 * s * sn)),
                )
            })
            .collect();
        let mut neighbours = Vec::with_capacity(8);
        for m in -1..=1 {
            for n in -1..=1 {
                if (m, n) != (0, 0) {
                    neighbours.push(translate(c(2.0 * s * f64::from(m), 2.0 * s * f64::from(n))));
                }
            }
        }
        let corner = s * SQRT_2; // 2^{−1/4}
        Self::finish(
            SurfaceKind::Torus,
            k,
            sides,
            neighbours,
            0,
            16.0 * s * s,
            2.0 * corner,
            2.0 * s,
            Some(s),
        )
    }

    fn build_elliptic(k: Kappa) -> Self {
        let r = 1.0 / k.sqrt_abs(); // rim at chart radius 1/√κ
        // J(z) = −1/(κz̄) = (0, −1/√κ, odd): antipodal map, no fixed point, orientation reversing.
        let j = Isometry::with_parity(Complex::ZERO, c(-r, 0.0), Parity::Odd);
        // Beyond the rim ⇔ X₀ < 0; sin_κ(dist) = −X₀/√κ.
        let sides = vec![Self::side(k, DVec3::new(-r, 0.0, 0.0), j)];
        let quarter = FRAC_PI_2 * r;
        Self::finish(
            SurfaceKind::Elliptic,
            k,
            sides,
            vec![j],
            1,
            2.0 * PI / k.value(),
            quarter,
            quarter,
            None,
        )
    }

    fn build_genus2(k: Kappa) -> Self {
        let scale = 1.0 / k.sqrt_abs();
        let a = 1.0 + SQRT_2;
        let b = (2.0 + 2.0 * SQRT_2).sqrt();
        let sides: Vec<Side> = (0..8)
            .map(|j| {
                let e = eighth_turn(j);
                // σ_j = (1+√2)Re(e^{−ijπ/4}z)·2/(1−|z|²) − √(2+2√2)·X₀, scaled to curvature κ.
                Self::side(
                    k,
                    DVec3::new(-b * scale, a * e.re, a * e.im),
                    Isometry::new(c(a, 0.0), e.scale(b * scale)),
                )
            })
            .collect();
        let g: Vec<Isometry> = sides.iter().map(|s| s.pairing).collect();
        // The 8 tiles around vertex v_j are P·D for the prefixes P of
        // g_j g_{j+3} g_{j+6} g_{j+1} g_{j+4} g_{j+7} g_{j+2} (§7.3).
        let mut neighbours: Vec<Isometry> = Vec::with_capacity(48);
        for j in 0..8 {
            let mut p = Isometry::IDENTITY;
            for step in [0, 3, 6, 1, 4, 7, 2] {
                p = p.compose(k, g[(j + step) % 8]);
                let centre = p.position();
                let duplicate = neighbours
                    .iter()
                    .any(|q| (q.position() - centre).abs() < 1e-9 * scale);
                if !duplicate {
                    neighbours.push(p);
                }
            }
        }
        let s = scale;
        Self::finish(
            SurfaceKind::Genus2,
            k,
            sides,
            neighbours,
            -2,
            4.0 * PI * s * s,
            libm::acosh(3.0 + 2.0 * SQRT_2) * s,
            libm::acosh(1.0 + SQRT_2) * s,
            None,
        )
    }

    /// The largest side test `max_j n_j·X` and its (first) index.
    #[inline]
    fn worst_side(&self, x: DVec3) -> (usize, f64) {
        let mut best = (0, f64::NEG_INFINITY);
        for (j, side) in self.sides.iter().enumerate() {
            let t = side.test(x);
            if t > best.1 {
                best = (j, t);
            }
        }
        best
    }

    /// `sin_κ` of the largest signed distance from `z` to a side: ≤ 0 inside D.
    #[must_use]
    pub fn side_excess(&self, z: Complex) -> f64 {
        self.worst_side(self.kappa.embed(z)).1
    }

    /// Whether `z` lies in the closed domain D (up to [`REDUCE_TOLERANCE`]).
    #[must_use]
    pub fn contains(&self, z: Complex) -> bool {
        self.kappa.in_chart(z) && self.side_excess(z) <= REDUCE_TOLERANCE
    }

    /// Reduce a point into D: while it lies beyond a side, map it back across that side.
    ///
    /// # Errors
    /// [`ReduceError::NotFinite`] for a NaN, an infinity or (κ < 0) a point off the chart;
    /// [`ReduceError::TooFar`] after [`MAX_REDUCE_STEPS`] steps.
    pub fn try_reduce_point(&self, z: Complex) -> Result<Reduced<Complex>, ReduceError> {
        let k = self.kappa;
        if !k.in_chart(z) {
            return Err(ReduceError::NotFinite);
        }
        let mut z = z;
        let mut deck = Isometry::IDENTITY;
        if z.norm_sqr() < self.inner_chart_radius_sq {
            return Ok(Reduced { value: z, deck });
        }
        for _ in 0..MAX_REDUCE_STEPS {
            let (j, t) = self.worst_side(k.embed(z));
            if !(t > REDUCE_TOLERANCE) {
                return Ok(Reduced { value: z, deck });
            }
            let g = self.sides[j].pairing_inv;
            z = g.apply(k, z);
            deck = g.compose(k, deck);
            if !k.in_chart(z) {
                return Err(ReduceError::NotFinite);
            }
        }
        Err(ReduceError::TooFar)
    }

    /// Reduce a pose into D by left multiplication with deck elements (`P ← g·P`); body
    /// velocities, being in the body frame, are untouched. The returned deck element's parity
    /// says whether the body came back mirrored (only on RP²).
    ///
    /// # Errors
    /// As [`Surface::try_reduce_point`].
    pub fn try_reduce_pose(&self, pose: Isometry) -> Result<Reduced<Isometry>, ReduceError> {
        let k = self.kappa;
        if !pose.is_finite() {
            return Err(ReduceError::NotFinite);
        }
        let mut p = pose;
        let mut deck = Isometry::IDENTITY;
        for _ in 0..MAX_REDUCE_STEPS {
            // |a|² < ρ_in² ⇔ |β|² < ρ_in²|α|²: inside the inscribed circle, nothing to test.
            if p.beta.norm_sqr() < self.inner_chart_radius_sq * p.alpha.norm_sqr() {
                return Ok(Reduced { value: p, deck });
            }
            let (j, t) = self.worst_side(p.embed_position(k));
            if !(t > REDUCE_TOLERANCE) {
                return if t.is_nan() {
                    Err(ReduceError::NotFinite)
                } else {
                    Ok(Reduced { value: p, deck })
                };
            }
            let g = self.sides[j].pairing_inv;
            p = g.compose(k, p);
            deck = g.compose(k, deck);
        }
        Err(ReduceError::TooFar)
    }

    /// [`Surface::try_reduce_pose`] for a pose known to be near D (a simulation step).
    ///
    /// # Panics
    /// If the pose is not finite or absurdly far out — a broken invariant of the caller.
    #[must_use]
    pub fn reduce_pose(&self, pose: Isometry) -> Reduced<Isometry> {
        self.try_reduce_pose(pose)
            .expect("pose to reduce must be finite and near the domain")
    }

    /// The images `g·P`, g ∈ N, of a body of metric radius `r` at pose `P` (in D) that reach into
    /// D — what must be drawn, or collided, beyond the glued sides. Appends to `out` (no
    /// allocation when it has capacity). Filters (§7.3, both provably necessary): `max_j n_j·X <
    /// sin_κ r` and `d(g(c), 0) < circumradius + r`; none when `d(0, c) + r ≤ inradius`.
    pub fn ghosts(&self, pose: Isometry, r: f64, out: &mut Vec<Isometry>) {
        let k = self.kappa;
        let d0 = k.two_arctan_ratio(pose.beta.abs(), pose.alpha.abs());
        if d0 + r <= self.inradius {
            return;
        }
        let sin_r = k.sin(r);
        let reach = self.circumradius + r;
        for g in &self.neighbours {
            let q = g.compose(k, pose);
            if self.worst_side(q.embed_position(k)).1 < sin_r
                && k.two_arctan_ratio(q.beta.abs(), q.alpha.abs()) < reach
            {
                out.push(q);
            }
        }
    }

    /// The surface distance of two points already in D: the minimum over `{id} ∪ N` of
    /// `d(z₁, g z₂)`. Exact whenever it is below the distance from D to the nearest non-touching
    /// tile (octagon: ≈ 2.2568; torus and RP²: always).
    #[must_use]
    pub fn distance_reduced(&self, z1: Complex, z2: Complex) -> f64 {
        let k = self.kappa;
        let mut best = k.distance(z1, z2);
        for g in &self.neighbours {
            let d = distance_to_image(k, z1, *g, z2);
            if d < best {
                best = d;
            }
        }
        best
    }

    /// `target` as seen from `frame`: among the images `{id} ∪ N` of `target`, the one nearest
    /// to the frame's origin, in the frame's own chart (`frame⁻¹·g·target`). In that chart the
    /// geodesics from the frame's origin are rays, so the result's `arg` is the bearing
    /// (positive: to the frame's own left) and its modulus grows with the surface distance.
    /// What the bots steer by.
    #[must_use]
    pub fn in_frame_nearest(&self, frame: Isometry, target: Complex) -> Complex {
        let k = self.kappa;
        let inv = frame.inverse();
        let mut best = inv.apply(k, target);
        for g in &self.neighbours {
            let w = inv.apply(k, g.apply(k, target));
            if w.norm_sqr() < best.norm_sqr() {
                best = w;
            }
        }
        best
    }

    /// The surface distance of any two chart points (both reduced first).
    ///
    /// # Errors
    /// As [`Surface::try_reduce_point`].
    pub fn try_distance(&self, z1: Complex, z2: Complex) -> Result<f64, ReduceError> {
        let a = self.try_reduce_point(z1)?.value;
        let b = self.try_reduce_point(z2)?.value;
        Ok(self.distance_reduced(a, b))
    }

    /// Among `{id} ∪ N`, the image `g·P₁` with the parity of `P₀` whose position is nearest to
    /// `P₀`'s: the lift used to interpolate or to compare two poses across a glued side.
    #[must_use]
    pub fn nearest_lift(&self, p0: Isometry, p1: Isometry) -> Option<Isometry> {
        let k = self.kappa;
        let z0 = p0.position();
        let z1 = p1.position();
        let mut best: Option<(f64, Isometry)> = None;
        let candidates = core::iter::once(&Isometry::IDENTITY).chain(self.neighbours.iter());
        for g in candidates {
            if g.parity.xor(p1.parity) != p0.parity {
                continue;
            }
            let d = distance_to_image(k, z0, *g, z1);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, *g));
            }
        }
        best.map(|(_, g)| g.compose(k, p1))
    }

    /// Interpolate between two snapshot poses (§5): lift `P₁` to the image nearest `P₀` with the
    /// same parity, `ξ = log(P₀⁻¹P₁')`, `P(t) = P₀·exp(tξ)`, reduced. Exact for motion at constant
    /// body velocity. Falls back to the nearer endpoint if no lift has `P₀`'s parity (impossible
    /// for poses on the same surface).
    #[must_use]
    pub fn interpolate(&self, p0: Isometry, p1: Isometry, t: f64) -> Isometry {
        let k = self.kappa;
        let Some(lift) = self.nearest_lift(p0, p1) else {
            return if t < 0.5 { p0 } else { p1 };
        };
        let rel = p0.inverse().compose(k, lift);
        let xi = log(k, rel);
        let p = p0.compose(k, xi.exp(k, t));
        self.try_reduce_pose(p).map_or(p, |r| r.value)
    }
}

/// `(cos, sin)` of `jπ/2`, exact.
fn quarter_turn(j: i32) -> (f64, f64) {
    match j.rem_euclid(4) {
        0 => (1.0, 0.0),
        1 => (0.0, 1.0),
        2 => (-1.0, 0.0),
        _ => (0.0, -1.0),
    }
}

/// `e^{ijπ/4}`, with the axis directions exact.
fn eighth_turn(j: i32) -> Complex {
    let (cs, sn) = quarter_turn(j.div_euclid(2));
    if j.rem_euclid(2) == 0 {
        c(cs, sn)
    } else {
        // e^{i(2m+1)π/4} = e^{imπ/2}·e^{iπ/4}
        c(cs, sn) * Complex::cis(FRAC_PI_4)
    }
}
