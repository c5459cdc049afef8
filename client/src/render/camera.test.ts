import { describe, expect, it } from 'vitest';
import { isometryToPose, poseToIsometry } from '../geom/pose';
import { toKlein } from '../geom/constructions';
import { applyInto, compose, newIsometry } from '../geom/isometry';
import { fitChartRadius, followCamera, panelRects, panelTransform, project, projectedRadius } from './camera';

const out = new Float64Array(3);

describe('the projection family', () => {
  it.each([-1, -0.4, 0, 0.6, 1])('u = ½ is the conformal chart itself (κ = %d)', (k) => {
    project(k, 0.5, 0.31, -0.22, out);
    expect(out[0]).toBeCloseTo(0.31, 14);
    expect(out[1]).toBeCloseTo(-0.22, 14);
  });

  it.each([-1, -0.4, 0.6, 1])('u = 0 is the projective (Klein / gnomonic) coordinate / 2 (κ = %d)', (k) => {
    const kl = toKlein(k, { re: 0.31, im: -0.22 });
    project(k, 0, 0.31, -0.22, out);
    expect(out[0]).toBeCloseTo(kl.re / 2, 13);
    expect(out[1]).toBeCloseTo(kl.im / 2, 13);
  });

  it('u = 1 is Gans for κ = −1: (X₁ + iX₂)/2 = z/(1 − |z|²)', () => {
    project(-1, 1, 0.5, 0, out);
    expect(out[0]).toBeCloseTo(0.5 / (1 - 0.25), 13);
  });

  it('every u has derivative 1 at the origin; κ = 0 is the same for every u', () => {
    for (const u of [0, 0.25, 0.5, 0.75, 1]) {
      for (const k of [-1, 0, 1]) {
        expect(projectedRadius(k, u, 1e-6) / 1e-6).toBeCloseTo(1, 6);
      }
      expect(projectedRadius(0, u, 0.7)).toBeCloseTo(0.7, 14);
    }
  });

  it('Klein keeps geodesics straight: three points of a κ = −1 geodesic project collinear', () => {
    // the geodesic through 0.2+0.3i and −0.5+0.1i, sampled via an isometry moving the real axis
    const g = poseToIsometry(-1, { a: { re: 0.2, im: 0.3 }, theta: 0.7, parity: 0 });
    const pts: [number, number][] = [];
    for (const x of [-0.6, 0.1, 0.5]) {
      const p = applyInto(-1, g, x, 0, { re: 0, im: 0 });
      project(-1, 0, p.re, p.im, out);
      pts.push([out[0] as number, out[1] as number]);
    }
    const [a, b, c] = pts as [[number, number], [number, number], [number, number]];
    const cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    expect(Math.abs(cross)).toBeLessThan(1e-12);
  });
});

describe('cameras and panels', () => {
  it('the follow camera puts the ship at 0, nose up', () => {
    for (const k of [-1, 0, 1]) {
      for (const parity of [0, 1] as const) {
        const p = poseToIsometry(k, { a: { re: 0.4, im: -0.3 }, theta: 2.1, parity });
        const cam = followCamera(k, p, newIsometry());
        const q = isometryToPose(compose(k, cam, p));
        expect(Math.hypot(q.a.re, q.a.im)).toBeLessThan(1e-12);
        expect(q.theta).toBeCloseTo(Math.PI / 2, 12);
        expect(q.parity).toBe(0); // the own ship is never drawn mirrored in its own frame
      }
    }
  });

  it('split view: three panels side by side covering the canvas', () => {
    const rs = panelRects(1280, 720, true);
    expect(rs).toHaveLength(3);
    expect(rs.reduce((s, r) => s + r.w, 0)).toBe(1280);
    expect(panelRects(1280, 720, false)).toEqual([{ x: 0, y: 0, w: 1280, h: 720 }]);
  });

  it('the panel transform maps the display radius to 46 % of the smaller side, centred', () => {
    const t = new Float32Array(4);
    panelTransform({ x: 0, y: 0, w: 1280, h: 720 }, 1280, 720, 2, t, 0);
    // p = (2, 0) → clip x = 2·scale = 0.92·720/1280
    expect(2 * (t[0] as number)).toBeCloseTo((0.92 * 720) / 1280, 6);
    expect(t[2]).toBeCloseTo(0, 6);
  });

  it('the domain view fits the Poincaré disk for κ = −1 and the domain otherwise', () => {
    expect(fitChartRadius('domain', -1, 0.84)).toBeCloseTo(0.995, 12);
    expect(fitChartRadius('domain', 0, 0.84)).toBeCloseTo(0.84 * 1.04, 12);
    expect(fitChartRadius('follow', 0, 1)).toBe(1.4);
    expect(fitChartRadius('follow', 1, 1)).toBeCloseTo(2.2, 12);
  });
});
