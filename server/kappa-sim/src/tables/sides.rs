//! [`SideTests`]: the side tests `n_j·X` of D for every side in one fixed, branch-free loop.

use kappa_geom::{DVec3, Surface};

use super::MAX_SIDES;

/// Sides tested per block of [`SideTests::above`] (one block for the torus and RP², two for
/// the octagon).
const SIDE_LANES: usize = 4;

/// The side normals of D as columns in blocks of [`SIDE_LANES`] (`cols[b][a][l]` = component a
/// of side `b·SIDE_LANES + l`), the last block padded; `mask` masks the padding off.
#[derive(Debug)]
pub(crate) struct SideTests {
    cols: [[[f64; SIDE_LANES]; 3]; MAX_SIDES / SIDE_LANES],
    blocks: usize,
    mask: u32,
}

impl SideTests {
    /// The side tests of `s` (at most [`MAX_SIDES`] sides).
    pub(super) fn new(s: &Surface) -> Self {
        Self {
            cols: core::array::from_fn(|b| {
                core::array::from_fn(|a| {
                    core::array::from_fn(|l| {
                        s.sides
                            .get(b * SIDE_LANES + l)
                            .map_or(0.0, |side| side.normal[a])
                    })
                })
            }),
            blocks: s.sides.len().div_ceil(SIDE_LANES),
            mask: (1u32 << s.sides.len()) - 1,
        }
    }

    /// The sides j of D with `n_j·x > threshold`, one bit each: every side in one fixed,
    /// branch-free loop. Each test is `n₀x₀ + n₁x₁ + n₂x₂` in that order (as
    /// `Surface::try_reduce_pose` computes it); a NaN test is false.
    #[inline]
    pub(crate) fn above(&self, x: DVec3, threshold: f64) -> u32 {
        let mut m = 0u32;
        for (b, c) in self.cols[..self.blocks].iter().enumerate() {
            for (l, ((n0, n1), n2)) in c[0].iter().zip(&c[1]).zip(&c[2]).enumerate() {
                let d = n0 * x.x + n1 * x.y + n2 * x.z;
                m |= u32::from(d > threshold) << (b * SIDE_LANES + l);
            }
        }
        m & self.mask
    }
}
