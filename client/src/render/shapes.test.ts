import { describe, expect, it } from 'vitest';
import { apply } from '../geom/isometry';
import { geodesicThrough } from '../geom/metric';
import { embed, dot3 } from '../geom/metric';
import { ELLIPTIC, GENUS2, TORUS } from '../geom/surface';
import {
  DOMAIN_LODS,
  SEG_DOT,
  SEG_JOIN_NEXT,
  SEG_JOIN_PREV,
  SEG_METRIC,
  SEG_ROUND,
  SEGMENT_FLOATS,
  SegmentList,
  bodySegments,
  domainGeometry,
  domainLevels,
  domainShape,
  dotSegment,
  gaussBonnet,
  geodesicPoint,
} from './shapes';
import { SLOT_SEGMENT_CAPACITY, SLOT_TRIANGLE_CAPACITY } from './shapetables';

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

  it('every level of detail fits a slot of the renderer tables', () => {
    for (const surf of [TORUS, ELLIPTIC, GENUS2]) {
      const g = domainLevels(domainShape(surf), surf.kappa);
      expect(g.levels).toHaveLength(DOMAIN_LODS.length);
      expect(g.outline.count).toBeLessThanOrEqual(SLOT_SEGMENT_CAPACITY);
      expect(g.fill.length / 6).toBeLessThanOrEqual(SLOT_TRIANGLE_CAPACITY);
      // coarser and coarser, each level one block, a side's pieces one block in it
      for (let l = 1; l < g.levels.length; l++) {
        expect(g.levels[l]!.outlineCount).toBeLessThan(g.levels[l - 1]!.outlineCount);
        expect(g.levels[l]!.fillCount).toBeLessThanOrEqual(g.levels[l - 1]!.fillCount);
        expect(g.levels[l]!.outlineFirst).toBe(g.levels[l - 1]!.outlineFirst + g.levels[l - 1]!.outlineCount);
      }
      for (const lv of g.levels) {
        const n = surf.sides.length >= 3 ? surf.sides.length : 4;
        expect(lv.sides).toHaveLength(n + 1);
        expect(lv.sides[0]).toBe(lv.outlineFirst);
        expect(lv.sides[n]).toBe(lv.outlineFirst + lv.outlineCount);
      }
    }
    const body = new SegmentList();
    bodySegments(body, [[1, 0], [0, 1], [-1, 0]], 3);
    expect(body.count).toBe(9);
    expect(body.data[7]).toBe(SEG_METRIC); // metric model flag
  });

  it('the pieces of a side are joined (mitred), the chevrons and the ends of a side are not', () => {
    const g = domainGeometry(domainShape(GENUS2), -1, 4, 6, true);
    const flags = (i: number): number => g.outline.data[i * SEGMENT_FLOATS + 7]!;
    const first = g.sides[0]!;
    expect(flags(first) & SEG_JOIN_PREV).toBe(0);
    expect(flags(first) & SEG_JOIN_NEXT).toBe(SEG_JOIN_NEXT);
    expect(flags(first + 1)).toBe(SEG_JOIN_PREV | SEG_JOIN_NEXT);
    expect(flags(first + 3) & SEG_JOIN_NEXT).toBe(0);
    // a joined pair shares its end exactly (the shader computes the shared corner from it)
    for (let i = 0; i + 1 < g.outline.count; i++) {
      if (flags(i) & SEG_JOIN_NEXT) {
        expect(g.outline.data[(i + 1) * SEGMENT_FLOATS]).toBe(g.outline.data[i * SEGMENT_FLOATS + 2]);
        expect(g.outline.data[(i + 1) * SEGMENT_FLOATS + 1]).toBe(g.outline.data[i * SEGMENT_FLOATS + 3]);
        expect(flags(i + 1) & SEG_JOIN_PREV).toBe(SEG_JOIN_PREV);
      }
    }
    // chevrons: side 0 has 4 pieces, then (pair + 1) chevrons of 2 strokes, none joined
    for (let i = first + 4; i < g.sides[1]!; i++) {
      expect(flags(i) & (SEG_JOIN_PREV | SEG_JOIN_NEXT)).toBe(0);
    }
  });

  it('dots: a bullet square between opposite side midpoints, a rock disc of its mean radius', () => {
    const l = new SegmentList();
    dotSegment(l, [[1, 0], [0, 1], [-1, 0], [0, -1]]);
    expect(l.data.slice(0, 4)).toEqual([0.5, 0.5, -0.5, -0.5]);
    expect(l.data[7]).toBe(SEG_METRIC | SEG_DOT);
    dotSegment(l, [[2, 0], [0, 2], [-2, 0]], true);
    expect(l.data.slice(8, 12)).toEqual([2, 0, -2, 0]);
    expect(l.data[15]).toBe(SEG_METRIC | SEG_DOT | SEG_ROUND);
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
