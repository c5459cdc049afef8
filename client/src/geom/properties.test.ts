// κ-generic property tests (fast-check), one body per property instantiated for every
// κ ∈ {−1, 0, 1, 0.37, −2.5}. Tolerances are explicit; failures print both values and the gap.
import fc from 'fast-check';
import { describe, expect, test } from 'vitest';
import { chartPoint, poseIsometry, twist } from './arbitraries';
import { type Complex, abs } from './complex';
import {
  bisectorReflection,
  fromKlein,
  geodesicCircle,
  halfTurn,
  midpoint,
  toKlein,
} from './constructions';
import {
  IDENTITY,
  apply,
  compose,
  determinant,
  holomorphicDerivative,
  inverse,
  pushMomentum,
  pushVelocity,
} from './isometry';
import { conformalFactor, distance, distanceFromOrigin, embed, geodesicThrough, weight } from './metric';
import { exp, expTwist, log } from './motion';
import { forward, isometryToPose, poseToIsometry, wrapAngle } from './pose';
import {
  TEST_KAPPAS,
  assertClose,
  assertCloseC,
  assertSameIsometry,
  assertTrue,
} from './test-support';
import { arcsinK, arctanK, cosK, sinK, tanK } from './trig';

const RUNS = { numRuns: 300 };
const real = (lo: number, hi: number) => fc.double({ min: lo, max: hi, noNaN: true });

