//! Quantization of poses and velocities (SPEC §6.1–6.2) as pure functions.
//!
//! Every formula is written in the order SPEC states it (`a_x/ρ · Q`, `θ/2π · 2048`,
//! `u/VEL_STEP`) with [`libm::round`] (half away from zero), so the TypeScript mirror
//! (`shared-proto/ts/src/quant.ts`) gives the same integers for the same floats. A NaN quantizes
//! to 0; values out of range are clamped.
//!
//! Scalars only: the chart scale ρ of a surface, dequantizing to an isometry and reducing into
//! the fundamental domain belong to `kappa-net` (this crate knows no geometry).

use core::f64::consts::TAU;

use crate::consts::{HEADING_STEPS, MAX_SPEED_CODE, Q, VEL_STEP};
use crate::motion::QPose;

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

/// The quantized pose of chart position `(x, y)`, heading `theta` and parity bit `parity` (0 or
/// 1; anything else is odd), with `rho` the surface's chart scale ρ (SPEC §6.1).
#[must_use]
pub fn quantize_pose(x: f64, y: f64, theta: f64, parity: u8, rho: f64) -> QPose {
    QPose {
        qx: quantize_coordinate(x, rho),
        qy: quantize_coordinate(y, rho),
        h: quantize_heading(theta),
        parity: u8::from(parity != 0),
    }
}

/// The inverse of [`quantize_pose`]: `(x, y, θ)` (the parity is the pose's own).
#[must_use]
pub fn dequantize_pose(p: QPose, rho: f64) -> (f64, f64, f64) {
    (
        dequantize_coordinate(p.qx, rho),
        dequantize_coordinate(p.qy, rho),
        dequantize_heading(p.h),
    )
}

/// A ship's body velocity `(ux, uy)`: `round(u/VEL_STEP)` per component, clamped to 16 bits.
#[must_use]
pub fn quantize_ship_velocity(ux: f64, uy: f64) -> (i16, i16) {
    let q = |x: f64| round_clamp(x / VEL_STEP, i32::from(i16::MIN), i32::from(i16::MAX)) as i16;
    (q(ux), q(uy))
}

/// The inverse of [`quantize_ship_velocity`], units/s.
#[must_use]
pub fn dequantize_ship_velocity(ux: i16, uy: i16) -> (f64, f64) {
    (f64::from(ux) * VEL_STEP, f64::from(uy) * VEL_STEP)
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

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use proptest::prelude::*;

    fn wrap_angle(t: f64) -> f64 {
        let r = t.rem_euclid(TAU);
        if r > PI { r - TAU } else { r }
    }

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
        assert_eq!(quantize_ship_velocity(100.0, -100.0), (i16::MAX, i16::MIN));
        assert_eq!(quantize_ship_velocity(0.25, -0.25), (512, -512));
    }

    proptest! {
        #[test]
        fn pose_round_trip_within_half_a_step(
            x in -1.0f64..1.0, y in -1.0f64..1.0, theta in -20.0f64..20.0, odd: bool,
            r in prop::sample::select(vec![0.5, 0.8, 1.2]),
        ) {
            let (x, y) = (x * r, y * r);
            let parity = u8::from(odd);
            let q = quantize_pose(x, y, theta, parity, r);
            prop_assert!(q.qx.abs() <= Q && q.qy.abs() <= Q && u32::from(q.h) < HEADING_STEPS);
            prop_assert_eq!(q.parity, parity);
            let (x2, y2, t2) = dequantize_pose(q, r);
            let half = 0.5 * r / QF * (1.0 + 1e-9);
            prop_assert!((x2 - x).abs() <= half, "x {} vs {}", x2, x);
            prop_assert!((y2 - y).abs() <= half, "y {} vs {}", y2, y);
            let dt = wrap_angle(t2 - theta).abs();
            prop_assert!(dt <= PI / HF * (1.0 + 1e-9) + 1e-12, "heading error {dt}");
            // Quantizing the dequantized value is the identity.
            prop_assert_eq!(quantize_pose(x2, y2, t2, parity, r), q);
        }

        #[test]
        fn velocity_round_trip_within_half_a_step(ux in -15.9f64..15.9, uy in -15.9f64..15.9, s in 0.0f64..7.99) {
            let (qx, qy) = quantize_ship_velocity(ux, uy);
            let (ux2, uy2) = dequantize_ship_velocity(qx, qy);
            prop_assert!((ux2 - ux).abs() <= VEL_STEP / 2.0);
            prop_assert!((uy2 - uy).abs() <= VEL_STEP / 2.0);
            let qs = quantize_speed(s);
            prop_assert!((dequantize_speed(qs) - s).abs() <= VEL_STEP / 2.0);
            prop_assert_eq!(quantize_speed(dequantize_speed(qs)), qs);
        }
    }
}
