/**
 * The cross-geometry view (GEOMETRY.md §8 (i)), the product's signature: a match simulated on
 * one surface drawn in any κ.
 *
 * A view shows curvature `kappa` (any real in [−1, 1]) and wraps positions on the *view surface*,
 * the closed surface of the nearest integer curvature (κ ≤ −½: the genus-2 octagon, |κ| < ½: the
 * torus, κ ≥ ½: the elliptic plane). A sim pose (a, θ, ε) is drawn at
 * `a' = a·ρ_view/ρ_sim` (ρ = chart circumradius of the surfaces), heading and parity kept, reduced
 * on the view surface (which may flip ε on RP²), and then expressed in the shown κ (same chart
 * position and heading), where shapes are drawn intrinsically. At κ ∈ {−1, 0, 1} this is exactly
 * §8 (i); between them it morphs the metric continuously (shapes and edges are drawn in the κ
 * shown) and, so that nothing jumps, the wrapping cross-fades between the two integer surfaces
 * around the mid-point ({@link viewLayers}): ρ_view is interpolated, every body is reduced on
 * both surfaces, drawn once where the two agree and in both places (faded by the weights) where
 * they do not, and both domains are drawn with the weights as opacity.
 *
 * Everything works on isometry records (`iso.ts`) and allocates nothing per call.
 */

import { chartRadius, twoArctanRatio } from '../geom/metric';
import { ELLIPTIC, GENUS2, type Surface, TORUS, REDUCE_TOLERANCE } from '../geom/surface';
import { sinK, arctanK } from '../geom/trig';
import { ISO, composeIso, rescaleIso, storeIso } from './iso';

/** The surface whose wrapping a view of curvature κ uses. */
export function surfaceForKappa(kappa: number): Surface {
  if (kappa <= -0.5) {
    return GENUS2;
  }
  return kappa >= 0.5 ? ELLIPTIC : TORUS;
}

/**
 * Half-width of the cross-fade band around κ = ±½ (in κ): within ±0.25 of an integer κ only the
 * nearest surface is drawn, exactly as at that integer; across [k + 0.25, k + 0.75] the weight
 * moves from one surface to the next (smoothstep).
 */
export const MORPH_BAND = 0.25;

/** One of the (one or two) surfaces a view of κ draws, with its weight (opacity). */
export interface ViewLayer {
  readonly surface: Surface;
  readonly weight: number;
}

/**
 * The surfaces a view of curvature κ wraps on, with weights summing to 1: the nearest integer
 * surface alone outside the cross-fade band, both neighbours inside it (the nearer first).
 */
export function viewLayers(kappa: number): ViewLayer[] {
  const k = Math.max(-1, Math.min(1, kappa));
  const k0 = Math.floor(k);
  const w = k - k0;
  if (k0 >= 1 || w <= 0.5 - MORPH_BAND || w >= 0.5 + MORPH_BAND) {
    return [{ surface: surfaceForKappa(k), weight: 1 }];
  }
  const t = (w - (0.5 - MORPH_BAND)) / (2 * MORPH_BAND);
  const wb = t * t * (3 - 2 * t);
  const a = surfaceForKappa(k0);
  const b = surfaceForKappa(k0 + 1);
  return wb < 0.5
    ? [
        { surface: a, weight: 1 - wb },
        { surface: b, weight: wb },
      ]
    : [
        { surface: b, weight: wb },
        { surface: a, weight: 1 - wb },
      ];
}

/** ρ_view of curvature κ: the layers' chart circumradii, weighted (continuous in κ). */
export function viewChartRadius(kappa: number): number {
  let r = 0;
  for (const l of viewLayers(kappa)) {
    r += l.weight * l.surface.chartCircumradius;
  }
  return r;
}

/** A surface's tables for the frame loop, built once. */
export interface SurfaceTables {
  readonly surface: Surface;
  /** `{id} ∪ N` as records (identity first). */
  readonly lifts: Float64Array;
  readonly liftCount: number;
  /** Side normals, 3 per side. */
  readonly normals: Float64Array;
  /** Inverse pairings as records, one per side. */
  readonly sideInverses: Float64Array;
  readonly sideCount: number;
  /** Chart radius² inside which a point is certainly in D. */
  readonly safeRadius2: number;
  /**
   * `across[q·sideCount + j]`: the lift q' whose tile is across side j of lift q's tile
   * (`lifts[q'] = lifts[q]·pairing_j`), −1 if that tile is not a lift. Empty for RP² (one side).
   */
  readonly across: Int16Array;
}

