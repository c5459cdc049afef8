/**
 * The three closed surfaces (GEOMETRY.md §7) as data plus the algorithms that use it: reduction
 * into the fundamental domain D, ghosts (the images of a body to draw), surface distance, and
 * nearest lifts for interpolation.
 *
 * The data (κ, side normals and pairings, the neighbour set N in its order) come only from
 * `surfaces.generated.ts`, generated from the Rust kernel. Everything here is written once against
 * that data; no function knows which surface it is working on.
 *
 * Reduction rule (GEOMETRY-CONFORMANCE.md): while `max_j n_j·X > 1e-12`, take the first j with the
 * largest value and apply `g_j⁻¹` on the left; at most `MAX_REDUCE_STEPS` steps.
 */

import type { Complex } from './complex';
import { GeomError } from './errors';
import { type Isometry, type Parity, compose, inverse, isometry, origin } from './isometry';
import { type ModelPoint, chartRadius, distanceFromOrigin, twoArctanRatio } from './metric';
import { SURFACES, type IsometryData, type SurfaceData } from './surfaces.generated';
import { sinK } from './trig';

/** A side is "crossed" when `n·X` exceeds this (sin_κ of the signed distance, metric units). */
export const REDUCE_TOLERANCE = 1e-12;

/** More reduction steps than this is an error (a point too far out, or not finite). */
export const MAX_REDUCE_STEPS = 10000;

export type SurfaceName = SurfaceData['name'];

