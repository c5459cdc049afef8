//! Constructions: midpoints, half-turns, reflections, bisectors, circles, lines (GEOMETRY.md §4).

use glam::DVec3;

use crate::complex::Complex;
use crate::isometry::Isometry;
use crate::kappa::Kappa;

/// `mid(0, a) = a/(1+√(1+κ|a|²))`, every κ, no case split.
#[inline]
#[must_use]
pub fn midpoint_from_origin(k: Kappa, a: Complex) -> Complex {
    a.scale(1.0 / (1.0 + k.w(a).sqrt()))
}

/// The geodesic midpoint of `z₁` and `z₂`: `T_{z₁}⁻¹(mid(0, T_{z₁} z₂))`.
#[must_use]
pub fn midpoint(k: Kappa, z1: Complex, z2: Complex) -> Complex {
    let t = Isometry::translation_to(k, z1);
    let local = t.inverse().apply(k, z2);
    t.apply(k, midpoint_from_origin(k, local))
}

/// The half-turn about `mid(0, a)`, swapping 0 and a: `H_a(z) = (a − z)/(1 + κāz)` (orientation
/// preserving). For other centres conjugate by a pose.
#[inline]
#[must_use]
pub fn half_turn(k: Kappa, a: Complex, z: Complex) -> Complex {
    (a - z) / (Complex::ONE + (a.conj() * z).scale(k.value()))
}

/// Reflection in the perpendicular bisector of 0 and a (orientation reversing, fixes the
/// bisector): `σ_a(z) = (a/ā)·(ā − z̄)/(1 + κaz̄)`. This is what the seed paper's "mirroring"
/// meant; its printed formula is wrong (GEOMETRY.md §0).
#[inline]
#[must_use]
pub fn bisector_reflection(k: Kappa, a: Complex, z: Complex) -> Complex {
    (a / a.conj()) * (a.conj() - z.conj()) / (Complex::ONE + (a * z.conj()).scale(k.value()))
}

/// The bisector function of 0 and a: `κ|a|²|z|² + 2Re(āz) − |a|²`, < 0 exactly where z is nearer
/// to 0, 0 on the bisector (eq 8).
#[inline]
#[must_use]
pub fn bisector_side(k: Kappa, a: Complex, z: Complex) -> f64 {
    let a2 = a.norm_sqr();
    k.value() * a2 * z.norm_sqr() + 2.0 * a.dot(z) - a2
}

/// A chart circle `|z − centre| = radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartCircle {
    /// Chart centre (not the geodesic centre).
    pub centre: Complex,
    /// Chart radius, > 0.
    pub radius: f64,
    /// κ > 0 only: the geodesic disk is the *outside* of this chart circle (it contains ∞).
    pub exterior: bool,
}

/// The bisector of 0 and a as a chart circle, κ ≠ 0: centre `−a/(κ|a|²)`, radius²
/// `(1+κ|a|²)/(κ²|a|²)` (the seed paper's form is right only for κ = ±1). `None` for κ = 0 (a
/// line) or a = 0.
#[must_use]
pub fn bisector_circle(k: Kappa, a: Complex) -> Option<ChartCircle> {
    let a2 = a.norm_sqr();
    let kv = k.value();
    if kv == 0.0 || a2 == 0.0 {
        return None;
    }
    Some(ChartCircle {
        centre: -a.scale(1.0 / (kv * a2)),
        radius: (k.w(a) / (kv * kv * a2)).sqrt(),
        exterior: false,
    })
}

/// The geodesic circle with centre `o` and metric radius `r` as a chart circle (paper III.C):
/// `p = tan_κ(r/2)`, `D = 1 − κ²p²|O|²`, centre `O(1+κp²)/D`, radius `p(1+κ|O|²)/D`.
/// κ > 0 with D < 0: the disk is the exterior. `None` when D = 0 (the circle is a line) or the
/// inputs are not finite.
#[must_use]
pub fn geodesic_circle(k: Kappa, o: Complex, r: f64) -> Option<ChartCircle> {
    let p = k.chart_radius(r);
    let kv = k.value();
    let d = 1.0 - kv * kv * p * p * o.norm_sqr();
    if d == 0.0 || !d.is_finite() || !p.is_finite() {
        return None;
    }
    let centre = o.scale((1.0 + kv * p * p) / d);
    let radius = p * k.w(o) / d;
    Some(ChartCircle {
        centre,
        radius: radius.abs(),
        exterior: d < 0.0,
    })
}

/// A geodesic `{z : n·X(z) = 0}` given by its normal in the model (§4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodesic {
    /// The normal `n`, scaled so that `√(n₁² + n₂² + κn₀²) = 1`.
    pub normal: DVec3,
}

impl Geodesic {
    /// The geodesic through two distinct points: `n = X(p₁) × X(p₂)`, normalised. `None` when the
    /// points coincide (or are antipodal for κ > 0).
    #[must_use]
    pub fn through(k: Kappa, p1: Complex, p2: Complex) -> Option<Self> {
        Self::from_normal(k, k.embed(p1).cross(k.embed(p2)))
    }

    /// From any normal, normalised; `None` if `n₁² + n₂² + κn₀² ≤ 0` (not a geodesic).
    #[must_use]
    pub fn from_normal(k: Kappa, n: DVec3) -> Option<Self> {
        let q = n.y * n.y + n.z * n.z + k.value() * n.x * n.x;
        if !(q > 0.0) || !q.is_finite() {
            return None;
        }
        let s = 1.0 / q.sqrt();
        Some(Self { normal: n * s })
    }

    /// `sin_κ` of the signed distance from `z` to this geodesic, from the model point `x = X(z)`.
    #[inline]
    #[must_use]
    pub fn sin_signed_distance_embedded(self, x: DVec3) -> f64 {
        self.normal.dot(x)
    }

    /// The signed metric distance from `z` to this geodesic (positive on the side `n` points to).
    #[must_use]
    pub fn signed_distance(self, k: Kappa, z: Complex) -> f64 {
        k.arcsin(self.sin_signed_distance_embedded(k.embed(z)))
    }
}
