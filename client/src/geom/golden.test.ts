// Golden values of GEOMETRY.md §9 (40-digit mpmath references, quoted to 15 digits), the RP²
// re-entry example of §7.2 and the octagon reduction golden of §7.3. VI1/VImid are Rust-only.
import { describe, expect, test } from 'vitest';
import { type Complex, complex } from './complex';
import { geodesicCircle, midpoint, midpointFromOrigin } from './constructions';
import { compose, inverse, isometry, apply } from './isometry';
import { distance } from './metric';
import { expTwist, log } from './motion';
import { isometryToPose, poseToIsometry } from './pose';
import { ELLIPTIC, GENUS2 } from './surface';
import { assertRel, assertRelC, assertSameIsometry } from './test-support';

const EPS = 1e-13;
const c = complex;

describe('§9 distance d(0.3+0.2i, −0.1+0.5i)', () => {
  test.each([
    [-1, 1.17715314696803],
    [0, 1],
    [1, 0.864754319393041],
  ])('κ = %d', (k, want) => {
    assertRel(distance(k, c(0.3, 0.2), c(-0.1, 0.5)), want, EPS, `d at κ=${k}`);
  });
});

describe('§9 pose(0.2+0.1i, 0.5)·pose(−0.3+0.4i, −1.2)', () => {
  test.each([
    [-1, c(-0.241315001359735, 0.352998343914904), -0.886495316578209],
    [0, c(-0.255044984008793, 0.307205363174888), -0.7],
    [1, c(-0.259897534644786, 0.26591749245396), -0.537884701087277],
  ])('κ = %d', (k, a, theta) => {
    const p1 = poseToIsometry(k, { a: c(0.2, 0.1), theta: 0.5, parity: 0 });
    const p2 = poseToIsometry(k, { a: c(-0.3, 0.4), theta: -1.2, parity: 0 });
    const p = isometryToPose(compose(k, p1, p2));
    assertRelC(p.a, a, EPS, `a at κ=${k}`);
    assertRel(p.theta, theta, EPS, `θ at κ=${k}`);
    expect(p.parity).toBe(0);
  });
});

describe('§9 exp(2ξ), ω = 0.7, v = 1.3+0.2i, and its log', () => {
  test.each([
    [-1, c(1.68677420732793, 0.853905421307863), c(1.58582435385746, 0.243972977516532)],
    [0, c(0.764842187284488, 0.644217687237691), c(1.19640427629857, 0.184062196353626)],
    [1, c(0.0807418963615767, 0.468275331741091), c(0.86965418751917, 0.133792951926026)],
  ])('κ = %d', (k, alpha, beta) => {
    const g = expTwist(k, 0.7, c(1.3, 0.2), 2);
    assertRelC(g.alpha, alpha, EPS, `α at κ=${k}`);
    assertRelC(g.beta, beta, EPS, `β at κ=${k}`);
    const xi = log(k, g);
    assertRel(xi.omega, 1.4, EPS, `log ω at κ=${k}`);
    assertRelC(xi.v, c(2.6, 0.4), EPS, `log v at κ=${k}`);
  });
});

describe('§9 circle O = 0.4+0.1i, R = 0.5', () => {
  test.each([
    [-1, c(0.379879754084861, 0.0949699385212153), 0.205376814874706],
    [1, c(0.430855362670976, 0.107713840667744), 0.302098481551973],
  ])('κ = %d', (k, centre, radius) => {
    const circle = geodesicCircle(k, c(0.4, 0.1), 0.5);
    expect(circle).not.toBeNull();
    if (circle === null) return;
    assertRelC(circle.center, centre, EPS, `centre at κ=${k}`);
    assertRel(circle.radius, radius, EPS, `radius at κ=${k}`);
    expect(circle.exterior).toBe(false);
  });
});

describe('§9 mid(0, 0.5+0.5i)', () => {
  test.each([
    [-1, 0.292893218813452],
    [1, 0.224744871391589],
  ])('κ = %d', (k, m) => {
    const want: Complex = c(m, m);
    assertRelC(midpointFromOrigin(k, c(0.5, 0.5)), want, EPS, `mid(0,a) at κ=${k}`);
    assertRelC(midpoint(k, c(0, 0), c(0.5, 0.5)), want, EPS, `mid(z1,z2) at κ=${k}`);
  });
});

describe('§7 surface goldens', () => {
  test('RP²: pose (1.02, θ=0) re-enters at the antipode moving inward, mirrored', () => {
    const p = poseToIsometry(1, { a: c(1.02, 0), theta: 0, parity: 0 });
    const r = ELLIPTIC.reducePose(p);
    const q = isometryToPose(r.value);
    assertRelC(q.a, c(-1 / 1.02, 0), EPS, 'a');
    expect(q.a.re).toBeCloseTo(-0.980392, 6);
    expect(Math.abs(q.theta)).toBeLessThanOrEqual(EPS);
    expect(q.parity).toBe(1);
    expect(r.steps).toBe(1);
    // explicit form of §7.2: (α, β, ε) ← (β, −α, ¬ε)
    assertSameIsometry(r.value, isometry(p.beta.re, p.beta.im, -p.alpha.re, -p.alpha.im, 1), EPS);
  });

  test('octagon: 0.9+0.3i → 0.158776069481374+0.476328208444111i via j = 0, 3, 6', () => {
    const r = GENUS2.reducePoint(c(0.9, 0.3));
    assertRelC(r.value, c(0.158776069481374, 0.476328208444111), EPS, 'reduced point');
    expect(r.steps).toBe(3);
    const s = GENUS2.sides;
    const gInv = (j: number) => inverse(s[j]!.pairing);
    const want = compose(-1, gInv(6), compose(-1, gInv(3), gInv(0)));
    assertSameIsometry(r.g, want, 1e-12, 'deck element g₆⁻¹g₃⁻¹g₀⁻¹');
    assertRelC(apply(-1, inverse(r.g), r.value), c(0.9, 0.3), 1e-12, 'g⁻¹(z_red) = z');
  });
});
