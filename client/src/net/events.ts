/**
 * The translation of the server's game events (SPEC §4.5) into feedback events (feedback.ts),
 * for `NetMatchView`. The view supplies what it knows through {@link TrackLookup} (poses of its
 * tracks at a tick, roster names, a bullet's path); this module holds the per-match memory the
 * translation needs: the spawn tick of each bullet still flying (for `acrossEdge`); a score's
 * `points` are its total minus the slot's total before it (the newest snapshot's, which precedes
 * this message's events, or the previous score event of the same message).
 *
 * One server `Events` message (one snapshot interval) is translated in order:
 * - `spawn`: ships and rocks → `spawn`; bullets → `shot` (and their spawn tick is kept);
 * - `destroy` of a ship or a rock → `explode` at its pose (a rock's `split`, which follows its
 *   `destroy`, adds nothing: one explosion); of a bullet → remembered as the last bullet of that
 *   owner to land in this message (a bullet's hit comes just before the ship it killed,
 *   `world.rs`); every destroyed id is forgotten at the end of the message;
 * - `death` → `death`, with the killer (a slot, or 0xFF: a rock) and, for a kill by a bullet of
 *   this message whose path the view can follow, whether it crossed a glued side;
 * - `score` → `score` with the points added, at the pose of the rock or ship whose destroy came
 *   last before it in the message (the sim awards the points right after destroying what was hit:
 *   `world/resolve.rs`), so a pop-up shows where they were won; `wave` → `wave`;
 * - `roundEnded` → `roundEnded` (reason, winner's slot and name, ticks to the next round),
 *   `standing` → `standing` (rank, slot, name, statistics), `roundStarted` → `roundStarted`;
 *   the destroys just before a `roundStarted` (the new round clearing the field) explode nothing.
 */

import { ROUND_NO_WINNER, type Events } from 'kappa-proto';
import type { MutComplex } from '../geom/complex';
import { type Isometry, type MutIsometry, composeInto, copyIsometry, newIsometry, positionInto } from '../geom/isometry';
import { expInto } from '../geom/motion';
import { REDUCE_TOLERANCE } from '../geom/surface';
import type { Predictor } from './predict';
import type { FeedbackEvent, FeedbackQueue } from './feedback';
import type { RefBody } from './reference';

/** The `by` of a death caused by a rock (SPEC §4.5). */
export const KILLED_BY_ROCK = 0xff;

/** Bullets whose spawn tick is kept at most (older ones are forgotten first). */
const MAX_BULLETS_REMEMBERED = 1024;

/** What the translator asks of the match view. */
export interface TrackLookup {
  /** The pose of entity `id` at tick `t` into `out` and its reference's body, or null if unknown. */
  locate(id: number, t: number, out: MutIsometry): RefBody | null;
  /**
   * Whether bullet `id`'s straight path from tick `from` to tick `to` leaves the fundamental
   * domain (crosses a glued side); null if the view holds no reference of it.
   */
  crossed(id: number, from: number, to: number): boolean | null;
  /** The roster name of `slot` ('' if unknown). */
  nameOf(slot: number): string;
  /** The score of `slot` in the newest snapshot (before this message's events), null if unknown. */
  scoreOf(slot: number): number | null;
  /** This viewer's slot, null for a spectator. */
  mySlot(): number | null;
}

export class EventTranslator {
  private readonly bulletSpawn = new Map<number, number>();
  private readonly scratch: MutIsometry = newIsometry();
  /** Per slot: the last score total of the message being translated. */
  private readonly lastScore = new Map<number, number>();
  /** Per slot: the last bullet of that owner destroyed in the message being translated. */
  private readonly landed = new Map<number, number>();
  /** The ids destroyed in the message being translated. */
  private readonly destroyed: number[] = [];
  /** The pose of the last rock or ship destroyed in the message being translated, if located. */
  private readonly hit: MutIsometry = newIsometry();
  private hitValid = false;
  /** Between a roundEnded and the next roundStarted: the results phase. */
  private inResults = false;

  /** Forget everything (another match). */
  reset(): void {
    this.bulletSpawn.clear();
    this.lastScore.clear();
    this.landed.clear();
    this.inResults = false;
  }

