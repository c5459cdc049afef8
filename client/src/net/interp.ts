/**
 * Drawing-side Lie-group helpers (GEOMETRY.md §5) on caller-owned values, allocation-free: the
 * relative twist `log(P₀⁻¹P₁)`, `P·exp(tξ)` and the interpolation `P₀·exp(s·log(P₀⁻¹P₁))`.
 * The formulas are the kernel's (`src/geom/motion.ts`); only the storage differs. Not on the wire
 * path, so not bit-matched to Rust.
 */

import type { Isometry } from '../geom/isometry';
import { type MutIsometry, composeInto, newIsometry, setIsometry } from './exact';
import { EXP_SERIES_THRESHOLD, type MutTwist, logInto, newTwist } from '../geom/motion';

export { type MutTwist, logInto, newTwist };

/** A mutable twist `(ω, v)`. */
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
