/**
 * Cameras and projections, as pure functions mirrored by `shaders/kappa.glsl`.
 *
 * - The **projection** of a chart point z of curvature κ with parameter u ∈ [0, 1]:
 *   `p = (X₁ + iX₂) / (2(u + (1 − u)X₀))`, X the model point of z (§4). u = ½ is the conformal
 *   chart itself (Poincaré disk / stereographic plane, p = z), u = 0 the projective (Klein /
 *   gnomonic) model where geodesics are straight, u = 1 Gans (κ < 0) / orthographic (κ > 0,
 *   the hemisphere). Every u has derivative 1 at the origin, so the morph is steady there.
 * - The **domain camera** is the identity: the whole fundamental domain, as in the seed paper.
 * - The **follow camera** is `R_{π/2}·P⁻¹` for the followed ship's pose P: the ship at the
 *   centre with its nose up, the neighbouring tiles around it.
 */

import { type Isometry, type MutIsometry, composeInto, inverseInto } from '../geom/isometry';
import { rotation } from '../geom/pose';

/** Projected point of the chart point (x, y): `[p.x, p.y, den]` into `out`. */
export function project(kappa: number, u: number, x: number, y: number, out: Float64Array): void {
  const r2 = x * x + y * y;
  const w = 1 + kappa * r2;
  const x0 = (1 - kappa * r2) / w;
  const den = u + (1 - u) * x0;
  const f = 1 / (w * den); // Y/2 = z/w
  out[0] = x * f;
  out[1] = y * f;
  out[2] = den;
}

const pScratch = new Float64Array(3);

/** The projected radius of chart radius r (the projection is radial). ∞ when behind the centre. */
export function projectedRadius(kappa: number, u: number, r: number): number {
  project(kappa, u, r, 0, pScratch);
  return pScratch[2] as number > 1e-9 ? (pScratch[0] as number) : Infinity;
}

/** Camera modes. */
export type CameraMode = 'domain' | 'follow';

/**
 * The chart radius a panel fits on screen: the domain's circumradius in the domain view; in the
 * follow view the neighbourhood: nearly the whole disk for κ < 0, 1.4 (about two tiles) for κ = 0,
 * up to 2.2 for κ > 0 (the ship's hemisphere and a rim of the other).
 */
export function fitChartRadius(mode: CameraMode, kappa: number, chartCircumradius: number): number {
  if (mode === 'domain') {
    // κ < 0: the whole Poincaré disk around the domain, as in the seed paper's figures
    return kappa < 0 ? Math.min(0.995 / Math.sqrt(-kappa), 1.3 * chartCircumradius) : chartCircumradius * 1.04;
  }
  if (kappa < 0) {
    return Math.min(0.985 / Math.sqrt(-kappa), 1.4);
  }
  // κ > 0: the ship's whole hemisphere and some of the other one
  return kappa > 0 ? 1.4 + 0.8 * Math.min(1, kappa) : 1.4;
}

/**
 * The display radius (projected units) that maps to the panel's half-size: the fit radius
 * projected, capped for projections that send it to infinity (gnomonic κ > 0, Gans κ < 0).
 */
export function fitDisplayRadius(mode: CameraMode, kappa: number, u: number, chartCircumradius: number): number {
  const r = fitChartRadius(mode, kappa, chartCircumradius);
  const d = projectedRadius(kappa, u, r);
  const cap = 4 * projectedRadius(kappa, 0.5, chartCircumradius);
  return Number.isFinite(d) && d > 0 ? Math.min(d, cap) : cap;
}

/** A panel: a rectangle of the canvas in framebuffer pixels (origin bottom-left). */
export interface PanelRect {
  readonly x: number;
  readonly y: number;
  readonly w: number;
  readonly h: number;
}

/** One full panel, or three side by side (the split view). */
export function panelRects(width: number, height: number, split: boolean): PanelRect[] {
  if (!split) {
    return [{ x: 0, y: 0, w: width, h: height }];
  }
  const w = Math.floor(width / 3);
  return [0, 1, 2].map((i) => ({ x: i * w, y: 0, w: i === 2 ? width - 2 * w : w, h: height }));
}

/** Pixels per projected unit of a panel whose display radius fills 92 % of its smaller half-size. */
export function pixelsPerUnit(panelWidth: number, panelHeight: number, displayRadius: number): number {
  return (0.46 * Math.min(panelWidth, panelHeight)) / displayRadius;
}

/**
 * The panel's transform from projected units to clip space, `clip = p·scale + offset`, written
 * as (scale.x, scale.y, offset.x, offset.y) into `out[o..o+4]`: the display radius `R` fills
 * 92 % of the panel's smaller half-size, centred in the panel.
 */
export function panelTransform(
  rect: PanelRect,
  width: number,
  height: number,
  displayRadius: number,
  out: Float32Array,
  o: number,
): void {
  const pxPerUnit = pixelsPerUnit(rect.w, rect.h, displayRadius);
  out[o] = (2 * pxPerUnit) / width;
  out[o + 1] = (2 * pxPerUnit) / height;
  out[o + 2] = ((rect.x + rect.w / 2) / width) * 2 - 1;
  out[o + 3] = ((rect.y + rect.h / 2) / height) * 2 - 1;
}

/** `R_{π/2}`: the nose up. */
const NOSE_UP: Isometry = rotation(Math.PI / 2);

/** The follow camera `R_{π/2}·P⁻¹` of the pose P (curvature k) into `out` (which may be P). */
export function followCamera(k: number, pose: Isometry, out: MutIsometry): MutIsometry {
  return composeInto(k, NOSE_UP, inverseInto(pose, out), out);
}
