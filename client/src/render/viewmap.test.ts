import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { apply, isometryGap, type Isometry, newIsometry } from '../geom/isometry';
import { isometryToPose, poseToIsometry, rescalePoseInto } from '../geom/pose';
import { ELLIPTIC, GENUS2, TORUS, type Surface } from '../geom/surface';
import { domainShape, geodesicPoint } from './shapes';
import { MORPH_BAND, VIEW_REDUCE_STEPS, mapToViewSurface, surfaceForKappa, viewChartRadius, viewLayers, viewMapping, viewMappings } from './viewmap';

const SURFACES: readonly Surface[] = [TORUS, ELLIPTIC, GENUS2];

/** A pose with its position anywhere in (about two domains of) the chart of s. */
const poseIn = (s: Surface): fc.Arbitrary<Isometry> =>
  fc
    .record({
      r: fc.double({ min: 0, max: s.kappa < 0 ? 0.97 : 2 * s.chartCircumradius, noNaN: true }),
      phi: fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }),
      theta: fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }),
      parity: fc.constantFrom<0 | 1>(0, 1),
    })
    .map(({ r, phi, theta, parity }) => poseToIsometry(s.kappa, { a: { re: r * Math.cos(phi), im: r * Math.sin(phi) }, theta, parity }));

describe('the view reduction is the kernel\'s, with a step cap', () => {
  it.each(SURFACES.map((s) => [s.name, s] as const))('within VIEW_REDUCE_STEPS it is Surface.reducePose on %s', (_, s) => {
    fc.assert(
      fc.property(poseIn(s), (p) => {
        const r = newIsometry();
        expect(mapToViewSurface(viewMapping(s, s.kappa), p, r)).toBe(true);
        expect(isometryGap(r, s.reducePose(p).value)).toBeLessThan(1e-9);
      }),
      { numRuns: 300 },
    );
  });

  it('a pose that needs more steps than the cap is refused, not drawn half reduced', () => {
    const far = poseToIsometry(0, { a: { re: 2 * VIEW_REDUCE_STEPS, im: 0 }, theta: 0, parity: 0 });
    expect(TORUS.reducePose(far).steps).toBeGreaterThan(VIEW_REDUCE_STEPS);
    const out = newIsometry();
    expect(mapToViewSurface(viewMapping(TORUS, 0), far, out)).toBe(false);
  });
});

describe('GEOMETRY.md §8 (i): positions × ρ_view/ρ_sim, headings and parity kept, then reduced', () => {
  it('the view surface is the nearest integer κ', () => {
    expect(surfaceForKappa(-1)).toBe(GENUS2);
    expect(surfaceForKappa(-0.6)).toBe(GENUS2);
    expect(surfaceForKappa(-0.3)).toBe(TORUS);
    expect(surfaceForKappa(0.49)).toBe(TORUS);
    expect(surfaceForKappa(0.5)).toBe(ELLIPTIC);
    expect(surfaceForKappa(1)).toBe(ELLIPTIC);
  });

  it('the scale is the ratio of chart circumradii', () => {
    expect(viewMapping(TORUS, 1).scale).toBeCloseTo(1 / 2 ** -0.25, 12);
    expect(viewMapping(GENUS2, 0).scale).toBeCloseTo(1, 12);
    expect(viewMapping(ELLIPTIC, -1).scale).toBeCloseTo(2 ** -0.25, 12);
  });

  it.each([
    ['torus', TORUS, 1],
    ['torus', TORUS, -1],
    ['genus2', GENUS2, 0],
    ['genus2', GENUS2, 1],
    ['elliptic', ELLIPTIC, 0],
    ['elliptic', ELLIPTIC, -1],
  ] as const)('sim %s shown in κ = %d', (_, sim, kappa) => {
    const m = viewMapping(sim, kappa);
    const view = m.surface;
    fc.assert(
      fc.property(poseIn(sim), (p0) => {
        const p = sim.reducePose(p0).value;
        const before = isometryToPose(p);
        const out = newIsometry();
        expect(mapToViewSurface(m, p, out)).toBe(true);
        // what the formula says: a' = a·s, θ' = θ, ε' = ε, then the kernel's reduction on the view surface
        const scaled = poseToIsometry(view.kappa, { a: { re: before.a.re * m.scale, im: before.a.im * m.scale }, theta: before.theta, parity: before.parity });
        const want = view.reducePose(scaled).value;
        expect(isometryGap(out, want)).toBeLessThan(1e-9);
        expect(view.contains(isometryToPose(out).a)).toBe(true);
      }),
      { numRuns: 200 },
    );
  });

  it('a pose shown in its own geometry is unchanged', () => {
    fc.assert(
      fc.property(poseIn(GENUS2), (p0) => {
        const p = GENUS2.reducePose(p0).value;
        const out = newIsometry();
        expect(mapToViewSurface(viewMapping(GENUS2, -1), p, out)).toBe(true);
        expect(isometryGap(out, p)).toBeLessThan(1e-12);
      }),
    );
  });

  it('RP² re-entry (§7.2): a pose at 1.02 comes back at −0.980392…, mirrored', () => {
    const p = poseToIsometry(1, { a: { re: 1.02, im: 0 }, theta: 0, parity: 0 });
    const out = newIsometry();
    expect(mapToViewSurface(viewMapping(ELLIPTIC, 1), p, out)).toBe(true);
    const q = isometryToPose(out);
    expect(q.parity).toBe(1);
    expect(q.a.re).toBeCloseTo(-1 / 1.02, 12);
    expect(q.a.im).toBeCloseTo(0, 12);
  });

  it('sim domains fall inside RP²\'s disk when scaled (§8: share outside 0 for 0→+1 and −1→+1)', () => {
    for (const sim of [TORUS, GENUS2]) {
      const m = viewMapping(sim, 1);
      for (let i = 0; i < 64; i++) {
        const phi = (2 * Math.PI * i) / 64;
        const p = poseToIsometry(sim.kappa, { a: { re: 0.99 * sim.chartCircumradius * Math.cos(phi), im: 0.99 * sim.chartCircumradius * Math.sin(phi) }, theta: 0, parity: 0 });
        const out = newIsometry();
        expect(mapToViewSurface(m, p, out)).toBe(true);
        expect(isometryToPose(out).parity).toBe(0);
      }
    }
  });

  it('rescalePoseInto to another κ keeps chart position and heading', () => {
    const p = poseToIsometry(-1, { a: { re: 0.3, im: -0.2 }, theta: 1.1, parity: 1 });
    const out = newIsometry();
    expect(rescalePoseInto(-0.4, 1, p, out)).toBe(true);
    const q = isometryToPose(out);
    expect(q.a.re).toBeCloseTo(0.3, 12);
    expect(q.a.im).toBeCloseTo(-0.2, 12);
    expect(q.theta).toBeCloseTo(1.1, 12);
    expect(q.parity).toBe(1);
    // |α|² + κ|β|² = 1 in the new κ
    expect(out.alpha.re ** 2 + out.alpha.im ** 2 - 0.4 * (out.beta.re ** 2 + out.beta.im ** 2)).toBeCloseTo(1, 12);
    // outside the chart of κ = −1: refused
    expect(rescalePoseInto(-1, 1, poseToIsometry(0, { a: { re: 1.2, im: 0 }, theta: 0, parity: 0 }), out)).toBe(false);
  });
});

