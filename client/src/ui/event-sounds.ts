/**
 * The match's events as sound: each feedback event (`net/feedback.ts`, as the HUD shows it) plays
 * its sound from where it happened, heard from the listener's own ship.
 * - `whereFrom`: bearing and distance of an event pose seen from the own ship, on the surface
 *   (the nearest image of the event, so a blast just across a glued edge is heard close by and
 *   from that side; on RP² a mirrored own ship hears left and right swapped, as it sees them).
 *   All of it is the kernel's: nearest lift, inverse and product, distance from the origin.
 * - `EventSounds`: which sound an event plays (a round's end: `roundOver`). The own ship's fire and thrust come from its
 *   buttons (`ship-sounds.ts`), not from here: events arrive one display delay late.
 */

import type { MutComplex } from '../geom/complex';
import { type Isometry, type MutIsometry, composeInto, inverseInto, newIsometry, positionInto } from '../geom/isometry';
import { distanceFromOrigin } from '../geom/metric';
import type { Surface } from '../geom/surface';
import type { Where } from '../audio/spatial';
import type { FeedbackEvent } from '../net/feedback';

/** Where an event sounds from when there is no own ship to hear it from: centred, full gain. */
const NO_LISTENER: Where = { bearing: 0, distance: 0 };

/** Scratch records for {@link whereFrom} (one per caller, reused). */
export interface WhereScratch {
  readonly lift: MutIsometry;
  readonly inv: MutIsometry;
  readonly rel: MutIsometry;
  readonly w: MutComplex;
}

export function newWhereScratch(): WhereScratch {
  return { lift: newIsometry(), inv: newIsometry(), rel: newIsometry(), w: { re: 0, im: 0 } };
}

/**
 * The bearing (radians, 0 straight ahead, counter-clockwise positive: a source on the ship's
 * left has bearing +π/2) and metric distance of the event pose `at`, heard from the pose `own`.
 */
export function whereFrom(s: Surface, own: Isometry | null, at: Isometry, t: WhereScratch): Where {
  if (own === null) return NO_LISTENER;
  const target = s.nearestLiftInto(own, at, t.lift, true) ? t.lift : at;
  composeInto(s.kappa, inverseInto(own, t.inv), target, t.rel);
  const w = positionInto(t.rel, t.w);
  if (!Number.isFinite(w.re) || !Number.isFinite(w.im)) return NO_LISTENER;
  return { bearing: Math.atan2(w.im, w.re), distance: distanceFromOrigin(s.kappa, w) };
}

/** What the event sounds drive (the sound engine in the app, a recorder in the tests). */
export interface EventSoundSink {
  rockDestroyed(size: number, where: Where): unknown;
  shipExploded(where: Where): unknown;
  waveStarted(): unknown;
  roundOver(): unknown;
}

export class EventSounds {
  private readonly scratch = newWhereScratch();

  constructor(private readonly sink: EventSoundSink) {}

  /** Play the sound of one event; `own` is the listener's ship pose (null: none alive). */
  play(e: FeedbackEvent, s: Surface, own: Isometry | null): void {
    if (e.kind === 'wave') {
      this.sink.waveStarted();
      return;
    }
    if (e.kind === 'roundEnded') {
      this.sink.roundOver();
      return;
    }
    // a ship's death comes with its explosion (kind 'explode', entity 'ship'): one sound for both
    if (e.kind !== 'explode' || !e.hasPose) return;
    const where = whereFrom(s, own, e.pose, this.scratch);
    if (e.entityKind === 'rock') {
      this.sink.rockDestroyed(e.size, where);
    } else if (e.entityKind === 'ship') {
      this.sink.shipExploded(where);
    }
  }
}
