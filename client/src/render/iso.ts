/**
 * Allocation-free isometry arithmetic for the frame loop: an isometry `(α, β, ε)` is five numbers
 * `[α.re, α.im, β.re, β.im, ε]` at an offset of a `Float64Array` (a "record"). The formulas are
 * the kernel's (`src/geom/isometry.ts`, GEOMETRY.md §3); `iso.test.ts` holds them to it.
 */

import type { Isometry } from '../geom/isometry';

/** Numbers per record. */
export const ISO = 5;

/** Write a kernel isometry into a record. */
export function storeIso(g: Isometry, out: Float64Array, o: number): void {
  out[o] = g.alpha.re;
  out[o + 1] = g.alpha.im;
  out[o + 2] = g.beta.re;
  out[o + 3] = g.beta.im;
  out[o + 4] = g.parity;
}

/** Copy a record. */
export function copyIso(src: Float64Array, s: number, out: Float64Array, o: number): void {
  out[o] = src[s] as number;
  out[o + 1] = src[s + 1] as number;
  out[o + 2] = src[s + 2] as number;
  out[o + 3] = src[s + 3] as number;
  out[o + 4] = src[s + 4] as number;
}

/** The identity into a record. */
export function identityIso(out: Float64Array, o: number): void {
  out[o] = 1;
  out[o + 1] = 0;
  out[o + 2] = 0;
  out[o + 3] = 0;
  out[o + 4] = 0;
}

/**
 * `out = g₁·g₂` in curvature k (parity rule `(A₁·conj^{ε₁}(A₂), ε₁ ⊕ ε₂)`, renormalised). `out`
 * may alias either input.
 */
export function composeIso(
  k: number,
  g1: Float64Array,
  i1: number,
  g2: Float64Array,
  i2: number,
  out: Float64Array,
  o: number,
): void {
  const a1r = g1[i1] as number;
  const a1i = g1[i1 + 1] as number;
  const b1r = g1[i1 + 2] as number;
  const b1i = g1[i1 + 3] as number;
  const e1 = g1[i1 + 4] as number;
  const c = e1 > 0.5 ? -1 : 1;
  const a2r = g2[i2] as number;
  const a2i = c * (g2[i2 + 1] as number);
  const b2r = g2[i2 + 2] as number;
  const b2i = c * (g2[i2 + 3] as number);
  const e2 = g2[i2 + 4] as number;
  const ar = a1r * a2r - a1i * a2i - k * (b1r * b2r + b1i * b2i);
  const ai = a1r * a2i + a1i * a2r - k * (b1i * b2r - b1r * b2i);
  const br = a1r * b2r - a1i * b2i + (b1r * a2r + b1i * a2i);
  const bi = a1r * b2i + a1i * b2r + (b1i * a2r - b1r * a2i);
  const n = Math.sqrt(ar * ar + ai * ai + k * (br * br + bi * bi));
  out[o] = ar / n;
  out[o + 1] = ai / n;
  out[o + 2] = br / n;
  out[o + 3] = bi / n;
  out[o + 4] = (e1 > 0.5) !== (e2 > 0.5) ? 1 : 0;
}

/** `out = g⁻¹ = (conj^ε(ᾱ, −β), ε)`. May alias. */
export function inverseIso(g: Float64Array, i: number, out: Float64Array, o: number): void {
  const ar = g[i] as number;
  const ai = g[i + 1] as number;
  const br = g[i + 2] as number;
  const bi = g[i + 3] as number;
  const e = g[i + 4] as number;
  out[o] = ar;
  out[o + 2] = -br;
  out[o + 4] = e;
  if (e > 0.5) {
    out[o + 1] = ai;
    out[o + 3] = bi;
  } else {
    out[o + 1] = -ai;
    out[o + 3] = -bi;
  }
}

/** `out = R_φ = (e^{iφ/2}, 0)`, the rotation about 0 by φ. */
export function rotationIso(phi: number, out: Float64Array, o: number): void {
  out[o] = Math.cos(0.5 * phi);
  out[o + 1] = Math.sin(0.5 * phi);
  out[o + 2] = 0;
  out[o + 3] = 0;
  out[o + 4] = 0;
}

/**
 * The pose with position `s·P(0)`, the same heading and parity as P, normalised for curvature
 * `kTo` (§8 (i) when s = ρ_view/ρ_sim; s = 1 re-expresses a pose in another κ). With
 * `u = α/|α|` (= e^{iθ/2} up to sign): `α' = u/√(1+κ|a'|²)`, `β' = a'ū/√(1+κ|a'|²)`, no trig.
 * Returns false (and leaves `out` untouched) when `a'` is not in the chart of `kTo`
 * (`1 + kTo|a'|² ≤ 1e-4`) or P is at ∞.
 */
export function rescaleIso(
  kTo: number,
  s: number,
  g: Float64Array,
  i: number,
  out: Float64Array,
  o: number,
): boolean {
  const ar = g[i] as number;
  const ai = g[i + 1] as number;
  const br = g[i + 2] as number;
  const bi = g[i + 3] as number;
  const m2 = ar * ar + ai * ai;
  if (!(m2 > 1e-300)) {
    return false;
  }
  // a = β/ᾱ = βα/|α|²
  const xr = (s * (br * ar - bi * ai)) / m2;
  const xi = (s * (br * ai + bi * ar)) / m2;
  const w = 1 + kTo * (xr * xr + xi * xi);
  if (!(w > 1e-4)) {
    return false;
  }
  const m = Math.sqrt(m2);
  const ur = ar / m;
  const ui = ai / m;
  const f = 1 / Math.sqrt(w);
  out[o] = ur * f;
  out[o + 1] = ui * f;
  // a·ū
  out[o + 2] = (xr * ur + xi * ui) * f;
  out[o + 3] = (xi * ur - xr * ui) * f;
  out[o + 4] = g[i + 4] as number;
  return true;
}

/** `|P(0)|²` of a record (∞ when α = 0). */
export function originRadius2(g: Float64Array, i: number): number {
  const a2 = (g[i] as number) ** 2 + (g[i + 1] as number) ** 2;
  const b2 = (g[i + 2] as number) ** 2 + (g[i + 3] as number) ** 2;
  return b2 / a2;
}

/** `P(0)` into `out[o], out[o+1]`. */
export function originOf(g: Float64Array, i: number, out: Float64Array, o: number): void {
  const ar = g[i] as number;
  const ai = g[i + 1] as number;
  const br = g[i + 2] as number;
  const bi = g[i + 3] as number;
  const d2 = ar * ar + ai * ai;
  out[o] = (br * ar - bi * ai) / d2;
  out[o + 1] = (br * ai + bi * ar) / d2;
}

/** Apply a record to the chart point (x, y) in curvature k, into `out[o], out[o+1]`. */
export function applyIso(k: number, g: Float64Array, i: number, x: number, y: number, out: Float64Array, o: number): void {
  const ar = g[i] as number;
  const ai = g[i + 1] as number;
  const br = g[i + 2] as number;
  const bi = g[i + 3] as number;
  const zi = (g[i + 4] as number) > 0.5 ? -y : y;
  const nr = ar * x - ai * zi + br;
  const ni = ar * zi + ai * x + bi;
  const dr = ar - k * (br * x + bi * zi);
  const di = -ai - k * (br * zi - bi * x);
  const d2 = dr * dr + di * di;
  out[o] = (nr * dr + ni * di) / d2;
  out[o + 1] = (ni * dr - nr * di) / d2;
}
