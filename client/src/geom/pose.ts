/**
 * Poses (GEOMETRY.md §3): `M_{a,θ}(z) = (e^{iθ}z + a)/(1 − κāe^{iθ}z) = T_a⁻¹∘R_θ`, so that
 * `M(0) = a` and θ is the heading. With parity 1 the pose is `z ↦ M_{a,θ}(z̄)`, a mirrored body:
 * body axis e₁ ↦ e^{iθ}, e₂ ↦ −i e^{iθ}.
 *
 * As an isometry: `α = e^{iθ/2}/√(1+κ|a|²)`, `β = a e^{−iθ/2}/√(1+κ|a|²)`; back: `a = β/ᾱ`,
 * `θ = 2 arg α` wrapped into (−π, π].
 *
 * ## Layout
 * - `wrapAngle`, `heading`: Rust's `wrap_angle` and `Isometry::heading` (bit for bit: the
 *   quantized heading of prediction depends on them).
 * - Constructors into a record (`fromPoseInto`, `rotationInto`) and as fresh values
 *   (`poseToIsometry`, `rotation`, `forward`, `translationTo`, `mirror`), in Rust's order.
 * - `rescalePoseInto` (§8 (i): a pose re-expressed in another κ or chart scale) and
 *   `samePlacement` (two records of one body in different κ).
 */

import type { Complex, MutComplex } from './complex';
import {
  type Isometry,
  type MutIsometry,
  type Parity,
  isometry,
  newIsometry,
  positionInto,
  renormalizeInto,
  setIsometry,
} from './isometry';
import { cosK, sinK } from './trig';

/** A pose: position `a` (chart point), heading θ (radians), parity. */
export interface Pose {
  readonly a: Complex;
  readonly theta: number;
  readonly parity: Parity;
}

const PI = Math.PI;
const TAU = 2 * Math.PI;

/** Scratch positions of `rescalePoseInto` and `samePlacement` (not reentrant, never exposed). */
const placeA: MutComplex = { re: 0, im: 0 };
const placeB: MutComplex = { re: 0, im: 0 };

/** Rust `kappa_geom::wrap_angle`: `x` into (−π, π] (`x − 2π·round(x/2π)`, then one fix-up). */
export function wrapAngle(t: number): number {
  if (t > -PI && t <= PI) {
    return t;
  }
  const q = t / TAU;
  // libm::round: half away from zero
  const rounded = q < 0 ? -Math.round(-q) : Math.round(q);
  const r = t - TAU * rounded;
  if (r <= -PI) {
    return r + TAU;
  }
  if (r > PI) {
    return r - TAU;
  }
  return r;
}

/** Rust `Isometry::heading`: `wrap_angle(2 arg α)`. */
export function heading(g: Isometry): number {
  return wrapAngle(2 * Math.atan2(g.alpha.im, g.alpha.re));
}

/**
 * Rust `Isometry::from_pose(k, a, θ, ε)` followed by `renormalized` (the dequantized pose of
 * SPEC §6.1, `kappa_net::quant::pose_isometry`): `n = 1/√(1 + κ|a|²)`, `h = e^{iθ/2}`,
 * `(h·n, (a·h̄)·n)`. Precondition: `1 + κ|a|² > 0` (a in the chart).
 */
export function fromPoseInto(
  k: number,
  ax: number,
  ay: number,
  theta: number,
  parity: Parity,
  out: MutIsometry,
): MutIsometry {
  const n = 1 / Math.sqrt(1 + k * (ax * ax + ay * ay));
  const hr = Math.cos(0.5 * theta);
  const hi = Math.sin(0.5 * theta);
  setIsometry(out, hr * n, hi * n, (ax * hr - ay * -hi) * n, (ax * -hi + ay * hr) * n, parity);
  return renormalizeInto(k, out, out);
}

/** The rotation about 0 by θ: `R_θ = M_{0,θ} = (e^{iθ/2}, 0)`. */
export function rotationInto(theta: number, out: MutIsometry): MutIsometry {
  return setIsometry(out, Math.cos(0.5 * theta), Math.sin(0.5 * theta), 0, 0, 0);
}

/** The isometry of a pose. Precondition: `1 + κ|a|² > 0` (a in the chart). */
export function poseToIsometry(kappa: number, p: Pose): Isometry {
  return fromPoseInto(kappa, p.a.re, p.a.im, p.theta, p.parity, newIsometry());
}

