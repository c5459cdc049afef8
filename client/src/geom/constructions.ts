/**
 * Constructions (GEOMETRY.md §4): the translations `T_a`, `T_a⁻¹` of a chart point, midpoints,
 * points along a geodesic, half-turns, reflections, geodesic circles as chart circles, and the
 * projective (Klein / gnomonic) coordinate. `toOriginInto`, `fromOriginInto` and
 * `geodesicPointInto` write caller-owned outputs (shape tables, overlays); the rest return values.
 */

import type { Complex, MutComplex } from './complex';
import { arctanK, tanK } from './trig';

/**
 * `T_a(z) = (z − a)/(1 + κāz)`, the translation taking a to 0, at `z = (x, y)`, into `out`
 * (which may be either input's storage: all inputs are read first).
 */
export function toOriginInto(k: number, ax: number, ay: number, x: number, y: number, out: MutComplex): MutComplex {
  const nr = x - ax;
  const ni = y - ay;
  const dr = 1 + k * (ax * x + ay * y);
  const di = k * (ax * y - ay * x);
  const d2 = dr * dr + di * di;
  out.re = (nr * dr + ni * di) / d2;
  out.im = (ni * dr - nr * di) / d2;
  return out;
}

/** `T_a⁻¹(z) = (z + a)/(1 − κāz)`, the translation taking 0 to a, at `z = (x, y)`, into `out`. */
export function fromOriginInto(k: number, ax: number, ay: number, x: number, y: number, out: MutComplex): MutComplex {
  const nr = x + ax;
  const ni = y + ay;
  const er = 1 - k * (ax * x + ay * y);
  const ei = -k * (ax * y - ay * x);
  const e2 = er * er + ei * ei;
  out.re = (nr * er + ni * ei) / e2;
  out.im = (ni * er - nr * ei) / e2;
  return out;
}

/**
 * The point at fraction t ∈ [0, 1] of the geodesic from p₁ to p₂ (metric fraction):
 * `T_{p₁}⁻¹(w·tan_κ(t·arctan_κ|w|)/|w|)` with `w = T_{p₁}(p₂)`, into `out`.
 */
export function geodesicPointInto(
  k: number,
  p1x: number,
  p1y: number,
  p2x: number,
  p2y: number,
  t: number,
  out: MutComplex,
): MutComplex {
  const w = toOriginInto(k, p1x, p1y, p2x, p2y, out);
  const wl = Math.hypot(w.re, w.im);
  if (wl === 0) {
    out.re = p1x;
    out.im = p1y;
    return out;
  }
  const q = tanK(k, t * arctanK(k, wl)) / wl;
  return fromOriginInto(k, p1x, p1y, w.re * q, w.im * q, out);
}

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
  const m = midpointFromOrigin(kappa, toOriginInto(kappa, z1.re, z1.im, z2.re, z2.im, { re: 0, im: 0 }));
  return fromOriginInto(kappa, z1.re, z1.im, m.re, m.im, { re: 0, im: 0 });
}

/** The half-turn about `mid(0, a)`, swapping 0 and a: `H_a(z) = (a − z)/(1 + κāz) = −T_a(z)`. */
export function halfTurn(kappa: number, a: Complex, z: Complex): Complex {
  const t = toOriginInto(kappa, a.re, a.im, z.re, z.im, { re: 0, im: 0 });
  return { re: -t.re, im: -t.im };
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
