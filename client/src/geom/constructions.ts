/**
 * Constructions (GEOMETRY.md §4): midpoints, half-turns, reflections, geodesic circles as chart
 * circles, and the projective (Klein / gnomonic) coordinate.
 */

import type { Complex } from './complex';
import { tanK } from './trig';

/** `mid(0, a) = a/(1 + √(1 + κ|a|²))`, every κ, no case split (the corrected eq 9). */
export function midpointFromOrigin(kappa: number, a: Complex): Complex {
  const f = 1 / (1 + Math.sqrt(1 + kappa * (a.re * a.re + a.im * a.im)));
  return { re: a.re * f, im: a.im * f };
}

/**
 * The geodesic midpoint `mid(z₁, z₂) = T_{z₁}⁻¹(mid(0, T_{z₁} z₂))`, with
 * `T_a(z) = (z − a)/(1 + κāz)` and `T_a⁻¹(z) = (z + a)/(1 − κāz)`. For κ > 0 and antipodal
 * points (no unique midpoint) the result has non-finite parts.
 */
export function midpoint(kappa: number, z1: Complex, z2: Complex): Complex {
  // w = T_{z1}(z2) = (z2 − z1)/(1 + κ z̄1 z2)
  const nr = z2.re - z1.re;
  const ni = z2.im - z1.im;
  const dr = 1 + kappa * (z1.re * z2.re + z1.im * z2.im);
  const di = kappa * (z1.re * z2.im - z1.im * z2.re);
  const d2 = dr * dr + di * di;
  const w = { re: (nr * dr + ni * di) / d2, im: (ni * dr - nr * di) / d2 };
  const m = midpointFromOrigin(kappa, w);
  // T_{z1}⁻¹(m) = (m + z1)/(1 − κ z̄1 m)
  const n2r = m.re + z1.re;
  const n2i = m.im + z1.im;
  const e2r = 1 - kappa * (z1.re * m.re + z1.im * m.im);
  const e2i = -kappa * (z1.re * m.im - z1.im * m.re);
  const e2 = e2r * e2r + e2i * e2i;
  return { re: (n2r * e2r + n2i * e2i) / e2, im: (n2i * e2r - n2r * e2i) / e2 };
}

/** The half-turn about `mid(0, a)`, swapping 0 and a: `H_a(z) = (a − z)/(1 + κāz)`. */
export function halfTurn(kappa: number, a: Complex, z: Complex): Complex {
  const nr = a.re - z.re;
  const ni = a.im - z.im;
  const dr = 1 + kappa * (a.re * z.re + a.im * z.im);
  const di = kappa * (a.re * z.im - a.im * z.re);
  const d2 = dr * dr + di * di;
  return { re: (nr * dr + ni * di) / d2, im: (ni * dr - nr * di) / d2 };
}

/**
 * The reflection in the perpendicular bisector of 0 and a (orientation reversing, fixes the
 * bisector pointwise): `σ_a(z) = (a/ā)·(ā − z̄)/(1 + κaz̄)`. What the seed paper's "mirroring"
 * meant (its printed formula is wrong, §0).
 */
export function bisectorReflection(kappa: number, a: Complex, z: Complex): Complex {
  // a/ā = a²/|a|²
  const a2 = a.re * a.re + a.im * a.im;
  const ur = (a.re * a.re - a.im * a.im) / a2;
  const ui = (2 * a.re * a.im) / a2;
  // (ā − z̄) = conj(a − z)
  const nr = a.re - z.re;
  const ni = -(a.im - z.im);
  // 1 + κ a z̄
  const dr = 1 + kappa * (a.re * z.re + a.im * z.im);
  const di = kappa * (a.im * z.re - a.re * z.im);
  const d2 = dr * dr + di * di;
  const qr = (nr * dr + ni * di) / d2;
  const qi = (ni * dr - nr * di) / d2;
  return { re: ur * qr - ui * qi, im: ur * qi + ui * qr };
}

/** A chart circle `|z − center| = radius`. */
export interface ChartCircle {
  /** Chart centre; not the geodesic centre. */
  readonly center: Complex;
  /** Chart radius, ≥ 0. */
  readonly radius: number;
  /** κ > 0 only: the geodesic disk is the outside of this chart circle (it contains ∞). */
  readonly exterior: boolean;
}

/**
 * The geodesic circle with centre O and metric radius R as a chart circle (paper III.C):
 * `p = tan_κ(R/2)`, `D = 1 − κ²p²|O|²`, centre `O(1+κp²)/D`, radius `p(1+κ|O|²)/D`. κ > 0 with
 * D < 0: O lies outside the chart circle and the disk is its exterior (radius reported as |·|).
 * `null` when D = 0 (the circle is a chart line) or when p or D is not finite.
 */
export function geodesicCircle(kappa: number, center: Complex, radius: number): ChartCircle | null {
  const p = tanK(kappa, 0.5 * radius);
  const o2 = center.re * center.re + center.im * center.im;
  const d = 1 - kappa * kappa * p * p * o2;
  if (d === 0 || !Number.isFinite(d) || !Number.isFinite(p)) {
    return null;
  }
  const f = (1 + kappa * p * p) / d;
  const r = (p * (1 + kappa * o2)) / d;
  return { center: { re: center.re * f, im: center.im * f }, radius: Math.abs(r), exterior: d < 0 };
}

/**
 * The projective (Klein for κ < 0, gnomonic for κ > 0) coordinate `k = 2z/(1 − κ|z|²) =
 * (X₁ + iX₂)/X₀`: geodesics are straight lines in k for every κ. κ > 0: ∞ on `|z| = 1/√κ`.
 */
export function toKlein(kappa: number, z: Complex): Complex {
  const f = 2 / (1 - kappa * (z.re * z.re + z.im * z.im));
  return { re: z.re * f, im: z.im * f };
}

/** The inverse of `toKlein`: `z = k/(1 + √(1 + κ|k|²))` (κ < 0: `|k|² (−κ) < 1`). */
export function fromKlein(kappa: number, k: Complex): Complex {
  const f = 1 / (1 + Math.sqrt(1 + kappa * (k.re * k.re + k.im * k.im)));
  return { re: k.re * f, im: k.im * f };
}
