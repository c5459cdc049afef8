/**
 * Isometries with parity (GEOMETRY.md §3).
 *
 * An element `(α, β)` with `|α|² + κ|β|² = 1` is the Möbius map `G(z) = (αz + β)/(−κβ̄z + ᾱ)`,
 * matrix `[[α, β], [−κβ̄, ᾱ]]`; `±(α, β)` is the same map. With parity ε the isometry is
 * `z ↦ G(z̄)` (ε = 1, orientation reversing) or `z ↦ G(z)` (ε = 0).
 *
 * Products follow `(A₁,ε₁)(A₂,ε₂) = (A₁·conj^{ε₁}(A₂), ε₁ ⊕ ε₂)` with `conj(α, β) = (ᾱ, β̄)`,
 * and are renormalised. The functions here work on scalar locals and allocate only the result.
 */

import type { Complex } from './complex';

/** 0: orientation preserving, 1: orientation reversing (`z ↦ G(z̄)`). */
export type Parity = 0 | 1;

/** An isometry `(α, β, ε)`. Example: the antipodal map of RP² is `{ α: 0, β: −1, ε: 1 }`. */
export interface Isometry {
  readonly alpha: Complex;
  readonly beta: Complex;
  readonly parity: Parity;
}

export function isometry(ar: number, ai: number, br: number, bi: number, parity: Parity): Isometry {
  return { alpha: { re: ar, im: ai }, beta: { re: br, im: bi }, parity };
}

export const IDENTITY: Isometry = isometry(1, 0, 0, 0, 0);

/** `ε₁ ⊕ ε₂`. */
export function xorParity(a: Parity, b: Parity): Parity {
  return a === b ? 0 : 1;
}

/** `|α|² + κ|β|²` (1 for a normalised element; ≤ 0 means "not an isometry"). */
export function determinant(kappa: number, g: Isometry): number {
  const { alpha: a, beta: b } = g;
  return a.re * a.re + a.im * a.im + kappa * (b.re * b.re + b.im * b.im);
}

/** `(α, β)/√(|α|² + κ|β|²)`. Non-finite parts if the determinant is ≤ 0. */
export function renormalise(kappa: number, g: Isometry): Isometry {
  const n = Math.sqrt(determinant(kappa, g));
  const { alpha: a, beta: b } = g;
  return isometry(a.re / n, a.im / n, b.re / n, b.im / n, g.parity);
}

/**
 * The product `g₁·g₂` (g₁ applied after g₂), parity rule of §3, renormalised:
 * `α = α₁α₂' − κβ₁β̄₂'`, `β = α₁β₂' + β₁ᾱ₂'` with `(α₂', β₂') = conj^{ε₁}(α₂, β₂)`.
 */
export function compose(kappa: number, g1: Isometry, g2: Isometry): Isometry {
  const a1r = g1.alpha.re;
  const a1i = g1.alpha.im;
  const b1r = g1.beta.re;
  const b1i = g1.beta.im;
  const c = g1.parity === 1 ? -1 : 1;
  const a2r = g2.alpha.re;
  const a2i = c * g2.alpha.im;
  const b2r = g2.beta.re;
  const b2i = c * g2.beta.im;
  // α₁α₂ − κ β₁β̄₂
  const ar = a1r * a2r - a1i * a2i - kappa * (b1r * b2r + b1i * b2i);
  const ai = a1r * a2i + a1i * a2r - kappa * (b1i * b2r - b1r * b2i);
  // α₁β₂ + β₁ᾱ₂
  const br = a1r * b2r - a1i * b2i + (b1r * a2r + b1i * a2i);
  const bi = a1r * b2i + a1i * b2r + (b1i * a2r - b1r * a2i);
  const n = Math.sqrt(ar * ar + ai * ai + kappa * (br * br + bi * bi));
  return isometry(ar / n, ai / n, br / n, bi / n, xorParity(g1.parity, g2.parity));
}

/** The inverse `(conj^ε(ᾱ, −β), ε)`. */
export function inverse(g: Isometry): Isometry {
  const { alpha: a, beta: b } = g;
  return g.parity === 0
    ? isometry(a.re, -a.im, -b.re, -b.im, 0)
    : isometry(a.re, a.im, -b.re, b.im, 1);
}

/**
 * `g(z)`: `G(z)` or `G(z̄)`. For κ > 0 a point mapped to ∞ comes out with non-finite parts
 * (see `applyHomogeneous` for a form that keeps ∞).
 */
