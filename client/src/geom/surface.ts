/**
 * The three closed surfaces (GEOMETRY.md §7) as data plus the algorithms that use it: reduction
 * into the fundamental domain D, ghosts (the images of a body to draw), surface distance, nearest
 * lifts for interpolation, and which tile lies across which side.
 *
 * The data (κ, side normals and pairings, the neighbour set N in its order) come only from
 * `surfaces.generated.ts`, generated from the Rust kernel. Everything here is written once against
 * that data; no function knows which surface it is working on.
 *
 * Reduction rule (GEOMETRY-CONFORMANCE.md): while `max_j n_j·X > 1e-12`, take the first j with the
 * largest value and apply `g_j⁻¹` on the left (`composeInto`, Rust's order: prediction reduces
 * with it too); at most `MAX_REDUCE_STEPS` steps (a caller may ask for fewer).
 *
 * ## Layout
 * - `reducePoseInPlace`, `reducePointInto`, `ghostsInto`, `nearestLiftInto`: allocation-free, on
 *   caller-owned records (the frame loop, prediction); outputs come last, as in `isometry.ts`.
 * - `reducePose`, `reducePoint`, `ghosts`, `nearestLift`, `distance…`: value-returning wrappers
 *   that throw `GeomError` where the `Into` forms return a failure code.
 */

import type { Complex, MutComplex } from './complex';
import { GeomError } from './errors';
import {
  type Isometry,
  type MutIsometry,
  applyInto,
  cloneIsometry,
  compose,
  composeInto,
  copyIsometry,
  embedPositionInto,
  homogeneousInto,
  inverse,
  isFiniteIsometry,
  isometry,
  isometryGap,
  newHomogeneous,
  newIsometry,
  positionInto,
  setIdentity,
  xorParity,
} from './isometry';
import { type ModelPoint, chartRadius, distanceFromOrigin, embedInto, inChart, twoArctanRatio } from './metric';
import { SURFACES, type IsometryData, type SurfaceData } from './surfaces.generated';
import { sinK } from './trig';

/** A side is "crossed" when `n·X` exceeds this (sin_κ of the signed distance, metric units). */
export const REDUCE_TOLERANCE = 1e-12;

/** More reduction steps than this is an error (a point too far out, or not finite). */
export const MAX_REDUCE_STEPS = 10000;

/** What the `reduce…Into` functions return when they give up (too many steps, not finite). */
export const REDUCE_FAILED = -1;

/** What `reducePointInto` returns when `|z|²` overflows (|z| > 1.3e154, κ ≥ 0). */
export const REDUCE_OVERFLOW = -2;

export type SurfaceName = SurfaceData['name'];

/** The surface names, in the order of the generated `SURFACES` (the order the lobby lists them in). */
export const SURFACE_NAMES: readonly SurfaceName[] = Object.values(SURFACES).map((s) => s.name);

/** One side of D: `n·X(z)` is `sin_κ` of the signed distance to it (> 0 beyond the side). */
export interface Side {
  readonly normal: ModelPoint;
  /** Maps D onto the tile across this side. */
  readonly pairing: Isometry;
  /** Applied on the left when a point or pose is beyond this side. */
  readonly pairingInverse: Isometry;
}

/** The result of a reduction: `value = g·input`, g a deck element, after `steps` side crossings. */
export interface Reduced<T> {
  readonly value: T;
  /** The deck element applied (product of the `g_j⁻¹`, renormalised); identity if none. */
  readonly g: Isometry;
  readonly steps: number;
}

function fromData(d: IsometryData): Isometry {
  return isometry(d.alpha[0], d.alpha[1], d.beta[0], d.beta[1], d.parity);
}

