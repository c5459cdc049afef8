// The three closed surfaces: the generated data against GEOMETRY.md §7, and property tests of
// reduction, ghosts, surface distance and interpolation, one body per surface.
import fc from 'fast-check';
import { describe, expect, test } from 'vitest';
import { chartPoint, poseIsometry, twist } from './arbitraries';
import { type Complex, abs } from './complex';
import { GeomError } from './errors';
import { advance, interpolatePose, snapshotTwist } from './interpolate';
import {
  IDENTITY,
  type Isometry,
  apply,
  compose,
  determinant,
  inverse,
  isometryGap,
  origin,
} from './isometry';
import { distance, distanceFromOrigin, embed } from './metric';
import { exp } from './motion';
import { poseToIsometry } from './pose';
import { ELLIPTIC, GENUS2, MAX_REDUCE_STEPS, SURFACE_NAMES, type Surface, TORUS, surface } from './surface';
import { assertClose, assertCloseC, assertSameIsometry, assertTrue } from './test-support';
import { mulberry32 } from '../random';
import { sinK, tanK } from './trig';

const RUNS = { numRuns: 300 };
const ALL: readonly Surface[] = [TORUS, ELLIPTIC, GENUS2];
const SQ2 = Math.SQRT2;

/** Random chart points that reach well beyond D (the octagon: up to d(0, z) ≈ 12). */
function farPoint(s: Surface): fc.Arbitrary<Complex> {
  if (s.kappa < 0) {
    return fc
      .tuple(fc.double({ min: 0, max: 12, noNaN: true }), fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }))
      .map(([d, phi]) => {
        const r = Math.tanh(d / 2);
        return { re: r * Math.cos(phi), im: r * Math.sin(phi) };
      });
  }
  return s.kappa > 0 ? chartPoint(1, 1).map((z) => ({ re: z.re * 5, im: z.im * 5 })) : chartPoint(0).map((z) => ({ re: z.re * 2, im: z.im * 2 }));
}

/** Random points of D (random far points, reduced). */
function domainPoint(s: Surface): fc.Arbitrary<Complex> {
  return farPoint(s).map((z) => s.reducePoint(z).value);
}

/** Random poses (both parities where the surface is non-orientable), reduced into D. */
function domainPose(s: Surface): fc.Arbitrary<Isometry> {
  const parities = fc.constantFrom<0 | 1>(...(s.kappa > 0 ? ([0, 1] as const) : ([0] as const)));
  return fc
    .tuple(farPoint(s), fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }), parities)
    .map(([a, theta, parity]) => s.reducePose(poseToIsometry(s.kappa, { a, theta, parity })).value);
}

/** `min over g ∈ {id} ∪ N` of the gap between g·P and Q: "P = Q up to the surface". */
function gapOnSurface(s: Surface, p: Isometry, q: Isometry): number {
  return Math.min(...s.lifts.map((g) => isometryGap(compose(s.kappa, g, p), q)));
}

