/**
 * The local player's own sounds from their buttons, before any server event says so: fire when
 * the fire button goes down and the ship can fire, then again every fire cooldown while it is
 * held (the simulation repeats a held fire at `FIRE_COOLDOWN_TICKS`); the thrust loop while the
 * thrust button is held and the ship is alive. Pure timing on wall-clock milliseconds: the sink
 * is the sound engine in the app and a recorder in the tests.
 */

import { FIRE_COOLDOWN_TICKS, TICKS_PER_SECOND } from '../content.generated';
import { FIRE, THRUST } from './input';

/** Milliseconds between two shots of a held fire button. */
export const FIRE_INTERVAL_MS = (1000 * FIRE_COOLDOWN_TICKS) / TICKS_PER_SECOND;

/** What the local sounds drive. */
export interface LocalSoundSink {
  fire(): unknown;
  setThrust(on: boolean): void;
}

export class LocalShipSounds {
  /** When the ship may fire next (ms); −∞: now. */
  private nextShot = -Infinity;
  private thrust = false;

  constructor(private readonly sink: LocalSoundSink) {}

  /**
   * One frame: the buttons held now and whether the own ship is there to act (alive, in a
   * match, playing). Returns the number of shots played this frame (0 or 1).
   */
  update(nowMs: number, buttons: number, canAct: boolean): number {
    const thrust = canAct && (buttons & THRUST) !== 0;
    if (thrust !== this.thrust) {
      this.thrust = thrust;
      this.sink.setThrust(thrust);
    }
    if (!canAct || (buttons & FIRE) === 0) {
      // a shot leaves at the next press once the cooldown since the last one has run out
      return 0;
    }
    if (nowMs < this.nextShot) {
      return 0;
    }
    // keep the cadence of a held button: the next shot one interval after this one's due time
    // (or after now, if frames were missed by more than an interval)
    const due = Number.isFinite(this.nextShot) && nowMs - this.nextShot < FIRE_INTERVAL_MS ? this.nextShot : nowMs;
    this.nextShot = due + FIRE_INTERVAL_MS;
    this.sink.fire();
    return 1;
  }
}
