//! Quantization of poses and velocities (SPEC §6.1–6.2) as pure functions.
//!
//! Every formula is written in the order SPEC states it (`a_x/ρ · Q`, `θ/2π · 2048`,
//! `u/VEL_STEP`) with [`libm::round`] (half away from zero), so the TypeScript mirror
//! (`shared-proto/ts/src/quant.ts`) gives the same integers for the same floats. A NaN quantizes
//! to 0; values out of range are clamped.

use core::f64::consts::TAU;

use kappa_geom::{Complex, Isometry, Parity, Surface, SurfaceKind, c};

use crate::consts::{HEADING_STEPS, MAX_SPEED_CODE, Q, VEL_STEP};

/// `Q` as a float.
const QF: f64 = Q as f64;
/// `HEADING_STEPS` as a float.
const HF: f64 = HEADING_STEPS as f64;

/// `round(x)`, clamped to `lo..=hi`, NaN → 0.
#[inline]
fn round_clamp(x: f64, lo: i32, hi: i32) -> i32 {
    let r = libm::round(x);
    if r.is_nan() {
        0
    } else {
        // Clamped to an i32 range first, so the cast is exact.
        r.clamp(f64::from(lo), f64::from(hi)) as i32
    }
}

/// The chart scale ρ of a surface (its `chart_circumradius`, SPEC §6.1).
#[must_use]
pub fn rho(kind: SurfaceKind) -> f64 {
    kind.surface().chart_circumradius
}

/// One chart coordinate: `round(x/ρ · Q)` clamped to ±Q.
#[inline]
#[must_use]
pub fn quantize_coordinate(x: f64, rho: f64) -> i32 {
    round_clamp(x / rho * QF, -Q, Q)
}

/// The inverse of [`quantize_coordinate`]: `q · ρ / Q`.
#[inline]
#[must_use]
pub fn dequantize_coordinate(q: i32, rho: f64) -> f64 {
    f64::from(q) * rho / QF
}

/// `h = round(θ/2π · 2048) mod 2048`.
#[inline]
#[must_use]
pub fn quantize_heading(theta: f64) -> u16 {
    let t = libm::round(theta / TAU * HF);
    if !t.is_finite() {
        return 0;
    }
    // rem_euclid of an integral float by 2048 is exact and in 0..2048.
    t.rem_euclid(HF) as u16
}

/// `θ = 2πh/2048`, in [0, 2π).
#[inline]
#[must_use]
pub fn dequantize_heading(h: u16) -> f64 {
    TAU * f64::from(h) / HF
}

/// The pose `(qx, qy, h, ε)` of the isometry `M_{a,θ}` with parity ε (SPEC §6.1); `rho` is
/// the surface's [`rho`].
#[must_use]
pub fn quantize_pose(a: Complex, theta: f64, parity: Parity, rho: f64) -> (i32, i32, u16, u8) {
    (
        quantize_coordinate(a.re, rho),
        quantize_coordinate(a.im, rho),
        quantize_heading(theta),
        parity.bit(),
    )
}

/// The inverse of [`quantize_pose`]: `(a, θ, ε)`. A parity other than 0 is odd.
#[must_use]
pub fn dequantize_pose(qx: i32, qy: i32, h: u16, parity: u8, rho: f64) -> (Complex, f64, Parity) {
    (
        c(
            dequantize_coordinate(qx, rho),
            dequantize_coordinate(qy, rho),
        ),
        dequantize_heading(h),
        if parity == 0 {
            Parity::Even
        } else {
            Parity::Odd
        },
    )
}

