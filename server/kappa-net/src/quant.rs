//! The geometric side of quantization (SPEC §6.1–6.2): what `kappa-proto`'s integers mean on a
//! surface. `kappa-proto` holds the scalar formulas; this module adds the surface's chart scale
//! ρ, turns isometries into [`QPose`]s and back (renormalised and reduced into the fundamental
//! domain), and joins the wire's [`SurfaceCode`] to `kappa-geom`'s [`SurfaceKind`].
//!
//! - [`rho`], [`quantize_pose`], [`pose_isometry`]: poses.
//! - [`quantize_ship_velocity`], [`dequantize_ship_velocity`]: body velocities as [`Complex`].
//! - [`surface_code`], [`surface_kind`]: the surface byte codes, whose one home is
//!   [`SurfaceKind::code`].

use kappa_geom::{Complex, Isometry, Parity, Surface, SurfaceKind, c};
use kappa_proto::{QPose, SurfaceCode, quant};

/// The chart scale ρ of a surface (its `chart_circumradius`, SPEC §6.1).
#[must_use]
pub fn rho(kind: SurfaceKind) -> f64 {
    kind.surface().chart_circumradius
}

/// The quantized pose of `pose` (in the domain) on a surface of chart scale `rho`.
#[must_use]
pub fn quantize_pose(pose: Isometry, rho: f64) -> QPose {
    let a = pose.position();
    quant::quantize_pose(a.re, a.im, pose.heading(), pose.parity.bit(), rho)
}

/// The dequantized pose as an isometry of `surface`: `(α, β)` from `(a, θ)`, renormalised and
/// reduced into the fundamental domain (SPEC §6.1). Total: the wire can carry positions that no
/// server sends (a corner of the 18-bit square lies outside the κ = −1 disk); such a position is
/// pulled in radially to the domain's circumradius, so a hostile message cannot make a receiver
/// compute with NaN.
#[must_use]
pub fn pose_isometry(surface: &Surface, q: QPose) -> Isometry {
    let rho = surface.chart_circumradius;
    let (x, y, theta) = quant::dequantize_pose(q, rho);
    let a = c(x, y);
    let eps = if q.parity == 0 {
        Parity::Even
    } else {
        Parity::Odd
    };
    let k = surface.kappa;
    let a = if k.w(a) > 0.0 {
        a
    } else {
        a.scale(rho / a.abs())
    };
    let pose = Isometry::from_pose(k, a, theta, eps).renormalized(k);
    surface.try_reduce_pose(pose).map_or(pose, |r| r.value)
}

/// A ship's body velocity: `round(u/VEL_STEP)` per component, clamped to 16 bits.
#[must_use]
pub fn quantize_ship_velocity(u: Complex) -> (i16, i16) {
    quant::quantize_ship_velocity(u.re, u.im)
}

/// The inverse of [`quantize_ship_velocity`], units/s.
#[must_use]
pub fn dequantize_ship_velocity(ux: i16, uy: i16) -> Complex {
    let (x, y) = quant::dequantize_ship_velocity(ux, uy);
    c(x, y)
}

/// The wire code of a surface.
#[must_use]
pub fn surface_code(kind: SurfaceKind) -> SurfaceCode {
    // Every kind's code is one of the three the wire knows (test `codes_agree_with_the_wire`).
    SurfaceCode::new(kind.code()).expect("every surface kind has a wire code")
}

/// The surface a wire code names.
#[must_use]
pub fn surface_kind(code: SurfaceCode) -> SurfaceKind {
    // A SurfaceCode holds only 0..=2, each of which names a kind (test `codes_agree_with_the_wire`).
    SurfaceKind::from_code(code.get()).expect("every wire surface code names a surface kind")
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use kappa_proto::consts::{Q, SURFACE_ELLIPTIC, SURFACE_GENUS2, SURFACE_TORUS};

    #[test]
    fn codes_agree_with_the_wire() {
        let wire = [SURFACE_TORUS, SURFACE_ELLIPTIC, SURFACE_GENUS2];
        for (kind, code) in SurfaceKind::ALL.into_iter().zip(wire) {
            assert_eq!(kind.code(), code, "{kind}");
            assert_eq!(SurfaceKind::from_code(code), Some(kind));
            assert_eq!(surface_kind(surface_code(kind)), kind);
        }
        for code in SurfaceCode::ALL {
            assert_eq!(surface_code(surface_kind(code)), code);
        }
        assert_eq!(SurfaceKind::from_code(3), None);
        assert_eq!(SurfaceCode::new(3), None);
    }

    #[test]
    fn surfaces_have_the_documented_steps() {
        // SPEC §6.1: chart step ρ/Q = 6.4e-6 (torus, octagon), 7.6e-6 (RP²).
        for (kind, step) in [
            (SurfaceKind::Torus, 6.4e-6),
            (SurfaceKind::Elliptic, 7.6e-6),
            (SurfaceKind::Genus2, 6.4e-6),
        ] {
            let s = rho(kind) / f64::from(Q);
            assert!(
                (s - step).abs() < 0.05e-6,
                "{kind:?}: step {s:e}, expected {step:e}"
            );
        }
    }

    #[test]
    fn pose_isometry_lands_near_the_original() {
        let surface = SurfaceKind::Genus2.surface();
        let k = surface.kappa;
        let a = c(0.2, -0.1);
        let pose = Isometry::from_pose(k, a, 1.0, Parity::Odd);
        let q = quantize_pose(pose, surface.chart_circumradius);
        let iso = pose_isometry(surface, q);
        let (a2, t2, p2) = iso.to_pose();
        assert!((a2 - a).abs() < 1e-5, "{a2:?}");
        assert!(kappa_geom::wrap_angle(t2 - 1.0).abs() <= PI / 2048.0 + 1e-12);
        assert_eq!(p2, Parity::Odd);
        assert!((iso.det(k) - 1.0).abs() < 1e-12);
    }

    /// Every corner and edge of the 18-bit square gives a finite pose in the domain.
    #[test]
    fn pose_isometry_is_total() {
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            for qx in [-Q, -Q / 2, 0, Q / 2, Q] {
                for qy in [-Q, -Q / 2, 0, Q / 2, Q] {
                    let q = QPose {
                        qx,
                        qy,
                        h: 100,
                        parity: 1,
                    };
                    let p = pose_isometry(s, q);
                    assert!(p.is_finite(), "{kind} {qx} {qy}");
                    assert!(
                        s.contains(p.position()),
                        "{kind} {qx} {qy}: {:?}",
                        p.position()
                    );
                }
            }
        }
    }
}