  /**
   * Translate one Events message into `queue`; the explosion of this viewer's own ship and its
   * player's death into `ownQueue` (the own ship is drawn ahead of the display tick).
   */
  translate(e: Events, view: TrackLookup, queue: FeedbackQueue, ownQueue: FeedbackQueue = queue): void {
    const t = e.tick;
    this.landed.clear();
    this.lastScore.clear();
    this.destroyed.length = 0;
    this.hitValid = false;
    // A new round clears the field just before its roundStarted (world/rounds.rs): those
    // destroys remove, they do not explode; nor does anything in the results phase (nothing
    // collides then), which also covers a clearing split over two messages.
    const cleared = e.events.findIndex((ev) => ev.kind === 'roundStarted');
    for (let i = 0; i < e.events.length; i++) {
      const ev = e.events[i] as Events['events'][number];
      switch (ev.kind) {
        case 'spawn': {
          if (ev.entityKind === 'bullet') this.rememberBullet(ev.id, t);
          const f = queue.push(ev.entityKind === 'bullet' ? 'shot' : 'spawn', t);
          f.id = ev.id;
          f.entityKind = ev.entityKind;
          this.place(f, ev.id, view);
          break;
        }
        case 'split':
          // the parent's own `destroy` came first and made the explosion
          break;
        case 'destroy': {
          this.destroyed.push(ev.id);
          const body = view.locate(ev.id, t, this.scratch);
          if (body === null) break;
          if (body.kind === 'bullet') {
            this.landed.set(body.owner, ev.id);
            break;
          }
          copyIsometry(this.hit, this.scratch);
          this.hitValid = true;
          if (this.inResults || i < cleared) break;
          const own = body.kind === 'ship' && body.slot === view.mySlot();
          const f = (own ? ownQueue : queue).push('explode', t);
          f.id = ev.id;
          this.place(f, ev.id, view);
          break;
        }
        case 'death': {
          const f = (view.mySlot() === ev.slot ? ownQueue : queue).push('death', t);
          f.entityKind = 'ship';
          f.slot = ev.slot;
          f.name = view.nameOf(ev.slot);
          f.mine = view.mySlot() === ev.slot;
          if (ev.by !== KILLED_BY_ROCK) {
            f.bySlot = ev.by;
            f.byName = view.nameOf(ev.by);
            const bullet = this.landed.get(ev.by);
            const spawn = bullet === undefined ? undefined : this.bulletSpawn.get(bullet);
            if (bullet !== undefined && spawn !== undefined) {
              f.acrossEdge = view.crossed(bullet, spawn, t);
            }
          }
          break;
        }
        case 'score': {
          const f = queue.push('score', t);
          f.slot = ev.slot;
          f.name = view.nameOf(ev.slot);
          f.score = ev.score;
          const before = this.lastScore.get(ev.slot) ?? view.scoreOf(ev.slot);
          f.points = before === null ? 0 : ev.score - before;
          this.lastScore.set(ev.slot, ev.score);
          if (this.hitValid) {
            copyIsometry(f.pose, this.hit);
            f.hasPose = true;
          }
          break;
        }
        case 'wave': {
          const f = queue.push('wave', t);
          f.wave = ev.number;
          break;
        }
        case 'roundStarted': {
          this.inResults = false;
          const f = queue.push('roundStarted', t);
          f.round = ev.round;
          break;
        }
        case 'roundEnded': {
          this.inResults = true;
          const f = queue.push('roundEnded', t);
          f.round = ev.round;
          f.reason = ev.reason;
          f.nextInTicks = ev.nextInTicks;
          if (ev.winner !== ROUND_NO_WINNER) {
            f.slot = ev.winner;
            f.name = view.nameOf(ev.winner);
            f.mine = view.mySlot() === ev.winner;
          }
          break;
        }
        case 'standing': {
          const f = queue.push('standing', t);
          f.round = ev.round;
          f.rank = ev.rank;
          f.slot = ev.slot;
          f.name = view.nameOf(ev.slot);
          f.mine = view.mySlot() === ev.slot;
          f.stats = ev.stats;
          break;
        }
      }
    }
    for (const id of this.destroyed) this.bulletSpawn.delete(id);
  }

  private rememberBullet(id: number, tick: number): void {
    if (this.bulletSpawn.size >= MAX_BULLETS_REMEMBERED) {
      const oldest = this.bulletSpawn.keys().next();
      if (oldest.done !== true) this.bulletSpawn.delete(oldest.value);
    }
    this.bulletSpawn.set(id, tick);
  }

  /** Fill the who/what/where of `f` from entity `id`'s track at `f.tick`. */
  private place(f: FeedbackEvent, id: number, view: TrackLookup): void {
    const body = view.locate(id, f.tick, f.pose);
    if (body === null) return;
    f.hasPose = true;
    f.entityKind = body.kind;
    switch (body.kind) {
      case 'ship':
        f.slot = body.slot;
        break;
      case 'rock':
        f.size = body.size;
        break;
      case 'bullet':
        f.slot = body.owner;
        break;
    }
    if (f.slot >= 0) f.name = view.nameOf(f.slot);
  }
}

const pathPoint: MutComplex = { re: 0, im: 0 };

/**
 * Whether the straight path `pose·exp(k·tick·(0, speed))`, k = `from` … `to` ticks (relative to
 * the pose's tick; negative goes back along it), leaves the fundamental domain D at some tick: a
 * body moving on a geodesic of the universal cover leaves D exactly when it crosses a glued side.
 * `scratch` is overwritten.
 */
export function pathLeavesDomain(p: Predictor, pose: Isometry, speed: number, from: number, to: number, scratch: MutIsometry): boolean {
  for (let k = from; k <= to; k++) {
    expInto(p.kappa, 0, speed, 0, k * p.constants.tick, scratch);
    composeInto(p.kappa, pose, scratch, scratch);
    if (!(p.surface.sideExcess(positionInto(scratch, pathPoint)) <= REDUCE_TOLERANCE)) return true;
  }
  return false;
}
