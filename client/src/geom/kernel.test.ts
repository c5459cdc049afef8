// The allocation-free forms of the kernel (`*Into`, `*InPlace`): aliasing of outputs and inputs,
// failure codes that leave the input as it came, and the value-returning wrappers being the same
// numbers. The geometry itself is held to the Rust kernel by vectors.test.ts and net.json.
import { describe, expect, test } from 'vitest';
import fc from 'fast-check';
import { poseIsometry, twist } from './arbitraries';
import { fromOriginInto, geodesicPointInto, midpoint, toOriginInto } from './constructions';
import { compose, composeInto, copyIsometry, inverse, inverseInto, isometry, newIsometry } from './isometry';
import { exp, expInto, log, logInto, newTwist } from './motion';
import { poseToIsometry, rescalePoseInto, samePlacement } from './pose';
import { ELLIPTIC, GENUS2, REDUCE_FAILED, REDUCE_OVERFLOW, TORUS, type Surface } from './surface';
import { assertCloseC, assertSameIsometry } from './test-support';

const SURFACES: readonly Surface[] = [TORUS, ELLIPTIC, GENUS2];

describe('outputs may alias inputs', () => {
  test.each([-1, 0, 1])('composeInto(g1, g2, g1) and (g1, g2, g2) equal compose, κ = %d', (k) => {
    fc.assert(
      fc.property(poseIsometry(k, 0.8), poseIsometry(k, 0.8), (g1, g2) => {
        const want = compose(k, g1, g2);
        const a = copyIsometry(newIsometry(), g1);
        composeInto(k, a, g2, a);
        const b = copyIsometry(newIsometry(), g2);
        composeInto(k, g1, b, b);
        expect(a).toEqual(want);
        expect(b).toEqual(want);
      }),
      { numRuns: 100 },
    );
  });

  test('inverseInto in place equals inverse, and g·g⁻¹ is the identity', () => {
    fc.assert(
      fc.property(poseIsometry(-1, 0.8), (g) => {
        const r = copyIsometry(newIsometry(), g);
        inverseInto(r, r);
        expect(r).toEqual(inverse(g));
        assertSameIsometry(compose(-1, g, r), isometry(1, 0, 0, 0, 0), 1e-12);
      }),
      { numRuns: 100 },
    );
  });

  test.each([-1, 0, 1])('expInto/logInto are the numbers of exp/log, κ = %d', (k) => {
    fc.assert(
      fc.property(twist(2, 1), fc.double({ min: -1, max: 1, noNaN: true }), (xi, t) => {
        const g = expInto(k, xi.omega, xi.v.re, xi.v.im, t, newIsometry());
        expect(g).toEqual(exp(k, xi, t));
        const out = logInto(k, g, newTwist());
        const want = log(k, g);
        expect([out.omega, out.vr, out.vi]).toEqual([want.omega, want.v.re, want.v.im]);
      }),
      { numRuns: 100 },
    );
  });
});