describe('the continuous κ morph', () => {
  it('one surface near an integer κ, two cross-fading around κ = ±½, weights summing to 1', () => {
    for (const k of [-1, -0.9, -0.76, -0.24, 0, 0.2, 0.76, 1]) {
      const l = viewLayers(k);
      expect(l).toHaveLength(1);
      expect(l[0]!.surface).toBe(surfaceForKappa(k));
      expect(l[0]!.weight).toBe(1);
    }
    for (const k of [-0.7, -0.5, -0.3, 0.3, 0.5, 0.7]) {
      const l = viewLayers(k);
      expect(l).toHaveLength(2);
      expect(l[0]!.weight + l[1]!.weight).toBeCloseTo(1, 12);
      expect(l[0]!.weight).toBeGreaterThanOrEqual(0.5); // the nearer first
    }
    expect(viewLayers(-0.5).map((l) => l.surface)).toEqual(expect.arrayContaining([GENUS2, TORUS]));
    expect(viewLayers(0.5).map((l) => l.surface)).toEqual(expect.arrayContaining([TORUS, ELLIPTIC]));
    expect(MORPH_BAND).toBeGreaterThan(0);
  });

  it('weights and ρ_view are continuous in κ (no jump at ±½)', () => {
    const weightOf = (k: number, s: Surface): number => viewLayers(k).find((l) => l.surface === s)?.weight ?? 0;
    for (let k = -1; k < 1; k += 0.001) {
      for (const s of SURFACES) {
        expect(Math.abs(weightOf(k + 0.001, s) - weightOf(k, s))).toBeLessThan(0.01);
      }
      expect(Math.abs(viewChartRadius(k + 0.001) - viewChartRadius(k))).toBeLessThan(1e-3);
    }
    // §8 (i) exactly at the integers
    expect(viewMapping(TORUS, 1).scale).toBeCloseTo(1 / 2 ** -0.25, 12);
    const m = viewMappings(TORUS, 0.5);
    expect(m).toHaveLength(2);
    expect(m[0]!.scale).toBe(m[1]!.scale);
  });
});

describe('tile adjacency (a shared side is drawn once)', () => {
  it.each([
    ['torus', TORUS],
    ['genus2', GENUS2],
  ] as const)('on %s the tile across side j of lift q shares that side', (_, s) => {
    const shape = domainShape(s);
    const k = s.kappa;
    let found = 0;
    for (let q = 0; q < s.lifts.length; q++) {
      for (let j = 0; j < s.sides.length; j++) {
        const r = s.across[q * s.sides.length + j]!;
        if (r < 0) continue;
        found++;
        // the midpoint of side j of tile q is the midpoint of some side of tile r
        const sd = shape.sides[j]!;
        const m = geodesicPoint(k, sd.start[0], sd.start[1], sd.end[0], sd.end[1], 0.5);
        const mq = apply(k, s.lifts[q]!, { re: m[0], im: m[1] });
        const hit = shape.sides.some((o) => {
          const mo = geodesicPoint(k, o.start[0], o.start[1], o.end[0], o.end[1], 0.5);
          const mr = apply(k, s.lifts[r]!, { re: mo[0], im: mo[1] });
          return Math.hypot(mr.re - mq.re, mr.im - mq.im) < 1e-9;
        });
        expect(hit).toBe(true);
      }
    }
    expect(found).toBeGreaterThanOrEqual(2 * s.sides.length);
    expect(ELLIPTIC.across).toHaveLength(0);
  });
});
