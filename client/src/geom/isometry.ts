/**
 * Isometries with parity (GEOMETRY.md §3): the kernel's one record type and its group operations.
 *
 * An element `(α, β)` with `|α|² + κ|β|² = 1` is the Möbius map `G(z) = (αz + β)/(−κβ̄z + ᾱ)`,
 * matrix `[[α, β], [−κβ̄, ᾱ]]`; `±(α, β)` is the same map. With parity ε the isometry is
 * `z ↦ G(z̄)` (ε = 1, orientation reversing) or `z ↦ G(z)` (ε = 0).
 *
 * Products follow `(A₁,ε₁)(A₂,ε₂) = (A₁·conj^{ε₁}(A₂), ε₁ ⊕ ε₂)` with `conj(α, β) = (ᾱ, β̄)`,
 * and are renormalised.
 *
 * ## Layout
 * - The record: `Isometry` (read) / `MutIsometry` (caller-owned output), `newIsometry`,
 *   `setIsometry`, `copyIsometry`, `setIdentity`.
 * - `*Into(…, out)` operations, allocation-free, in the Rust kernel's operation order
 *   (`server/kappa-geom/src/isometry.rs`: products as `Complex::mul`, renormalisation by the
 *   reciprocal of the norm), so that prediction (`net/predict.ts`) gets the server's bits. The
 *   output comes last (`set…`/`copy…` take it first, like an assignment); each reads all of its
 *   inputs before writing `out`, so `out` may alias an input.
 * - The object-style API (`compose`, `inverse`, `apply`, …): thin wrappers that allocate their
 *   result, for tests, the conformance process and code off the frame loop.
 */

import type { Complex, MutComplex } from './complex';

/** 0: orientation preserving, 1: orientation reversing (`z ↦ G(z̄)`). */
export type Parity = 0 | 1;

/** An isometry `(α, β, ε)`. Example: the antipodal map of RP² is `{ α: 0, β: −1, ε: 1 }`. */
export interface Isometry {
  readonly alpha: Complex;
  readonly beta: Complex;
  readonly parity: Parity;
}

/** A caller-owned isometry record (what `*Into` writes); assignable wherever one is read. */
export interface MutIsometry {
  alpha: MutComplex;
  beta: MutComplex;
  parity: Parity;
}

/** A fresh record `(α, β, ε)`. */
export function isometry(ar: number, ai: number, br: number, bi: number, parity: Parity): MutIsometry {
  return { alpha: { re: ar, im: ai }, beta: { re: br, im: bi }, parity };
}

/** A fresh identity record (for scratch and outputs). */
export function newIsometry(): MutIsometry {
  return isometry(1, 0, 0, 0, 0);
}

export const IDENTITY: Isometry = newIsometry();

export function setIsometry(
  out: MutIsometry,
  ar: number,
  ai: number,
  br: number,
  bi: number,
  parity: Parity,
): MutIsometry {
  out.alpha.re = ar;
  out.alpha.im = ai;
  out.beta.re = br;
  out.beta.im = bi;
  out.parity = parity;
  return out;
}

export function setIdentity(out: MutIsometry): MutIsometry {
  return setIsometry(out, 1, 0, 0, 0, 0);
}

export function copyIsometry(out: MutIsometry, g: Isometry): MutIsometry {
  return setIsometry(out, g.alpha.re, g.alpha.im, g.beta.re, g.beta.im, g.parity);
}

/** A fresh copy (for values handed out of a module that reuses its records). */
export function cloneIsometry(g: Isometry): MutIsometry {
  return isometry(g.alpha.re, g.alpha.im, g.beta.re, g.beta.im, g.parity);
}

/** `ε₁ ⊕ ε₂`. */
export function xorParity(a: Parity, b: Parity): Parity {
  return a === b ? 0 : 1;
}

/** Whether every part is finite. */
export function isFiniteIsometry(g: Isometry): boolean {
  return (
    Number.isFinite(g.alpha.re) &&
    Number.isFinite(g.alpha.im) &&
    Number.isFinite(g.beta.re) &&
    Number.isFinite(g.beta.im)
  );
}

/** `|α|² + κ|β|²` (1 for a normalised element; ≤ 0 means "not an isometry"). */
export function determinant(kappa: number, g: Isometry): number {
  const { alpha: a, beta: b } = g;
  return a.re * a.re + a.im * a.im + kappa * (b.re * b.re + b.im * b.im);
}

/** Rust `Isometry::renormalized`: `(α, β)·(1/√(|α|² + κ|β|²))`. Non-finite if det ≤ 0. */
export function renormalizeInto(k: number, g: Isometry, out: MutIsometry): MutIsometry {
  const s = 1 / Math.sqrt(determinant(k, g));
  return setIsometry(out, g.alpha.re * s, g.alpha.im * s, g.beta.re * s, g.beta.im * s, g.parity);
}

/**
 * Rust `Isometry::mul_raw`: `g₁·g₂` with the parity rule, not renormalised:
 * `(α₁α₂' − κβ₁β̄₂', α₁β₂' + β₁ᾱ₂')`, `(α₂', β₂') = conj^{ε₁}(α₂, β₂)`.
 */
