/**
 * Poses (GEOMETRY.md §3): `M_{a,θ}(z) = (e^{iθ}z + a)/(1 − κāe^{iθ}z) = T_a⁻¹∘R_θ`, so that
 * `M(0) = a` and θ is the heading. With parity 1 the pose is `z ↦ M_{a,θ}(z̄)`, a mirrored body:
 * body axis e₁ ↦ e^{iθ}, e₂ ↦ −i e^{iθ}.
 *
 * As an isometry: `α = e^{iθ/2}/√(1+κ|a|²)`, `β = a e^{−iθ/2}/√(1+κ|a|²)`; back: `a = β/ᾱ`,
 * `θ = 2 arg α` wrapped into (−π, π].
 */

import type { Complex } from './complex';
import { type Isometry, type Parity, isometry, origin } from './isometry';
import { cosK, sinK } from './trig';

/** A pose: position `a` (chart point), heading θ (radians), parity. */
export interface Pose {
  readonly a: Complex;
  readonly theta: number;
  readonly parity: Parity;
}

const TWO_PI = 2 * Math.PI;

/** `x` wrapped into (−π, π]. */
export function wrapAngle(x: number): number {
  let r = x % TWO_PI; // exact (fmod)
  if (r > Math.PI) {
    r -= TWO_PI;
  } else if (r <= -Math.PI) {
    r += TWO_PI;
  }
  return r;
}

/** The isometry of a pose. Precondition: `1 + κ|a|² > 0` (a in the chart). */
export function poseToIsometry(kappa: number, p: Pose): Isometry {
  const { a } = p;
  const s = Math.sqrt(1 + kappa * (a.re * a.re + a.im * a.im));
  const c = Math.cos(0.5 * p.theta);
  const sn = Math.sin(0.5 * p.theta);
  // a·e^{−iθ/2} = (a.re c + a.im sn) + i(a.im c − a.re sn)
  return isometry(c / s, sn / s, (a.re * c + a.im * sn) / s, (a.im * c - a.re * sn) / s, p.parity);
}

/**
 * The pose of an isometry: `a = β/ᾱ`, `θ = 2 arg α` in (−π, π]. For κ > 0 and α = 0 (the body
 * at ∞) `a` has non-finite parts.
 */
export function isometryToPose(g: Isometry): Pose {
  return {
    a: origin(g),
    theta: wrapAngle(2 * Math.atan2(g.alpha.im, g.alpha.re)),
    parity: g.parity,
  };
}

/** The rotation about 0 by θ: `R_θ = M_{0,θ} = (e^{iθ/2}, 0)`. */
export function rotation(theta: number): Isometry {
  return isometry(Math.cos(0.5 * theta), Math.sin(0.5 * theta), 0, 0, 0);
}

/**
 * The translation by metric distance `s` along the body x-axis, `M_{x,0}` with `x = tan_κ(s/2)`:
 * `(cos_κ(s/2), sin_κ(s/2))`.
 */
export function forward(kappa: number, s: number): Isometry {
  return isometry(cosK(kappa, 0.5 * s), 0, sinK(kappa, 0.5 * s), 0, 0);
}

/** `M_{a,0} = T_a⁻¹`, the translation taking 0 to `a`: `(1, a)/√(1+κ|a|²)`. */
export function translationTo(kappa: number, a: Complex): Isometry {
  const s = Math.sqrt(1 + kappa * (a.re * a.re + a.im * a.im));
  return isometry(1 / s, 0, a.re / s, a.im / s, 0);
}

/** The mirror in the line through 0 at angle φ: `(e^{iφ}, 0, 1)`, i.e. `z ↦ e^{2iφ} z̄`. */
export function mirror(phi: number): Isometry {
  return isometry(Math.cos(phi), Math.sin(phi), 0, 0, 1);
}
