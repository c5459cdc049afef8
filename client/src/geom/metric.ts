/**
 * The chart metric `ds = λ|dz|`, `λ(z) = 2/(1+κ|z|²)` (Gauss curvature κ), distances and the
 * model embedding `X` (GEOMETRY.md §1, §2, §4).
 */

import type { Complex } from './complex';
import { arctanK, tanK } from './trig';

/** `w(z) = 1 + κ|z|²`. */
export function weight(kappa: number, z: Complex): number {
  return 1 + kappa * (z.re * z.re + z.im * z.im);
}

/** The conformal factor `λ(z) = 2/w(z)`. */
export function conformalFactor(kappa: number, z: Complex): number {
  return 2 / weight(kappa, z);
}

/**
 * Whether `z` is a finite point of the chart. κ < 0: the open disk `|z|² (−κ) < 1`, tested as
 * `w(z) > 0` (the same set in floating point: `1 − y > 0` for every double `y < 1`).
 */
export function inChart(kappa: number, z: Complex): boolean {
  return Number.isFinite(z.re) && Number.isFinite(z.im) && (kappa >= 0 || weight(kappa, z) > 0);
}

/**
 * `2 arctan_κ(num/den)` for `num, den ≥ 0`, in the stable forms of §2: κ > 0 through
 * `(2/√κ)·atan2(√κ·num, den)` (valid up to the antipode, also for den = 0), otherwise through
 * `arctan_κ` of the ratio (artanh for κ < 0).
 */
export function twoArctanRatio(kappa: number, num: number, den: number): number {
  if (kappa > 0) {
    const r = Math.sqrt(kappa);
    return (2 / r) * Math.atan2(r * num, den);
  }
  return 2 * arctanK(kappa, num / den);
}

/** Geodesic distance (eq 7): `d(z₁,z₂) = 2 arctan_κ(|z₁ − z₂| / |1 + κ z̄₂ z₁|)`. */
export function distance(kappa: number, z1: Complex, z2: Complex): number {
  const dx = z1.re - z2.re;
  const dy = z1.im - z2.im;
  const num = Math.sqrt(dx * dx + dy * dy);
  // z̄₂ z₁
  const pr = z2.re * z1.re + z2.im * z1.im;
  const pi = z2.re * z1.im - z2.im * z1.re;
  const er = 1 + kappa * pr;
  const ei = kappa * pi;
  const den = Math.sqrt(er * er + ei * ei);
  return twoArctanRatio(kappa, num, den);
}

/** `d(0, z) = 2 arctan_κ|z|`. */
export function distanceFromOrigin(kappa: number, z: Complex): number {
  return twoArctanRatio(kappa, Math.sqrt(z.re * z.re + z.im * z.im), 1);
}

/** The chart radius of a point at metric distance `r` from 0: `tan_κ(r/2)`. */
export function chartRadius(kappa: number, r: number): number {
  return tanK(kappa, 0.5 * r);
}

/** A point of the model `X₀² + κ(X₁² + X₂²) = 1`: `[X₀, X₁, X₂]`. */
export type ModelPoint = readonly [number, number, number];

/**
 * The model embedding `X(z) = (1 − κ|z|², 2x, 2y)/(1 + κ|z|²)` (§4). Geodesics are the planes
 * `n·X = 0`; for a unit normal (`n₁² + n₂² + κn₀² = 1`) `n·X(z)` is `sin_κ` of the signed distance.
 */
export function embed(kappa: number, z: Complex): ModelPoint {
  const x = embedInto(kappa, z.re, z.im, new Float64Array(3));
  return [x[0] as number, x[1] as number, x[2] as number];
}

/** `X(z)` at `z = (x, y)` into `out` (Rust `Kappa::embed`: one reciprocal, three products). */
export function embedInto(kappa: number, x: number, y: number, out: Float64Array): Float64Array {
  const kr2 = kappa * (x * x + y * y);
  const inv = 1 / (1 + kr2);
  out[0] = (1 - kr2) * inv;
  out[1] = 2 * x * inv;
  out[2] = 2 * y * inv;
  return out;
}

/** `n·X`, the dot product of a normal with a model point. */
export function dot3(n: ModelPoint, x: ModelPoint): number {
  return n[0] * x[0] + n[1] * x[1] + n[2] * x[2];
}

/**
 * The unit normal of the geodesic through `p₁`, `p₂`: `n = X(p₁) × X(p₂)` scaled so that
 * `n₁² + n₂² + κn₀² = 1`. `null` when the points coincide (or are antipodal, κ > 0).
 */
export function geodesicThrough(kappa: number, p1: Complex, p2: Complex): ModelPoint | null {
  const a = embed(kappa, p1);
  const b = embed(kappa, p2);
  const n0 = a[1] * b[2] - a[2] * b[1];
  const n1 = a[2] * b[0] - a[0] * b[2];
  const n2 = a[0] * b[1] - a[1] * b[0];
  const q = n1 * n1 + n2 * n2 + kappa * n0 * n0;
  if (!(q > 0) || !Number.isFinite(q)) {
    return null;
  }
  const s = Math.sqrt(q);
  return [n0 / s, n1 / s, n2 / s];
}
