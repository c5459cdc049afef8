//! Chart circles: the geodesic disks of the broad phase as exact circles of the conformal chart
//! (GEOMETRY.md §4), and a one-division pose position for culling.

use kappa_geom::{Complex, Isometry};

/// `P(0) = β/ᾱ = βα/|α|²` with one division: for culling only (the exact tests use
/// [`Isometry::position`], as the baseline does).
#[inline]
pub(crate) fn fast_position(p: Isometry) -> Complex {
    (p.beta * p.alpha).scale(1.0 / p.alpha.norm_sqr())
}

/// The chart circle of the geodesic disk of radius R around chart point c, from `p = tan_κ(R/2)`
/// (§4): centre `c(1+κp²)/D`, radius `p(1+κ|c|²)/D`, `D = 1 − κ²p²|c|²`. `None` when `D ≤ 0`
/// (κ > 0: the disk contains ∞, so it is far from D).
#[inline]
pub(crate) fn chart_circle(k: f64, p: f64, c: Complex) -> Option<(Complex, f64)> {
    let c2 = c.norm_sqr();
    let d = 1.0 - k * k * p * p * c2;
    if !(d > 0.0) {
        return None;
    }
    let inv = 1.0 / d;
    Some((c.scale((1.0 + k * p * p) * inv), p * (1.0 + k * c2) * inv))
}

/// [`chart_circle`] for two radii at once around the position `P(0) = βα/|α|²` of a pose,
/// with one division for both and none for the position: in terms of `A = |α|²`, `B = |β|²`,
/// the centre is `βα(1+κp²)/Dₚ` and the radius `p(A+κB)/Dₚ` with `Dₚ = A − κ²p²B`.
#[inline]
pub(crate) fn pose_chart_circles(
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
