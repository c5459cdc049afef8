/**
 * Drawing-side Lie-group helpers (GEOMETRY.md §5) on caller-owned values, allocation-free: the
 * relative twist `log(P₀⁻¹P₁)`, `P·exp(tξ)` and the interpolation `P₀·exp(s·log(P₀⁻¹P₁))`.
 * The formulas are the kernel's (`src/geom/motion.ts`); only the storage differs. Not on the wire
 * path, so not bit-matched to Rust.
 */

import type { Isometry } from '../geom/isometry';
import { type MutIsometry, composeInto, newIsometry, setIsometry } from './exact';

/** A mutable twist `(ω, v)`. */
export interface MutTwist {
  omega: number;
  vr: number;
  vi: number;
}

export function newTwist(): MutTwist {
  return { omega: 0, vr: 0, vi: 0 };
}

const EXP_SERIES_THRESHOLD = 1e-6;
const LOG_SERIES_THRESHOLD = 1e-12;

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
export function expInto(k: number, xi: MutTwist, t: number, out: MutIsometry): MutIsometry {
  const delta = (xi.omega * xi.omega + k * (xi.vr * xi.vr + xi.vi * xi.vi)) / 4;
  const x = delta * t * t;
  let c: number;
  let sh: number;
  if (x > EXP_SERIES_THRESHOLD) {
    const r = Math.sqrt(x);
    c = Math.cos(r);
    sh = Math.sin(r) / r;
  } else if (x < -EXP_SERIES_THRESHOLD) {
    const r = Math.sqrt(-x);
    c = Math.cosh(r);
    sh = Math.sinh(r) / r;
  } else {
    c = 1 - x / 2 + (x * x) / 24;
    sh = 1 - x / 6 + (x * x) / 120;
  }
  const s = t * sh;
  return setIsometry(out, c, (s * xi.omega) / 2, (s * xi.vr) / 2, (s * xi.vi) / 2, 0);
}

/** `g⁻¹ = (conj^ε(ᾱ, −β), ε)`. */
export function inverseInto(g: Isometry, out: MutIsometry): MutIsometry {
  const ar = g.alpha.re;
  const ai = g.alpha.im;
  const br = g.beta.re;
  const bi = g.beta.im;
  return g.parity === 0 ? setIsometry(out, ar, -ai, -br, -bi, 0) : setIsometry(out, ar, ai, -br, bi, 1);
}

const scratchInv = newIsometry();
const scratchRel = newIsometry();
const scratchExp = newIsometry();

/** `log(P₀⁻¹P₁)` (P₁ already lifted next to P₀, same parity). */
export function relativeTwistInto(k: number, p0: Isometry, p1: Isometry, out: MutTwist): MutTwist {
  composeInto(k, inverseInto(p0, scratchInv), p1, scratchRel);
  return logInto(k, scratchRel, out);
}

/** `P·exp(t·ξ)` into `out` (which may be `p`). */
export function advanceInto(k: number, p: Isometry, xi: MutTwist, t: number, out: MutIsometry): MutIsometry {
  return composeInto(k, p, expInto(k, xi, t, scratchExp), out);
}

const scratchTwist = newTwist();

/**
 * `P₀·exp(s·log(P₀⁻¹P₁))` into `out` (may alias either input), not reduced. P₁ must already be
 * the lift nearest P₀ with P₀'s parity.
 */
export function interpolateInto(k: number, p0: Isometry, p1: Isometry, s: number, out: MutIsometry): MutIsometry {
  relativeTwistInto(k, p0, p1, scratchTwist);
  return advanceInto(k, p0, scratchTwist, s, out);
}

/** `3s² − 2s³` on [0, 1] (C¹ blend weights). */
export function smoothstep(s: number): number {
  if (s <= 0) return 0;
  if (s >= 1) return 1;
  return s * s * (3 - 2 * s);
}