/** A closed surface, prepared for the hot paths from its generated data. */
export class Surface {
  readonly name: SurfaceName;
  readonly kappa: number;
  readonly chi: number;
  readonly area: number;
  /** Metric distance from 0 to the farthest point of D. */
  readonly circumradius: number;
  /** Metric distance from 0 to the nearest side of D. */
  readonly inradius: number;
  /** Chart radius of the farthest point of D (§8 ρ). */
  readonly chartCircumradius: number;
  readonly sides: readonly Side[];
  /** The ghost set N: the deck elements whose tiles touch D, in the generated order. */
  readonly neighbours: readonly Isometry[];
  /** `{id} ∪ N`: the candidates for surface distances and nearest lifts, identity first. */
  readonly lifts: readonly Isometry[];
  /**
   * `across[q·sides + j]`: the lift q' whose tile is across side j of lift q's tile
   * (`lifts[q'] = lifts[q]·pairing_j`), −1 if that tile is not a lift. Empty for RP² (one side).
   */
  readonly across: Int16Array;
  /**
   * Chart radius² below which a point is certainly inside D: 0.999² × the inscribed circle, so
   * that skipping the side test there cannot change any answer.
   */
  readonly safeRadius2: number;

  /** Side normals, 3 per side (flat, for the reduction loop). */
  private readonly normals: Float64Array;
  /** The value `n_j·X` of the side the last `worstSide` picked. */
  private worstValue = -Infinity;
  /** Scratch: a pose as it came in (restored when a reduction gives up), the model point. */
  private readonly saved: MutIsometry = newIsometry();
  private readonly x3 = new Float64Array(3);
  private readonly hom = newHomogeneous();
  private readonly point: MutComplex = { re: 0, im: 0 };
  private readonly q0: MutComplex = { re: 0, im: 0 };
  private readonly q1: MutComplex = { re: 0, im: 0 };

  constructor(data: SurfaceData) {
    this.name = data.name;
    this.kappa = data.kappa;
    this.chi = data.chi;
    this.area = data.area;
    this.circumradius = data.circumradius;
    this.inradius = data.inradius;
    this.chartCircumradius = data.chartCircumradius;
    this.sides = data.sides.map((s) => {
      const pairing = fromData(s.pairing);
      return {
        normal: [s.normal[0], s.normal[1], s.normal[2]] as const,
        pairing,
        pairingInverse: inverse(pairing),
      };
    });
    this.neighbours = data.neighbours.map(fromData);
    this.lifts = [newIsometry(), ...this.neighbours];
    this.normals = new Float64Array(3 * this.sides.length);
    this.sides.forEach((s, j) => this.normals.set(s.normal, 3 * j));
    const rin = chartRadius(this.kappa, this.inradius);
    this.safeRadius2 = 0.999 * 0.999 * rin * rin;
    this.across = acrossTable(this.kappa, this.lifts, this.sides);
  }

  /**
   * The first j with the largest `n_j·X` for the model point `(x0, x1, x2)` (Rust's
   * `worst_side`; NaN values never win), its value in `worstValue`; −1 if none.
   */
  private worstSide(x0: number, x1: number, x2: number): number {
    const nm = this.normals;
    let best = -1;
    let bestValue = -Infinity;
    for (let j = 0, o = 0; o < nm.length; j++, o += 3) {
      const v = (nm[o] as number) * x0 + (nm[o + 1] as number) * x1 + (nm[o + 2] as number) * x2;
      if (v > bestValue) {
        bestValue = v;
        best = j;
      }
    }
    this.worstValue = bestValue;
    return best;
  }

  /** The side to cross for the model point: `worstSide` if its value exceeds the tolerance, else −1. */
  private pickSide(x0: number, x1: number, x2: number): number {
    const j = this.worstSide(x0, x1, x2);
    return this.worstValue > REDUCE_TOLERANCE ? j : -1;
  }

  /** `max_j n_j·X(z)` at the chart point (x, y): > 0 beyond some side. */
  private excessAt(x: number, y: number): number {
    const m = embedInto(this.kappa, x, y, this.x3);
    this.worstSide(m[0] as number, m[1] as number, m[2] as number);
    return this.worstValue;
  }

  /** `max_j n_j·X(z)`: > 0 beyond some side (sin_κ of the distance past the worst side). */
  sideExcess(z: Complex): number {
    return this.excessAt(z.re, z.im);
  }