/** Whether two records are the same isometry (α, β and −α, −β are). */
function sameIso(a: Float64Array, i: number, b: Float64Array, j: number, tol: number): boolean {
  if ((a[i + 4] as number) > 0.5 !== (b[j + 4] as number) > 0.5) {
    return false;
  }
  let dp = 0;
  let dm = 0;
  for (let c = 0; c < 4; c++) {
    dp += Math.abs((a[i + c] as number) - (b[j + c] as number));
    dm += Math.abs((a[i + c] as number) + (b[j + c] as number));
  }
  return Math.min(dp, dm) < tol;
}

const TABLES = new Map<Surface, SurfaceTables>();

/** The (cached) tables of a surface. */
export function tablesOf(s: Surface): SurfaceTables {
  const cached = TABLES.get(s);
  if (cached !== undefined) {
    return cached;
  }
  const lifts = new Float64Array(ISO * s.lifts.length);
  s.lifts.forEach((g, i) => storeIso(g, lifts, ISO * i));
  const normals = new Float64Array(3 * s.sides.length);
  const sideInverses = new Float64Array(ISO * s.sides.length);
  s.sides.forEach((side, j) => {
    normals.set(side.normal, 3 * j);
    storeIso(side.pairingInverse, sideInverses, ISO * j);
  });
  const rin = chartRadius(s.kappa, s.inradius);
  const n = s.lifts.length;
  const sidesN = s.sides.length;
  const across = new Int16Array(sidesN >= 3 ? n * sidesN : 0).fill(-1);
  if (sidesN >= 3) {
    const pairings = new Float64Array(ISO * sidesN);
    s.sides.forEach((side, j) => storeIso(side.pairing, pairings, ISO * j));
    const g = new Float64Array(ISO);
    for (let q = 0; q < n; q++) {
      for (let j = 0; j < sidesN; j++) {
        composeIso(s.kappa, lifts, ISO * q, pairings, ISO * j, g, 0);
        for (let r = 0; r < n; r++) {
          if (sameIso(g, 0, lifts, ISO * r, 1e-9)) {
            across[q * sidesN + j] = r;
            break;
          }
        }
      }
    }
  }
  const t: SurfaceTables = {
    surface: s,
    lifts,
    liftCount: s.lifts.length,
    normals,
    sideInverses,
    sideCount: s.sides.length,
    safeRadius2: 0.999 * 0.999 * rin * rin,
    across,
  };
  TABLES.set(s, t);
  return t;
}

/** How one view maps a simulated match onto one of its layers. */
export interface ViewMapping {
  /** The curvature the match is simulated in. */
  readonly simKappa: number;
  /** The curvature shown (continuous). */
  readonly kappa: number;
  /** The view surface (wrapping) and its tables. */
  readonly tables: SurfaceTables;
  /** `ρ_view/ρ_sim`, ρ_view from {@link viewChartRadius} (the same for every layer of κ). */
  readonly scale: number;
  /** The layer's weight (1 unless κ is in a cross-fade band). */
  readonly weight: number;
}

/** The mapping of a match on `sim` shown in curvature `kappa` onto its first (nearest) layer. */
export function viewMapping(sim: Surface, kappa: number): ViewMapping {
  return viewMappings(sim, kappa)[0] as ViewMapping;
}

/** The mappings onto every layer of `kappa` ({@link viewLayers}), nearest first. */
export function viewMappings(sim: Surface, kappa: number): ViewMapping[] {
  const scale = viewChartRadius(kappa) / sim.chartCircumradius;
  return viewLayers(kappa).map((l) => ({ simKappa: sim.kappa, kappa, tables: tablesOf(l.surface), scale, weight: l.weight }));
}

/**
 * Reduce the record at `o` in place on the tables' surface (left multiplication by the inverse
 * side pairings while `max_j n_j·X > 1e-12`, first j with the largest value — the kernel's rule,
 * GEOMETRY-CONFORMANCE.md). Returns the number of steps, or −1 after `maxSteps`.
 */
