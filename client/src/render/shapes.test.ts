import { describe, expect, it } from 'vitest';
import { apply } from '../geom/isometry';
import { geodesicThrough } from '../geom/metric';
import { embed, dot3 } from '../geom/metric';
import { ELLIPTIC, GENUS2, TORUS } from '../geom/surface';
import { SegmentList, bodySegments, domainGeometry, domainShape, gaussBonnet, geodesicPoint } from './shapes';

describe('domain shapes', () => {
  it('the octagon has its vertices at chart radius 2^(−1/4), angle π/8 + jπ/4', () => {
    const s = domainShape(GENUS2);
    expect(s.vertices).toHaveLength(8);
    s.vertices.forEach(([x, y], j) => {
      expect(Math.hypot(x, y)).toBeCloseTo(2 ** -0.25, 12);
      expect(Math.atan2(y, x)).toBeCloseTo(((Math.PI / 8 + (j * Math.PI) / 4 + Math.PI) % (2 * Math.PI)) - Math.PI, 12);
    });
  });

  it('the torus square has corners ±s ± si', () => {
    const s = domainShape(TORUS);
    const side = 2 ** -0.75;
    expect(s.vertices.map(([x, y]) => [Math.abs(x), Math.abs(y)].map((v) => Math.round((v / side) * 1e9) / 1e9))).toEqual([
      [1, 1],
      [1, 1],
      [1, 1],
      [1, 1],
    ]);
    expect(domainShape(ELLIPTIC).kind).toBe('circle');
  });

  it('glued sides share a pair, and the pairing maps one arrow onto the other', () => {
    for (const surf of [TORUS, GENUS2]) {
      const s = domainShape(surf);
      const n = s.sides.length;
      for (let j = 0; j < n; j++) {
        const side = s.sides[j]!;
        const g = surf.sides[j]!.pairing;
        // the partner side: the one whose midpoint g maps onto this side's midpoint
        const partner = s.sides.findIndex((q, i) => {
          if (i === j) return false;
          const m = geodesicPoint(surf.kappa, q.start[0], q.start[1], q.end[0], q.end[1], 0.5);
          const mm = geodesicPoint(surf.kappa, side.start[0], side.start[1], side.end[0], side.end[1], 0.5);
          const gm = apply(surf.kappa, g, { re: m[0], im: m[1] });
          return Math.hypot(gm.re - mm[0], gm.im - mm[1]) < 1e-9;
        });
        expect(partner).toBeGreaterThanOrEqual(0);
        const q = s.sides[partner]!;
        expect(q.pair).toBe(side.pair);
        // arrow tail (the start if forward, else the end) maps to the other arrow's tail
        const tailQ = q.forward ? q.start : q.end;
        const tailJ = side.forward ? side.start : side.end;
        const gt = apply(surf.kappa, g, { re: tailQ[0], im: tailQ[1] });
        expect(Math.hypot(gt.re - tailJ[0], gt.im - tailJ[1])).toBeLessThan(1e-9);
      }
      expect(new Set(s.sides.map((x) => x.pair)).size).toBe(n / 2);
    }
  });

  it('geodesicPoint stays on the geodesic for any κ', () => {
    for (const k of [-1, -0.3, 0, 0.4, 1]) {
      const p1 = { re: 0.3, im: -0.4 };
      const p2 = { re: -0.5, im: 0.2 };
      const n = geodesicThrough(k, p1, p2);
      expect(n).not.toBeNull();
      for (const t of [0, 0.25, 0.5, 0.9, 1]) {
        const [x, y] = geodesicPoint(k, p1.re, p1.im, p2.re, p2.im, t);
        expect(Math.abs(dot3(n!, embed(k, { re: x, im: y })))).toBeLessThan(1e-12);
      }
      const end = geodesicPoint(k, p1.re, p1.im, p2.re, p2.im, 1);
      expect(end[0]).toBeCloseTo(p2.re, 12);
      expect(end[1]).toBeCloseTo(p2.im, 12);
    }
  });

  it('outline and fill fit the renderer tables', () => {
    for (const surf of [TORUS, ELLIPTIC, GENUS2]) {
      const g = domainGeometry(domainShape(surf), surf.kappa);
      expect(g.outline.count).toBeLessThanOrEqual(256);
      expect(g.fill.length / 6).toBeLessThanOrEqual(170);
    }
    const body = new SegmentList();
    bodySegments(body, [[1, 0], [0, 1], [-1, 0]], 3);
    expect(body.count).toBe(9);
    expect(body.data[7]).toBe(1); // metric model flag
  });
});

describe('Gauss–Bonnet on the drawn domain', () => {
  it.each([
    ['genus2', GENUS2, -1, 4 * Math.PI],
    ['torus', TORUS, 0, 4 * Math.SQRT2],
    ['elliptic', ELLIPTIC, 1, 2 * Math.PI],
  ] as const)('%s at its own κ: κA = 2πχ and the area is §7\'s', (_, surf, k, area) => {
    const gb = gaussBonnet(surf, domainShape(surf), k);
    expect(gb.area).toBeCloseTo(area, 4);
    expect(gb.curvatureIntegral).toBeCloseTo(gb.twoPiChi, 3);
    expect(gb.boundaryTerm).toBeCloseTo(gb.twoPiChi, 9);
  });

  it('for a morphed κ the drawn geodesic polygon still satisfies κA = Σangles − (n−2)π', () => {
    for (const k of [-0.8, -0.45, -0.2, 0.3]) {
      const s = k <= -0.5 ? GENUS2 : TORUS;
      const gb = gaussBonnet(s, domainShape(s), k);
      expect(gb.curvatureIntegral).toBeCloseTo(gb.boundaryTerm, 3);
    }
    const gb = gaussBonnet(ELLIPTIC, domainShape(ELLIPTIC), 0.7);
    expect(gb.curvatureIntegral).toBeCloseTo(gb.boundaryTerm, 9);
  });
});
