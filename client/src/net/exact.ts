/**
 * The few kernel operations that prediction needs, written in the Rust kernel's operation order
 * (`server/kappa-geom/src/isometry.rs`, `lie.rs`, `surface.rs`; `server/kappa-sim/src/integrate.rs`),
 * on caller-owned mutable values.
 *
 * Why not the TS kernel (`src/geom`) here: its products divide by the norm where Rust multiplies
 * by the reciprocal, and its `exp` series is expanded where Rust's is in Horner form — both
 * correct, both different in the last bit. The predicted values of a residual record must be the
 * server's bits (SPEC §6.3: a one-step difference costs a keyframe), so the wire path mirrors
 * Rust step by step; the drawing path (interpolation, blending) uses the kernel freely. Every
 * function reads all of its inputs before writing `out`, so `out` may alias an input, and none
 * allocates.
 */

import type { Complex } from '../geom/complex';
import type { Isometry, Parity } from '../geom/isometry';
import type { Surface } from '../geom/surface';

/** A mutable complex number (scratch and output values). */
export interface MutComplex {
  re: number;
  im: number;
}

/** A mutable isometry `(α, β, ε)`; assignable wherever an `Isometry` is read. */
export interface MutIsometry {
  alpha: MutComplex;
  beta: MutComplex;
  parity: Parity;
}

/** The reduction tolerance of the kernels (`REDUCE_TOLERANCE`). */
const REDUCE_TOLERANCE = 1e-12;
/** Rust's `MAX_REDUCE_STEPS`. */
const MAX_REDUCE_STEPS = 10000;
/** `kappa_sim::integrate::DRIFT_SERIES_THRESHOLD`. */
const DRIFT_SERIES_THRESHOLD = 1e-3;
/** `kappa_geom::lie::EXP_SERIES_THRESHOLD`. */
const EXP_SERIES_THRESHOLD = 1e-6;

const PI = Math.PI;
const TAU = 2 * Math.PI;

export function newIsometry(): MutIsometry {
  return { alpha: { re: 1, im: 0 }, beta: { re: 0, im: 0 }, parity: 0 };
}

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

export function copyIsometry(out: MutIsometry, g: Isometry): MutIsometry {
  return setIsometry(out, g.alpha.re, g.alpha.im, g.beta.re, g.beta.im, g.parity);
}

/** A fresh immutable copy (for values handed out of the module). */
export function freezeIsometry(g: Isometry): Isometry {
  return {
    alpha: { re: g.alpha.re, im: g.alpha.im },
    beta: { re: g.beta.re, im: g.beta.im },
    parity: g.parity,
  };
}

/** Rust `Isometry::renormalized`: `(α, β)·(1/√(|α|² + κ|β|²))`. */
export function renormalizeInto(k: number, g: Isometry, out: MutIsometry): MutIsometry {
  const ar = g.alpha.re;
  const ai = g.alpha.im;
  const br = g.beta.re;
  const bi = g.beta.im;
  const s = 1 / Math.sqrt(ar * ar + ai * ai + k * (br * br + bi * bi));
  return setIsometry(out, ar * s, ai * s, br * s, bi * s, g.parity);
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
  const parity: Parity = g1.parity === g2.parity ? 0 : 1;
  // α₁·a₂ − (β₁·conj(b₂))·κ, each product as Rust's `Complex::mul`.
  const ar = a1r * a2r - a1i * a2i - (b1r * b2r - b1i * -b2i) * k;
  const ai = a1r * a2i + a1i * a2r - (b1r * -b2i + b1i * b2r) * k;
  // α₁·b₂ + β₁·conj(a₂)
  const br = a1r * b2r - a1i * b2i + (b1r * a2r - b1i * -a2i);
  const bi = a1r * b2i + a1i * b2r + (b1r * -a2i + b1i * a2r);
  return setIsometry(out, ar, ai, br, bi, parity);
}

/** Rust `Isometry::compose`: `mul_raw` then `renormalized`. */
export function composeInto(k: number, g1: Isometry, g2: Isometry, out: MutIsometry): MutIsometry {
  return renormalizeInto(k, mulRawInto(k, g1, g2, out), out);
}

/** `kappa_sim::integrate::RENORMALIZE_NEWTON_LIMIT`. */
const RENORMALIZE_NEWTON_LIMIT = 1e-8;

/**
 * `kappa_sim::integrate::renormalize`: for `|det − 1| ≤ 1e-8` one Newton step for `1/√det`,
 * `s = 1 − (det − 1)/2`; otherwise `renormalizeInto`.
 */
export function renormalizeNewtonInto(k: number, g: Isometry, out: MutIsometry): MutIsometry {
  const ar = g.alpha.re;
  const ai = g.alpha.im;
  const br = g.beta.re;
  const bi = g.beta.im;
  const e = ar * ar + ai * ai + k * (br * br + bi * bi) - 1;
  if (!(Math.abs(e) <= RENORMALIZE_NEWTON_LIMIT)) {
    return renormalizeInto(k, g, out);
  }
  const s = 1 - 0.5 * e;
  return setIsometry(out, ar * s, ai * s, br * s, bi * s, g.parity);
}

/**
 * Rust `Isometry::from_pose(k, a, θ, ε)` followed by `renormalized` (the dequantized pose of
 * SPEC §6.1): `n = 1/√(1 + κ|a|²)`, `h = e^{iθ/2}`, `(h·n, (a·h̄)·n)`.
 */
