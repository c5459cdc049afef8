/**
 * The two clocks of a session (clock.ts): the server clock leans to the earliest observations
 * (only an early packet proves how far the server is), the arrival clock follows their mean
 * (`ARRIVAL_GAIN` both ways), so that the usual lateness of handling a table is behind the drawn
 * tick rather than out of the margin for loss.
 */

import { describe, expect, it } from 'vitest';
import { ARRIVAL_GAIN, ServerClock } from './clock';

const TICK_MS = 1000 / 60;

function lcg(seed: number): () => number {
  let x = seed >>> 0;
  return () => {
    x = (Math.imul(x, 1664525) + 1013904223) >>> 0;
    return x / 2 ** 32;
  };
}

/** Tables every 2 ticks for 20 s, each handled `50 + U(0, 33)` ms after its tick; the clock's lag behind the earliest arrival at the end, ms. */
function lagBehindEarliest(clock: ServerClock): number {
  const r = lcg(9);
  for (let tick = 0; tick < 1200; tick += 2) {
    const now = tick * TICK_MS + 50 + 33 * r();
    clock.observe(tick, now, 0);
  }
  const end = 1200 * TICK_MS;
  // The earliest arrival is 50 ms after the tick: the server's tick less 3 ticks.
  return (end / TICK_MS - 50 / TICK_MS - clock.estimate(end)) * TICK_MS;
}

describe('server and arrival clocks', () => {
  it('the server clock reads near the earliest arrivals', () => {
    // Measured over seeds: 4–9 ms.
    expect(lagBehindEarliest(new ServerClock(TICK_MS))).toBeLessThan(10);
  });

  it('the arrival clock reads their mean: about half of the 33 ms spread later', () => {
    // The mean of U(0, 33) is 16.5 ms; measured over seeds 15.5–18 ms.
    const lag = lagBehindEarliest(new ServerClock(TICK_MS, ARRIVAL_GAIN, ARRIVAL_GAIN));
    expect(lag).toBeGreaterThan(13);
    expect(lag).toBeLessThan(21);
  });
});
