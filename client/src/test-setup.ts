// Vitest setup: fast-check runs from a fixed seed, so that `npm test` is deterministic (CI gives
// the same verdict on every run). Explore other inputs with FC_SEED=<integer> or FC_SEED=random;
// a failure prints its seed and shrink path for replay.
import fc from 'fast-check';

const DEFAULT_SEED = 20251213;
const env = process.env['FC_SEED'];
if (env !== 'random') {
  const seed = env === undefined ? DEFAULT_SEED : Number.parseInt(env, 10);
  if (!Number.isSafeInteger(seed)) {
    throw new Error(`FC_SEED must be an integer or "random", got ${JSON.stringify(env)}`);
  }
  fc.configureGlobal({ seed });
}
