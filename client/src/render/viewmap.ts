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
 * The geometry is the kernel's (`src/geom`: `rescalePoseInto`, `Surface.reducePoseInPlace`,
 * `Surface.ghostsInto`); this module only chooses surfaces, weights and scales, and allocates
 * nothing per call.
 */

import { smoothstep } from '../geom/interpolate';
import type { Isometry, MutIsometry } from '../geom/isometry';
import { rescalePoseInto } from '../geom/pose';
import { ELLIPTIC, GENUS2, type Surface, TORUS } from '../geom/surface';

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
  const wb = smoothstep((w - (0.5 - MORPH_BAND)) / (2 * MORPH_BAND));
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

/**
 * Most side crossings a drawn pose may need on the view surface (a rescaled pose lies within a
 * few tiles of D); a pose that needs more is not drawn.
 */
export const VIEW_REDUCE_STEPS = 64;

/** How one view maps a simulated match onto one of its layers. */
export interface ViewMapping {
  /** The curvature the match is simulated in. */
  readonly simKappa: number;
  /** The curvature shown (continuous). */
  readonly kappa: number;
  /** The view surface (wrapping). */
  readonly surface: Surface;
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
  return viewLayers(kappa).map((l) => ({ simKappa: sim.kappa, kappa, surface: l.surface, scale, weight: l.weight }));
}

/**
 * Map the sim pose `g` into the view surface: rescale positions by ρ_view/ρ_sim (normalised for
 * the view surface's integer κ) and reduce. Writes `out` (which may be `g`); false if the pose
 * cannot be placed (not finite, outside the chart, or not reducible in `VIEW_REDUCE_STEPS`).
 */
export function mapToViewSurface(m: ViewMapping, g: Isometry, out: MutIsometry): boolean {
  const view = m.surface;
  return rescalePoseInto(view.kappa, m.scale, g, out) && view.reducePoseInPlace(out, VIEW_REDUCE_STEPS) >= 0;
}