  /** Whether z is a chart point in D (up to `REDUCE_TOLERANCE`). */
  contains(z: Complex): boolean {
    return inChart(this.kappa, z) && this.sideExcess(z) <= REDUCE_TOLERANCE;
  }

  /**
   * Reduce the pose `p` (a normalised isometry) in place so that its position `P(0)` is in D, by
   * left multiplication with deck elements (the parity flips when one reverses orientation). The
   * side test uses `X = (|α|² − κ|β|², 2Re(αβ), 2Im(αβ))`, valid also at a = ∞. The deck element
   * applied goes to `deck` if one is given. Returns the number of steps, or `REDUCE_FAILED`
   * (leaving `p` as it came) when `p` is not finite or needs more than `maxSteps` steps — where
   * Rust's predictor keeps the unreduced pose.
   */
  reducePoseInPlace(p: MutIsometry, maxSteps: number = MAX_REDUCE_STEPS, deck: MutIsometry | null = null): number {
    if (!isFiniteIsometry(p)) {
      return REDUCE_FAILED;
    }
    const k = this.kappa;
    const x = this.x3;
    copyIsometry(this.saved, p);
    if (deck !== null) {
      setIdentity(deck);
    }
    for (let steps = 0; ; steps++) {
      const a = p.alpha;
      const b = p.beta;
      if (b.re * b.re + b.im * b.im < this.safeRadius2 * (a.re * a.re + a.im * a.im)) {
        return steps; // |P(0)|² = |β|²/|α|² inside the safe disk
      }
      embedPositionInto(k, p, x);
      const j = this.pickSide(x[0] as number, x[1] as number, x[2] as number);
      if (j < 0) {
        return steps;
      }
      if (steps === maxSteps) {
        copyIsometry(p, this.saved);
        return REDUCE_FAILED;
      }
      const g = (this.sides[j] as Side).pairingInverse;
      composeInto(k, g, p, p);
      if (deck !== null) {
        composeInto(k, g, deck, deck);
      }
    }
  }

  /**
   * Reduce the chart point `(x, y)` into D, into `out`; the deck element applied to `deck` if one
   * is given. Precondition: finite and in the chart (κ < 0: `|z|²(−κ) < 1`). Returns the number
   * of steps, `REDUCE_FAILED` after `maxSteps` crossings, or `REDUCE_OVERFLOW` when `|z|²` is not
   * finite (rather than an unreduced point).
   */
  reducePointInto(
    x: number,
    y: number,
    out: MutComplex,
    deck: MutIsometry | null = null,
    maxSteps: number = MAX_REDUCE_STEPS,
  ): number {
    const k = this.kappa;
    out.re = x;
    out.im = y;
    if (deck !== null) {
      setIdentity(deck);
    }
    for (let steps = 0; ; steps++) {
      const r2 = out.re * out.re + out.im * out.im;
      if (r2 < this.safeRadius2) {
        return steps;
      }
      if (r2 === Infinity) {
        return REDUCE_OVERFLOW;
      }
      const m = embedInto(k, out.re, out.im, this.x3);
      const j = this.pickSide(m[0] as number, m[1] as number, m[2] as number);
      if (j < 0) {
        return steps;
      }
      if (steps === maxSteps) {
        return REDUCE_FAILED;
      }
      const g = (this.sides[j] as Side).pairingInverse;
      applyInto(k, g, out.re, out.im, out);
      if (deck !== null) {
        composeInto(k, g, deck, deck);
      }
    }
  }

  /**
   * Reduce a chart point into D. Precondition: z finite and in the chart (κ < 0: `|z|²(−κ) < 1`).
   * Throws `GeomError`: 'reduce-steps' after `MAX_REDUCE_STEPS` crossings, 'overflow' when
   * `|z|²` is not finite (rather than returning an unreduced point).
   */
  reducePoint(z: Complex): Reduced<Complex> {
    const value = { re: 0, im: 0 };
    const g = newIsometry();
    const steps = this.reducePointInto(z.re, z.im, value, g);
    if (steps === REDUCE_OVERFLOW) {
      throw new GeomError('overflow', 'point too far out to reduce (|z|² overflows)');
    }
    if (steps === REDUCE_FAILED) {
      throw new GeomError('reduce-steps', `point needs more than ${MAX_REDUCE_STEPS} reduction steps`);
    }
    return { value, g, steps };
  }

