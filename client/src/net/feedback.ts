/**
 * Feedback events: what the server's game events (SPEC §4.5: spawn, destroy, split, death, score,
 * wave, and the round events) mean to the screen and the speakers, translated by `NetMatchView` (match-view.ts) with
 * what the client knows at the event tick: who (slot and roster name), what (entity kind, rock
 * size) and where (the entity's pose at the event tick, from its track's references: the
 * interpolated/predicted pose in the *simulated* surface's chart, reduced, before any view
 * mapping).
 *
 * - {@link FeedbackEvent}: one event, a reused record (the queue's pool).
 * - {@link FeedbackQueue}: a fixed ring of records; events are held until the display tick
 *   reaches them (an explosion appears when the rock is drawn gone), then drained into the
 *   caller's array. No allocation after construction. The view's own ship is drawn ahead of
 *   the others (predicted at the client time), so its explosion and its player's death go to a
 *   second queue released at once: they show when the ship vanishes.
 *
 * Kinds: `explode` (a rock or ship was hit: ship and rock `destroy` events, a rock's `split`),
 * `death` (a player lost a ship: the killer's slot, or a rock), `score`, `wave`, `spawn` (a ship
 * or rock entered; bullets are `shot`), and the rounds: `roundEnded` (why, the winner, the
 * results phase's length), one `standing` per player after it (rank, slot, the round's
 * statistics), `roundStarted`. A bullet's `destroy` (it hit something or expired: the
 * wire does not say which) is not an event here.
 *
 * A `score` carries the pose of what was hit for the points (the rock or ship destroyed just before
 * it), when the view located it.
 *
 * `spawn` and `shot` carry no pose (`hasPose` false): the server sends an interval's events just
 * before its snapshot, so the new entity has no reference yet when its event is translated.
 *
 * `acrossEdge` of a death: whether the killing bullet's straight path from its spawn to the hit
 * left the fundamental domain (crossed a glued side) — known only when the client saw the
 * bullet's Spawn event and holds a reference of it; null otherwise (a rock, a ship collision, a
 * bullet fired and landed between two snapshots, or one fired before this client joined).
 */

import { type MutIsometry, copyIsometry, newIsometry } from '../geom/isometry';
import type { EntityKind, RoundEndReason, RoundStats } from 'kappa-proto';

/** What a feedback event is. */
export type FeedbackKind = 'explode' | 'death' | 'score' | 'wave' | 'spawn' | 'shot' | 'roundStarted' | 'roundEnded' | 'standing';

/** One feedback event (a reused record: copy what you keep). */
export interface FeedbackEvent {
  /** The server tick of the event. */
  tick: number;
  kind: FeedbackKind;
  /** The entity (explode, spawn, shot; death: the ship), −1 if none. */
  id: number;
  /** explode, spawn, shot: the entity's kind; death: 'ship'; else null. */
  entityKind: EntityKind | null;
  /** Rocks: 0 small, 1 medium, 2 large; else −1. */
  size: number;
  /** The player concerned (a ship's or bullet's owner, the victim of a death, the scorer), −1 if none. */
  slot: number;
  /** That player's roster name ('' if none). */
  name: string;
  /** death: the killer's slot, −1 for a rock. */
  bySlot: number;
  /** death: the killer's roster name ('' for a rock). */
  byName: string;
  /** death: whether the killing shot crossed a glued side; null when unknown (see the module doc). */
  acrossEdge: boolean | null;
  /** score: the player's new total. */
  score: number;
  /** score: the points this event added (the total minus the last known total; 0 if unknown). */
  points: number;
  /** wave: its number. */
  wave: number;
  /** Whether `pose` holds the entity's pose at the event tick (score: where the points were won). */
  hasPose: boolean;
  /** The pose at the event tick (sim chart, reduced): `pose(0)` the position. */
  readonly pose: MutIsometry;
  /** death, standing: whether the player is this viewer's own. */
  mine: boolean;
  /** roundStarted, roundEnded, standing: the round number; else 0. */
  round: number;
  /** standing: the place, from 1; else 0. */
  rank: number;
  /** roundEnded: why (the winner is `slot`/`name`, −1/'' for none); else null. */
  reason: RoundEndReason | null;
  /** roundEnded: ticks from the event until the next round starts. */
  nextInTicks: number;
  /** standing: the player's statistics for the round (an immutable decoded record); else null. */
  stats: RoundStats | null;
}