export function fromPoseInto(
  k: number,
  ax: number,
  ay: number,
  theta: number,
  parity: Parity,
  out: MutIsometry,
): MutIsometry {
  const n = 1 / Math.sqrt(1 + k * (ax * ax + ay * ay));
  const hr = Math.cos(0.5 * theta);
  const hi = Math.sin(0.5 * theta);
  setIsometry(out, hr * n, hi * n, (ax * hr - ay * -hi) * n, (ax * -hi + ay * hr) * n, parity);
  return renormalizeInto(k, out, out);
}

/**
 * Rust `Surface::try_reduce_pose`, in place: while the worst side test exceeds the tolerance,
 * `P ← g_j⁻¹·P`. Returns false (leaving `p` as it got) when the pose is not finite, outside
 * the chart, or too far out — where Rust's predictor keeps the unreduced pose.
 */
export function reduceInPlace(surface: Surface, p: MutIsometry): boolean {
  const k = surface.kappa;
  const sides = surface.sides;
  if (
    !Number.isFinite(p.alpha.re) ||
    !Number.isFinite(p.alpha.im) ||
    !Number.isFinite(p.beta.re) ||
    !Number.isFinite(p.beta.im)
  ) {
    return false;
  }
  const ar0 = p.alpha.re;
  const ai0 = p.alpha.im;
  const br0 = p.beta.re;
  const bi0 = p.beta.im;
  const parity0 = p.parity;
  for (let step = 0; step < MAX_REDUCE_STEPS; step++) {
    const ar = p.alpha.re;
    const ai = p.alpha.im;
    const br = p.beta.re;
    const bi = p.beta.im;
    // embed_position: (|α|² − κ|β|², 2 Re αβ, 2 Im αβ)
    const x0 = ar * ar + ai * ai - k * (br * br + bi * bi);
    const x1 = 2 * (ar * br - ai * bi);
    const x2 = 2 * (ar * bi + ai * br);
    let best = -1;
    let bestT = -Infinity;
    for (let j = 0; j < sides.length; j++) {
      const n = (sides[j] as (typeof sides)[number]).normal;
      const t = n[0] * x0 + n[1] * x1 + n[2] * x2;
      if (t > bestT) {
        bestT = t;
        best = j;
      }
    }
    if (!(bestT > REDUCE_TOLERANCE)) {
      if (Number.isNaN(bestT)) {
        setIsometry(p, ar0, ai0, br0, bi0, parity0);
        return false;
      }
      return true;
    }
    composeInto(k, (sides[best] as (typeof sides)[number]).pairingInverse, p, p);
  }
  setIsometry(p, ar0, ai0, br0, bi0, parity0);
  return false;
}

/** Rust `kappa_geom::wrap_angle`: into (−π, π]. */
export function wrapAngle(t: number): number {
  if (t > -PI && t <= PI) {
    return t;
  }
  const q = t / TAU;
  const rounded = q < 0 ? -Math.round(-q) : Math.round(q);
  const r = t - TAU * rounded;
  if (r <= -PI) {
    return r + TAU;
  }
  if (r > PI) {
    return r - TAU;
  }
  return r;
}

/** Rust `Isometry::position`: `β/ᾱ` by the textbook division. */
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

/** Rust `Isometry::heading`: `wrap_angle(2 arg α)`. */
export function heading(g: Isometry): number {
  return wrapAngle(2 * Math.atan2(g.alpha.im, g.alpha.re));
}

/**
 * Rust `Twist::new(0, v).exp(k, t)`: `(C(x), S·v/2)`, `x = κ|v|²t²/4`, `S = t·Ŝ(x)`, the
 * geodesic step of a free body.
 */
export function expGeodesicInto(
  k: number,
  vr: number,
  vi: number,
  t: number,
  out: MutIsometry,
): MutIsometry {
  const delta = 0.25 * (0 * 0 + k * (vr * vr + vi * vi));
  const x = delta * t * t;
  let cc: number;
  let shat: number;
  if (Math.abs(x) < EXP_SERIES_THRESHOLD) {
    cc = 1 - x * (0.5 - x * (1 / 24));
    shat = 1 - x * (1 / 6 - x * (1 / 120));
  } else if (x > 0) {
    const r = Math.sqrt(x);
    cc = Math.cos(r);
    shat = Math.sin(r) / r;
  } else {
    const r = Math.sqrt(-x);
    cc = Math.cosh(r);
    shat = Math.sinh(r) / r;
  }
  const s = t * shat;
  const half = 0.5 * s;
  return setIsometry(out, cc, half * 0, vr * half, vi * half, 0);
}

/**
 * `kappa_sim::integrate::drift`: `exp(h·(0, v))` by its five-term series below
 * `DRIFT_SERIES_THRESHOLD`, else by `expGeodesicInto`.
 */
export function driftInto(k: number, vr: number, vi: number, h: number, out: MutIsometry): MutIsometry {
  const x = 0.25 * k * (vr * vr + vi * vi) * h * h;
  if (Math.abs(x) >= DRIFT_SERIES_THRESHOLD) {
    return expGeodesicInto(k, vr, vi, h, out);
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
    pose: { alpha: { re: Math.cos(p), im: Math.sin(p) }, beta: { re: 0, im: 0 }, parity: 0 },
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
