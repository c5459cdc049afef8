/**
 * Bit-exactness across engines: the WASM engine (`make wasm`) re-runs the three replays of
 * `make replay-vectors` (bot matches on every surface recorded by the native kappa-sim) and its
 * state hash equals the native re-run's at every second and at the end; seeking anywhere gives
 * the same hashes; the messages a spectator gets decode with the client's codec.
 */

import { readFileSync, existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { decodeServerMsg } from 'kappa-proto';
import { describe, expect, it } from 'vitest';
import { type ReplayModule, loadEngine } from './engine';

const ROOT = resolve(__dirname, '../../..');
const WASM = resolve(ROOT, 'client/public/kappa-replay.wasm');
const VECTORS = resolve(ROOT, 'target/replay-vectors/hashes.jsonl');

interface Vector {
  readonly file: string;
  readonly surface: string;
  readonly ticks: number;
  readonly final: string;
  readonly hashes: readonly (readonly [number, string])[];
}

function need(path: string, make: string): Uint8Array {
  if (!existsSync(path)) {
    throw new Error(`${path} is missing: run \`make ${make}\` first`);
  }
  return readFileSync(path);
}

async function engine(): Promise<ReplayModule> {
  return loadEngine(need(WASM, 'wasm'));
}

function vectors(): Vector[] {
  const text = new TextDecoder().decode(need(VECTORS, 'replay-vectors'));
  return text
    .split('\n')
    .filter((l) => l.trim() !== '')
    .map((l) => JSON.parse(l) as Vector);
}

describe('the WASM replay engine', () => {
  it('gives the native hashes at every recorded second of all three surfaces', async () => {
    const m = await engine();
    const vs = vectors();
    expect(vs.map((v) => v.surface).sort()).toEqual(['elliptic', 'genus2', 'torus']);
    let checks = 0;
    for (const v of vs) {
      const r = m.open(need(resolve(ROOT, v.file), 'replay-vectors'));
      expect(r.ticks).toBe(v.ticks);
      expect(r.info.surface).toBe(v.surface);
      // the bots' names, recorded with their joins (`kappa-sim run` names them `bot N`)
      expect(r.names.map((n) => [n.tick, n.slot, n.name])).toEqual([0, 1, 2, 3].map((i) => [0, i, `bot ${i + 1}`]));
      // the file's own recorded hashes (one a second and the end), checked by the WASM scan
      expect(r.info.checks).toBe(v.ticks / 60 + 1);
      expect(r.info.firstMismatch).toBeNull();
      let mismatches = 0;
      for (const [tick, hash] of v.hashes) {
        r.run(tick - r.tick);
        expect(r.tick).toBe(tick);
        if (r.hash() !== hash) mismatches++;
        checks++;
      }
      r.run(v.ticks);
      expect(r.hash()).toBe(v.final);
      expect(mismatches).toBe(0);
      // seeks, backwards and forwards
      for (const [tick, hash] of [...v.hashes].reverse().filter((_, i) => i % 7 === 0)) {
        expect(r.seek(tick)).toBe(tick);
        expect(r.hash()).toBe(hash);
      }
      r.close();
    }
    expect(checks).toBeGreaterThanOrEqual(3 * 60);
  });

  it('queues a Welcome, a roster and a keyframe, then events, rosters and snapshots a spectator decodes', async () => {
    const m = await engine();
    const v = vectors()[0];
    if (v === undefined) throw new Error('no vectors');
    const r = m.open(need(resolve(ROOT, v.file), 'replay-vectors'));
    const first = r.messages().map((b) => decodeServerMsg(b).type);
    expect(first).toEqual(['Welcome', 'Roster', 'Snapshot']);
    r.step(120);
    const types = r.messages().map((b) => decodeServerMsg(b).type);
    expect(types.filter((t) => t === 'Snapshot').length).toBe(60);
    expect(new Set(types)).toEqual(new Set(['Snapshot', 'Events', 'Roster']));
    expect(r.info.markers.some((mk) => mk.kind === 'wave')).toBe(true);
    expect(r.info.checkpointTicks).toBe(300);
    r.close();
  });

  it('refuses bytes that are no replay, with the reason', async () => {
    const m = await engine();
    expect(() => m.open(new TextEncoder().encode('hello'))).toThrow(/not a kappa-sim replay/);
  });
});
