/**
 * Client interpolation between two snapshots of a body on a surface (GEOMETRY.md §5):
 * lift P₁ to the image `P₁' = g·P₁`, g ∈ {id} ∪ N, nearest P₀ with the same parity;
 * `ξ = log(P₀⁻¹P₁')` (orientation preserving); `P(t) = P₀·exp(tξ)`, t ∈ [0, 1]; then reduce.
 * Exact for motion at constant (ω, v) between the snapshots.
 *
 * Per snapshot pair compute `snapshotTwist` once; per frame call `advance`.
 */

import { GeomError } from './errors';
import { type Isometry, compose, inverse } from './isometry';
import { type Twist, exp, log } from './motion';
import type { Surface } from './surface';

/**
 * The twist ξ that carries P₀ to the lift of P₁ nearest P₀ in unit time. Preconditions: both
 * poses normalised (reduced or not). Throws `GeomError` ('parity-mismatch') if no lift of P₁ has
 * P₀'s parity.
 */
export function snapshotTwist(surf: Surface, p0: Isometry, p1: Isometry): Twist {
  const lifted = surf.nearestLift(p0, p1);
  if (lifted === null) {
    throw new GeomError('parity-mismatch', 'no lift of P1 has the parity of P0');
  }
  return log(surf.kappa, compose(surf.kappa, inverse(p0), lifted));
}

/**
 * `P₀·exp(tξ)`, reduced into D. For a mirrored P₀ the parity rule conjugates the right factor.
 * Throws `GeomError` ('reduce-steps') like `Surface.reducePose`.
 */
export function advance(surf: Surface, p0: Isometry, xi: Twist, t: number): Isometry {
  return surf.reducePose(compose(surf.kappa, p0, exp(surf.kappa, xi, t))).value;
}

/** The pose at fraction t ∈ [0, 1] between the snapshots P₀ (t = 0) and P₁ (t = 1), reduced. */
export function interpolatePose(surf: Surface, p0: Isometry, p1: Isometry, t: number): Isometry {
  return advance(surf, p0, snapshotTwist(surf, p0, p1), t);
}