export function apply(kappa: number, g: Isometry, z: Complex): Complex {
  const zr = z.re;
  const zi = g.parity === 1 ? -z.im : z.im;
  const { alpha: a, beta: b } = g;
  // N = αζ + β
  const nr = a.re * zr - a.im * zi + b.re;
  const ni = a.re * zi + a.im * zr + b.im;
  // D = −κβ̄ζ + ᾱ
  const dr = a.re - kappa * (b.re * zr + b.im * zi);
  const di = -a.im - kappa * (b.re * zi - b.im * zr);
  const d2 = dr * dr + di * di;
  return { re: (nr * dr + ni * di) / d2, im: (ni * dr - nr * di) / d2 };
}

/** `g(z) = N/D` as the pair `[N.re, N.im, D.re, D.im]`, finite also when `g(z) = ∞` (D = 0). */
export function applyHomogeneous(
  kappa: number,
  g: Isometry,
  z: Complex,
): readonly [number, number, number, number] {
  const zr = z.re;
  const zi = g.parity === 1 ? -z.im : z.im;
  const { alpha: a, beta: b } = g;
  return [
    a.re * zr - a.im * zi + b.re,
    a.re * zi + a.im * zr + b.im,
    a.re - kappa * (b.re * zr + b.im * zi),
    -a.im - kappa * (b.re * zi - b.im * zr),
  ];
}

/** `g(0) = β/ᾱ`, the image of the chart origin (a pose's position). */
export function origin(g: Isometry): Complex {
  const { alpha: a, beta: b } = g;
  const d2 = a.re * a.re + a.im * a.im;
  // β/ᾱ = β·α/|α|²
  return { re: (b.re * a.re - b.im * a.im) / d2, im: (b.re * a.im + b.im * a.re) / d2 };
}

/**
 * The derivative of the holomorphic part `G'(w) = 1/(−κβ̄w + ᾱ)²` at `w` (parity ignored: for
 * ε = 1 pass `w = z̄`). `λ(G w)|G'(w)| = λ(w)`.
 */
export function holomorphicDerivative(kappa: number, g: Isometry, w: Complex): Complex {
  const { alpha: a, beta: b } = g;
  const dr = a.re - kappa * (b.re * w.re + b.im * w.im);
  const di = -a.im - kappa * (b.re * w.im - b.im * w.re);
  // 1/D² = D̄²/|D|⁴
  const sr = dr * dr - di * di;
  const si = -2 * dr * di;
  const m = dr * dr + di * di;
  const m2 = m * m;
  return { re: sr / m2, im: si / m2 };
}

/**
 * Push-forward of a chart velocity `v` at `q` by `g`: ε = 0: `G'(q)·v`; ε = 1: `G'(q̄)·v̄`.
 */
export function pushVelocity(kappa: number, g: Isometry, q: Complex, v: Complex): Complex {
  const mirrored = g.parity === 1;
  const w = mirrored ? { re: q.re, im: -q.im } : q;
  const d = holomorphicDerivative(kappa, g, w);
  const vr = v.re;
  const vi = mirrored ? -v.im : v.im;
  return { re: d.re * vr - d.im * vi, im: d.re * vi + d.im * vr };
}

/**
 * Push-forward of a chart momentum `p = 8q̇/w²` (a covector) at `q` by `g`: ε = 0:
 * `p / conj(G'(q))`; ε = 1: `p̄ / conj(G'(q̄))`. Energy `|p|²w²/16` is invariant.
 */
export function pushMomentum(kappa: number, g: Isometry, q: Complex, p: Complex): Complex {
  const mirrored = g.parity === 1;
  const w = mirrored ? { re: q.re, im: -q.im } : q;
  const d = holomorphicDerivative(kappa, g, w);
  const pr = p.re;
  const pi = mirrored ? -p.im : p.im;
  // p / conj(d) = p·d / |d|²
  const m = d.re * d.re + d.im * d.im;
  return { re: (pr * d.re - pi * d.im) / m, im: (pr * d.im + pi * d.re) / m };
}

/**
 * How far apart two isometries are as maps: `min over ± of |α₁ ∓ α₂| + |β₁ ∓ β₂|` (the sign
 * ambiguity removed); `Infinity` if the parities differ. For tests and deduplication.
 */
export function isometryGap(g1: Isometry, g2: Isometry): number {
  if (g1.parity !== g2.parity) {
    return Infinity;
  }
  const a1 = g1.alpha;
  const a2 = g2.alpha;
  const b1 = g1.beta;
  const b2 = g2.beta;
  const minus =
    Math.hypot(a1.re - a2.re, a1.im - a2.im) + Math.hypot(b1.re - b2.re, b1.im - b2.im);
  const plus =
    Math.hypot(a1.re + a2.re, a1.im + a2.im) + Math.hypot(b1.re + b2.re, b1.im + b2.im);
  return Math.min(minus, plus);
}
