// The sound-parameter table (audio/sounds.ts): every sound playable by the graph builder's rules
// (positive times, glides an exponential ramp can follow, peaks in (0, 1]), and the families
// ordered as the ear expects (a bigger rock: longer and deeper).

import { describe, expect, it } from 'vitest';
import { type Layer, SOUNDS, SOUND_NAMES, type SoundName, rockSound, soundDuration } from './sounds';

function lowest(layers: readonly Layer[]): number {
  let f = Infinity;
  for (const l of layers) {
    f = Math.min(f, ...(l.source === 'noise' ? l.filter.cutoff : l.pitch));
  }
  return f;
}

describe('the sound table', () => {
  it('names the eight sounds of the game', () => {
    expect([...SOUND_NAMES].sort()).toEqual(['fire', 'rockLarge', 'rockMedium', 'rockSmall', 'roundOver', 'shipExplosion', 'thrust', 'waveStarted']);
  });

  it('has layers the graph can build', () => {
    for (const name of SOUND_NAMES) {
      const spec = SOUNDS[name];
      expect(spec.layers.length, name).toBeGreaterThan(0);
      let peaks = 0;
      for (const l of spec.layers) {
        expect(l.at, name).toBeGreaterThanOrEqual(0);
        expect(l.attack, name).toBeGreaterThan(0);
        expect(l.decay, name).toBeGreaterThan(0);
        expect(l.peak, name).toBeGreaterThan(0);
        expect(l.peak, name).toBeLessThanOrEqual(1);
        peaks += l.peak;
        const glides = [...(l.source === 'noise' ? [] : [l.pitch]), ...(l.filter === null ? [] : [l.filter.cutoff])];
        for (const g of glides) {
          for (const hz of g) {
            // exponential ramps need positive values; keep within hearing and below Nyquist at 22.05 kHz
            expect(hz, name).toBeGreaterThanOrEqual(20);
            expect(hz, name).toBeLessThanOrEqual(11000);
          }
        }
        if (l.filter !== null) {
          expect(l.filter.q, name).toBeGreaterThan(0);
        }
      }
      // layers sum without clipping the master at full volume
      expect(peaks, name).toBeLessThanOrEqual(1.6);
    }
  });

  it('loops only the thrust; one-shots end within two seconds', () => {
    for (const name of SOUND_NAMES) {
      expect(SOUNDS[name].loop, name).toBe(name === 'thrust');
      const d = soundDuration(SOUNDS[name]);
      expect(d, name).toBeGreaterThan(0);
      expect(d, name).toBeLessThanOrEqual(2);
    }
    expect(soundDuration(SOUNDS.fire)).toBeLessThan(0.2); // a shot every 0.2 s does not pile up
  });

  it('makes a bigger rock longer and deeper, and a ship explosion longer than any rock', () => {
    const rocks: SoundName[] = ['rockSmall', 'rockMedium', 'rockLarge'];
    const d = rocks.map((r) => soundDuration(SOUNDS[r]));
    const f = rocks.map((r) => lowest(SOUNDS[r].layers));
    expect(d[0]!).toBeLessThan(d[1]!);
    expect(d[1]!).toBeLessThan(d[2]!);
    expect(f[0]!).toBeGreaterThan(f[1]!);
    expect(f[1]!).toBeGreaterThan(f[2]!);
    expect(d[2]!).toBeLessThan(soundDuration(SOUNDS.shipExplosion));
  });

  it('maps a rock size to its sound', () => {
    expect(rockSound(0)).toBe('rockSmall');
    expect(rockSound(1)).toBe('rockMedium');
    expect(rockSound(2)).toBe('rockLarge');
  });
});
