/**
 * The simulation's integrator steps (`server/kappa-sim/src/integrate.rs`, GEOMETRY.md §6.7) on
 * kernel records, operation for operation: the drift series, the Newton renormalisation and the
 * ship step. They live with the kernel because they are Lie-group arithmetic that must match the
 * server's bits: a predicted pose is the base of a residual record (SPEC §6.3), and a one-ulp
 * difference costs a keyframe. `net/predict.ts` is their only user.
 */

import type { Complex, MutComplex } from './complex';
import {
  type Isometry,
  type MutIsometry,
  copyIsometry,
  determinant,
  isometry,
  mulRawInto,
  newIsometry,
  renormalizeInto,
  setIsometry,
} from './isometry';
import { expInto } from './motion';

/** `kappa_sim::integrate::DRIFT_SERIES_THRESHOLD`. */
const DRIFT_SERIES_THRESHOLD = 1e-3;

/** `kappa_sim::integrate::RENORMALIZE_NEWTON_LIMIT`. */
const RENORMALIZE_NEWTON_LIMIT = 1e-8;

/**
 * `kappa_sim::integrate::renormalize`: for `|det − 1| ≤ 1e-8` one Newton step for `1/√det`,
 * `s = 1 − (det − 1)/2`; otherwise `renormalizeInto`.
 */
export function renormalizeNewtonInto(k: number, g: Isometry, out: MutIsometry): MutIsometry {
  const e = determinant(k, g) - 1;
  if (!(Math.abs(e) <= RENORMALIZE_NEWTON_LIMIT)) {
    return renormalizeInto(k, g, out);
  }
  const s = 1 - 0.5 * e;
  return setIsometry(out, g.alpha.re * s, g.alpha.im * s, g.beta.re * s, g.beta.im * s, g.parity);
}

/**
 * `kappa_sim::integrate::drift`: `exp(h·(0, v))` by its five-term series below
 * `DRIFT_SERIES_THRESHOLD`, else by `expInto`.
 */
export function driftInto(k: number, vr: number, vi: number, h: number, out: MutIsometry): MutIsometry {
  const x = 0.25 * k * (vr * vr + vi * vi) * h * h;
  if (Math.abs(x) >= DRIFT_SERIES_THRESHOLD) {
    return expInto(k, 0, vr, vi, h, out);
  }
  const cc = 1 - x * (0.5 - x * (1 / 24 - x * (1 / 720 - x * (1 / 40_320))));
  const sh = 1 - x * (1 / 6 - x * (1 / 120 - x * (1 / 5040 - x * (1 / 362_880))));
  const f = 0.5 * h * sh;
  return setIsometry(out, cc, 0, vr * f, vi * f, 0);
}

/** `kappa_sim::integrate::TurnStep`: the per-tick factors of a turn at rate ω. */
export interface TurnStep {
  /** `(e^{ihω/4}, 0)`. */
  readonly pose: Isometry;
  /** `e^{−ihω/2}`. */
  readonly velocity: Complex;
}

export function turnStep(omega: number, h: number): TurnStep {
  const p = 0.25 * h * omega;
  const v = -0.5 * h * omega;
  return {
    pose: isometry(Math.cos(p), Math.sin(p), 0, 0, 0),
    velocity: { re: Math.cos(v), im: Math.sin(v) },
  };
}

/** A ship's integrator state: pose and body velocity (mutable, caller-owned). */
export interface ShipState {
  readonly pose: MutIsometry;
  readonly u: MutComplex;
}

export function newShipState(): ShipState {
  return { pose: newIsometry(), u: { re: 0, im: 0 } };
}

export function copyShipState(out: ShipState, s: ShipState): ShipState {
  copyIsometry(out.pose, s.pose);
  out.u.re = s.u.re;
  out.u.im = s.u.im;
  return out;
}

/** Scratch of `shipStepInPlace` (one module-level instance: the function is not reentrant). */
const stepScratch: MutIsometry = newIsometry();

/**
 * `kappa_sim::integrate::ship_step` in place (GEOMETRY.md §6.7), not reduced: turn half,
 * half kick (clamped), drift, half kick (clamped), turn half — three raw products and one
 * Newton renormalisation at the end, as the simulation does.
 */
export function shipStepInPlace(
  k: number,
  s: ShipState,
  turn: TurnStep,
  thrust: number,
  cap: number,
  h: number,
): void {
  const kick = 0.5 * h * thrust;
  const tr = turn.velocity.re;
  const ti = turn.velocity.im;
  mulRawInto(k, s.pose, turn.pose, s.pose);
  // u ← clamp(u·e^{−ihω/2} + kick)
  let ur = s.u.re * tr - s.u.im * ti + kick;
  let ui = s.u.re * ti + s.u.im * tr + 0;
  let s2 = ur * ur + ui * ui;
  if (s2 > cap * cap) {
    const f = cap / Math.sqrt(s2);
    ur *= f;
    ui *= f;
  }
  mulRawInto(k, s.pose, driftInto(k, ur, ui, h, stepScratch), s.pose);
  ur = ur + kick;
  ui = ui + 0;
  s2 = ur * ur + ui * ui;
  if (s2 > cap * cap) {
    const f = cap / Math.sqrt(s2);
    ur *= f;
    ui *= f;
  }
  renormalizeNewtonInto(k, mulRawInto(k, s.pose, turn.pose, s.pose), s.pose);
  s.u.re = ur * tr - ui * ti;
  s.u.im = ur * ti + ui * tr;
}