/** The surface names, in the order of `SURFACES`. */
export const SURFACE_NAMES = ['torus', 'elliptic', 'genus2'] as const satisfies readonly SurfaceName[];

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

  /** Side normals, 3 per side (flat, for the reduction loop). */
  private readonly normals: Float64Array;
  /** Inverse pairings `(α.re, α.im, β.re, β.im)`, 4 per side. */
  private readonly inverses: Float64Array;
  private readonly inverseParities: Uint8Array;
  /**
   * Chart radius² below which a point is certainly inside D: 0.999² × the inscribed circle, so
   * that skipping the side test there cannot change any answer.
   */
  private readonly safeRadius2: number;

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
    this.lifts = [isometry(1, 0, 0, 0, 0), ...this.neighbours];
    const n = this.sides.length;
    this.normals = new Float64Array(3 * n);
    this.inverses = new Float64Array(4 * n);
    this.inverseParities = new Uint8Array(n);
    this.sides.forEach((s, j) => {
      this.normals.set(s.normal, 3 * j);
      const g = s.pairingInverse;
      this.inverses.set([g.alpha.re, g.alpha.im, g.beta.re, g.beta.im], 4 * j);
      this.inverseParities[j] = g.parity;
    });
    const rin = chartRadius(this.kappa, this.inradius);
    this.safeRadius2 = 0.999 * 0.999 * rin * rin;
  }

  /**
   * The side to cross for the model point `(x0, x1, x2)`: the first j with the largest
   * `n_j·X`, or −1 when every value is ≤ `REDUCE_TOLERANCE` (the point is in D).
   */
  private pickSide(x0: number, x1: number, x2: number): number {
    const nm = this.normals;
    let best = -1;
    let bestValue = REDUCE_TOLERANCE;
    for (let j = 0, o = 0; o < nm.length; j++, o += 3) {
      const v = (nm[o] as number) * x0 + (nm[o + 1] as number) * x1 + (nm[o + 2] as number) * x2;
      if (v > bestValue) {
        bestValue = v;
        best = j;
      }
    }
    return best;
  }

  /** `max_j n_j·X(z)`: > 0 beyond some side (sin_κ of the distance past the worst side). */
  sideExcess(z: Complex): number {
    const kr2 = this.kappa * (z.re * z.re + z.im * z.im);
    const w = 1 + kr2;
    const x0 = (1 - kr2) / w;
    const x1 = (2 * z.re) / w;
    const x2 = (2 * z.im) / w;
    let m = -Infinity;
    for (const s of this.sides) {
      const n = s.normal;
      m = Math.max(m, n[0] * x0 + n[1] * x1 + n[2] * x2);
    }
    return m;
  }

  /** Whether z is in D (up to `REDUCE_TOLERANCE`). */
  contains(z: Complex): boolean {
    return this.sideExcess(z) <= REDUCE_TOLERANCE;
  }

  /**
   * Reduce a chart point into D. Precondition: z finite and in the chart (κ < 0: `|z|²(−κ) < 1`).
   * Throws `GeomError`: 'reduce-steps' after `MAX_REDUCE_STEPS` crossings, 'overflow' when
   * `|z|²` is not finite (rather than returning an unreduced point).
   */
  reducePoint(z: Complex): Reduced<Complex> {
    const k = this.kappa;
    const inv = this.inverses;
    let x = z.re;
    let y = z.im;
    // the accumulated deck element h (z_red = h(z)), as scalars
    let har = 1;
    let hai = 0;
    let hbr = 0;
    let hbi = 0;
    let hp: Parity = 0;
    let steps = 0;
    for (;;) {
      const r2 = x * x + y * y;
      if (r2 < this.safeRadius2) {
        break;
      }
      if (r2 === Infinity) {
        throw new GeomError('overflow', 'point too far out to reduce (|z|² overflows)');
      }
      const kr2 = k * r2;
      const w = 1 + kr2;
      const j = this.pickSide((1 - kr2) / w, (2 * x) / w, (2 * y) / w);
      if (j < 0) {
        break;
      }
      if (steps === MAX_REDUCE_STEPS) {
        throw new GeomError('reduce-steps', `point needs more than ${MAX_REDUCE_STEPS} reduction steps`);
      }
      steps++;
      const o = 4 * j;
      const ar = inv[o] as number;
      const ai = inv[o + 1] as number;
      const br = inv[o + 2] as number;
      const bi = inv[o + 3] as number;
      const mirrored = this.inverseParities[j] === 1;
      // z ← g(ζ), ζ = conj^ε(z): (αζ + β)/(−κβ̄ζ + ᾱ)
      const zr = x;
      const zi = mirrored ? -y : y;
      const nr = ar * zr - ai * zi + br;
      const ni = ar * zi + ai * zr + bi;
      const dr = ar - k * (br * zr + bi * zi);
      const di = -ai - k * (br * zi - bi * zr);
      const d2 = dr * dr + di * di;
      x = (nr * dr + ni * di) / d2;
      y = (ni * dr - nr * di) / d2;
      // h ← g·h (parity rule), renormalised
      const c = mirrored ? -1 : 1;
      const a2r = har;
      const a2i = c * hai;
      const b2r = hbr;
      const b2i = c * hbi;
      const pr = ar * a2r - ai * a2i - k * (br * b2r + bi * b2i);
      const pi = ar * a2i + ai * a2r - k * (bi * b2r - br * b2i);
      const qr = ar * b2r - ai * b2i + (br * a2r + bi * a2i);
      const qi = ar * b2i + ai * b2r + (bi * a2r - br * a2i);
      const n = Math.sqrt(pr * pr + pi * pi + k * (qr * qr + qi * qi));
      har = pr / n;
      hai = pi / n;
      hbr = qr / n;
      hbi = qi / n;
      hp = mirrored === (hp === 1) ? 0 : 1;
    }
    return { value: { re: x, im: y }, g: isometry(har, hai, hbr, hbi, hp), steps };
  }

  /**
   * Reduce a pose (normalised isometry) so that its position `P(0)` is in D, by left
   * multiplication with deck elements (the parity flips when one reverses orientation). The side
   * test uses `X = (|α|² − κ|β|², 2Re(αβ), 2Im(αβ))`, valid also at a = ∞.
   * Throws `GeomError` ('reduce-steps') after `MAX_REDUCE_STEPS` crossings.
   */
  reducePose(pose: Isometry): Reduced<Isometry> {
    const k = this.kappa;
    const inv = this.inverses;
    let par = pose.alpha.re;
    let pai = pose.alpha.im;
    let pbr = pose.beta.re;
    let pbi = pose.beta.im;
    let pp: Parity = pose.parity;
    let har = 1;
    let hai = 0;
    let hbr = 0;
    let hbi = 0;
    let hp: Parity = 0;
    let steps = 0;
    for (;;) {
      const a2 = par * par + pai * pai;
      const b2 = pbr * pbr + pbi * pbi;
      if (b2 < this.safeRadius2 * a2) {
        break; // |P(0)|² = |β|²/|α|² inside the safe disk
      }
      // αβ
      const abr = par * pbr - pai * pbi;
      const abi = par * pbi + pai * pbr;
      const j = this.pickSide(a2 - k * b2, 2 * abr, 2 * abi);
      if (j < 0) {
        break;
      }
      if (steps === MAX_REDUCE_STEPS) {
        throw new GeomError('reduce-steps', `pose needs more than ${MAX_REDUCE_STEPS} reduction steps`);
      }
      steps++;
      const o = 4 * j;
      const ar = inv[o] as number;
      const ai = inv[o + 1] as number;
      const br = inv[o + 2] as number;
      const bi = inv[o + 3] as number;
      const mirrored = this.inverseParities[j] === 1;
      const c = mirrored ? -1 : 1;
      {
        // P ← g·P
        const a2r = par;
        const a2i = c * pai;
        const b2r = pbr;
        const b2i = c * pbi;
        const pr = ar * a2r - ai * a2i - k * (br * b2r + bi * b2i);
        const pi = ar * a2i + ai * a2r - k * (bi * b2r - br * b2i);
        const qr = ar * b2r - ai * b2i + (br * a2r + bi * a2i);
        const qi = ar * b2i + ai * b2r + (bi * a2r - br * a2i);
        const n = Math.sqrt(pr * pr + pi * pi + k * (qr * qr + qi * qi));
        par = pr / n;
        pai = pi / n;
        pbr = qr / n;
        pbi = qi / n;
        pp = mirrored === (pp === 1) ? 0 : 1;
      }
      {
        // h ← g·h
        const a2r = har;
        const a2i = c * hai;
        const b2r = hbr;
        const b2i = c * hbi;
        const pr = ar * a2r - ai * a2i - k * (br * b2r + bi * b2i);
        const pi = ar * a2i + ai * a2r - k * (bi * b2r - br * b2i);
        const qr = ar * b2r - ai * b2i + (br * a2r + bi * a2i);
        const qi = ar * b2i + ai * b2r + (bi * a2r - br * a2i);
        const n = Math.sqrt(pr * pr + pi * pi + k * (qr * qr + qi * qi));
        har = pr / n;
        hai = pi / n;
        hbr = qr / n;
        hbi = qi / n;
        hp = mirrored === (hp === 1) ? 0 : 1;
      }
    }
    return {
      value: isometry(par, pai, pbr, pbi, pp),
      g: isometry(har, hai, hbr, hbi, hp),
      steps,
    };
  }

  /**
   * The ghosts of a body: its images `g·P` to draw, for every g ∈ N with
   * `max_j n_j·X(g(c)) < sin_κ(r)` and `d(g(c), 0) < circumradius + r`, where `c = P(0)` and r is
   * the body's metric radius; none when `d(0, c) + r ≤ inradius`. Precondition: P reduced (c ∈ D).
   * The images are appended to `out` (cleared first), which is returned.
   */
  ghosts(pose: Isometry, r: number, out: Isometry[] = []): Isometry[] {
    out.length = 0;
    const k = this.kappa;
    // c = β/ᾱ
    const { alpha: a, beta: b } = pose;
    const a2 = a.re * a.re + a.im * a.im;
    const cr = (b.re * a.re - b.im * a.im) / a2;
    const ci = (b.re * a.im + b.im * a.re) / a2;
    if (distanceFromOrigin(k, { re: cr, im: ci }) + r <= this.inradius) {
      return out;
    }
    const sinR = sinK(k, r);
    const reach = this.circumradius + r;
    for (const g of this.neighbours) {
      // g(c) homogeneously: N/D
      const zr = cr;
      const zi = g.parity === 1 ? -ci : ci;
      const ga = g.alpha;
      const gb = g.beta;
      const nr = ga.re * zr - ga.im * zi + gb.re;
      const ni = ga.re * zi + ga.im * zr + gb.im;
      const dr = ga.re - k * (gb.re * zr + gb.im * zi);
      const di = -ga.im - k * (gb.re * zi - gb.im * zr);
      // X(N/D) = (|D|² − κ|N|², 2Re(N D̄), 2Im(N D̄))/(|D|² + κ|N|²)
      const n2 = nr * nr + ni * ni;
      const d2 = dr * dr + di * di;
      const w = d2 + k * n2;
      const x0 = (d2 - k * n2) / w;
      const x1 = (2 * (nr * dr + ni * di)) / w;
      const x2 = (2 * (ni * dr - nr * di)) / w;
      let excess = -Infinity;
      for (const s of this.sides) {
        const n = s.normal;
        excess = Math.max(excess, n[0] * x0 + n[1] * x1 + n[2] * x2);
      }
      if (!(excess < sinR)) {
        continue;
      }
      if (!(twoArctanRatio(k, Math.sqrt(n2), Math.sqrt(d2)) < reach)) {
        continue;
      }
      out.push(compose(k, g, pose));
    }
    return out;
  }

  /**
   * `d(z₁, g z₂)` with `g z₂ = N/D` evaluated homogeneously:
   * `2 arctan_κ(|z₁D − N| / |D̄ + κN̄z₁|)`, finite also when `g z₂ = ∞` (κ > 0).
   */
  private liftDistance(g: Isometry, z1: Complex, z2: Complex): number {
    const k = this.kappa;
    const zr = z2.re;
    const zi = g.parity === 1 ? -z2.im : z2.im;
    const ga = g.alpha;
    const gb = g.beta;
    // N = αζ + β, D = −κβ̄ζ + ᾱ
    const nr = ga.re * zr - ga.im * zi + gb.re;
    const ni = ga.re * zi + ga.im * zr + gb.im;
    const dr = ga.re - k * (gb.re * zr + gb.im * zi);
    const di = -ga.im - k * (gb.re * zi - gb.im * zr);
    // z₁D − N
    const ur = z1.re * dr - z1.im * di - nr;
    const ui = z1.re * di + z1.im * dr - ni;
    // D̄ + κN̄z₁
    const vr = dr + k * (nr * z1.re + ni * z1.im);
    const vi = -di + k * (nr * z1.im - ni * z1.re);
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
   * nearest `P₀(0)` (the first such g on ties) — §5 "Client interpolation". `null` if no
   * candidate has P₀'s parity (impossible for reduced poses of one body on these surfaces).
   */
  nearestLift(p0: Isometry, p1: Isometry): Isometry | null {
    const q0 = origin(p0);
    const q1 = origin(p1);
    let best: Isometry | null = null;
    let bestD = Infinity;
    for (const g of this.lifts) {
      if ((g.parity === p1.parity ? 0 : 1) !== p0.parity) {
        continue;
      }
      const d = this.liftDistance(g, q0, q1);
      if (best === null || d < bestD) {
        best = g;
        bestD = d;
      }
    }
    return best === null ? null : compose(this.kappa, best, p1);
  }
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