export function reduceIso(t: SurfaceTables, g: Float64Array, o: number, maxSteps = 64): number {
  const k = t.surface.kappa;
  const nm = t.normals;
  for (let steps = 0; ; steps++) {
    const ar = g[o] as number;
    const ai = g[o + 1] as number;
    const br = g[o + 2] as number;
    const bi = g[o + 3] as number;
    const a2 = ar * ar + ai * ai;
    const b2 = br * br + bi * bi;
    if (b2 < t.safeRadius2 * a2) {
      return steps;
    }
    const x0 = a2 - k * b2;
    const x1 = 2 * (ar * br - ai * bi);
    const x2 = 2 * (ar * bi + ai * br);
    let best = -1;
    let bestValue = REDUCE_TOLERANCE;
    for (let j = 0; j < t.sideCount; j++) {
      const v = (nm[3 * j] as number) * x0 + (nm[3 * j + 1] as number) * x1 + (nm[3 * j + 2] as number) * x2;
      if (v > bestValue) {
        bestValue = v;
        best = j;
      }
    }
    if (best < 0) {
      return steps;
    }
    if (steps === maxSteps) {
      return -1;
    }
    composeIso(k, t.sideInverses, ISO * best, g, o, g, o);
  }
}

/**
 * Map the sim pose record at `i` into the view surface: rescale positions by ρ_view/ρ_sim
 * (normalised for the view surface's integer κ) and reduce. Writes `out[o]`; false if the pose
 * cannot be placed (not finite, or not reducible).
 */
export function mapToViewSurface(m: ViewMapping, g: Float64Array, i: number, out: Float64Array, o: number): boolean {
  if (!rescaleIso(m.tables.surface.kappa, m.scale, g, i, out, o)) {
    return false;
  }
  return reduceIso(m.tables, out, o) >= 0;
}

/**
 * The images of a body (record at `i`, reduced on the view surface, metric radius r) that the
 * domain view draws besides the body itself: `g·P` for g ∈ N with
 * `max_j n_j·X(g(c)) < sin_κ r` and `d(g(c), 0) < circumradius + r` (the kernel's `ghosts`
 * filter, §7). Writes them as records from `out[o]` on; returns how many (at most `max`).
 */
export function ghostImages(
  t: SurfaceTables,
  g: Float64Array,
  i: number,
  r: number,
  out: Float64Array,
  o: number,
  max: number,
): number {
  const s = t.surface;
  const k = s.kappa;
  const ar = g[i] as number;
  const ai = g[i + 1] as number;
  const br = g[i + 2] as number;
  const bi = g[i + 3] as number;
  const a2 = ar * ar + ai * ai;
  const cr = (br * ar - bi * ai) / a2;
  const ci = (br * ai + bi * ar) / a2;
  const c = Math.sqrt(cr * cr + ci * ci);
  if (2 * arctanK(k, c) + r <= s.inradius) {
    return 0;
  }
  const sinR = sinK(k, r);
  const reach = s.circumradius + r;
  const L = t.lifts;
  const nm = t.normals;
  let n = 0;
  for (let q = 1; q < t.liftCount && n < max; q++) {
    const b = ISO * q;
    const gar = L[b] as number;
    const gai = L[b + 1] as number;
    const gbr = L[b + 2] as number;
    const gbi = L[b + 3] as number;
    const zi = (L[b + 4] as number) > 0.5 ? -ci : ci;
    const nr = gar * cr - gai * zi + gbr;
    const ni = gar * zi + gai * cr + gbi;
    const dr = gar - k * (gbr * cr + gbi * zi);
    const di = -gai - k * (gbr * zi - gbi * cr);
    const n2 = nr * nr + ni * ni;
    const d2 = dr * dr + di * di;
    const w = d2 + k * n2;
    const x0 = (d2 - k * n2) / w;
    const x1 = (2 * (nr * dr + ni * di)) / w;
    const x2 = (2 * (ni * dr - nr * di)) / w;
    let excess = -Infinity;
    for (let j = 0; j < t.sideCount; j++) {
      const v = (nm[3 * j] as number) * x0 + (nm[3 * j + 1] as number) * x1 + (nm[3 * j + 2] as number) * x2;
      if (v > excess) {
        excess = v;
      }
    }
    if (!(excess < sinR)) {
      continue;
    }
    if (!(twoArctanRatio(k, Math.sqrt(n2), Math.sqrt(d2)) < reach)) {
      continue;
    }
    composeIso(k, L, b, g, i, out, o + ISO * n);
    n++;
  }
  return n;
}