export function mulRawInto(k: number, g1: Isometry, g2: Isometry, out: MutIsometry): MutIsometry {
  const a1r = g1.alpha.re;
  const a1i = g1.alpha.im;
  const b1r = g1.beta.re;
  const b1i = g1.beta.im;
  const c = g1.parity === 1 ? -1 : 1;
  const a2r = g2.alpha.re;
  const a2i = c * g2.alpha.im;
  const b2r = g2.beta.re;
  const b2i = c * g2.beta.im;
  const parity = xorParity(g1.parity, g2.parity);
  // α₁·a₂ − (β₁·conj(b₂))·κ, each product as Rust's `Complex::mul`.
  const ar = a1r * a2r - a1i * a2i - (b1r * b2r - b1i * -b2i) * k;
  const ai = a1r * a2i + a1i * a2r - (b1r * -b2i + b1i * b2r) * k;
  // α₁·b₂ + β₁·conj(a₂)
  const br = a1r * b2r - a1i * b2i + (b1r * a2r - b1i * -a2i);
  const bi = a1r * b2i + a1i * b2r + (b1r * -a2i + b1i * a2r);
  return setIsometry(out, ar, ai, br, bi, parity);
}

/** Rust `Isometry::compose`: `g₁·g₂` (g₁ applied after g₂), `mul_raw` then `renormalized`. */
export function composeInto(k: number, g1: Isometry, g2: Isometry, out: MutIsometry): MutIsometry {
  return renormalizeInto(k, mulRawInto(k, g1, g2, out), out);
}

/** `g⁻¹ = (conj^ε(ᾱ, −β), ε)`. */
export function inverseInto(g: Isometry, out: MutIsometry): MutIsometry {
  const ar = g.alpha.re;
  const ai = g.alpha.im;
  const br = g.beta.re;
  const bi = g.beta.im;
  return g.parity === 0 ? setIsometry(out, ar, -ai, -br, -bi, 0) : setIsometry(out, ar, ai, -br, bi, 1);
}

/** `g(z) = N/D` kept homogeneous: `N = αζ + β`, `D = ᾱ − κβ̄ζ`, `ζ = conj^ε(z)`. */
export interface Homogeneous {
  nr: number;
  ni: number;
  dr: number;
  di: number;
}

export function newHomogeneous(): Homogeneous {
  return { nr: 0, ni: 0, dr: 1, di: 0 };
}

/**
 * Rust `Isometry::apply_homogeneous` at the chart point `(x, y)`: finite also when `g(z) = ∞`
 * (D = 0, κ > 0).
 */
export function homogeneousInto(k: number, g: Isometry, x: number, y: number, out: Homogeneous): Homogeneous {
  const zi = g.parity === 1 ? -y : y;
  const { alpha: a, beta: b } = g;
  out.nr = a.re * x - a.im * zi + b.re;
  out.ni = a.re * zi + a.im * x + b.im;
  out.dr = a.re - k * (b.re * x + b.im * zi);
  out.di = -a.im - k * (b.re * zi - b.im * x);
  return out;
}

const applyScratch = newHomogeneous();

/**
 * `g(z)` at the chart point `(x, y)`: `N/D` by the textbook division. For κ > 0 a point mapped
 * to ∞ comes out with non-finite parts (see `homogeneousInto` for a form that keeps ∞).
 */
export function applyInto(k: number, g: Isometry, x: number, y: number, out: MutComplex): MutComplex {
  const h = homogeneousInto(k, g, x, y, applyScratch);
  const d2 = h.dr * h.dr + h.di * h.di;
  out.re = (h.nr * h.dr + h.ni * h.di) / d2;
  out.im = (h.ni * h.dr - h.nr * h.di) / d2;
  return out;
}

/** Rust `Isometry::position`: `g(0) = β/ᾱ` by the textbook division (a pose's position). */
export function positionInto(g: Isometry, out: MutComplex): MutComplex {
  const ar = g.alpha.re;
  const ai = -g.alpha.im;
  const br = g.beta.re;
  const bi = g.beta.im;
  const n = ar * ar + ai * ai;
  out.re = (br * ar + bi * ai) / n;
  out.im = (bi * ar - br * ai) / n;
  return out;
}

/**
 * The model point of the position, `X(g(0)) = (|α|² − κ|β|², 2 Re αβ, 2 Im αβ)` up to the
 * positive factor `1/(|α|² + κ|β|²)` (Rust `Isometry::embed_position`), valid also at a = ∞.
 */
export function embedPositionInto(k: number, g: Isometry, out: Float64Array): Float64Array {
  const { alpha: a, beta: b } = g;
  out[0] = a.re * a.re + a.im * a.im - k * (b.re * b.re + b.im * b.im);
  out[1] = 2 * (a.re * b.re - a.im * b.im);
  out[2] = 2 * (a.re * b.im + a.im * b.re);
  return out;
}

// ---- object-style wrappers (allocate their result) ----

/** `(α, β)/√(|α|² + κ|β|²)`. Non-finite parts if the determinant is ≤ 0. */
export function renormalise(kappa: number, g: Isometry): Isometry {
  return renormalizeInto(kappa, g, newIsometry());
}

/** The product `g₁·g₂` (g₁ applied after g₂), parity rule of §3, renormalised. */
export function compose(kappa: number, g1: Isometry, g2: Isometry): Isometry {
  return composeInto(kappa, g1, g2, newIsometry());
}

/** The inverse `(conj^ε(ᾱ, −β), ε)`. */
export function inverse(g: Isometry): Isometry {
  return inverseInto(g, newIsometry());
}

/** `g(z)`: `G(z)` or `G(z̄)`; non-finite parts where `g(z) = ∞`. */
export function apply(kappa: number, g: Isometry, z: Complex): Complex {
  return applyInto(kappa, g, z.re, z.im, { re: 0, im: 0 });
}

/** `g(0) = β/ᾱ`, the image of the chart origin (a pose's position). */
export function origin(g: Isometry): Complex {
  return positionInto(g, { re: 0, im: 0 });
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
