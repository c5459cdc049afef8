/**
 * Whom the follow camera follows: the viewer's own ship; without one (out of lives, respawning,
 * or a spectator), the watched slot's ship when it flies, else the first ship. The watched slot
 * cycles over the ships flying ({@link nextWatched}, the app's watch key).
 */

/** What {@link followedIndex} reads of a frame's entities. */
export interface FollowCandidate {
  readonly kind: string;
  readonly slot: number;
}

/**
 * The index among the first `n` of `entities` of the ship to follow: `mySlot`'s, else `watch`'s,
 * else the first ship; −1 without ships.
 */
export function followedIndex(entities: readonly FollowCandidate[], n: number, mySlot: number | null, watch: number): number {
  let first = -1;
  let watched = -1;
  for (let i = 0; i < n; i++) {
    const e = entities[i];
    if (e === undefined || e.kind !== 'ship') continue;
    if (mySlot !== null && e.slot === mySlot) return i;
    if (first < 0) first = i;
    if (watched < 0 && e.slot === watch) watched = i;
  }
  return watched >= 0 ? watched : first;
}

/** The slot to watch after `current`: the next of `flying` (any order) in slot order, wrapping; −1 if none. */
export function nextWatched(current: number, flying: readonly number[]): number {
  let next = -1;
  let lowest = -1;
  for (const s of flying) {
    if (lowest < 0 || s < lowest) lowest = s;
    if (s > current && (next < 0 || s < next)) next = s;
  }
  return next >= 0 ? next : lowest;
}
