//! The motion fields of snapshot records (SPEC §4.3, §6.1–6.3) at the integer level: one
//! quantized pose type, [`QPose`], and its residual, [`PoseResidual`], shared by every record;
//! [`ShipMotion`] and [`BodyMotion`] add the velocity fields, absolute or residual.
//!
//! - Types: [`QPose`], [`PoseResidual`], [`ShipMotion`], [`BodyMotion`].
//! - Integer arithmetic of residuals: [`QPose::residual_from`], [`QPose::with_residual`].
//! - Bit codecs of the fields (crate-private), used by `snapshot`'s record readers and writers.
//!
//! Turning floats into these integers (and poses into isometries) is `kappa-net`'s business.

use crate::bits::{BitReader, BitWriter};
use crate::consts::{
    HEADING_BITS, HEADING_STEPS, MAX_HEADING_RESIDUAL, MAX_POSITION_RESIDUAL,
    MAX_SHIP_VELOCITY_RESIDUAL, MAX_SPEED_CODE, MAX_SPEED_RESIDUAL, MIN_HEADING_RESIDUAL,
    POSITION_BITS, Q, SHIP_VELOCITY_BITS, SPEED_BITS,
};
use crate::error::{DecodeError, EncodeError};

/// A quantized pose (SPEC §6.1): the chart position and heading of `M_{a,θ}` and its parity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct QPose {
    /// Chart x · Q/ρ, ±`Q` (18-bit two's complement; −2¹⁷ is invalid).
    pub qx: i32,
    /// Chart y · Q/ρ, ±`Q`.
    pub qy: i32,
    /// Heading · 2048/2π, 0..2048.
    pub h: u16,
    /// ε, 0 or 1.
    pub parity: u8,
}

/// A pose as `se` differences from a predicted [`QPose`] (SPEC §6.3); the parity is absolute.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PoseResidual {
    /// `qx − px`, |·| ≤ 2Q.
    pub dqx: i32,
    /// `qy − py`, |·| ≤ 2Q.
    pub dqy: i32,
    /// `wrap₂₀₄₈(h − ph)`, −1024..=1023.
    pub dh: i16,
    /// ε, absolute.
    pub parity: u8,
}

impl QPose {
    /// The residual of `self` against the prediction `base`.
    #[must_use]
    pub fn residual_from(self, base: Self) -> PoseResidual {
        PoseResidual {
            dqx: self.qx - base.qx,
            dqy: self.qy - base.qy,
            dh: heading_residual(self.h, base.h),
            parity: self.parity,
        }
    }

    /// The pose given by the prediction `self` and the residual `r`, positions clamped to ±Q.
    #[must_use]
    pub fn with_residual(self, r: PoseResidual) -> Self {
        Self {
            qx: (self.qx + r.dqx).clamp(-Q, Q),
            qy: (self.qy + r.dqy).clamp(-Q, Q),
            h: apply_heading_residual(self.h, r.dh),
            parity: r.parity,
        }
    }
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

/// A speed from a predicted speed code and a residual, clamped to 0..=16 383.
#[must_use]
pub fn apply_speed_residual(ps: u16, dspeed: i32) -> u16 {
    // Clamped to 0..=16383, which fits u16.
    (i32::from(ps) + dspeed).clamp(0, MAX_SPEED_CODE) as u16
}

/// A ship's pose and body velocity (SPEC §6.1–6.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShipMotion {
    /// `mode = 0`: quantized values.
    Absolute {
        /// The pose.
        pose: QPose,
        /// Body velocity x / `VEL_STEP` (16-bit two's complement).
        ux: i16,
        /// Body velocity y / `VEL_STEP`.
        uy: i16,
    },
    /// `mode = 1` (deltas only): `se` differences from the prediction (SPEC §6.3).
    Residual {
        /// The pose residual.
        pose: PoseResidual,
        /// `ux − pux`, |·| ≤ 65 535.
        dux: i32,
        /// `uy − puy`, |·| ≤ 65 535.
        duy: i32,
    },
}

/// A rock's or bullet's pose and speed (they move on geodesics along their heading).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BodyMotion {
    /// `mode = 0`.
    Absolute {
        /// The pose.
        pose: QPose,
        /// Speed / `VEL_STEP`, 0..=16 383.
        speed: u16,
    },
    /// `mode = 1` (deltas only).
    Residual {
        /// The pose residual.
        pose: PoseResidual,
        /// `speed − pspeed`, |·| ≤ 16 383.
        dspeed: i32,
    },
}