  /**
   * Reduce a pose (normalised isometry): `reducePoseInPlace` on a copy. A pose that is not finite
   * comes back unchanged. Throws `GeomError` ('reduce-steps') after `MAX_REDUCE_STEPS` crossings.
   */
  reducePose(pose: Isometry): Reduced<Isometry> {
    const value = cloneIsometry(pose);
    const g = newIsometry();
    if (!isFiniteIsometry(pose)) {
      return { value, g, steps: 0 };
    }
    const steps = this.reducePoseInPlace(value, MAX_REDUCE_STEPS, g);
    if (steps === REDUCE_FAILED) {
      throw new GeomError('reduce-steps', `pose needs more than ${MAX_REDUCE_STEPS} reduction steps`);
    }
    return { value, g, steps };
  }

  /**
   * The ghosts of a body: its images `g·P` to draw, for every g ∈ N with
   * `max_j n_j·X(g(c)) < sin_κ(r)` and `d(g(c), 0) < circumradius + r`, where `c = P(0)` and r is
   * the body's metric radius; none when `d(0, c) + r ≤ inradius`. Precondition: P reduced (c ∈ D).
   * Writes them to `out[first]`, `out[first + 1]`, … (at most `max`); returns how many.
   */
  ghostsInto(pose: Isometry, r: number, out: readonly MutIsometry[], first: number, max: number): number {
    const k = this.kappa;
    const c = positionInto(pose, this.point);
    const cr = c.re;
    const ci = c.im;
    if (distanceFromOrigin(k, c) + r <= this.inradius) {
      return 0;
    }
    const sinR = sinK(k, r);
    const reach = this.circumradius + r;
    const h = this.hom;
    let n = 0;
    for (let q = 0; q < this.neighbours.length && n < max; q++) {
      const g = this.neighbours[q] as Isometry;
      // g(c) homogeneously: N/D; X(N/D) = (|D|² − κ|N|², 2Re(N D̄), 2Im(N D̄))/(|D|² + κ|N|²)
      homogeneousInto(k, g, cr, ci, h);
      const n2 = h.nr * h.nr + h.ni * h.ni;
      const d2 = h.dr * h.dr + h.di * h.di;
      const w = d2 + k * n2;
      this.worstSide((d2 - k * n2) / w, (2 * (h.nr * h.dr + h.ni * h.di)) / w, (2 * (h.ni * h.dr - h.nr * h.di)) / w);
      if (!(this.worstValue < sinR)) {
        continue;
      }
      if (!(twoArctanRatio(k, Math.sqrt(n2), Math.sqrt(d2)) < reach)) {
        continue;
      }
      composeInto(k, g, pose, out[first + n] as MutIsometry);
      n++;
    }
    return n;
  }

  /** `ghostsInto` as fresh values, appended to `out` (cleared first), which is returned. */
  ghosts(pose: Isometry, r: number, out: Isometry[] = []): Isometry[] {
    const images = this.neighbours.map(() => newIsometry());
    const n = this.ghostsInto(pose, r, images, 0, images.length);
    out.length = 0;
    out.push(...images.slice(0, n));
    return out;
  }

  /**
   * `d(z₁, g z₂)` with `g z₂ = N/D` evaluated homogeneously:
   * `2 arctan_κ(|z₁D − N| / |D̄ + κN̄z₁|)`, finite also when `g z₂ = ∞` (κ > 0).
   */
  private liftDistance(g: Isometry, z1: Complex, z2: Complex): number {
    const k = this.kappa;
    const h = homogeneousInto(k, g, z2.re, z2.im, this.hom);
    // z₁D − N
    const ur = z1.re * h.dr - z1.im * h.di - h.nr;
    const ui = z1.re * h.di + z1.im * h.dr - h.ni;
    // D̄ + κN̄z₁
    const vr = h.dr + k * (h.nr * z1.re + h.ni * z1.im);
    const vi = -h.di + k * (h.nr * z1.im - h.ni * z1.re);
    return twoArctanRatio(k, Math.sqrt(ur * ur + ui * ui), Math.sqrt(vr * vr + vi * vi));
  }

