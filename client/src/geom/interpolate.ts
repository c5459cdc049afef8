/**
 * Client interpolation between two snapshots of a body on a surface (GEOMETRY.md §5), the one
 * copy the client has: lift P₁ to the image `P₁' = g·P₁`, g ∈ {id} ∪ N, nearest P₀ with the
 * same parity; `ξ = log(P₀⁻¹P₁')` (orientation preserving); `P(t) = P₀·exp(tξ)`, t ∈ [0, 1];
 * then reduce. Exact for motion at constant (ω, v) between the snapshots.
 *
 * ## Layout
 * - `relativeTwistInto`, `advanceInto`, `interpolateInto`: allocation-free, on records, not
 *   reduced (the frame loop in `net/match-view.ts` lifts and reduces itself).
 * - `snapshotTwist`, `advance`, `interpolatePose`: the surface-level forms (lift, reduce, throw).
 * - `smoothstep`: the C¹ blend weight used with them.
 */

import { GeomError } from './errors';
import { type Isometry, type MutIsometry, composeInto, inverseInto, newIsometry } from './isometry';
import { type MutTwist, type Twist, expInto, log, logInto, newTwist } from './motion';
import type { Surface } from './surface';

const scratchInv = newIsometry();
const scratchRel = newIsometry();
const scratchExp = newIsometry();
const scratchTwist = newTwist();

/** `log(P₀⁻¹P₁)` into `out` (P₁ already lifted next to P₀, same parity). */
export function relativeTwistInto(k: number, p0: Isometry, p1: Isometry, out: MutTwist): MutTwist {
  composeInto(k, inverseInto(p0, scratchInv), p1, scratchRel);
  return logInto(k, scratchRel, out);
}

/** `P·exp(t·ξ)` into `out` (which may be `p`), not reduced. */
export function advanceInto(k: number, p: Isometry, xi: MutTwist, t: number, out: MutIsometry): MutIsometry {
  return composeInto(k, p, expInto(k, xi.omega, xi.vr, xi.vi, t, scratchExp), out);
}

/**
 * `P₀·exp(s·log(P₀⁻¹P₁))` into `out` (may alias either input), not reduced. P₁ must already be
 * the lift nearest P₀ with P₀'s parity.
 */
export function interpolateInto(k: number, p0: Isometry, p1: Isometry, s: number, out: MutIsometry): MutIsometry {
  relativeTwistInto(k, p0, p1, scratchTwist);
  return advanceInto(k, p0, scratchTwist, s, out);
}

/**
 * The twist ξ that carries P₀ to the lift of P₁ nearest P₀ in unit time. Preconditions: both
 * poses normalised (reduced or not). Throws `GeomError` ('parity-mismatch') if no lift of P₁ has
 * P₀'s parity.
 */
export function snapshotTwist(surf: Surface, p0: Isometry, p1: Isometry): Twist {
  const lifted = newIsometry();
  if (!surf.nearestLiftInto(p0, p1, lifted)) {
    throw new GeomError('parity-mismatch', 'no lift of P1 has the parity of P0');
  }
  return log(surf.kappa, composeInto(surf.kappa, inverseInto(p0, newIsometry()), lifted, lifted));
}

/**
 * `P₀·exp(tξ)`, reduced into D. For a mirrored P₀ the parity rule conjugates the right factor.
 * Throws `GeomError` ('reduce-steps') like `Surface.reducePose`.
 */
export function advance(surf: Surface, p0: Isometry, xi: Twist, t: number): Isometry {
  const k = surf.kappa;
  const p = composeInto(k, p0, expInto(k, xi.omega, xi.v.re, xi.v.im, t, newIsometry()), newIsometry());
  return surf.reducePose(p).value;
}

/** The pose at fraction t ∈ [0, 1] between the snapshots P₀ (t = 0) and P₁ (t = 1), reduced. */
export function interpolatePose(surf: Surface, p0: Isometry, p1: Isometry, t: number): Isometry {
  return advance(surf, p0, snapshotTwist(surf, p0, p1), t);
}

/** `3s² − 2s³` on [0, 1], clamped outside (C¹ blend weights). */
export function smoothstep(s: number): number {
  if (s <= 0) return 0;
  if (s >= 1) return 1;
  return s * s * (3 - 2 * s);
}
