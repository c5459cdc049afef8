//! The reduction fast path of the step: a moved pose back into D with the fewest side tests.
//!
//! A pose strictly inside D's inscribed circle is returned at once; one past it gets every side
//! test in one branch-free pass ([`crate::tables::SideTests::above`], the same arithmetic in the
//! same order as `Surface::try_reduce_pose`), and only a pose beyond some side calls the kernel.
//! Every result is bit for bit what `try_reduce_pose` returns.

use kappa_geom::surface::REDUCE_TOLERANCE;
use kappa_geom::{Isometry, Surface};

use crate::tables::tables;

/// Reduce a moved pose on `s`; on the (impossible for bounded speeds, finite poses) failure keep
/// `previous`.
///
/// `inner_sq` is [`inner_chart_radius_sq`]: a pose strictly inside that circle is returned as it
/// is, exactly what `try_reduce_pose` returns for it, without the call.
#[inline]
pub(crate) fn reduce_on(
    s: &Surface,
    inner_sq: f64,
    pose: Isometry,
    previous: Isometry,
) -> Isometry {
    if inside_inner(inner_sq, pose) {
        return pose;
    }
    reduce_outer(s, pose, || previous)
}

/// Whether `pose` is strictly inside the circle [`inner_chart_radius_sq`].
#[inline]
pub(crate) fn inside_inner(inner_sq: f64, pose: Isometry) -> bool {
    pose.beta.norm_sqr() < inner_sq * pose.alpha.norm_sqr()
}

/// [`reduce_on`] past its inner-circle test; `previous` is called only if the reduction fails.
#[inline]
pub(crate) fn reduce_outer(
    s: &Surface,
    pose: Isometry,
    previous: impl FnOnce() -> Isometry,
) -> Isometry {
    // `try_reduce_pose`'s own first test, same arithmetic in the same order: inside every
    // side (up to its tolerance), the pose is returned as it is.
    // (No side above the tolerance: its largest test, as `worst_side` finds it, is not
    // either; NaN tests are skipped by both.)
    let x = pose.embed_position(s.kappa);
    if tables(s.kind).sides.above(x, REDUCE_TOLERANCE) == 0 {
        return pose;
    }
    match s.try_reduce_pose(pose) {
        Ok(r) => r.value,
        Err(e) => {
            debug_assert!(false, "reduction failed ({e}) for {pose:?}");
            previous()
        }
    }
}

/// `tan_κ(inradius/2)²·(1 − 10⁻⁹)`: a point with `|a|²` below it is inside the inscribed circle
/// of D by a margin that covers `kappa-geom`'s own rounding of the same bound, so its reduction
/// is the identity.
pub(crate) fn inner_chart_radius_sq(s: &Surface) -> f64 {
    let r = s.kappa.chart_radius(s.inradius);
    r * r * (1.0 - 1e-9)
}