/**
 * The pose of an isometry: `a = β/ᾱ`, `θ = 2 arg α` in (−π, π]. For κ > 0 and α = 0 (the body
 * at ∞) `a` has non-finite parts.
 */
export function isometryToPose(g: Isometry): Pose {
  return { a: positionInto(g, { re: 0, im: 0 }), theta: heading(g), parity: g.parity };
}

/** The rotation about 0 by θ as a fresh value. */
export function rotation(theta: number): Isometry {
  return rotationInto(theta, newIsometry());
}

/**
 * The translation by metric distance `s` along the body x-axis, `M_{x,0}` with `x = tan_κ(s/2)`:
 * `(cos_κ(s/2), sin_κ(s/2))`.
 */
export function forward(kappa: number, s: number): Isometry {
  return isometry(cosK(kappa, 0.5 * s), 0, sinK(kappa, 0.5 * s), 0, 0);
}

/** `M_{a,0} = T_a⁻¹`, the translation taking 0 to `a`: `(1, a)/√(1+κ|a|²)`. */
export function translationTo(kappa: number, a: Complex): Isometry {
  const n = 1 / Math.sqrt(1 + kappa * (a.re * a.re + a.im * a.im));
  return isometry(n, 0, a.re * n, a.im * n, 0);
}

/** The mirror in the line through 0 at angle φ: `(e^{iφ}, 0, 1)`, i.e. `z ↦ e^{2iφ} z̄`. */
export function mirror(phi: number): Isometry {
  return isometry(Math.cos(phi), Math.sin(phi), 0, 0, 1);
}

/** `1 + κ|a'|²` at or below which `rescalePoseInto` refuses a position (too near κ < 0's rim). */
export const RESCALE_MIN_WEIGHT = 1e-4;

/**
 * The pose with position `s·P(0)`, the same heading and parity as P, normalised for curvature
 * `kTo` (§8 (i) when s = ρ_view/ρ_sim; s = 1 re-expresses a pose in another κ). With
 * `u = α/|α|` (= e^{iθ/2} up to sign): `α' = u/√(1+κ|a'|²)`, `β' = a'ū/√(1+κ|a'|²)`, no trig.
 * Returns false (and leaves `out` untouched) when `a'` is not in the chart of `kTo`
 * (`1 + kTo|a'|² ≤ RESCALE_MIN_WEIGHT`) or P is at ∞. `out` may be `g`.
 */
export function rescalePoseInto(kTo: number, s: number, g: Isometry, out: MutIsometry): boolean {
  const ar = g.alpha.re;
  const ai = g.alpha.im;
  const m2 = ar * ar + ai * ai;
  if (!(m2 > 1e-300)) {
    return false;
  }
  const a = positionInto(g, placeA);
  const xr = s * a.re;
  const xi = s * a.im;
  const w = 1 + kTo * (xr * xr + xi * xi);
  if (!(w > RESCALE_MIN_WEIGHT)) {
    return false;
  }
  const m = Math.sqrt(m2);
  const ur = ar / m;
  const ui = ai / m;
  const f = 1 / Math.sqrt(w);
  // a·ū
  setIsometry(out, ur * f, ui * f, (xr * ur + xi * ui) * f, (xi * ur - xr * ui) * f, g.parity);
  return true;
}

/**
 * Whether two records put a body at the same place: the same chart position `β/ᾱ`, heading
 * `α/|α|` (up to sign) and parity, each within `tol` (records normalised for different κ differ
 * in |α| only).
 */
export function samePlacement(a: Isometry, b: Isometry, tol: number): boolean {
  if (a.parity !== b.parity) {
    return false;
  }
  const pa = positionInto(a, placeA);
  const pb = positionInto(b, placeB);
  const ma = Math.sqrt(a.alpha.re * a.alpha.re + a.alpha.im * a.alpha.im);
  const mb = Math.sqrt(b.alpha.re * b.alpha.re + b.alpha.im * b.alpha.im);
  const uar = a.alpha.re / ma;
  const uai = a.alpha.im / ma;
  const ubr = b.alpha.re / mb;
  const ubi = b.alpha.im / mb;
  const dPos = Math.abs(pa.re - pb.re) + Math.abs(pa.im - pb.im);
  const dSame = Math.abs(uar - ubr) + Math.abs(uai - ubi);
  const dFlip = Math.abs(uar + ubr) + Math.abs(uai + ubi);
  return dPos < tol && Math.min(dSame, dFlip) < tol;
}