describe('generated surface data', () => {
  test('names, κ, χ and area: Gauss–Bonnet κA = 2πχ; torus area 16s² = 4√2', () => {
    expect(SURFACE_NAMES.map((n) => surface(n).name)).toEqual(['torus', 'elliptic', 'genus2']);
    expect([TORUS.kappa, ELLIPTIC.kappa, GENUS2.kappa]).toEqual([0, 1, -1]);
    expect([TORUS.chi, ELLIPTIC.chi, GENUS2.chi]).toEqual([0, 1, -2]);
    for (const s of [ELLIPTIC, GENUS2]) {
      assertClose(s.kappa * s.area, 2 * Math.PI * s.chi, 1e-15, `${s.name}: κA − 2πχ`);
    }
    const half = 2 ** -0.75;
    assertClose(TORUS.area, 16 * half * half, 1e-15, 'torus area');
    assertClose(TORUS.area, 4 * SQ2, 1e-15, 'torus area = 4√2');
  });

  test('radii: torus 2·2^-¼ / 2s, RP² π/2, octagon arcosh(3+2√2) / arcosh(1+√2), ρ = tan_κ(R/2)', () => {
    assertClose(TORUS.circumradius, 2 * 2 ** -0.25, 1e-15, 'torus R');
    assertClose(TORUS.inradius, 2 * 2 ** -0.75, 1e-15, 'torus r_in');
    assertClose(ELLIPTIC.circumradius, Math.PI / 2, 1e-15, 'RP² R');
    assertClose(ELLIPTIC.inradius, Math.PI / 2, 1e-15, 'RP² r_in');
    assertClose(GENUS2.circumradius, 2.448452447678, 1e-12, 'octagon R');
    assertClose(GENUS2.inradius, 1.528570919481, 1e-12, 'octagon r_in');
    for (const s of ALL) {
      assertClose(tanK(s.kappa, s.circumradius / 2), s.chartCircumradius, 1e-15, `${s.name}: ρ`);
    }
    assertClose(GENUS2.chartCircumradius, 0.840896415254, 1e-12, 'octagon vertex chart radius');
    assertClose(tanK(-1, GENUS2.inradius / 2), Math.sqrt(SQ2 - 1), 1e-15, 'octagon edge midpoint chart radius');
  });

  test('side normals are unit (n₁² + n₂² + κn₀² = 1); pairings are normalised isometries', () => {
    for (const s of ALL) {
      for (const side of s.sides) {
        const [n0, n1, n2] = side.normal;
        assertClose(n1 * n1 + n2 * n2 + s.kappa * n0 * n0, 1, 1e-14, `${s.name}: |n|`);
        assertClose(determinant(s.kappa, side.pairing), 1, 1e-14, `${s.name}: det`);
      }
      for (const g of s.neighbours) {
        assertClose(determinant(s.kappa, g), 1, 1e-13, `${s.name}: det(neighbour)`);
      }
    }
  });

  test('each pairing maps D onto the tile across its side: g(0) is the mirror image of 0 in the side', () => {
    for (const s of ALL) {
      for (const side of s.sides) {
        const g0 = origin(side.pairing);
        // the side is the perpendicular bisector of 0 and g(0): n·X(g(0)) = −n·X(0) (κ > 0: g(0) = ∞)
        const x0 = embed(s.kappa, { re: 0, im: 0 });
        const nx0 = side.normal[0] * x0[0] + side.normal[1] * x0[1] + side.normal[2] * x0[2];
        if (s.kappa > 0) {
          expect(Math.hypot(side.pairing.alpha.re, side.pairing.alpha.im)).toBe(0);
          continue;
        }
        const xg = embed(s.kappa, g0);
        const nxg = side.normal[0] * xg[0] + side.normal[1] * xg[1] + side.normal[2] * xg[2];
        assertClose(nxg, -nx0, 1e-14, `${s.name}: n·X(g(0)) = −n·X(0)`);
        assertClose(distanceFromOrigin(s.kappa, g0), 2 * s.inradius, 1e-13, `${s.name}: d(0, g(0)) = 2 r_in`);
      }
    }
  });

  test('octagon generators: g_j = (1+√2, √(2+2√2)e^{ijπ/4}), g_{j+4} = g_j⁻¹, g_j(0) = 0.910179721124 e^{ijπ/4}', () => {
    const sh = Math.sqrt(2 + 2 * SQ2);
    GENUS2.sides.forEach((side, j) => {
      const e = { re: Math.cos((j * Math.PI) / 4), im: Math.sin((j * Math.PI) / 4) };
      assertSameIsometry(side.pairing, { alpha: { re: 1 + SQ2, im: 0 }, beta: { re: sh * e.re, im: sh * e.im }, parity: 0 }, 1e-15);
      assertSameIsometry(GENUS2.sides[(j + 4) % 8]!.pairing, inverse(side.pairing), 1e-15, 'g_{j+4} = g_j⁻¹');
      assertCloseC(origin(side.pairing), { re: 0.910179721124 * e.re, im: 0.910179721124 * e.im }, 1e-12);
    });
  });

  test('octagon relation g₀g₃g₆g₁g₄g₇g₂g₅ = I', () => {
    let w = IDENTITY;
    for (const j of [0, 3, 6, 1, 4, 7, 2, 5]) {
      w = compose(-1, w, GENUS2.sides[j]!.pairing);
    }
    assertSameIsometry(w, IDENTITY, 1e-12, 'relation word');
  });

  test('neighbour sets: torus 8 translations 2s(m+in) (m outer, n inner), RP² [J], octagon 48 from the vertex stars', () => {
    const t = 2 * 2 ** -0.75;
    const want: Complex[] = [];
    for (const m of [-1, 0, 1]) for (const n of [-1, 0, 1]) if (m !== 0 || n !== 0) want.push({ re: t * m, im: t * n });
    expect(TORUS.neighbours.length).toBe(8);
    TORUS.neighbours.forEach((g, i) => assertCloseC(origin(g), want[i]!, 1e-15, `torus neighbour ${i}`));
    expect(ELLIPTIC.neighbours.length).toBe(1);
    assertSameIsometry(ELLIPTIC.neighbours[0]!, { alpha: { re: 0, im: 0 }, beta: { re: -1, im: 0 }, parity: 1 }, 0);
    // octagon: rebuild N from the stars of §7.3 and compare in order
    const stars: Isometry[] = [];
    const centres: Complex[] = [];
    for (let jv = 0; jv < 8; jv++) {
      let p = IDENTITY;
      for (const j of [0, 3, 6, 1, 4, 7, 2]) {
        p = compose(-1, p, GENUS2.sides[(j + jv) % 8]!.pairing);
        const c = origin(p);
        if (centres.every((u) => Math.hypot(u.re - c.re, u.im - c.im) > 1e-9)) {
          centres.push(c);
          stars.push(p);
        }
      }
    }
    expect(stars.length).toBe(48);
    expect(GENUS2.neighbours.length).toBe(48);
    GENUS2.neighbours.forEach((g, i) => assertSameIsometry(g, stars[i]!, 1e-12, `octagon neighbour ${i}`));
    // every neighbour tile shares a vertex with D; none is D itself
    const vertices = [...Array(8).keys()].map((j) => {
      const phi = Math.PI / 8 + (j * Math.PI) / 4;
      return { re: 2 ** -0.25 * Math.cos(phi), im: 2 ** -0.25 * Math.sin(phi) };
    });
    for (const g of GENUS2.neighbours) {
      assertTrue(abs(origin(g)) > 0.5, 'neighbour is not D');
      const touches = vertices.some((v) => vertices.some((u) => abs({ re: apply(-1, g, v).re - u.re, im: apply(-1, g, v).im - u.im }) < 1e-9));
      assertTrue(touches, 'neighbour tile touches D at a vertex');
    }
  });

  test('the neighbour sets are closed under inverses', () => {
    for (const s of ALL) {
      for (const g of s.neighbours) {
        const gi = inverse(g);
        const best = Math.min(...s.neighbours.map((h) => isometryGap(h, gi)));
        assertTrue(best < 1e-9 * Math.max(1, abs(g.alpha) + abs(g.beta)), `${s.name}: inverse of a neighbour is a neighbour (gap ${best})`);
      }
    }
  });
});

