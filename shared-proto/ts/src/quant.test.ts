import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { HEADING_STEPS, Q, VEL_STEP } from './consts.generated';
import {
  applyHeadingResidual,
  dequantizePose,
  dequantizeShipVelocity,
  dequantizeSpeed,
  headingResidual,
  quantizeCoordinate,
  quantizeHeading,
  quantizePose,
  quantizeShipVelocity,
  quantizeSpeed,
} from './quant';

const wrap = (t: number): number => t - 2 * Math.PI * Math.round(t / (2 * Math.PI));

describe('quantization (SPEC §6), same values as the Rust tests', () => {
  it('exact values', () => {
    const r = 0.5;
    expect(quantizeCoordinate(0.5, r)).toBe(Q);
    expect(quantizeCoordinate(-0.5, r)).toBe(-Q);
    expect(quantizeCoordinate(2, r)).toBe(Q);
    expect(quantizeCoordinate(Number.NaN, r)).toBe(0);
    expect(quantizeCoordinate(-1e-9, r)).toBe(0);
    expect(Object.is(quantizeCoordinate(-1e-9, r), 0)).toBe(true);
    expect(quantizeHeading(0)).toBe(0);
    expect(quantizeHeading(Math.PI)).toBe(1024);
    expect(quantizeHeading(-Math.PI)).toBe(1024);
    expect(quantizeHeading(-Math.PI / 1024)).toBe(2047);
    expect(quantizeHeading(2 * Math.PI)).toBe(0);
    expect(quantizeHeading(Number.POSITIVE_INFINITY)).toBe(0);
    expect(quantizeHeading((0.5 * 2 * Math.PI) / 2048)).toBe(1);
    expect(quantizeHeading((-0.5 * 2 * Math.PI) / 2048)).toBe(2047);
    expect(quantizeSpeed(8)).toBe(16383);
    expect(quantizeSpeed(-1)).toBe(0);
    expect(quantizeSpeed(1)).toBe(2048);
    expect(quantizeShipVelocity([100, -100])).toEqual([32767, -32768]);
    expect(quantizeShipVelocity([0.25, -0.25])).toEqual([512, -512]);
    expect([headingResidual(0, 2047), headingResidual(2047, 0), headingResidual(1024, 0), headingResidual(1023, 0)]).toEqual([
      1, -1, -1024, 1023,
    ]);
    expect([applyHeadingResidual(2047, 1), applyHeadingResidual(0, -1024)]).toEqual([0, 1024]);
  });

  it('round trips within half a step', () => {
    fc.assert(
      fc.property(
        fc.double({ min: -1, max: 1, noNaN: true }),
        fc.double({ min: -1, max: 1, noNaN: true }),
        fc.double({ min: -20, max: 20, noNaN: true }),
        fc.constantFrom<0 | 1>(0, 1),
        fc.constantFrom(0.840896415253715, 1, 0.8408964152537145),
        (x, y, theta, parity, rho) => {
          const p = quantizePose([x * rho, y * rho], theta, parity, rho);
          expect(Math.abs(p.qx) <= Q && Math.abs(p.qy) <= Q && p.h >= 0 && p.h < HEADING_STEPS).toBe(true);
          const d = dequantizePose(p, rho);
          const half = ((0.5 * rho) / Q) * (1 + 1e-9);
          expect(Math.abs(d.a[0] - x * rho)).toBeLessThanOrEqual(half);
          expect(Math.abs(d.a[1] - y * rho)).toBeLessThanOrEqual(half);
          expect(Math.abs(wrap(d.theta - theta))).toBeLessThanOrEqual((Math.PI / HEADING_STEPS) * (1 + 1e-9) + 1e-12);
          expect(d.parity).toBe(parity);
          expect(quantizePose(d.a, d.theta, d.parity, rho)).toEqual(p);
        },
      ),
    );
    fc.assert(
      fc.property(
        fc.double({ min: -15.9, max: 15.9, noNaN: true }),
        fc.double({ min: 0, max: 7.99, noNaN: true }),
        (u, s) => {
          const [qx] = quantizeShipVelocity([u, 0]);
          const [ux] = dequantizeShipVelocity(qx, 0);
          expect(Math.abs(ux - u)).toBeLessThanOrEqual(VEL_STEP / 2);
          const qs = quantizeSpeed(s);
          expect(Math.abs(dequantizeSpeed(qs) - s)).toBeLessThanOrEqual(VEL_STEP / 2);
        },
      ),
    );
    fc.assert(
      fc.property(fc.integer({ min: 0, max: 2047 }), fc.integer({ min: 0, max: 2047 }), (h, ph) => {
        const d = headingResidual(h, ph);
        expect(d >= -1024 && d <= 1023).toBe(true);
        expect(applyHeadingResidual(ph, d)).toBe(h);
      }),
    );
  });
});