/// The dequantized pose as an isometry of `surface`: `(α, β)` from `(a, θ)`, renormalised and
/// reduced into the fundamental domain (SPEC §6.1). Total: the wire can carry positions that no
/// server sends (a corner of the 18-bit square lies outside the κ = −1 disk); such a position is
/// pulled in radially to the domain's circumradius, so a hostile message cannot make a receiver
/// compute with NaN.
#[must_use]
pub fn pose_isometry(surface: &Surface, qx: i32, qy: i32, h: u16, parity: u8) -> Isometry {
    let rho = surface.chart_circumradius;
    let (a, theta, eps) = dequantize_pose(qx, qy, h, parity, rho);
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
    let q = |x: f64| round_clamp(x / VEL_STEP, i32::from(i16::MIN), i32::from(i16::MAX)) as i16;
    (q(u.re), q(u.im))
}

/// The inverse of [`quantize_ship_velocity`], units/s.
#[must_use]
pub fn dequantize_ship_velocity(ux: i16, uy: i16) -> Complex {
    c(f64::from(ux) * VEL_STEP, f64::from(uy) * VEL_STEP)
}

/// A rock's or bullet's speed: `round(speed/VEL_STEP)` clamped to 0..=16 383.
#[must_use]
pub fn quantize_speed(speed: f64) -> u16 {
    // 0..=16383 fits u16.
    round_clamp(speed / VEL_STEP, 0, MAX_SPEED_CODE) as u16
}

/// The inverse of [`quantize_speed`], units/s.
#[must_use]
pub fn dequantize_speed(q: u16) -> f64 {
    f64::from(q) * VEL_STEP
}

/// The heading residual `wrap₂₀₄₈(h − ph)` in −1024..=1023 (SPEC §6.1).
#[must_use]
pub fn heading_residual(h: u16, ph: u16) -> i16 {
    let steps = HEADING_STEPS as i32;
    let d = (i32::from(h) - i32::from(ph)).rem_euclid(steps);
    // In −1024..=1023.
    (if d >= steps / 2 { d - steps } else { d }) as i16
}

