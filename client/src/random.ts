/**
 * The client's one seeded PRNG: mulberry32, uniform doubles in [0, 1) from a 32-bit seed.
 * Deterministic and platform-independent (integer ops only), for what must look random yet
 * replay the same: the demo match's bots and rocks (`render/demo.ts`) and the tests' sweeps.
 * Not for anything secret (rejoin tokens come from the server).
 */

/**
 * A mulberry32 generator seeded with `seed` (taken mod 2³²).
 * Example: `const rnd = mulberry32(7); rnd() // 0.0117…`
 */
export function mulberry32(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
