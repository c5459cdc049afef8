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

#[cfg(test)]
mod tests {
    use kappa_geom::{Isometry, Parity, SurfaceKind, c};

    use super::{inner_chart_radius_sq, reduce_on};
    use crate::tables::tables;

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

    fn bits(p: Isometry) -> [u64; 5] {
        [
            p.alpha.re.to_bits(),
            p.alpha.im.to_bits(),
            p.beta.re.to_bits(),
            p.beta.im.to_bits(),
            u64::from(p.parity.bit()),
        ]
    }

    /// Random poses over D's chart box and a margin beyond it (inside, near and past the
    /// sides), both parities.
    fn poses(kind: SurfaceKind, rng: &mut Rng, n: usize) -> Vec<Isometry> {
        let s = kind.surface();
        let k = s.kappa;
        let h = 1.2 * s.chart_box_half;
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let z = c(h * (2.0 * rng.unit() - 1.0), h * (2.0 * rng.unit() - 1.0));
            if !k.in_chart(z) || k.w(z) < 0.05 {
                continue; // κ < 0: off the disk, or so near its rim that D is far away
            }
            let parity = if rng.unit() < 0.5 {
                Parity::Even
            } else {
                Parity::Odd
            };
            out.push(Isometry::from_pose(k, z, 6.0 * rng.unit(), parity));
        }
        out
    }

    /// The step's fast path returns bit for bit what the kernel's `try_reduce_pose` returns,
    /// for poses that stay and poses that move, on every surface.
    #[test]
    fn fast_path_is_the_kernel_reduction() {
        let mut rng = Rng(5);
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            let inner = inner_chart_radius_sq(s);
            let (mut kept, mut moved) = (0, 0);
            for p in poses(kind, &mut rng, 40_000) {
                let want = s.try_reduce_pose(p).expect("a finite pose near D reduces");
                let got = reduce_on(s, inner, p, Isometry::IDENTITY);
                assert_eq!(bits(got), bits(want.value), "{kind}: {p:?}");
                if bits(want.value) == bits(p) {
                    kept += 1;
                } else {
                    moved += 1;
                }
            }
            assert!(
                kept > 5000 && moved > 5000,
                "{kind}: {kept} kept, {moved} moved: the sweep misses a branch"
            );
        }
    }

    /// Each bit of `SideTests::above` is the kernel's side test `n_j·X > threshold`.
    #[test]
    fn side_tests_are_the_kernel_side_tests() {
        let mut rng = Rng(9);
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            let t = tables(kind);
            for p in poses(kind, &mut rng, 5_000) {
                let x = p.embed_position(s.kappa);
                for threshold in [-0.3, -1e-3, 0.0, kappa_geom::surface::REDUCE_TOLERANCE, 0.2] {
                    let want = s.sides.iter().enumerate().fold(0u32, |m, (j, side)| {
                        m | u32::from(side.normal.dot(x) > threshold) << j
                    });
                    assert_eq!(
                        t.sides.above(x, threshold),
                        want,
                        "{kind}: {x:?} {threshold}"
                    );
                }
            }
        }
    }
}