/// The heading from a prediction and a residual: `(ph + dh) mod 2048`.
#[must_use]
pub fn apply_heading_residual(ph: u16, dh: i16) -> u16 {
    // In 0..2048.
    (i32::from(ph) + i32::from(dh)).rem_euclid(HEADING_STEPS as i32) as u16
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use proptest::prelude::*;

    #[test]
    fn exact_values() {
        let r = 0.5;
        assert_eq!(quantize_coordinate(0.5, r), Q);
        assert_eq!(quantize_coordinate(-0.5, r), -Q);
        assert_eq!(quantize_coordinate(2.0, r), Q, "clamped");
        assert_eq!(quantize_coordinate(f64::NAN, r), 0);
        assert_eq!(quantize_heading(0.0), 0);
        assert_eq!(quantize_heading(PI), 1024);
        assert_eq!(quantize_heading(-PI), 1024);
        assert_eq!(quantize_heading(-PI / 1024.0), 2047);
        assert_eq!(quantize_heading(TAU), 0);
        assert_eq!(quantize_heading(f64::INFINITY), 0);
        // Half a step rounds away from zero in both directions.
        assert_eq!(quantize_heading(0.5 * TAU / 2048.0), 1);
        assert_eq!(quantize_heading(-0.5 * TAU / 2048.0), 2047);
        assert_eq!(quantize_speed(8.0), 16_383);
        assert_eq!(quantize_speed(-1.0), 0);
        assert_eq!(quantize_speed(1.0), 2048);
        assert_eq!(
            quantize_ship_velocity(c(100.0, -100.0)),
            (i16::MAX, i16::MIN)
        );
        assert_eq!(quantize_ship_velocity(c(0.25, -0.25)), (512, -512));
        assert_eq!(heading_residual(0, 2047), 1);
        assert_eq!(heading_residual(2047, 0), -1);
        assert_eq!(heading_residual(1024, 0), -1024);
        assert_eq!(heading_residual(1023, 0), 1023);
        assert_eq!(apply_heading_residual(2047, 1), 0);
        assert_eq!(apply_heading_residual(0, -1024), 1024);
    }

    #[test]
    fn surfaces_have_the_documented_steps() {
        // SPEC §6.1: chart step ρ/Q = 6.4e-6 (torus, octagon), 7.6e-6 (RP²).
        for (kind, step) in [
            (SurfaceKind::Torus, 6.4e-6),
            (SurfaceKind::Elliptic, 7.6e-6),
            (SurfaceKind::Genus2, 6.4e-6),
        ] {
            let s = rho(kind) / QF;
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
        let (qx, qy, h, e) = quantize_pose(a, 1.0, Parity::Odd, surface.chart_circumradius);
        let iso = pose_isometry(surface, qx, qy, h, e);
        let (a2, t2, p2) = iso.to_pose();
        assert!((a2 - a).abs() < 1e-5, "{a2:?}");
        assert!(kappa_geom::wrap_angle(t2 - 1.0).abs() <= PI / 2048.0 + 1e-12);
        assert_eq!(p2, Parity::Odd);
        assert!((iso.det(k) - 1.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn pose_round_trip_within_half_a_step(
            x in -1.0f64..1.0, y in -1.0f64..1.0, theta in -20.0f64..20.0, odd: bool,
            kind in prop::sample::select(SurfaceKind::ALL.to_vec()),
        ) {
            let r = rho(kind);
            let a = c(x * r, y * r);
            let parity = if odd { Parity::Odd } else { Parity::Even };
            let (qx, qy, h, e) = quantize_pose(a, theta, parity, r);
            prop_assert!(qx.abs() <= Q && qy.abs() <= Q && u32::from(h) < HEADING_STEPS);
            let (a2, t2, p2) = dequantize_pose(qx, qy, h, e, r);
            let half = 0.5 * r / QF * (1.0 + 1e-9);
            prop_assert!((a2.re - a.re).abs() <= half, "x {} vs {}", a2.re, a.re);
            prop_assert!((a2.im - a.im).abs() <= half, "y {} vs {}", a2.im, a.im);
            let dt = kappa_geom::wrap_angle(t2 - theta).abs();
            prop_assert!(dt <= PI / HF * (1.0 + 1e-9) + 1e-12, "heading error {dt}");
            prop_assert_eq!(p2, parity);
            // Quantizing the dequantized value is the identity.
            prop_assert_eq!(quantize_pose(a2, t2, p2, r), (qx, qy, h, e));
        }

        #[test]
        fn velocity_round_trip_within_half_a_step(ux in -15.9f64..15.9, uy in -15.9f64..15.9, s in 0.0f64..7.99) {
            let (qx, qy) = quantize_ship_velocity(c(ux, uy));
            let u2 = dequantize_ship_velocity(qx, qy);
            prop_assert!((u2.re - ux).abs() <= VEL_STEP / 2.0);
            prop_assert!((u2.im - uy).abs() <= VEL_STEP / 2.0);
            let qs = quantize_speed(s);
            prop_assert!((dequantize_speed(qs) - s).abs() <= VEL_STEP / 2.0);
            prop_assert_eq!(quantize_speed(dequantize_speed(qs)), qs);
        }

        #[test]
        fn heading_residual_inverts(h in 0u16..2048, ph in 0u16..2048) {
            let d = heading_residual(h, ph);
            prop_assert!((-1024..=1023).contains(&d));
            prop_assert_eq!(apply_heading_residual(ph, d), h);
        }
    }
}

#[cfg(test)]
mod total_tests {
    use super::*;
    use kappa_geom::SurfaceKind;

    /// Every corner and edge of the 18-bit square gives a finite pose in the domain.
    #[test]
    fn pose_isometry_is_total() {
        for kind in SurfaceKind::ALL {
            let s = kind.surface();
            for qx in [-Q, -Q / 2, 0, Q / 2, Q] {
                for qy in [-Q, -Q / 2, 0, Q / 2, Q] {
                    let p = pose_isometry(s, qx, qy, 100, 1);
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
