/**
 * `ReplaySource` over the WASM engine (`make wasm`, `make replay-vectors`): the client's own
 * session and view draw the replay at the tick shown; play, speed, pause, step and seek move
 * that tick as they say.
 */

import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import type { ViewEntity } from '../net/view';
import { loadEngine } from './engine';
import { DELAY_TICKS, ReplaySource } from './source';

const ROOT = resolve(__dirname, '../../..');

function need(path: string, make: string): Uint8Array {
  if (!existsSync(path)) throw new Error(`${path} is missing: run \`make ${make}\` first`);
  return readFileSync(path);
}

async function source(surface: string): Promise<ReplaySource> {
  const m = await loadEngine(need(resolve(ROOT, 'client/public/kappa-replay.wasm'), 'wasm'));
  return new ReplaySource(m.open(need(resolve(ROOT, `target/replay-vectors/${surface}.kreplay`), 'replay-vectors')));
}

describe('ReplaySource', () => {
  it('draws the match through the live pipeline at the tick shown', async () => {
    const s = await source('genus2');
    expect(s.view.surface).toBe('genus2');
    s.seek(600);
    s.update(0);
    expect(s.tick).toBe(600);
    expect(s.engineTick).toBe(600 + DELAY_TICKS);
    const out: ViewEntity[] = [];
    const n = s.view.entities(12345, out);
    expect(n).toBeGreaterThan(3);
    expect(s.view.live).toBe(true);
    expect(s.view.displayTick).toBeCloseTo(600, 6);
    expect(s.view.players().length).toBe(4);
  });

  it('plays at its speed, pauses, steps one tick and stops at the end', async () => {
    const s = await source('torus');
    s.seek(0);
    s.setSpeed(4);
    s.play();
    // one real second at 4× in frames of 100 ms: 240 ticks
    for (let ms = 1000; ms <= 2000; ms += 100) s.update(ms);
    expect(s.tick).toBeCloseTo(240, 6);
    s.pause();
    s.update(5000);
    expect(s.tick).toBeCloseTo(240, 6);
    s.stepTick();
    expect(s.tick).toBeCloseTo(241, 6);
    s.seek(s.ticks - 10);
    s.setSpeed(8);
    s.play();
    s.update(0);
    s.update(200);
    s.update(400);
    expect(s.tick).toBe(s.ticks);
    expect(s.playing).toBe(false);
    expect(s.engineTick).toBe(s.ticks);
  });

  it('a seek anywhere re-simulates from a checkpoint and gives the straight run hash', async () => {
    const a = await source('elliptic');
    const b = await source('elliptic');
    a.seek(2000);
    b.replay.seek(0);
    b.replay.run(2000 + DELAY_TICKS);
    expect(a.hash()).toBe(b.hash());
  });
});
