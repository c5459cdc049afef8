// The sound engine before any audio context exists (audio/engine.ts): every call is a safe
// no-op, volume and mute are kept for when the context comes. The graph itself is tested in a
// real browser (tests/e2e/feedback.spec.mts renders it offline).

import { describe, expect, it } from 'vitest';
import { SoundEngine } from './engine';

describe('SoundEngine without a context', () => {
  it('plays nothing before unlock and keeps the volume and mute', () => {
    const e = new SoundEngine({ volume: 0.5, muted: false, createContext: () => null });
    expect(e.running).toBe(false);
    expect(e.fire()).toBe(false);
    expect(e.rockDestroyed(2, { bearing: 1, distance: 0.5 })).toBe(false);
    e.setThrust(true);
    expect(e.thrusting).toBe(false);
    expect(e.gain).toBe(0.25);
    e.setMuted(true);
    expect(e.gain).toBe(0);
    e.setMuted(false);
    e.setVolume(3);
    expect(e.volume).toBe(1);
    e.setVolume(Number.NaN);
    expect(e.volume).toBe(0);
    expect(e.played).toBe(0);
  });

  it('stays silent when the context cannot be made', () => {
    let calls = 0;
    const e = new SoundEngine({
      volume: 1,
      muted: false,
      createContext: () => {
        calls += 1;
        throw new Error('no audio device');
      },
    });
    expect(() => e.unlock()).not.toThrow();
    expect(calls).toBe(1);
    expect(e.running).toBe(false);
    expect(e.waveStarted()).toBe(false);
    expect(e.voices).toBe(0);
  });
});