describe.each(TEST_KAPPAS)('κ = %d', (k) => {
  test('κ-trig identities: cos² + κ sin² = 1, tan = sin/cos, arctan∘tan = id, arcsin∘sin = id', () => {
    // |√|κ| x| < 1.4 keeps tan away from its pole and arcsin on its principal branch
    const xmax = k === 0 ? 3 : 1.4 / Math.sqrt(Math.abs(k));
    fc.assert(
      fc.property(real(-xmax, xmax), (x) => {
        const s = sinK(k, x);
        const co = cosK(k, x);
        assertClose(co * co + k * s * s, 1, 1e-14, 'cos² + κ sin²');
        assertClose(tanK(k, x), s / co, 1e-13, 'tan = sin/cos');
        assertClose(arctanK(k, tanK(k, x)), x, 1e-13, 'arctan(tan x)');
        assertClose(arcsinK(k, s), x, 1e-12, 'arcsin(sin x)');
      }),
      RUNS,
    );
  });

  test('distance: symmetric, zero on the diagonal, d(0, z) = 2 arctan_κ|z|', () => {
    fc.assert(
      fc.property(chartPoint(k), chartPoint(k), (z1, z2) => {
        assertClose(distance(k, z1, z2), distance(k, z2, z1), 1e-14, 'symmetry');
        expect(distance(k, z1, z1)).toBe(0);
        assertClose(distance(k, { re: 0, im: 0 }, z1), distanceFromOrigin(k, z1), 1e-14, 'from 0');
        assertClose(distanceFromOrigin(k, z1), 2 * arctanK(k, abs(z1)), 1e-14, '2 arctan|z|');
      }),
      RUNS,
    );
  });

  test('isometry invariance of distance (both parities)', () => {
    fc.assert(
      fc.property(poseIsometry(k), chartPoint(k), chartPoint(k), (g, z1, z2) => {
        const d = distance(k, z1, z2);
        assertClose(distance(k, apply(k, g, z1), apply(k, g, z2)), d, 1e-10, 'd(g z1, g z2)');
      }),
      RUNS,
    );
  });

  test('triangle inequality', () => {
    fc.assert(
      fc.property(chartPoint(k), chartPoint(k), chartPoint(k), (a, b, c) => {
        const lhs = distance(k, a, c);
        const rhs = distance(k, a, b) + distance(k, b, c);
        assertTrue(lhs <= rhs + 1e-12 * Math.max(1, rhs), `d(a,c) = ${lhs} > ${rhs} = d(a,b) + d(b,c)`);
      }),
      RUNS,
    );
  });

  test('products are normalised and associative; g⁻¹·g = g·g⁻¹ = id; apply respects products', () => {
    fc.assert(
      fc.property(poseIsometry(k), poseIsometry(k), poseIsometry(k), chartPoint(k, 0.5), (g, h, f, z) => {
        const gh = compose(k, g, h);
        // |α|² + κ|β|² cancels for large elements: the bound scales with |α|² + |κ||β|²
        const size = abs(gh.alpha) ** 2 + Math.abs(k) * abs(gh.beta) ** 2;
        assertClose(determinant(k, gh), 1, 1e-15 * size, 'det(g·h)');
        assertSameIsometry(compose(k, inverse(g), g), IDENTITY, 1e-13, 'g⁻¹·g');
        assertSameIsometry(compose(k, g, inverse(g)), IDENTITY, 1e-13, 'g·g⁻¹');
        assertSameIsometry(compose(k, compose(k, g, h), f), compose(k, g, compose(k, h, f)), 1e-12, 'associativity');
        const lhs = apply(k, compose(k, g, h), z);
        const rhs = apply(k, g, apply(k, h, z));
        assertCloseC(lhs, rhs, 1e-10, '(g·h)(z) = g(h(z))');
      }),
      RUNS,
    );
  });

  test('pose ↔ isometry round trip; M(0) = a; M\'(0) = e^{iθ}(1+κ|a|²)', () => {
    fc.assert(
      fc.property(chartPoint(k), real(-Math.PI, Math.PI), (a, theta) => {
        const g = poseToIsometry(k, { a, theta, parity: 0 });
        assertClose(determinant(k, g), 1, 1e-14, 'det');
        const p = isometryToPose(g);
        assertCloseC(p.a, a, 1e-14, 'a');
        assertClose(wrapAngle(p.theta - theta), 0, 1e-14, 'θ');
        assertCloseC(apply(k, g, { re: 0, im: 0 }), a, 1e-14, 'M(0)');
        const d = holomorphicDerivative(k, g, { re: 0, im: 0 });
        const w = weight(k, a);
        assertCloseC(d, { re: Math.cos(theta) * w, im: Math.sin(theta) * w }, 1e-13, "M'(0)");
      }),
      RUNS,
    );
  });

  test('push-forwards: λ|v| and the energy |p|²w²/16 are invariant; λ(Gz)|G\'(z)| = λ(z)', () => {
    fc.assert(
      fc.property(poseIsometry(k), chartPoint(k, 0.6), chartPoint(k), (g, q, v) => {
        const q2 = apply(k, g, q);
        const v2 = pushVelocity(k, g, q, v);
        assertClose(conformalFactor(k, q2) * abs(v2), conformalFactor(k, q) * abs(v), 1e-10, 'speed');
        const w = weight(k, q);
        const p = { re: (8 * v.re) / (w * w), im: (8 * v.im) / (w * w) };
        const p2 = pushMomentum(k, g, q, p);
        const w2 = weight(k, q2);
        const e1 = (abs(p) ** 2 * w * w) / 16;
        const e2 = (abs(p2) ** 2 * w2 * w2) / 16;
        assertClose(e2, e1, 1e-9, 'energy');
        // the pushed momentum is the momentum of the pushed velocity
        assertCloseC(p2, { re: (8 * v2.re) / (w2 * w2), im: (8 * v2.im) / (w2 * w2) }, 1e-9, 'p ↔ v');
        if (g.parity === 0) {
          const lam = conformalFactor(k, q2) * abs(holomorphicDerivative(k, g, q));
          assertClose(lam, conformalFactor(k, q), 1e-10, 'λ(Gz)|G\'(z)|');
        }
      }),
      RUNS,
    );
  });

  test('exp∘log round trip for twists whose rotation half-angle is < π/2', () => {
    fc.assert(
      fc.property(twist(2, 2), real(-1.5, 1.5), (xi, t) => {
        const x = ((xi.omega ** 2 + k * abs(xi.v) ** 2) / 4) * t * t;
        fc.pre(x < (Math.PI / 2 - 0.05) ** 2);
        const back = log(k, expTwist(k, xi.omega, xi.v, t));
        assertClose(back.omega, xi.omega * t, 1e-12, 'ω t');
        assertCloseC(back.v, { re: xi.v.re * t, im: xi.v.im * t }, 1e-12, 'v t');
      }),
      RUNS,
    );
  });

  test('log∘exp: exp(log g) = ±g for every orientation-preserving g', () => {
    fc.assert(
      fc.property(poseIsometry(k, 0.9, fc.constant(0)), (g) => {
        assertSameIsometry(exp(k, log(k, g)), g, 1e-12, 'exp(log g)');
      }),
      RUNS,
    );
  });

  test('exp is a one-parameter group: exp(sξ)·exp(tξ) = exp((s+t)ξ)', () => {
    fc.assert(
      fc.property(twist(2, 2), real(-1, 1), real(-1, 1), (xi, s, t) => {
        const lhs = compose(k, exp(k, xi, s), exp(k, xi, t));
        assertSameIsometry(lhs, exp(k, xi, s + t), 1e-12, 'group law');
      }),
      RUNS,
    );
  });

  test('ω = 0 is the geodesic: exp(t(0, v))(0) = e^{i arg v} tan_κ(|v|t/2), speed |v|', () => {
    fc.assert(
      fc.property(twist(0, 2), real(0, 1.2), (xi, t) => {
        const speed = abs(xi.v);
        fc.pre(speed > 1e-6);
        const z = apply(k, exp(k, xi, t), { re: 0, im: 0 });
        const r = tanK(k, (speed * t) / 2);
        assertCloseC(z, { re: (xi.v.re / speed) * r, im: (xi.v.im / speed) * r }, 1e-13, 'position');
        assertClose(distanceFromOrigin(k, z), speed * t, 1e-12, 'distance travelled');
      }),
      RUNS,
    );
  });

  test('forward(s) moves the origin by metric distance s along the body x-axis', () => {
    fc.assert(
      fc.property(real(0, 1.5), (s) => {
        const z = apply(k, forward(k, s), { re: 0, im: 0 });
        assertClose(z.im, 0, 1e-15, 'Im');
        assertClose(distanceFromOrigin(k, z), s, 1e-13, 'distance');
      }),
      RUNS,
    );
  });

  test('midpoint: d(z₁, m) = d(m, z₂) = d(z₁, z₂)/2', () => {
    fc.assert(
      fc.property(chartPoint(k), chartPoint(k), (z1, z2) => {
        const d = distance(k, z1, z2);
        // κ > 0: away from antipodal pairs (no unique midpoint)
        fc.pre(k <= 0 || d < (0.95 * Math.PI) / Math.sqrt(k));
        const m = midpoint(k, z1, z2);
        assertClose(distance(k, z1, m), d / 2, 1e-11, 'd(z1, m)');
        assertClose(distance(k, m, z2), d / 2, 1e-11, 'd(m, z2)');
      }),
      RUNS,
    );
  });

  test('half-turn swaps 0 and a; the bisector reflection swaps them and is an isometry', () => {
    fc.assert(
      fc.property(chartPoint(k, 0.8), chartPoint(k, 0.8), chartPoint(k, 0.8), (a, z1, z2) => {
        fc.pre(abs(a) > 1e-3);
        const o = { re: 0, im: 0 };
        assertCloseC(halfTurn(k, a, o), a, 1e-13, 'H_a(0)');
        assertCloseC(halfTurn(k, a, a), o, 1e-13, 'H_a(a)');
        assertCloseC(bisectorReflection(k, a, o), a, 1e-12, 'σ_a(0)');
        assertCloseC(bisectorReflection(k, a, a), o, 1e-12, 'σ_a(a)');
        const d = distance(k, z1, z2);
        assertClose(distance(k, halfTurn(k, a, z1), halfTurn(k, a, z2)), d, 1e-10, 'H_a isometry');
        assertClose(
          distance(k, bisectorReflection(k, a, z1), bisectorReflection(k, a, z2)),
          d,
          1e-10,
          'σ_a isometry',
        );
      }),
      RUNS,
    );
  });

  test('geodesic circle: points at distance R from O lie on the chart circle; exterior flag', () => {
    const rmax = k > 0 ? (0.95 * Math.PI) / Math.sqrt(k) : 2;
    fc.assert(
      fc.property(chartPoint(k, 0.8), real(0.01, rmax), real(-Math.PI, Math.PI), (o, r, phi) => {
        const circle = geodesicCircle(k, o, r);
        fc.pre(circle !== null);
        if (circle === null) return;
        // the point at distance r from O in direction φ (as seen at O)
        const pose = poseToIsometry(k, { a: o, theta: phi, parity: 0 });
        const z = apply(k, pose, { re: tanK(k, r / 2), im: 0 });
        fc.pre(Number.isFinite(z.re) && abs(z) < 1e6);
        assertClose(distance(k, z, o), r, 1e-10, 'd(z, O)');
        const rho = Math.hypot(z.re - circle.center.re, z.im - circle.center.im);
        assertClose(rho, circle.radius, 1e-9, '|z − c|');
        // O is inside the geodesic disk: inside the chart circle unless the disk is the exterior
        const inside = Math.hypot(o.re - circle.center.re, o.im - circle.center.im) < circle.radius;
        expect(inside).toBe(!circle.exterior);
        if (k <= 0) expect(circle.exterior).toBe(false);
      }),
      RUNS,
    );
  });

  test('Klein coordinate: inverse round trip; geodesics are straight lines', () => {
    fc.assert(
      fc.property(poseIsometry(k, 0.5, fc.constant(0)), real(-1, 1), real(-1, 1), real(-1, 1), (p, s1, s2, s3) => {
        // three points on the geodesic through p(0) along its heading
        const zs: Complex[] = [s1, s2, s3].map((s) => apply(k, compose(k, p, forward(k, s)), { re: 0, im: 0 }));
        const ks = zs.map((z) => toKlein(k, z));
        fc.pre(ks.every((q) => Number.isFinite(q.re) && abs(q) < 1e3));
        // the Klein coordinate is projective: for κ > 0, z and its antipode −1/(κz̄) share k, and
        // fromKlein returns the one in the hemisphere |z|² κ < 1
        zs.forEach((z, i) => {
          if (k <= 0 || k * (z.re * z.re + z.im * z.im) < 0.99) {
            assertCloseC(fromKlein(k, ks[i]!), z, 1e-12, 'fromKlein(toKlein z)');
          }
        });
        const [a, b, c] = ks as [Complex, Complex, Complex];
        const cross = (b.re - a.re) * (c.im - a.im) - (b.im - a.im) * (c.re - a.re);
        const scale = Math.max(1, abs(a), abs(b), abs(c)) ** 2;
        assertClose(cross / scale, 0, 1e-11, 'collinearity of Klein points');
      }),
      RUNS,
    );
  });

  test('lines: n = X(p₁) × X(p₂) vanishes on both points; X lies on the model', () => {
    fc.assert(
      fc.property(chartPoint(k), chartPoint(k), (p1, p2) => {
        const x = embed(k, p1);
        assertClose(x[0] * x[0] + k * (x[1] * x[1] + x[2] * x[2]), 1, 1e-13, 'X₀² + κ(X₁² + X₂²)');
        const n = geodesicThrough(k, p1, p2);
        fc.pre(n !== null && distance(k, p1, p2) > 1e-3);
        if (n === null) return;
        const y = embed(k, p2);
        assertClose(n[0] * x[0] + n[1] * x[1] + n[2] * x[2], 0, 1e-12, 'n·X(p₁)');
        assertClose(n[0] * y[0] + n[1] * y[1] + n[2] * y[2], 0, 1e-12, 'n·X(p₂)');
      }),
      RUNS,
    );
  });
});