describe.each(ALL.map((s) => [s.name, s] as const))('%s', (_name, s) => {
  const k = s.kappa;

  test('reducePoint lands in D and the recorded deck element maps back', () => {
    fc.assert(
      fc.property(farPoint(s), (z) => {
        const r = s.reducePoint(z);
        assertTrue(s.sideExcess(r.value) <= 1e-12, `reduced point ${JSON.stringify(r.value)} is beyond a side`);
        assertClose(distance(k, apply(k, inverse(r.g), r.value), z), 0, 1e-9, 'd(g⁻¹(z_red), z)');
        assertCloseC(apply(k, r.g, z), r.value, 1e-9, 'g(z) = z_red');
        assertTrue(distanceFromOrigin(k, r.value) <= distanceFromOrigin(k, z) + 1e-9, 'reduction never moves away from 0');
        assertTrue(distanceFromOrigin(k, r.value) <= s.circumradius + 1e-9, 'within the circumradius');
      }),
      RUNS,
    );
  });

  test('reducePose lands in D, keeps the pose up to the deck element, flips parity only with it', () => {
    const parities = fc.constantFrom<0 | 1>(0, 1);
    fc.assert(
      fc.property(farPoint(s), fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }), parities, (a, theta, parity) => {
        const p = poseToIsometry(k, { a, theta, parity });
        const r = s.reducePose(p);
        assertTrue(s.sideExcess(origin(r.value)) <= 1e-11, 'reduced pose position is in D');
        assertSameIsometry(compose(k, r.g, p), r.value, 1e-9, 'g·P = P_red');
        expect(r.value.parity).toBe(r.g.parity === p.parity ? 0 : 1);
        // the pose reduction moves the position exactly like the point reduction
        const rp = s.reducePoint(a);
        assertCloseC(origin(r.value), rp.value, 1e-9, 'position = reduced point');
        expect(r.g.parity).toBe(rp.g.parity);
      }),
      RUNS,
    );
  });

  test('points of D are fixed by the reduction', () => {
    fc.assert(
      fc.property(domainPoint(s), (z) => {
        const r = s.reducePoint(z);
        expect(r.steps).toBe(0);
        expect(r.value).toEqual(z);
      }),
      RUNS,
    );
  });

  test('surfaceDistance is symmetric, ≤ the chart distance in D, 0 on the diagonal, invariant under the deck', () => {
    fc.assert(
      fc.property(domainPoint(s), domainPoint(s), (z1, z2) => {
        const d12 = s.distance(z1, z2);
        assertClose(d12, s.distance(z2, z1), 1e-12, 'symmetry');
        assertTrue(d12 <= distance(k, z1, z2) + 1e-12, `surface distance ${d12} > chart distance`);
        assertClose(s.distance(z1, z1), 0, 1e-12, 'd(z, z)');
        // moving a point by a deck element does not change the surface distance
        for (const g of s.neighbours.slice(0, 8)) {
          const gz = apply(k, g, z2);
          // RP²: J maps points near 0 to near ∞; far beyond 1e100 the chart cannot carry them
          if (!(abs(gz) < 1e100) || (k < 0 && abs(gz) > 0.9999)) continue;
          assertClose(s.distance(z1, gz), d12, 1e-9, 'deck invariance');
        }
      }),
      RUNS,
    );
  });

  test('surfaceDistance agrees with the brute-force minimum over a larger ball of deck elements', () => {
    // words of length ≤ 2 in the neighbours: far more tiles than {id} ∪ N
    const ball: Isometry[] = [...s.lifts];
    for (const g of s.neighbours) for (const h of s.neighbours) ball.push(compose(k, g, h));
    fc.assert(
      fc.property(domainPoint(s), domainPoint(s), (z1, z2) => {
        const brute = Math.min(...ball.map((g) => distance(k, z1, apply(k, g, z2))).filter(Number.isFinite));
        const d = s.distanceReduced(z1, z2);
        // exact below δ₂ ≈ 2.2568 on the octagon; always on the torus and RP²
        if (k >= 0 || brute < 2.25) {
          assertClose(d, brute, 1e-10, 'surface distance vs brute force');
        } else {
          assertTrue(d >= brute - 1e-10, 'never below the true distance');
        }
      }),
      { numRuns: 100 },
    );
  });

  test('ghosts: every tile that the body disk B(c, r) enters is drawn as a ghost g·P', () => {
    fc.assert(
      fc.property(
        domainPose(s),
        fc.double({ min: 0.05, max: k < 0 ? 1.1 : 0.9, noNaN: true }),
        fc.array(fc.tuple(fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: -Math.PI, max: Math.PI, noNaN: true })), { minLength: 40, maxLength: 40 }),
        (pose, r, samples) => {
          const ghosts = s.ghosts(pose, r);
          const c = origin(pose);
          const centres = ghosts.map(origin);
          if (distanceFromOrigin(k, c) + r <= s.inradius) {
            expect(ghosts.length).toBe(0);
          }
          for (const [u, phi] of samples) {
            // a point of the body disk, in body coordinates, mapped by the pose
            const rho = tanK(k, (r * Math.sqrt(u)) / 2);
            const p = apply(k, pose, { re: rho * Math.cos(phi), im: rho * Math.sin(phi) });
            const red = s.reducePoint(p);
            if (red.steps === 0) continue;
            const needed = apply(k, red.g, c); // the ghost centre whose disk covers red.value
            if (isometryGap(red.g, IDENTITY) < 1e-9) continue;
            const hit = centres.some((q) => distance(k, q, needed) < 1e-8);
            assertTrue(hit, `no ghost at ${JSON.stringify(needed)} covering ${JSON.stringify(red.value)} (r = ${r})`);
          }
          // every ghost passes both filters and is g·P for a neighbour g
          for (const q of centres) {
            assertTrue(distanceFromOrigin(k, q) < s.circumradius + r, 'ghost within R + r');
            assertTrue(s.sideExcess(q) < sinK(k, r), 'ghost within r of D');
          }
        },
      ),
      { numRuns: 200 },
    );
  });

  test('interpolation: t = 0 and t = 1 give the snapshots (up to the surface)', () => {
    fc.assert(
      fc.property(domainPose(s), twist(2, 1), (p0, xi) => {
        const p1 = s.reducePose(compose(k, p0, exp(k, xi, 0.3))).value;
        assertTrue(gapOnSurface(s, interpolatePose(s, p0, p1, 0), p0) < 1e-12, 'P(0) = P₀');
        assertTrue(gapOnSurface(s, interpolatePose(s, p0, p1, 1), p1) < 1e-9, 'P(1) = P₁');
      }),
      RUNS,
    );
  });

  test('interpolation reproduces motion at constant (ω, v), also across edges and the RP² rim', () => {
    fc.assert(
      fc.property(domainPose(s), twist(2, 1.5), fc.double({ min: 0, max: 1, noNaN: true }), (p0, xi, t) => {
        const dt = 0.2;
        const p1 = s.reducePose(compose(k, p0, exp(k, xi, dt))).value;
        const scaled = snapshotTwist(s, p0, p1);
        assertClose(scaled.omega, xi.omega * dt, 1e-9, 'ω Δt');
        assertCloseC(scaled.v, { re: xi.v.re * dt, im: xi.v.im * dt }, 1e-9, 'v Δt');
        const got = advance(s, p0, scaled, t);
        const want = s.reducePose(compose(k, p0, exp(k, xi, t * dt))).value;
        assertTrue(gapOnSurface(s, got, want) < 1e-9, 'P(t) = reduce(P₀ exp(t Δt ξ))');
      }),
      RUNS,
    );
  });

  test('ghost set and lifts: identity first, then N in order', () => {
    expect(s.lifts.length).toBe(s.neighbours.length + 1);
    assertSameIsometry(s.lifts[0]!, IDENTITY, 0);
    s.neighbours.forEach((g, i) => expect(s.lifts[i + 1]).toBe(g));
  });
});

