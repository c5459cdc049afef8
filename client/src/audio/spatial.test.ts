// Panning by bearing, attenuation by distance and the master gain (audio/spatial.ts).

import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { REF_DISTANCE, gainForDistance, masterGain, panForBearing } from './spatial';

describe('panForBearing', () => {
  it('centres a source ahead or behind and puts one abeam to its side', () => {
    expect(panForBearing(0)).toBe(0);
    expect(Math.abs(panForBearing(Math.PI))).toBeLessThan(1e-12);
    expect(panForBearing(Math.PI / 2)).toBeCloseTo(-0.85, 12); // to the left
    expect(panForBearing(-Math.PI / 2)).toBeCloseTo(0.85, 12); // to the right
    expect(panForBearing(-Math.PI / 4)).toBeGreaterThan(0);
    expect(panForBearing(3 * Math.PI / 4)).toBeLessThan(0); // behind, to the left
  });

  it('centres a non-finite bearing', () => {
    expect(panForBearing(Number.NaN)).toBe(0);
    expect(panForBearing(Infinity)).toBe(0);
  });

  it('stays in [−1, 1], mirrors with the bearing and repeats every turn', () => {
    fc.assert(
      fc.property(fc.double({ min: -50, max: 50, noNaN: true }), (b) => {
        const p = panForBearing(b);
        expect(Math.abs(p)).toBeLessThanOrEqual(1);
        expect(panForBearing(-b)).toBeCloseTo(-p, 12);
        expect(panForBearing(b + 2 * Math.PI)).toBeCloseTo(p, 9);
      }),
    );
  });
});

describe('gainForDistance', () => {
  it('is full inside the reference distance and falls off beyond it', () => {
    expect(gainForDistance(0)).toBe(1);
    expect(gainForDistance(REF_DISTANCE)).toBe(1);
    expect(gainForDistance(1)).toBeCloseTo(REF_DISTANCE / (REF_DISTANCE + 1.5 * (1 - REF_DISTANCE)), 12);
    expect(gainForDistance(3)).toBeLessThan(0.1);
    expect(gainForDistance(Infinity)).toBe(0);
    expect(gainForDistance(Number.NaN)).toBe(1);
    expect(gainForDistance(-1)).toBe(1);
  });

  it('never grows with distance and stays in (0, 1] for finite distances', () => {
    fc.assert(
      fc.property(fc.double({ min: 0, max: 1e6, noNaN: true }), fc.double({ min: 0, max: 1e6, noNaN: true }), (a, b) => {
        const [near, far] = a <= b ? [a, b] : [b, a];
        expect(gainForDistance(far)).toBeLessThanOrEqual(gainForDistance(near));
        expect(gainForDistance(far)).toBeGreaterThan(0);
        expect(gainForDistance(near)).toBeLessThanOrEqual(1);
      }),
    );
  });
});

describe('masterGain', () => {
  it('is the volume squared, 0 when muted, clamped to [0, 1]', () => {
    expect(masterGain(1, false)).toBe(1);
    expect(masterGain(0.5, false)).toBe(0.25);
    expect(masterGain(0.5, true)).toBe(0);
    expect(masterGain(1, true)).toBe(0);
    expect(masterGain(2, false)).toBe(1);
    expect(masterGain(-1, false)).toBe(0);
    expect(masterGain(Number.NaN, false)).toBe(0);
  });
});