  /**
   * The surface distance of two points of D: `min over g ∈ {id} ∪ N of d(z₁, g z₂)`, evaluated
   * homogeneously (so that `J(0) = ∞` on the elliptic plane is fine). Exact whenever it is below
   * δ₂ ≈ 2.2568 on the octagon, always on the torus and RP² (§7). Precondition: both in D.
   */
  distanceReduced(z1: Complex, z2: Complex): number {
    let best = Infinity;
    for (const g of this.lifts) {
      const d = this.liftDistance(g, z1, z2);
      if (d < best) {
        best = d;
      }
    }
    return best;
  }

  /**
   * The surface distance of two chart points: reduce both, then `distanceReduced`.
   * Throws `GeomError` ('reduce-steps') like `reducePoint`.
   */
  distance(z1: Complex, z2: Complex): number {
    return this.distanceReduced(this.reducePoint(z1).value, this.reducePoint(z2).value);
  }

  /**
   * The lift `g·P₁`, g ∈ {id} ∪ N, with the same parity as P₀, whose position `g(P₁(0))` is
   * nearest `P₀(0)` (the first such g on ties) — §5 "Client interpolation" — into `out` (which
   * may be either input). False (`out` untouched) if no candidate has P₀'s parity (impossible for
   * reduced poses of one body on these surfaces). With `anyParity` the parity is not asked for:
   * the nearest image of P₁ seen from P₀ (another body: where a sound comes from).
   */
  nearestLiftInto(p0: Isometry, p1: Isometry, out: MutIsometry, anyParity = false): boolean {
    const q0 = positionInto(p0, this.q0);
    const q1 = positionInto(p1, this.q1);
    let best: Isometry | null = null;
    let bestD = Infinity;
    for (const g of this.lifts) {
      if (!anyParity && xorParity(g.parity, p1.parity) !== p0.parity) {
        continue;
      }
      const d = this.liftDistance(g, q0, q1);
      if (best === null || d < bestD) {
        best = g;
        bestD = d;
      }
    }
    if (best === null) {
      return false;
    }
    composeInto(this.kappa, best, p1, out);
    return true;
  }

  /** `nearestLiftInto` as a fresh value; `null` if no candidate has P₀'s parity. */
  nearestLift(p0: Isometry, p1: Isometry): Isometry | null {
    const out = newIsometry();
    return this.nearestLiftInto(p0, p1, out) ? out : null;
  }
}

/** The `across` table of a surface with three or more sides (see `Surface.across`). */
function acrossTable(k: number, lifts: readonly Isometry[], sides: readonly Side[]): Int16Array {
  const n = lifts.length;
  const m = sides.length;
  const across = new Int16Array(m >= 3 ? n * m : 0).fill(-1);
  if (m < 3) {
    return across;
  }
  for (let q = 0; q < n; q++) {
    for (let j = 0; j < m; j++) {
      const g = compose(k, lifts[q] as Isometry, (sides[j] as Side).pairing);
      const r = lifts.findIndex((l) => isometryGap(g, l) < 1e-9);
      across[q * m + j] = r;
    }
  }
  return across;
}

export const TORUS: Surface = new Surface(SURFACES.torus);
export const ELLIPTIC: Surface = new Surface(SURFACES.elliptic);
export const GENUS2: Surface = new Surface(SURFACES.genus2);

const BY_NAME: { readonly [N in SurfaceName]: Surface } = {
  torus: TORUS,
  elliptic: ELLIPTIC,
  genus2: GENUS2,
};

/** The prepared surface of a name. */
export function surface(name: SurfaceName): Surface {
  return BY_NAME[name];
}

/** Whether a string names a surface. */
export function isSurfaceName(s: string): s is SurfaceName {
  return (SURFACE_NAMES as readonly string[]).includes(s);
}