export function newFeedbackEvent(): FeedbackEvent {
  return {
    tick: 0,
    kind: 'wave',
    id: -1,
    entityKind: null,
    size: -1,
    slot: -1,
    name: '',
    bySlot: -1,
    byName: '',
    acrossEdge: null,
    score: 0,
    points: 0,
    wave: 0,
    hasPose: false,
    pose: newIsometry(),
    mine: false,
    round: 0,
    rank: 0,
    reason: null,
    nextInTicks: 0,
    stats: null,
  };
}

/** Reset `e` to a blank event of `kind` at `tick`. */
export function resetFeedbackEvent(e: FeedbackEvent, kind: FeedbackKind, tick: number): FeedbackEvent {
  e.tick = tick;
  e.kind = kind;
  e.id = -1;
  e.entityKind = null;
  e.size = -1;
  e.slot = -1;
  e.name = '';
  e.bySlot = -1;
  e.byName = '';
  e.acrossEdge = null;
  e.score = 0;
  e.points = 0;
  e.wave = 0;
  e.hasPose = false;
  e.mine = false;
  e.round = 0;
  e.rank = 0;
  e.reason = null;
  e.nextInTicks = 0;
  e.stats = null;
  return e;
}

/** Copy every field of `src` into `dst`. */
export function copyFeedbackEvent(dst: FeedbackEvent, src: FeedbackEvent): FeedbackEvent {
  dst.tick = src.tick;
  dst.kind = src.kind;
  dst.id = src.id;
  dst.entityKind = src.entityKind;
  dst.size = src.size;
  dst.slot = src.slot;
  dst.name = src.name;
  dst.bySlot = src.bySlot;
  dst.byName = src.byName;
  dst.acrossEdge = src.acrossEdge;
  dst.score = src.score;
  dst.points = src.points;
  dst.wave = src.wave;
  dst.hasPose = src.hasPose;
  copyIsometry(dst.pose, src.pose);
  dst.mine = src.mine;
  dst.round = src.round;
  dst.rank = src.rank;
  dst.reason = src.reason;
  dst.nextInTicks = src.nextInTicks;
  dst.stats = src.stats;
  return dst;
}

/** Events held at most (a full ring drops the oldest). */
export const FEEDBACK_CAPACITY = 256;

/** A fixed ring of feedback events, released in tick order once the display reaches them. */
export class FeedbackQueue {
  private readonly ring: FeedbackEvent[];
  private head = 0;
  private size = 0;
  /** Events dropped because the ring was full (the oldest go first). */
  dropped = 0;

  constructor(readonly capacity: number = FEEDBACK_CAPACITY) {
    this.ring = Array.from({ length: capacity }, newFeedbackEvent);
  }

  /** Events waiting. */
  get length(): number {
    return this.size;
  }

  /** A record to fill for a new event at the back (the oldest is dropped when full). */
  push(kind: FeedbackKind, tick: number): FeedbackEvent {
    if (this.size === this.capacity) {
      this.head = (this.head + 1) % this.capacity;
      this.size--;
      this.dropped++;
    }
    const e = this.ring[(this.head + this.size) % this.capacity] as FeedbackEvent;
    this.size++;
    return resetFeedbackEvent(e, kind, tick);
  }

  /**
   * Move the events with `tick ≤ upTo` (in arrival order; the server sends them in tick order)
   * into `out` from index `start` on, reusing its records (grown with fresh ones as needed);
   * returns the new end of `out`'s filled part.
   */
  drain(upTo: number, out: FeedbackEvent[], start = 0): number {
    let n = start;
    while (this.size > 0) {
      const e = this.ring[this.head] as FeedbackEvent;
      if (!(e.tick <= upTo)) break;
      let o = out[n];
      if (o === undefined) {
        o = newFeedbackEvent();
        out[n] = o;
      }
      copyFeedbackEvent(o, e);
      n++;
      this.head = (this.head + 1) % this.capacity;
      this.size--;
    }
    return n;
  }

  clear(): void {
    this.head = 0;
    this.size = 0;
  }
}