impl ShipMotion {
    /// Whether this is `mode = 1`.
    #[inline]
    #[must_use]
    pub const fn is_residual(&self) -> bool {
        matches!(self, Self::Residual { .. })
    }
}

impl BodyMotion {
    /// Whether this is `mode = 1`.
    #[inline]
    #[must_use]
    pub const fn is_residual(&self) -> bool {
        matches!(self, Self::Residual { .. })
    }
}

// ---------------------------------------------------------------------------------------------
// Field codecs

fn read_q(r: &mut BitReader<'_>) -> Result<i32, DecodeError> {
    let v = r.read_signed(POSITION_BITS)?;
    if v < -i64::from(Q) {
        return Err(DecodeError::BadValue);
    }
    // 18 bits, sign-extended: fits.
    Ok(v as i32)
}

fn write_q(w: &mut BitWriter<'_>, v: i32) -> Result<(), EncodeError> {
    if v.unsigned_abs() > Q.unsigned_abs() {
        return Err(DecodeError::BadValue.into());
    }
    w.write_signed(i64::from(v), POSITION_BITS)
}

fn read_bounded_se(r: &mut BitReader<'_>, lo: i32, hi: i32) -> Result<i32, DecodeError> {
    let v = r.read_se()?;
    if v < i64::from(lo) || v > i64::from(hi) {
        return Err(DecodeError::BadValue);
    }
    // Within an i32 range by the check.
    Ok(v as i32)
}

fn write_bounded_se(w: &mut BitWriter<'_>, v: i32, lo: i32, hi: i32) -> Result<(), EncodeError> {
    if v < lo || v > hi {
        return Err(DecodeError::BadValue.into());
    }
    w.write_se(i64::from(v))
}

fn read_parity(r: &mut BitReader<'_>) -> Result<u8, DecodeError> {
    // One bit.
    r.read_bits(1).map(|v| v as u8)
}

fn read_pose(r: &mut BitReader<'_>) -> Result<QPose, DecodeError> {
    let qx = read_q(r)?;
    let qy = read_q(r)?;
    // 11 bits.
    let h = r.read_bits(HEADING_BITS)? as u16;
    let parity = read_parity(r)?;
    Ok(QPose { qx, qy, h, parity })
}

fn write_pose(w: &mut BitWriter<'_>, p: QPose) -> Result<(), EncodeError> {
    if u32::from(p.h) >= 1 << HEADING_BITS || p.parity > 1 {
        return Err(DecodeError::BadValue.into());
    }
    write_q(w, p.qx)?;
    write_q(w, p.qy)?;
    w.write_bits(u64::from(p.h), HEADING_BITS)?;
    w.write_bits(u64::from(p.parity), 1)
}

fn read_pose_residual(r: &mut BitReader<'_>) -> Result<PoseResidual, DecodeError> {
    let dqx = read_bounded_se(r, -MAX_POSITION_RESIDUAL, MAX_POSITION_RESIDUAL)?;
    let dqy = read_bounded_se(r, -MAX_POSITION_RESIDUAL, MAX_POSITION_RESIDUAL)?;
    // −1024..=1023 by the check.
    let dh = read_bounded_se(r, MIN_HEADING_RESIDUAL, MAX_HEADING_RESIDUAL)? as i16;
    let parity = read_parity(r)?;
    Ok(PoseResidual {
        dqx,
        dqy,
        dh,
        parity,
    })
}

fn write_pose_residual(w: &mut BitWriter<'_>, p: PoseResidual) -> Result<(), EncodeError> {
    if p.parity > 1 {
        return Err(DecodeError::BadValue.into());
    }
    write_bounded_se(w, p.dqx, -MAX_POSITION_RESIDUAL, MAX_POSITION_RESIDUAL)?;
    write_bounded_se(w, p.dqy, -MAX_POSITION_RESIDUAL, MAX_POSITION_RESIDUAL)?;
    write_bounded_se(
        w,
        i32::from(p.dh),
        MIN_HEADING_RESIDUAL,
        MAX_HEADING_RESIDUAL,
    )?;
    w.write_bits(u64::from(p.parity), 1)
}

