/**
 * fast-check generators for the kernel's property tests (test-only module). Chart points are
 * drawn uniformly by area in a disk: for κ < 0 inside `frac` of the chart radius `1/√−κ`, for
 * κ ≥ 0 of radius 3.
 */

import fc from 'fast-check';
import type { Complex } from './complex';
import type { Isometry, Parity } from './isometry';
import type { Twist } from './motion';
import { poseToIsometry } from './pose';

const unit = fc.double({ min: 0, max: 1, noNaN: true });
const angle = fc.double({ min: -Math.PI, max: Math.PI, noNaN: true });

/** The radius of the disk the chart points are drawn from. */
export function chartDiskRadius(kappa: number, frac = 0.9): number {
  return kappa < 0 ? frac / Math.sqrt(-kappa) : 3;
}

export function chartPoint(kappa: number, frac = 0.9): fc.Arbitrary<Complex> {
  const rmax = chartDiskRadius(kappa, frac);
  return fc.tuple(unit, angle).map(([u, phi]) => {
    const r = rmax * Math.sqrt(u);
    return { re: r * Math.cos(phi), im: r * Math.sin(phi) };
  });
}

export const parity: fc.Arbitrary<Parity> = fc.constantFrom<Parity>(0, 1);

/** A pose isometry with position from `chartPoint`, any heading, the given parities. */
export function poseIsometry(
  kappa: number,
  frac = 0.9,
  parities: fc.Arbitrary<Parity> = parity,
): fc.Arbitrary<Isometry> {
  return fc
    .tuple(chartPoint(kappa, frac), angle, parities)
    .map(([a, theta, p]) => poseToIsometry(kappa, { a, theta, parity: p }));
}

/** A twist with `|ω| ≤ wmax` and `|v| ≤ vmax`. */
export function twist(wmax: number, vmax: number): fc.Arbitrary<Twist> {
  return fc
    .tuple(fc.double({ min: -wmax, max: wmax, noNaN: true }), unit, angle)
    .map(([omega, u, phi]) => ({
      omega,
      v: { re: vmax * u * Math.cos(phi), im: vmax * u * Math.sin(phi) },
    }));
}