describe('reduction edge cases', () => {
  test('first side with the largest value wins: torus corner point crosses side 0 before side 1', () => {
    const r = TORUS.reducePoint({ re: 0.7, im: 0.7 });
    expect(r.steps).toBe(2);
    assertCloseC(r.value, { re: 0.7 - 2 * 2 ** -0.75, im: 0.7 - 2 * 2 ** -0.75 }, 1e-15);
  });

  test('RP²: |z| > 1 maps to −1/z̄ with parity 1; a rim point stays', () => {
    const r = ELLIPTIC.reducePoint({ re: 0, im: 2 });
    assertCloseC(r.value, { re: 0, im: -0.5 }, 1e-15); // −1/conj(2i) = −1/(−2i) = −i/2
    expect(r.g.parity).toBe(1);
    const rim = ELLIPTIC.reducePoint({ re: 0.6, im: 0.8 });
    expect(rim.steps).toBe(0);
  });

  test('a point whose |z|² overflows is a GeomError, not a silently unreduced point', () => {
    expect(() => ELLIPTIC.reducePoint({ re: 1e160, im: 0 })).toThrow(GeomError);
    assertCloseC(ELLIPTIC.reducePoint({ re: 1e150, im: 0 }).value, { re: -1e-150, im: 0 }, 1e-15);
  });

  test(`more than ${MAX_REDUCE_STEPS} steps is a GeomError`, () => {
    expect(() => TORUS.reducePoint({ re: 1e6, im: 0 })).toThrow(GeomError);
    expect(() => TORUS.reducePose(poseToIsometry(0, { a: { re: 0, im: -1e6 }, theta: 0, parity: 0 }))).toThrow(GeomError);
    // 10000 steps exactly is still fine: x = 10000·2s lands on 0
    const far = 10000 * 2 * 2 ** -0.75 + 0.1;
    expect(TORUS.reducePoint({ re: far, im: 0 }).steps).toBe(10000);
  });

  test('elliptic surface distance handles J(0) = ∞: d(0, 0) = 0, d(0, rim) = π/2', () => {
    assertClose(ELLIPTIC.distance({ re: 0, im: 0 }, { re: 0, im: 0 }), 0, 1e-15);
    assertClose(ELLIPTIC.distance({ re: 0, im: 0 }, { re: 1, im: 0 }), Math.PI / 2, 1e-15);
    // rim points z and −z are the same point of RP²
    assertClose(ELLIPTIC.distance({ re: 0.6, im: 0.8 }, { re: -0.6, im: -0.8 }), 0, 1e-7);
  });

  test('d_RP² = min(d, π − d)', () => {
    fc.assert(
      fc.property(poseIsometry(1, 1, fc.constant(0)).map(origin), poseIsometry(1, 1, fc.constant(0)).map(origin), (z1, z2) => {
        const a = ELLIPTIC.reducePoint(z1).value;
        const b = ELLIPTIC.reducePoint(z2).value;
        const d = distance(1, a, b);
        assertClose(ELLIPTIC.distanceReduced(a, b), Math.min(d, Math.PI - d), 1e-12);
      }),
      RUNS,
    );
  });

  test('torus distance = min over the 9 images of 2|z₁ − z₂ − 2s(m+in)|', () => {
    const t = 2 * 2 ** -0.75;
    fc.assert(
      fc.property(domainPoint(TORUS), domainPoint(TORUS), (z1, z2) => {
        let best = Infinity;
        for (const m of [-1, 0, 1]) for (const n of [-1, 0, 1]) best = Math.min(best, 2 * Math.hypot(z1.re - z2.re - t * m, z1.im - z2.im - t * n));
        assertClose(TORUS.distanceReduced(z1, z2), best, 1e-14);
      }),
      RUNS,
    );
  });

  test('interpolation between poses of different parity on an orientable surface is a GeomError', () => {
    const p0 = poseToIsometry(-1, { a: { re: 0.1, im: 0 }, theta: 0, parity: 0 });
    const p1 = poseToIsometry(-1, { a: { re: 0.1, im: 0 }, theta: 0, parity: 1 });
    expect(() => snapshotTwist(GENUS2, p0, p1)).toThrow(GeomError);
  });
});

