// The seeded PRNG: its sequence is pinned (the demo match and the test sweeps depend on it), it
// depends on the seed only, and it stays in [0, 1).

import { describe, expect, it } from 'vitest';
import { mulberry32 } from './random';

describe('mulberry32', () => {
  it('gives the pinned mulberry32 sequence', () => {
    const r = mulberry32(7);
    expect([r(), r(), r()]).toEqual([0.011704753153026104, 0.06195825757458806, 0.97690763277933]);
    expect(mulberry32(0)()).toBe(0.26642920868471265);
  });

  it('replays the same sequence for the same seed, taken mod 2^32', () => {
    const a = mulberry32(123);
    const b = mulberry32(123 + 2 ** 32);
    for (let i = 0; i < 100; i++) expect(a()).toBe(b());
  });

  it('stays in [0, 1) and spreads over it', () => {
    const r = mulberry32(1);
    let low = 0;
    for (let i = 0; i < 10000; i++) {
      const x = r();
      expect(x >= 0 && x < 1).toBe(true);
      if (x < 0.5) low++;
    }
    expect(low).toBeGreaterThan(4800);
    expect(low).toBeLessThan(5200);
  });
});
