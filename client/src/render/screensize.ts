/**
 * Screen sizes for culling and levels of detail (pure): how many pixels a metric disk or a body
 * covers at a pose in a panel, and whether it is in the panel at all, for the projection family
 * of `camera.ts`. One `PanelScale` per frame builder, `set` once per panel.
 */

import type { MutComplex } from '../geom/complex';
import { type Isometry, positionInto } from '../geom/isometry';
import { arctanK, tanK } from '../geom/trig';
import { pixelsPerUnit, projectedRadius } from './camera';

export class PanelScale {
  /** Pixels per projected unit of the current panel. */
  pxPerUnit = 1;
  /** Half extents of the current panel, projected units. */
  halfX = 1;
  halfY = 1;
  /** The largest pixels per metric unit of the last `footprint` (∞ if unbounded). */
  footprintScale = 0;
  private readonly pt: MutComplex = { re: 0, im: 0 };

  /** The panel of `widthPx × heightPx` showing the display radius `displayRadius`. */
  set(widthPx: number, heightPx: number, displayRadius: number): void {
    this.pxPerUnit = pixelsPerUnit(widthPx, heightPx, displayRadius);
    this.halfX = widthPx / 2 / this.pxPerUnit;
    this.halfY = heightPx / 2 / this.pxPerUnit;
  }

  /**
   * The on-screen diameter (px) of the metric disk of radius R around the centre of the record
   * `g` (curvature k, projection u), 0 if it is outside the panel, ∞ if it reaches past the
   * projection's horizon. Exact for the conformal chart (a geodesic disk is a chart disk), a
   * bound with a margin for the other projections.
   */
  footprint(k: number, u: number, R: number, g: Isometry): number {
    positionInto(g, this.pt);
    const cx = this.pt.re;
    const cy = this.pt.im;
    const rc = Math.hypot(cx, cy);
    if (k < 0 && !(rc * Math.sqrt(-k) < 1)) {
      return 0;
    }
    const d = 2 * arctanK(k, rc);
    this.footprintScale = Infinity;
    if (k > 0 && d + R >= (0.999 * Math.PI) / Math.sqrt(k)) {
      return Infinity;
    }
    const pIn = projectedRadius(k, u, tanK(k, (d - R) / 2));
    const pOut = projectedRadius(k, u, tanK(k, (d + R) / 2));
    if (!Number.isFinite(pIn) || !Number.isFinite(pOut)) {
      return Infinity;
    }
    // the most pixels per metric unit in the disk, at its nearest or farthest point from the
    // projection centre (κ < 0: the nearest; κ > 0 the chart stretches outwards)
    this.footprintScale = 1.05 * Math.max(this.pixelsPerMetric(k, u, d <= R ? 0 : tanK(k, (d - R) / 2)), this.pixelsPerMetric(k, u, tanK(k, (d + R) / 2)));
    const mid = (pIn + pOut) / 2;
    const rad = 0.6 * Math.abs(pOut - pIn);
    const dx = rc > 0 ? cx / rc : 1;
    const dy = rc > 0 ? cy / rc : 0;
    if (Math.abs(mid * dx) - rad > this.halfX || Math.abs(mid * dy) - rad > this.halfY) {
      return 0;
    }
    return Math.abs(pOut - pIn) * this.pxPerUnit;
  }

  /**
   * The on-screen radius (px) of a body of metric radius r at the centre of `g` (curvature k,
   * projection u), the larger of the radial and tangential scales of the projection; 0 if it is
   * outside the panel.
   */
  bodyPixels(k: number, u: number, r: number, g: Isometry): number {
    positionInto(g, this.pt);
    const cx = this.pt.re;
    const cy = this.pt.im;
    const r2 = cx * cx + cy * cy;
    const w = 1 + k * r2;
    if (!(w > 1e-6)) {
      return 0;
    }
    const rc = Math.sqrt(r2);
    const chart = (r * w) / 2; // metric length r at c, in chart units (1/λ = (1 + κ|c|²)/2)
    const p0 = projectedRadius(k, u, rc);
    if (!Number.isFinite(p0)) {
      return 0;
    }
    const h = Math.max(1e-6, chart);
    const p1 = projectedRadius(k, u, rc + h);
    const radial = Number.isFinite(p1) ? Math.abs(p1 - p0) / h : 1;
    const tangential = rc > 1e-9 ? p0 / rc : 1;
    const rad = chart * Math.max(radial, tangential);
    const dx = rc > 1e-9 ? cx / rc : 1;
    const dy = rc > 1e-9 ? cy / rc : 0;
    if (Math.abs(p0 * dx) - rad > this.halfX || Math.abs(p0 * dy) - rad > this.halfY) {
      return 0;
    }
    return rad * this.pxPerUnit;
  }

  /**
   * Pixels per metric unit at chart radius r: a metric unit is (1 + κr²)/2 chart units, times
   * the projection's larger (radial, tangential) scale there.
   */
  private pixelsPerMetric(k: number, u: number, r: number): number {
    const p0 = projectedRadius(k, u, r);
    const h = 1e-4;
    const p1 = projectedRadius(k, u, r + h);
    if (!Number.isFinite(p0) || !Number.isFinite(p1)) {
      return Infinity;
    }
    const radial = Math.abs(p1 - p0) / h;
    const tangential = r > 1e-9 ? p0 / r : 1;
    return ((1 + k * r * r) / 2) * Math.max(radial, tangential) * this.pxPerUnit;
  }
}