describe('interpolation across edges (the GEOMETRY.md §5 sweep)', () => {
  test('900 snapshot pairs starting near the sides: exact twist and midpoint, many crossings', () => {
    const rnd = mulberry32(5);
    const uni = (lo: number, hi: number) => lo + (hi - lo) * rnd();
    const half = 2 ** -0.75;
    const rm = Math.sqrt(SQ2 - 1);
    let crossings = 0;
    let worst = 0;
    for (const s of ALL) {
      const k = s.kappa;
      for (let trial = 0; trial < 300; trial++) {
        let z0: Complex;
        if (k === 0) {
          z0 = { re: (rnd() < 0.5 ? -1 : 1) * half * 0.97, im: uni(-half, half) };
        } else if (k > 0) {
          const phi = uni(0, 2 * Math.PI);
          z0 = { re: 0.97 * Math.cos(phi), im: 0.97 * Math.sin(phi) };
        } else if (trial % 2 === 1) {
          const phi = Math.PI / 8 + (Math.floor(uni(0, 8)) * Math.PI) / 4;
          z0 = { re: 0.97 * 2 ** -0.25 * Math.cos(phi), im: 0.97 * 2 ** -0.25 * Math.sin(phi) };
        } else {
          const phi = (Math.floor(uni(0, 8)) * Math.PI) / 4;
          z0 = { re: 0.99 * rm * Math.cos(phi), im: 0.99 * rm * Math.sin(phi) };
        }
        const xi = { omega: uni(-2, 2), v: { re: uni(0.5, 1.5), im: uni(-0.3, 0.3) } };
        const parity = k > 0 && trial % 3 === 0 ? 1 : 0; // some RP² bodies already mirrored
        const p0 = poseToIsometry(k, { a: z0, theta: uni(0, 2 * Math.PI), parity });
        const dt = 0.2;
        const truth = (t: number) => compose(k, p0, exp(k, xi, t));
        const p1 = s.reducePose(truth(dt)).value;
        const unreduced = origin(truth(dt));
        const q1 = origin(p1);
        if (p1.parity !== p0.parity || Math.hypot(q1.re - unreduced.re, q1.im - unreduced.im) > 1e-9) {
          crossings++;
        }
        const scaled = snapshotTwist(s, p0, p1);
        worst = Math.max(
          worst,
          Math.abs(scaled.omega - xi.omega * dt),
          Math.hypot(scaled.v.re - xi.v.re * dt, scaled.v.im - xi.v.im * dt),
          gapOnSurface(s, advance(s, p0, scaled, 0.5), s.reducePose(truth(0.5 * dt)).value),
        );
      }
    }
    assertTrue(worst < 1e-12, `worst interpolation error ${worst}`);
    assertTrue(crossings > 100, `only ${crossings} of 900 snapshot pairs crossed an edge`);
  });
});
