// Quantization of poses and velocities (SPEC §6.1–6.2), mirror of shared-proto/rust/src/quant.rs:
// the same formulas in the same order with the same rounding (half away from zero), so both
// languages give the same integers for the same floats. NaN quantizes to 0; out of range clamps.

import { HEADING_STEPS, MAX_SPEED_CODE, Q, VEL_STEP } from './consts.generated';

const TAU = 2 * Math.PI;

/** round half away from zero (Rust's f64::round / libm::round); never returns −0. */
export function roundHalfAway(x: number): number {
  const r = x < 0 ? -Math.round(-x) : Math.round(x);
  return r === 0 ? 0 : r;
}

function roundClamp(x: number, lo: number, hi: number): number {
  const r = roundHalfAway(x);
  if (Number.isNaN(r)) return 0;
  return Math.min(hi, Math.max(lo, r));
}

/** One chart coordinate: round(x/ρ · Q) clamped to ±Q. */
export function quantizeCoordinate(x: number, rho: number): number {
  return roundClamp((x / rho) * Q, -Q, Q);
}

/** q · ρ / Q. */
export function dequantizeCoordinate(q: number, rho: number): number {
  return (q * rho) / Q;
}

/** h = round(θ/2π · 2048) mod 2048. */
export function quantizeHeading(theta: number): number {
  const t = roundHalfAway((theta / TAU) * HEADING_STEPS);
  if (!Number.isFinite(t)) return 0;
  const r = t % HEADING_STEPS;
  const h = r < 0 ? r + HEADING_STEPS : r;
  return h === 0 ? 0 : h;
}

/** θ = 2πh/2048, in [0, 2π). */
export function dequantizeHeading(h: number): number {
  return (TAU * h) / HEADING_STEPS;
}

export interface QuantizedPose {
  readonly qx: number;
  readonly qy: number;
  readonly h: number;
  readonly parity: number;
}

/** The pose (qx, qy, h, ε) of M_{a,θ} with parity ε; rho is the surface's chartCircumradius. */
export function quantizePose(
  a: readonly [number, number],
  theta: number,
  parity: 0 | 1,
  rho: number,
): QuantizedPose {
  return {
    qx: quantizeCoordinate(a[0], rho),
    qy: quantizeCoordinate(a[1], rho),
    h: quantizeHeading(theta),
    parity,
  };
}

/** The inverse of quantizePose: a (chart point), θ and ε. */
export function dequantizePose(
  p: QuantizedPose,
  rho: number,
): { a: [number, number]; theta: number; parity: 0 | 1 } {
  return {
    a: [dequantizeCoordinate(p.qx, rho), dequantizeCoordinate(p.qy, rho)],
    theta: dequantizeHeading(p.h),
    parity: p.parity === 0 ? 0 : 1,
  };
}

/** A ship's body velocity: round(u/VEL_STEP) per component, clamped to 16 bits. */
export function quantizeShipVelocity(u: readonly [number, number]): [number, number] {
  return [roundClamp(u[0] / VEL_STEP, -32768, 32767), roundClamp(u[1] / VEL_STEP, -32768, 32767)];
}

/** Units/s. */
export function dequantizeShipVelocity(ux: number, uy: number): [number, number] {
  return [ux * VEL_STEP, uy * VEL_STEP];
}

/** A rock's or bullet's speed: round(speed/VEL_STEP) clamped to 0..=16383. */
export function quantizeSpeed(speed: number): number {
  return roundClamp(speed / VEL_STEP, 0, MAX_SPEED_CODE);
}

/** Units/s. */
export function dequantizeSpeed(q: number): number {
  return q * VEL_STEP;
}

/** wrap₂₀₄₈(h − ph) in −1024..=1023. */
export function headingResidual(h: number, ph: number): number {
  const d = (((h - ph) % HEADING_STEPS) + HEADING_STEPS) % HEADING_STEPS;
  return d >= HEADING_STEPS / 2 ? d - HEADING_STEPS : d;
}

/** (ph + dh) mod 2048. */
export function applyHeadingResidual(ph: number, dh: number): number {
  return (((ph + dh) % HEADING_STEPS) + HEADING_STEPS) % HEADING_STEPS;
}
