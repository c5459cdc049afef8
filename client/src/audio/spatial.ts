/**
 * Where a sound comes from, as the ear hears it: pure functions from the bearing and distance of
 * the source seen from the listener's ship to a stereo pan and a gain. The caller measures the
 * bearing and distance in whatever geometry it plays in; nothing here knows any geometry.
 *
 * Bearing: radians in the ship's frame, 0 straight ahead, counter-clockwise positive (π/2 to
 * the left, −π/2 to the right). Distance: metric units of the simulated surface, 0 at the ship.
 */

/** Distance inside which a sound plays at full gain. */
export const REF_DISTANCE = 0.25;
/** How fast the gain falls beyond {@link REF_DISTANCE} (the inverse-distance model's rolloff). */
export const ROLLOFF = 1.5;

/** How far a bearing pans: a source abeam is not pushed fully into one ear. */
const PAN_WIDTH = 0.85;

/**
 * The stereo pan (−1 left … +1 right) of a source at `bearing`: `−sin(bearing)` scaled by the
 * pan width, so a source ahead or behind is centred and one abeam sits well to its side.
 * A non-finite bearing is centred.
 */
export function panForBearing(bearing: number): number {
  if (!Number.isFinite(bearing)) {
    return 0;
  }
  const p = -Math.sin(bearing) * PAN_WIDTH;
  // −0 → 0: a centred source is exactly centred
  return p === 0 ? 0 : Math.max(-1, Math.min(1, p));
}

/**
 * The gain (0 … 1) of a source at `distance`, by the inverse-distance model Web Audio's
 * PannerNode uses: 1 inside {@link REF_DISTANCE}, `ref / (ref + rolloff·(d − ref))` beyond.
 * A negative or NaN distance counts as 0 (the listener's own ship); +∞ is silent.
 */
export function gainForDistance(distance: number): number {
  if (Number.isNaN(distance) || distance <= REF_DISTANCE) {
    return 1;
  }
  if (distance === Infinity) {
    return 0;
  }
  return REF_DISTANCE / (REF_DISTANCE + ROLLOFF * (distance - REF_DISTANCE));
}

/** Where a sound is heard: the caller's bearing and distance. */
export interface Where {
  readonly bearing: number;
  readonly distance: number;
}

/** The listener's own ship: centred, full gain. */
export const HERE: Where = { bearing: 0, distance: 0 };

/**
 * The master gain for a volume (0 … 1, clamped) and a mute flag: the volume squared (a slider
 * that sounds even), 0 when muted.
 */
export function masterGain(volume: number, muted: boolean): number {
  if (muted || !Number.isFinite(volume)) {
    return 0;
  }
  const v = Math.max(0, Math.min(1, volume));
  return v * v;
}
