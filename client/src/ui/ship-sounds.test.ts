// The own ship's sounds from its buttons (ui/ship-sounds.ts): fire at the press and then at the
// simulation's cooldown while held, thrust while held, nothing while the ship cannot act.

import { describe, expect, it } from 'vitest';
import { FIRE_COOLDOWN_TICKS, TICKS_PER_SECOND } from '../content.generated';
import { FIRE, LEFT, THRUST } from './input';
import { FIRE_INTERVAL_MS, LocalShipSounds } from './ship-sounds';

class Recorder {
  shots = 0;
  thrust: boolean[] = [];
  fire(): void {
    this.shots += 1;
  }
  setThrust(on: boolean): void {
    this.thrust.push(on);
  }
}

const FRAME = 1000 / 60;

describe('LocalShipSounds', () => {
  it('fires at the cadence of the simulation while fire is held', () => {
    expect(FIRE_INTERVAL_MS).toBeCloseTo((1000 * FIRE_COOLDOWN_TICKS) / TICKS_PER_SECOND, 12);
    const r = new Recorder();
    const s = new LocalShipSounds(r);
    // one second of 60 fps frames with fire held: the sim fires at ticks 0, 12, 24, 36, 48
    for (let i = 0; i < 60; i++) {
      s.update(i * FRAME, FIRE, true);
    }
    expect(r.shots).toBe(Math.ceil(TICKS_PER_SECOND / FIRE_COOLDOWN_TICKS));
  });

  it('plays the first shot on the press and none again before the cooldown', () => {
    const r = new Recorder();
    const s = new LocalShipSounds(r);
    expect(s.update(1000, FIRE, true)).toBe(1);
    expect(s.update(1016, 0, true)).toBe(0);
    expect(s.update(1050, FIRE, true)).toBe(0); // re-pressed inside the cooldown
    expect(s.update(1000 + FIRE_INTERVAL_MS, FIRE, true)).toBe(1);
    expect(s.update(5000, LEFT | FIRE, true)).toBe(1); // after a long pause: at once
    expect(r.shots).toBe(3);
  });

  it('does not catch up on frames missed during a long stall', () => {
    const r = new Recorder();
    const s = new LocalShipSounds(r);
    s.update(0, FIRE, true);
    s.update(2000, FIRE, true); // a frame 2 s late plays one shot, not ten
    s.update(2000 + FRAME, FIRE, true);
    expect(r.shots).toBe(2);
  });

  it('holds the thrust loop while thrust is held and the ship can act', () => {
    const r = new Recorder();
    const s = new LocalShipSounds(r);
    s.update(0, THRUST, true);
    s.update(16, THRUST | LEFT, true);
    s.update(33, LEFT, true);
    s.update(50, THRUST, true);
    s.update(66, THRUST, false); // the ship died
    expect(r.thrust).toEqual([true, false, true, false]);
  });

  it('plays nothing while the ship cannot act', () => {
    const r = new Recorder();
    const s = new LocalShipSounds(r);
    for (let i = 0; i < 30; i++) {
      s.update(i * FRAME, FIRE | THRUST, false);
    }
    expect(r.shots).toBe(0);
    expect(r.thrust).toEqual([]);
    expect(s.update(30 * FRAME, FIRE, true)).toBe(1); // and fires as soon as it can
  });
});