describe('reduction in place', () => {
  test.each(SURFACES.map((s) => [s.name, s] as const))('reducePoseInPlace is reducePose, deck included, on %s', (_, s) => {
    fc.assert(
      fc.property(poseIsometry(s.kappa, s.kappa < 0 ? 0.95 : 2), (p) => {
        const want = s.reducePose(p);
        const r = copyIsometry(newIsometry(), p);
        const deck = newIsometry();
        expect(s.reducePoseInPlace(r, undefined, deck)).toBe(want.steps);
        expect(r).toEqual(want.value);
        expect(deck).toEqual(want.g);
        assertSameIsometry(compose(s.kappa, deck, p), r, 1e-9);
      }),
      { numRuns: 200 },
    );
  });

  test('a reduction that gives up leaves the pose as it came', () => {
    const far = poseToIsometry(0, { a: { re: 40, im: -25 }, theta: 0.3, parity: 0 });
    const r = copyIsometry(newIsometry(), far);
    expect(TORUS.reducePoseInPlace(r, 5)).toBe(REDUCE_FAILED);
    expect(r).toEqual(far);
    const nan = isometry(Number.NaN, 0, 0, 0, 0);
    expect(TORUS.reducePoseInPlace(nan)).toBe(REDUCE_FAILED);
    expect(TORUS.reducePoseInPlace(r)).toBeGreaterThan(5);
  });

  test('reducePointInto reports too many steps and overflow as codes', () => {
    const out = { re: 0, im: 0 };
    expect(TORUS.reducePointInto(40, 0, out, null, 5)).toBe(REDUCE_FAILED);
    expect(ELLIPTIC.reducePointInto(1e160, 0, out)).toBe(REDUCE_OVERFLOW);
    const deck = newIsometry();
    const steps = GENUS2.reducePointInto(0.7, 0.5, out, deck);
    const want = GENUS2.reducePoint({ re: 0.7, im: 0.5 });
    expect(steps).toBe(want.steps);
    expect(out).toEqual(want.value);
    expect(deck).toEqual(want.g);
  });

  test('ghostsInto writes from `first` on, at most `max`, the same images as ghosts', () => {
    // near a corner of the torus' square: ghosts across both sides and the corner
    const p = poseToIsometry(0, { a: { re: 0.55, im: 0.55 }, theta: 1, parity: 0 });
    const want = TORUS.ghosts(p, 0.2);
    expect(want.length).toBeGreaterThan(1);
    const out = Array.from({ length: 64 }, newIsometry);
    const untouched = copyIsometry(newIsometry(), out[0]!);
    expect(TORUS.ghostsInto(p, 0.2, out, 1, 63)).toBe(want.length);
    expect(out[0]).toEqual(untouched);
    want.forEach((g, i) => expect(out[1 + i]).toEqual(g));
    expect(TORUS.ghostsInto(p, 0.2, out, 1, 1)).toBe(1);
  });
});

describe('chart translations and geodesic points', () => {
  test.each([-1, 0, 1])('T_a⁻¹(T_a(z)) = z and the geodesic point at ½ is the midpoint, κ = %d', (k) => {
    const a = { re: 0.3, im: -0.2 };
    const z = { re: -0.1, im: 0.45 };
    const t = toOriginInto(k, a.re, a.im, z.re, z.im, { re: 0, im: 0 });
    assertCloseC(fromOriginInto(k, a.re, a.im, t.re, t.im, { re: 0, im: 0 }), z, 1e-14);
    assertCloseC(toOriginInto(k, a.re, a.im, a.re, a.im, { re: 1, im: 1 }), { re: 0, im: 0 }, 0);
    assertCloseC(geodesicPointInto(k, a.re, a.im, z.re, z.im, 0.5, { re: 0, im: 0 }), midpoint(k, a, z), 1e-14);
    assertCloseC(geodesicPointInto(k, a.re, a.im, z.re, z.im, 0, { re: 0, im: 0 }), a, 1e-15);
    assertCloseC(geodesicPointInto(k, a.re, a.im, z.re, z.im, 1, { re: 0, im: 0 }), z, 1e-14);
  });
});

describe('placements across κ', () => {
  test('a pose rescaled into another κ is the same placement; a moved one is not', () => {
    const p = poseToIsometry(-1, { a: { re: 0.3, im: -0.2 }, theta: 1.1, parity: 1 });
    const q = newIsometry();
    expect(rescalePoseInto(0.4, 1, p, q)).toBe(true);
    expect(samePlacement(p, q, 1e-12)).toBe(true);
    const moved = poseToIsometry(-1, { a: { re: 0.3, im: -0.2 + 1e-6 }, theta: 1.1, parity: 1 });
    expect(samePlacement(p, moved, 1e-9)).toBe(false);
    const turned = poseToIsometry(-1, { a: { re: 0.3, im: -0.2 }, theta: 1.1 + 1e-6, parity: 1 });
    expect(samePlacement(p, turned, 1e-9)).toBe(false);
    const mirrored = poseToIsometry(-1, { a: { re: 0.3, im: -0.2 }, theta: 1.1, parity: 0 });
    expect(samePlacement(p, mirrored, 1e-9)).toBe(false);
  });
});
