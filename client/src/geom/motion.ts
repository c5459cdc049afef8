/**
 * Motion (GEOMETRY.md §5): body velocities (twists) `ξ = (ω, v)`, the exponential and the log.
 *
 * `ξ = ½[[iω, v], [−κv̄, −iω]]`: `v` is the complex body velocity (Re v forward, Im v to the left,
 * metric units per second), ω the turn rate relative to parallel transport. A body moves as
 * `P(t) = P₀·exp(tξ)` (for a mirrored P₀ the right factor is conjugated by the parity rule).
 */

import type { Complex } from './complex';
import { type Isometry, isometry } from './isometry';

/** A body velocity. Example: `{ omega: 0.7, v: { re: 1.3, im: 0.2 } }`. */
export interface Twist {
  readonly omega: number;
  readonly v: Complex;
}

/** `|x|` below which `C` and `Ŝ` use their series (§5). */
export const EXP_SERIES_THRESHOLD = 1e-6;

/** `C(x) = cos √x` (x > 0), `cosh √−x` (x < 0), entire in x. */
function cFun(x: number): number {
  if (x > EXP_SERIES_THRESHOLD) {
    return Math.cos(Math.sqrt(x));
  }
  if (x < -EXP_SERIES_THRESHOLD) {
    return Math.cosh(Math.sqrt(-x));
  }
  return 1 - x / 2 + (x * x) / 24;
}

/** `Ŝ(x) = sin √x / √x` (x > 0), `sinh √−x / √−x` (x < 0), entire in x. */
function sFun(x: number): number {
  if (x > EXP_SERIES_THRESHOLD) {
    const r = Math.sqrt(x);
    return Math.sin(r) / r;
  }
  if (x < -EXP_SERIES_THRESHOLD) {
    const r = Math.sqrt(-x);
    return Math.sinh(r) / r;
  }
  return 1 - x / 6 + (x * x) / 120;
}

/**
 * `exp(tξ) = (c + i S ω/2, S v/2)` with `Δ = (ω² + κ|v|²)/4`, `x = Δt²`, `c = C(x)`,
 * `S = t·Ŝ(x)` — exactly as §5 writes it (no sign normalisation). Orientation preserving.
 */
export function expTwist(kappa: number, omega: number, v: Complex, t: number): Isometry {
  const delta = (omega * omega + kappa * (v.re * v.re + v.im * v.im)) / 4;
  const x = delta * t * t;
  const c = cFun(x);
  const s = t * sFun(x);
  return isometry(c, (s * omega) / 2, (s * v.re) / 2, (s * v.im) / 2, 0);
}

/** `exp(tξ)` for a twist value. */
export function exp(kappa: number, xi: Twist, t = 1): Isometry {
  return expTwist(kappa, xi.omega, xi.v, t);
}

/** `|σ²|` at or below which `log` uses `s = 1 − σ²/6` (§5). */
export const LOG_SERIES_THRESHOLD = 1e-12;

/**
 * The twist ξ with `exp(ξ) = ±g` (§5): if Re α < 0 negate both; `σ² = (Im α)² + κ|β|²`;
 * `σ² > 1e-12`: `s = √σ²/atan2(√σ², Re α)`; `σ² < −1e-12`: `s = √−σ²/asinh(√−σ²)`; otherwise
 * `s = 1 − σ²/6`. Then `ω = 2 Im α/s`, `v = 2β/s`.
 *
 * Precondition: g is normalised and orientation preserving (its parity is ignored).
 */
export function log(kappa: number, g: Isometry): Twist {
  const t = logInto(kappa, g, newTwist());
  return { omega: t.omega, v: { re: t.vr, im: t.vi } };
}

/** A twist as three mutable numbers, for allocation-free per-frame code. */
export interface MutTwist {
  omega: number;
  vr: number;
  vi: number;
}

export function newTwist(): MutTwist {
  return { omega: 0, vr: 0, vi: 0 };
}

/** The twist ξ with `exp(ξ) = ±g` (g normalised; its parity is ignored). */
export function logInto(k: number, g: Isometry, out: MutTwist): MutTwist {
  let ar = g.alpha.re;
  let ai = g.alpha.im;
  let br = g.beta.re;
  let bi = g.beta.im;
  if (ar < 0) {
    ar = -ar;
    ai = -ai;
    br = -br;
    bi = -bi;
  }
  const sigma2 = ai * ai + k * (br * br + bi * bi);
  let s: number;
  if (sigma2 > LOG_SERIES_THRESHOLD) {
    const sg = Math.sqrt(sigma2);
    s = sg / Math.atan2(sg, ar);
  } else if (sigma2 < -LOG_SERIES_THRESHOLD) {
    const sg = Math.sqrt(-sigma2);
    s = sg / Math.asinh(sg);
  } else {
    s = 1 - sigma2 / 6;
  }
  out.omega = (2 * ai) / s;
  out.vr = (2 * br) / s;
  out.vi = (2 * bi) / s;
  return out;
}

/** `exp(t·ξ)` (orientation preserving). */