/// A ship's motion fields (after its age), in the mode read before.
pub(crate) fn read_ship_motion(
    r: &mut BitReader<'_>,
    residual: bool,
) -> Result<ShipMotion, DecodeError> {
    const M: i32 = MAX_SHIP_VELOCITY_RESIDUAL;
    Ok(if residual {
        let pose = read_pose_residual(r)?;
        let dux = read_bounded_se(r, -M, M)?;
        let duy = read_bounded_se(r, -M, M)?;
        ShipMotion::Residual { pose, dux, duy }
    } else {
        let pose = read_pose(r)?;
        // 16-bit fields, sign-extended.
        let ux = r.read_signed(SHIP_VELOCITY_BITS)? as i16;
        let uy = r.read_signed(SHIP_VELOCITY_BITS)? as i16;
        ShipMotion::Absolute { pose, ux, uy }
    })
}

/// A ship's motion fields.
pub(crate) fn write_ship_motion(w: &mut BitWriter<'_>, m: &ShipMotion) -> Result<(), EncodeError> {
    const M: i32 = MAX_SHIP_VELOCITY_RESIDUAL;
    match *m {
        ShipMotion::Absolute { pose, ux, uy } => {
            write_pose(w, pose)?;
            w.write_signed(i64::from(ux), SHIP_VELOCITY_BITS)?;
            w.write_signed(i64::from(uy), SHIP_VELOCITY_BITS)
        }
        ShipMotion::Residual { pose, dux, duy } => {
            write_pose_residual(w, pose)?;
            write_bounded_se(w, dux, -M, M)?;
            write_bounded_se(w, duy, -M, M)
        }
    }
}

/// A rock's or bullet's motion fields (after its age), in the mode read before.
pub(crate) fn read_body_motion(
    r: &mut BitReader<'_>,
    residual: bool,
) -> Result<BodyMotion, DecodeError> {
    Ok(if residual {
        let pose = read_pose_residual(r)?;
        let dspeed = read_bounded_se(r, -MAX_SPEED_RESIDUAL, MAX_SPEED_RESIDUAL)?;
        BodyMotion::Residual { pose, dspeed }
    } else {
        let pose = read_pose(r)?;
        // 14 bits.
        let speed = r.read_bits(SPEED_BITS)? as u16;
        BodyMotion::Absolute { pose, speed }
    })
}

/// A rock's or bullet's motion fields.
pub(crate) fn write_body_motion(w: &mut BitWriter<'_>, m: &BodyMotion) -> Result<(), EncodeError> {
    match *m {
        BodyMotion::Absolute { pose, speed } => {
            if u32::from(speed) >= 1 << SPEED_BITS {
                return Err(DecodeError::BadValue.into());
            }
            write_pose(w, pose)?;
            w.write_bits(u64::from(speed), SPEED_BITS)
        }
        BodyMotion::Residual { pose, dspeed } => {
            write_pose_residual(w, pose)?;
            write_bounded_se(w, dspeed, -MAX_SPEED_RESIDUAL, MAX_SPEED_RESIDUAL)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn heading_residual_edges() {
        assert_eq!(heading_residual(0, 2047), 1);
        assert_eq!(heading_residual(2047, 0), -1);
        assert_eq!(heading_residual(1024, 0), -1024);
        assert_eq!(heading_residual(1023, 0), 1023);
        assert_eq!(apply_heading_residual(2047, 1), 0);
        assert_eq!(apply_heading_residual(0, -1024), 1024);
        assert_eq!(apply_speed_residual(10, -20), 0);
        assert_eq!(apply_speed_residual(16_000, 1000), 16_383);
    }

    proptest! {
        #[test]
        fn heading_residual_inverts(h in 0u16..2048, ph in 0u16..2048) {
            let d = heading_residual(h, ph);
            prop_assert!((-1024..=1023).contains(&d));
            prop_assert_eq!(apply_heading_residual(ph, d), h);
        }

        #[test]
        fn pose_residual_inverts(
            qx in -Q..=Q, qy in -Q..=Q, h in 0u16..2048, e in 0u8..2,
            px in -Q..=Q, py in -Q..=Q, ph in 0u16..2048, pe in 0u8..2,
        ) {
            let pose = QPose { qx, qy, h, parity: e };
            let base = QPose { qx: px, qy: py, h: ph, parity: pe };
            prop_assert_eq!(base.with_residual(pose.residual_from(base)), pose);
        }
    }
}
