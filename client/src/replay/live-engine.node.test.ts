/**
 * The WASM engine's live-log ABI (`make wasm`): `openLive` takes live-log bytes (the shared
 * vector of live-log.test.ts, whose keys and hashes are made up, so the re-run cannot verify
 * it) and `extend` takes the log again; bytes that are no live log, or that do not extend the
 * open one, are refused with the reason and leave the engine as it was. The real match, re-run
 * and verified, is kappa-replay-wasm's tests/live.rs (native) and tests/e2e/rewind.spec.mts
 * (Chromium). Also where a rewind opens (rewind.ts).
 */

import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { loadEngine } from './engine';
import { REWIND_TICKS, rewindTarget } from './rewind';

const ROOT = resolve(__dirname, '../../..');
const WASM = resolve(ROOT, 'client/public/kappa-replay.wasm');
const VECTOR = resolve(ROOT, 'shared-proto/vectors/livelog.bin');

async function module(): Promise<Awaited<ReturnType<typeof loadEngine>>> {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run \`make wasm\` first`);
  return loadEngine(readFileSync(WASM));
}

describe('the engine on a live log', () => {
  it('opens the shared vector as a live log, extends it, and refuses what is not one', async () => {
    const m = await module();
    const bytes = new Uint8Array(readFileSync(VECTOR));
    const r = m.openLive(bytes);
    expect(r.info.live).toBe(true);
    expect(r.ticks).toBe(130);
    expect(r.info.surface).toBe('genus2');
    // made-up keys: the first wave's key is missing, so the re-run cannot be verified
    expect(r.info.firstMismatch).not.toBeNull();
    expect(r.extend(bytes)).toBe(130);
    expect(() => r.extend(bytes.subarray(0, 40))).toThrow(/live log/);
    expect(r.ticks).toBe(130);
    expect(r.seek(60)).toBeLessThanOrEqual(130);
    r.close();
    expect(() => m.openLive(new TextEncoder().encode('KSREPLAY but not'))).toThrow(/not a live log/);
  });
});

describe('rewindTarget', () => {
  it('goes back from the tick shown, within what the log covers', () => {
    expect(rewindTarget(1000, 1200, REWIND_TICKS)).toBe(400);
    expect(rewindTarget(1000, 900, REWIND_TICKS)).toBe(300);
    expect(rewindTarget(1000, 900, 0)).toBe(900);
    expect(rewindTarget(300, 900, REWIND_TICKS)).toBe(0);
  });
});
