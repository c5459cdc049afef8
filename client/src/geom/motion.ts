/**
 * Motion (GEOMETRY.md §5): body velocities (twists) `ξ = (ω, v)`, the exponential and the log.
 *
 * `ξ = ½[[iω, v], [−κv̄, −iω]]`: `v` is the complex body velocity (Re v forward, Im v to the left,
 * metric units per second), ω the turn rate relative to parallel transport. A body moves as
 * `P(t) = P₀·exp(tξ)` (for a mirrored P₀ the right factor is conjugated by the parity rule).
 *
 * `expInto` and `logInto` are Rust's `Twist::exp` and `lie::log` (`server/kappa-geom/src/lie.rs`)
 * operation for operation, on caller-owned records; `exp`, `expTwist` and `log` wrap them.
 */

import type { Complex } from './complex';
import { type Isometry, type MutIsometry, newIsometry, setIsometry } from './isometry';

/** A body velocity. Example: `{ omega: 0.7, v: { re: 1.3, im: 0.2 } }`. */
export interface Twist {
  readonly omega: number;
  readonly v: Complex;
}

/** A twist as three mutable numbers, for allocation-free code. */
export interface MutTwist {
  omega: number;
  vr: number;
  vi: number;
}

export function newTwist(): MutTwist {
  return { omega: 0, vr: 0, vi: 0 };
}

/** `|x|` below which `C` and `Ŝ` use their series (§5). */
export const EXP_SERIES_THRESHOLD = 1e-6;

/** `|σ²|` at or below which `log` uses `s = 1 − σ²/6` (§5). */
export const LOG_SERIES_THRESHOLD = 1e-12;

/**
 * `exp(t·(ω, v)) = (c + i S ω/2, S v/2)` with `Δ = (ω² + κ|v|²)/4`, `x = Δt²`, `c = C(x)`,
 * `S = t·Ŝ(x)`, `C(x) = cos √x`, `Ŝ(x) = sin √x / √x` (cosh/sinh for x < 0, Horner series for
 * `|x| < EXP_SERIES_THRESHOLD`) — Rust's `Twist::exp`; no sign normalisation. Orientation
 * preserving.
 */
export function expInto(k: number, omega: number, vr: number, vi: number, t: number, out: MutIsometry): MutIsometry {
  const delta = 0.25 * (omega * omega + k * (vr * vr + vi * vi));
  const x = delta * t * t;
  let cc: number;
  let shat: number;
  if (Math.abs(x) < EXP_SERIES_THRESHOLD) {
    cc = 1 - x * (0.5 - x * (1 / 24));
    shat = 1 - x * (1 / 6 - x * (1 / 120));
  } else if (x > 0) {
    const r = Math.sqrt(x);
    cc = Math.cos(r);
    shat = Math.sin(r) / r;
  } else {
    const r = Math.sqrt(-x);
    cc = Math.cosh(r);
    shat = Math.sinh(r) / r;
  }
  const half = 0.5 * (t * shat);
  return setIsometry(out, cc, half * omega, vr * half, vi * half, 0);
}

/**
 * The twist ξ with `exp(ξ) = ±g` (§5), Rust's `lie::log`: if Re α < 0 negate both;
 * `σ² = (Im α)² + κ|β|²`; `|σ²| ≤ 1e-12`: `s = 1 − σ²/6`; `σ² > 0`: `s = √σ²/atan2(√σ², Re α)`;
 * otherwise `s = √−σ²/asinh(√−σ²)`. Then `ω = 2 Im α/s`, `v = β·(2/s)`.
 *
 * Precondition: g is normalised and orientation preserving (its parity is ignored).
 */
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
  if (Math.abs(sigma2) <= LOG_SERIES_THRESHOLD) {
    s = 1 - sigma2 / 6;
  } else if (sigma2 > 0) {
    const r = Math.sqrt(sigma2);
    s = r / Math.atan2(r, ar);
  } else {
    const r = Math.sqrt(-sigma2);
    s = r / Math.asinh(r);
  }
  const f = 2 / s;
  out.omega = (2 * ai) / s;
  out.vr = br * f;
  out.vi = bi * f;
  return out;
}

/** `exp(tξ)` of `(ω, v)` as a fresh value. */
export function expTwist(kappa: number, omega: number, v: Complex, t: number): Isometry {
  return expInto(kappa, omega, v.re, v.im, t, newIsometry());
}

/** `exp(tξ)` for a twist value. */
export function exp(kappa: number, xi: Twist, t = 1): Isometry {
  return expInto(kappa, xi.omega, xi.v.re, xi.v.im, t, newIsometry());
}

/** `log(g)` as a twist value (see `logInto`). */
export function log(kappa: number, g: Isometry): Twist {
  const t = logInto(kappa, g, newTwist());
  return { omega: t.omega, v: { re: t.vr, im: t.vi } };
}
