/**
 * `NetMatchView`: the `MatchView` the renderer reads (view.ts), fed by a `Session`.
 *
 * - Remote entities are drawn at `displayTick = arrival time − delay` (the session's arrival
 *   clock: the tick tables arrive with now, so the path's one-way delay never eats the margin
 *   that `delay` keeps for loss and jitter) from their references:
 *   each entity keeps the references it had, each taking over at its anchor (or when it
 *   arrived, if later); a new one is blended in over `blendMs` from the old one's prediction
 *   with `P_old(t)·exp(w·log(P_old(t)⁻¹·P_new(t)'))`, P_new lifted to the image nearest P_old
 *   (`Surface.nearestLift`), w a smoothstep, so no jump is visible, across glued sides too.
 * - The own ship is predicted at the client time (server time + input lead) from the newest
 *   own-ship reference by re-simulating the inputs sent since that table (client-side
 *   prediction). When a new table moves the prediction, the difference to what was drawn is
 *   kept as a body-frame twist and decayed (time constant `correctionMs`), so nothing snaps.
 *
 * Per frame, `entities` evaluates into pooled objects with the kernel's allocation-free forms
 * (`src/geom`: `interpolateInto`, `nearestLiftInto`, `reducePoseInPlace`): no allocation.
 *
 * Game events become feedback events (events.ts, feedback.ts) located with the tracks' poses at
 * the event tick, held until the display tick reaches them: `drainFeedback`.
 */

import { BUTTON_THRUST, SHIP_FLAG_INVULNERABLE, dequantizeSpeed } from 'kappa-proto';
import { defaultDelayTicks } from './delay';
import type { Events, Roster, Welcome } from 'kappa-proto';
import { type ShipState, copyShipState, newShipState } from '../geom/integrate';
import { advanceInto, interpolateInto, relativeTwistInto, smoothstep } from '../geom/interpolate';
import { type Isometry, type MutIsometry, copyIsometry, newIsometry } from '../geom/isometry';
import { type MutTwist, newTwist } from '../geom/motion';
import { type FeedbackEvent, FeedbackQueue } from './feedback';
import { type HeldCount, HeldFrames } from './held';
import { EventTranslator, type TrackLookup, pathLeavesDomain } from './events';
import type { SurfaceName } from '../geom/surface';
import type { Predictor } from './predict';
import type { Reference } from './reference';
import type { Session } from './session';
import type { Table } from './table';
import type { EntityKindName, MatchView, ViewConnection, ViewEntity, ViewPlayer } from './view';

export interface MatchViewOptions {
  /** Remote entities are drawn this many ticks behind the arrival clock (`Session.arrivalTime`). Default: `defaultDelayTicks` (a player's 3 snapshot intervals, at most 100 ms; a spectator's 2 intervals more). */
  readonly delayTicks?: number;
  /** A new reference is blended in over this long, ms. Example: 100. */
  readonly blendMs?: number;
  /** Time constant of the own-ship correction decay, ms. Example: 120. */
  readonly correctionMs?: number;
  /** A correction larger than this (metric units, or 1 rad) snaps instead. Example: 0.5. */
  readonly snapDistance?: number;
}

/** Own-ship prediction steps at most this many ticks past its table (a stalled stream). */
const MAX_OWN_STEPS = 600;
/** Snapshots older than this mean the view is no longer live, ms. */
const LIVE_TIMEOUT_MS = 1000;

interface Entry {
  readonly ref: Reference;
  /** The tick from which this reference is drawn (its blend starts). */
  readonly start: number;
  /** The dequantized pose at the anchor. */
  readonly pose0: MutIsometry;
  /** Rocks and bullets: units/s. */
  readonly speed: number;
  /** Ships: the integrator state at `cacheTick`, and the unreduced state one tick later. */
  readonly cache: ShipState | null;
  cacheTick: number;
  readonly next: ShipState | null;
  nextValid: boolean;
}

interface Track {
  readonly id: number;
  readonly kind: EntityKindName;
  readonly entries: Entry[];
  /** The first reference seen (kept when `entries` are pruned: a bullet's path). */
  readonly first: Entry;
  /** The tick from which the entity is gone (Infinity while present). */
  gone: number;
}

interface Own {
  readonly id: number;
  readonly ref: Reference;
  /** The table tick the base state is for. */
  tick: number;
  /** The predicted state at `tick` (the authoritative reference's prediction). */
  readonly base: ShipState;
}

function sameRef(a: Reference, b: Reference): boolean {
  if (a.anchor !== b.anchor) return false;
  const p = a.pose;
  const q = b.pose;
  if (p.qx !== q.qx || p.qy !== q.qy || p.h !== q.h || p.parity !== q.parity) return false;
  const x = a.body;
  const y = b.body;
  switch (x.kind) {
    case 'ship':
      return (
        y.kind === 'ship' &&
        x.slot === y.slot &&
        x.flags === y.flags &&
        x.buttons === y.buttons &&
        x.ux === y.ux &&
        x.uy === y.uy
      );
    case 'rock':
      return y.kind === 'rock' && x.size === y.size && x.speed === y.speed;
    case 'bullet':
      return y.kind === 'bullet' && x.owner === y.owner && x.speed === y.speed;
  }
}

function newViewEntity(pose: Isometry): ViewEntity {
  return { id: 0, kind: 'rock', pose, radius: 0, slot: -1, size: 0, invulnerable: false, thrusting: false };
}

/** The match as the renderer sees it, fed by a session. */
export class NetMatchView implements MatchView {
  private readonly session: Session;
  private readonly options: MatchViewOptions;
  private predictor: Predictor | null = null;
  private welcome: Welcome | null = null;
  private roster: Roster | null = null;
  private table: Table | null = null;
  private readonly tracks = new Map<number, Track>();
  private own: Own | null = null;
  private delay = 6;
  private readonly held = new HeldFrames();
  private blendTicks = 6;

  private lastDisplayTick = Number.NaN;
  private lastFrameMs = Number.NaN;
  private lastTableMs = Number.NaN;
  private playersCache: ViewPlayer[] = [];
  private playersDirty = true;
  private shapesValue: readonly (readonly (readonly [number, number])[])[] = [];

  // Own-ship correction.
  private readonly ownShown: MutIsometry = newIsometry();
  private ownShownValid = false;
  private ownShownTime = Number.NaN;
  private ownShownMs = Number.NaN;
  private ownShownId = -1;
  private pendingCorrection = false;
  private readonly correction: MutTwist = newTwist();
  private correctionStartMs = Number.NaN;
  private mirroredValue = false;

  // Scratch.
  private readonly poses: MutIsometry[] = [];
  private readonly tmpPose: MutIsometry = newIsometry();
  /** The nearest lift of a blend's newer pose (`nearestLiftInto`). */
  private readonly tmpLift: MutIsometry = newIsometry();
  private readonly ownA: ShipState = newShipState();
  private readonly ownB: ShipState = newShipState();

  // Feedback.
  private readonly feedback = new FeedbackQueue();
  private readonly ownFeedback = new FeedbackQueue(32);
  private readonly translator = new EventTranslator();
  private readonly lookup: TrackLookup = {
    locate: (id, t, out) => this.locate(id, t, out),
    crossed: (id, from, to) => this.crossed(id, from, to),
    nameOf: (slot) => this.nameOf(slot),
    scoreOf: (slot) => this.table?.players.get(slot)?.score ?? null,
    mySlot: () => this.session.slot,
  };

  constructor(session: Session, options: MatchViewOptions = {}) {
    this.session = session;
    this.options = options;
    session.subscribe({
      welcome: (w) => this.onWelcome(w),
      table: (t, now) => this.onTable(t, now),
      roster: (r) => {
        this.roster = r;
        this.playersDirty = true;
      },
      events: (e) => this.onEvents(e),
    });
    if (session.welcome !== null) this.onWelcome(session.welcome);
  }

  // ---- MatchView

  get surface(): SurfaceName {
    return this.welcome?.surface ?? 'torus';
  }

  get mySlot(): number | null {
    return this.session.slot;
  }

  get live(): boolean {
    return (
      this.session.state === 'live' &&
      this.table !== null &&
      !(this.lastFrameMs - this.lastTableMs > LIVE_TIMEOUT_MS)
    );
  }

  get rttMs(): number {
    return this.session.rttMs;
  }

  get transport(): string {
    return this.session.transportKind;
  }

  get displayTick(): number {
    return this.lastDisplayTick;
  }

  get spectators(): number {
    return this.roster?.spectators ?? 0;
  }

  get shapes(): readonly (readonly (readonly [number, number])[])[] {
    return this.shapesValue;
  }

  /** The remote delay, ticks. */
  get delayTicks(): number {
    return this.delay;
  }

  entities(nowMs: number, out: ViewEntity[]): number {
    this.lastFrameMs = nowMs;
    const p = this.predictor;
    if (p === null) return 0;
    const arrival = this.session.arrivalTime(nowMs);
    if (Number.isNaN(arrival)) return 0;
    const t = arrival - this.delay;
    this.lastDisplayTick = t;
    this.held.frame(nowMs, t, this.table?.tick ?? Number.NaN);
    const mySlot = this.session.slot;
    let n = 0;
    for (const track of this.tracks.values()) {
      if (t >= track.gone) {
        this.tracks.delete(track.id);
        continue;
      }
      const first = track.entries[0];
      if (first === undefined) continue;
      if (track.kind === 'ship' && first.ref.body.kind === 'ship' && first.ref.body.slot === mySlot) continue;
      const pose = this.pose(n);
      const m = this.evaluate(track, t, pose, true);
      if (m === null) continue;
      const e = this.slot(out, n, pose);
      this.fill(e, track.id, m.ref);
      n++;
    }
    if (this.own !== null) {
      const pose = this.pose(n);
      const buttons = this.ownPose(nowMs, pose);
      if (buttons !== null) {
        const e = this.slot(out, n, pose);
        this.fill(e, this.own.id, this.own.ref);
        e.thrusting = (buttons & BUTTON_THRUST) !== 0;
        n++;
      }
    }
    return n;
  }

  players(): readonly ViewPlayer[] {
    if (this.playersDirty) {
      this.playersDirty = false;
      const slots = new Map<number, ViewPlayer>();
      for (const r of this.roster?.players ?? []) {
        slots.set(r.slot, { slot: r.slot, name: r.name, score: 0, lives: 0, alive: false, connected: r.connected });
      }
      for (const pr of this.table?.players.values() ?? []) {
        const known = slots.get(pr.slot);
        slots.set(pr.slot, {
          slot: pr.slot,
          name: known?.name ?? `player ${pr.slot + 1}`,
          connected: known?.connected ?? false,
          score: pr.score,
          lives: pr.lives,
          alive: pr.alive,
        });
      }
      this.playersCache = [...slots.values()].sort((a, b) => a.slot - b.slot);
    }
    return this.playersCache;
  }

  mirrored(): boolean {
    return this.mirroredValue;
  }

  connection(nowMs: number): ViewConnection {
    const s = this.session.status;
    return {
      state: s.state,
      problem: s.problem,
      attempt: s.attempt,
      retryInMs: s.retryAtMs === null ? null : Math.max(0, s.retryAtMs - nowMs),
    };
  }

  /**
   * Move the feedback events the display has reached (tick ≤ the last `entities` call's display
   * tick; the own ship's explosion and death at once) into `out`, reusing its records; returns
   * the count.
   */
  drainFeedback(out: FeedbackEvent[]): number {
    const n = this.ownFeedback.drain(Infinity, out);
    return Number.isNaN(this.lastDisplayTick) ? n : this.feedback.drain(this.lastDisplayTick, out, n);
  }

  // ---- extras for tests and tools

  /** Frames drawn and those with nothing to interpolate to (held.ts). */
  heldFrames(): HeldCount {
    return { frames: this.held.frames, held: this.held.held };
  }

  /**
   * The drawn pose of remote entity `id` at display tick `t` (no pruning), or null. A fresh
   * value.
   */
  remotePose(id: number, t: number): Isometry | null {
    const track = this.tracks.get(id);
    if (track === undefined || t >= track.gone) return null;
    const out = newIsometry();
    return this.evaluate(track, t, out, false) === null ? null : out;
  }

  /** The own ship's drawn pose at `nowMs` (a fresh value), or null. */
  ownShipPose(nowMs: number): Isometry | null {
    const out = newIsometry();
    return this.ownPose(nowMs, out) === null ? null : out;
  }

  /** The own ship's prediction at client time `c` (ticks) without the correction, or null. */
  ownPrediction(c: number): Isometry | null {
    const out = newIsometry();
    return this.predictOwn(c, out) === null ? null : out;
  }

  // ---- session events

  private onWelcome(w: Welcome): void {
    const p = this.session.predictor;
    if (this.welcome !== null && (this.welcome.surface !== w.surface || p !== this.predictor)) {
      // Another match or other constants: nothing carries over.
      this.tracks.clear();
      this.own = null;
      this.table = null;
      this.feedback.clear();
      this.ownFeedback.clear();
      this.translator.reset();
    }
    this.welcome = w;
    this.predictor = p;
    this.shapesValue = w.shapes.map((s) => s.map(([x, y]) => [x / 127, y / 127] as const));
    if (p !== null) {
      const tickMs = 1000 / w.tickRate;
      this.delay = this.options.delayTicks ?? defaultDelayTicks(w.role, p.interval, tickMs);
      this.blendTicks = Math.max(1, (this.options.blendMs ?? 100) / tickMs);
    }
    this.playersDirty = true;
  }

  private onTable(t: Table, nowMs: number): void {
    const p = this.predictor;
    if (p === null) return;
    if (this.table !== null && t.tick <= this.table.tick) return;
    this.table = t;
    this.lastTableMs = nowMs;
    this.playersDirty = true;
    const shownFrom = Number.isNaN(this.lastDisplayTick) ? -Infinity : this.lastDisplayTick;
    const mySlot = this.session.slot;
    let own: [number, Reference] | null = null;
    for (const [id, ref] of t.entities) {
      if (mySlot !== null && ref.body.kind === 'ship' && ref.body.slot === mySlot) own = [id, ref];
      let track = this.tracks.get(id);
      if (track === undefined) {
        const first = this.entry(p, ref, ref.anchor);
        track = { id, kind: ref.body.kind, entries: [first], first, gone: Infinity };
        this.tracks.set(id, track);
        continue;
      }
      track.gone = Infinity;
      const last = track.entries[track.entries.length - 1];
      if (last !== undefined && sameRef(last.ref, ref)) continue;
      const start = Math.max(ref.anchor, shownFrom, last?.start ?? -Infinity);
      if (own !== null && own[0] === id) {
        // The own ship is drawn from its prediction: its track (never evaluated, never pruned)
        // keeps only the newest reference, for the moment it becomes remote (a spectator view).
        track.entries.length = 0;
      }
      track.entries.push(this.entry(p, ref, start));
    }
    for (const track of this.tracks.values()) {
      if (!t.entities.has(track.id) && track.gone === Infinity) {
        track.gone = t.tick;
      }
    }
    this.updateOwn(p, t, own);
  }

  private onEvents(e: Events): void {
    if (this.predictor !== null) this.translator.translate(e, this.lookup, this.feedback, this.ownFeedback);
    for (const ev of e.events) {
      if (ev.kind === 'destroy') {
        const track = this.tracks.get(ev.id);
        if (track !== undefined) track.gone = Math.min(track.gone, e.tick);
      } else if (ev.kind === 'split') {
        const track = this.tracks.get(ev.parent);
        if (track !== undefined) track.gone = Math.min(track.gone, e.tick);
      }
    }
  }

  // ---- feedback lookups (events.ts)

  private locate(id: number, t: number, out: MutIsometry): Reference['body'] | null {
    const track = this.tracks.get(id);
    if (track === undefined) return null;
    const m = this.evaluate(track, t, out, false);
    return m === null ? null : m.ref.body;
  }

  private crossed(id: number, from: number, to: number): boolean | null {
    const track = this.tracks.get(id);
    const p = this.predictor;
    if (track === undefined || track.kind !== 'bullet' || p === null) return null;
    const e = track.first;
    return pathLeavesDomain(p, e.pose0, e.speed, from - e.ref.anchor, to - e.ref.anchor, this.tmpPose);
  }

  private nameOf(slot: number): string {
    for (const r of this.roster?.players ?? []) if (r.slot === slot) return r.name;
    return slot >= 0 && slot < 255 ? `player ${slot + 1}` : '';
  }

  private entry(p: Predictor, ref: Reference, start: number): Entry {
    const pose0 = p.poseInto(ref.pose, newIsometry());
    if (ref.body.kind === 'ship') {
      const cache = p.shipStartInto(ref, newShipState());
      return { ref, start, pose0, speed: 0, cache, cacheTick: ref.anchor, next: newShipState(), nextValid: false };
    }
    return {
      ref,
      start,
      pose0,
      speed: dequantizeSpeed(ref.body.speed),
      cache: null,
      cacheTick: ref.anchor,
      next: null,
      nextValid: false,
    };
  }

  private updateOwn(p: Predictor, t: Table, found: [number, Reference] | null): void {
    if (found === null) {
      this.own = null;
      return;
    }
    const [id, ref] = found;
    const old = this.own;
    if (old !== null && old.id === id && sameRef(old.ref, ref) && t.tick >= old.tick) {
      // The same reference: its prediction advances with its own buttons.
      const b = ref.body.kind === 'ship' ? ref.body.buttons : 0;
      for (let k = old.tick; k < t.tick; k++) p.shipStep(old.base, b);
      old.tick = t.tick;
    } else {
      this.own = { id, ref, tick: t.tick, base: p.predictInto(ref, t.tick, newShipState()) };
    }
    this.pendingCorrection = old !== null && old.id === id;
    if (old === null || old.id !== id) {
      this.clearCorrection();
    }
  }

  // ---- evaluation

  private pose(i: number): MutIsometry {
    let p = this.poses[i];
    if (p === undefined) {
      p = newIsometry();
      this.poses[i] = p;
    }
    return p;
  }

  private slot(out: ViewEntity[], i: number, pose: MutIsometry): ViewEntity {
    let e = out[i];
    if (e === undefined) {
      e = newViewEntity(pose);
      out[i] = e;
    }
    e.pose = pose;
    return e;
  }

  private fill(e: ViewEntity, id: number, ref: Reference): void {
    const c = (this.predictor as Predictor).constants;
    const b = ref.body;
    e.id = id;
    e.kind = b.kind;
    switch (b.kind) {
      case 'ship':
        e.radius = c.shipRadius;
        e.slot = b.slot;
        e.size = 0;
        e.invulnerable = (b.flags & SHIP_FLAG_INVULNERABLE) !== 0;
        e.thrusting = (b.buttons & BUTTON_THRUST) !== 0;
        break;
      case 'rock':
        e.radius = c.rockRadius[b.size as 0 | 1 | 2] ?? c.rockRadius[0];
        e.slot = -1;
        e.size = b.size;
        e.invulnerable = false;
        e.thrusting = false;
        break;
      case 'bullet':
        e.radius = c.bulletRadius;
        e.slot = b.owner;
        e.size = 0;
        e.invulnerable = false;
        e.thrusting = false;
        break;
    }
  }

  /** A reference's own prediction at real tick t into `out`. */
  private entryPose(e: Entry, t: number, out: MutIsometry): void {
    const p = this.predictor as Predictor;
    const anchor = e.ref.anchor;
    if (e.cache === null || e.next === null || e.ref.body.kind !== 'ship') {
      p.bodyInto(e.pose0, e.speed, t - anchor, out);
      return;
    }
    const buttons = e.ref.body.buttons;
    let n = Math.floor(t);
    let f = t - n;
    if (n < anchor) {
      n = anchor;
      f = 0;
    }
    if (e.cacheTick > n) {
      p.shipStartInto(e.ref, e.cache);
      e.cacheTick = anchor;
      e.nextValid = false;
    }
    while (e.cacheTick < n) {
      if (e.nextValid) {
        copyShipState(e.cache, e.next);
        p.surface.reducePoseInPlace(e.cache.pose);
        e.nextValid = false;
      } else {
        p.shipStep(e.cache, buttons);
      }
      e.cacheTick++;
    }
    if (f === 0) {
      copyIsometry(out, e.cache.pose);
      return;
    }
    if (!e.nextValid) {
      copyShipState(e.next, e.cache);
      p.shipStepUnreduced(e.next, buttons);
      e.nextValid = true;
    }
    interpolateInto(p.kappa, e.cache.pose, e.next.pose, f, out);
    p.surface.reducePoseInPlace(out);
  }

  /**
   * The drawn pose of a track at display tick t into `out`; returns the reference in charge
   * (for the kind fields), or null when not drawn. `prune` drops references no longer needed.
   */
  private evaluate(track: Track, t: number, out: MutIsometry, prune: boolean): Entry | null {
    const entries = track.entries;
    const first = entries[0];
    if (first === undefined || t < first.ref.anchor) return null;
    const p = this.predictor as Predictor;
    let m = entries.length - 1;
    while (m > 0 && (entries[m] as Entry).start > t) m--;
    let j0 = m;
    while (j0 > 0 && t - (entries[j0] as Entry).start < this.blendTicks) j0--;
    this.entryPose(entries[j0] as Entry, t, out);
    for (let j = j0 + 1; j <= m; j++) {
      const e = entries[j] as Entry;
      const w = smoothstep((t - e.start) / this.blendTicks);
      const next = this.tmpPose;
      this.entryPose(e, t, next);
      const lifted = this.tmpLift;
      if (!p.surface.nearestLiftInto(out, next, lifted)) {
        if (w >= 0.5) copyIsometry(out, next);
        continue;
      }
      interpolateInto(p.kappa, out, lifted, w, out);
      p.surface.reducePoseInPlace(out);
    }
    if (!Number.isFinite(out.alpha.re) || !Number.isFinite(out.beta.re)) return null;
    if (prune && j0 > 0) entries.splice(0, j0);
    return entries[prune ? m - j0 : m] as Entry;
  }

  // ---- own ship

  private buttonsFor(tick: number, own: Own): number {
    const sent = this.session.inputAt(tick);
    if (sent !== null) return sent;
    const newest = this.session.newestInputTick;
    if (newest !== null && tick > newest) return this.session.buttons;
    return own.ref.body.kind === 'ship' ? own.ref.body.buttons : 0;
  }

  /** The own ship's prediction at client time c (ticks) into `out`; its buttons, or null. */
  private predictOwn(c: number, out: MutIsometry): number | null {
    const own = this.own;
    const p = this.predictor;
    if (own === null || p === null || !Number.isFinite(c)) return null;
    let n = Math.floor(c);
    let f = c - n;
    if (n < own.tick) {
      n = own.tick;
      f = 0;
    }
    n = Math.min(n, own.tick + MAX_OWN_STEPS);
    const s = copyShipState(this.ownA, own.base);
    for (let k = own.tick + 1; k <= n; k++) p.shipStep(s, this.buttonsFor(k, own));
    if (f === 0) {
      copyIsometry(out, s.pose);
    } else {
      const s2 = copyShipState(this.ownB, s);
      p.shipStepUnreduced(s2, this.buttonsFor(n + 1, own));
      interpolateInto(p.kappa, s.pose, s2.pose, f, out);
      p.surface.reducePoseInPlace(out);
    }
    return this.buttonsFor(n, own);
  }

  private clearCorrection(): void {
    this.correction.omega = 0;
    this.correction.vr = 0;
    this.correction.vi = 0;
    this.correctionStartMs = Number.NaN;
    this.pendingCorrection = false;
  }

  /** The own ship as drawn at `nowMs`: prediction plus the decaying correction. */
  private ownPose(nowMs: number, out: MutIsometry): number | null {
    const own = this.own;
    const p = this.predictor;
    if (own === null || p === null) return null;
    const c = this.session.clientTime(nowMs);
    if (this.pendingCorrection && this.ownShownValid && this.ownShownId === own.id) {
      // What the new prediction says for the moment last drawn, against what was drawn.
      const then = this.tmpPose;
      if (this.predictOwn(this.ownShownTime, then) !== null) {
        const lifted = this.tmpLift;
        if (p.surface.nearestLiftInto(then, this.ownShown, lifted)) {
          relativeTwistInto(p.kappa, then, lifted, this.correction);
          const d = Math.hypot(this.correction.vr, this.correction.vi);
          const snap = this.options.snapDistance ?? 0.5;
          if (d > snap || Math.abs(this.correction.omega) > 1 || !Number.isFinite(d)) {
            this.clearCorrection();
          } else {
            this.correctionStartMs = this.ownShownMs;
          }
        } else {
          this.clearCorrection();
        }
      }
    }
    this.pendingCorrection = false;
    const buttons = this.predictOwn(c, out);
    if (buttons === null) return null;
    if (!Number.isNaN(this.correctionStartMs)) {
      const tau = this.options.correctionMs ?? 120;
      const decay = Math.exp(-Math.max(0, nowMs - this.correctionStartMs) / tau);
      if (decay < 1e-4) {
        this.clearCorrection();
      } else {
        advanceInto(p.kappa, out, this.correction, decay, out);
        p.surface.reducePoseInPlace(out);
      }
    }
    copyIsometry(this.ownShown, out);
    this.ownShownValid = true;
    this.ownShownTime = c;
    this.ownShownMs = nowMs;
    this.ownShownId = own.id;
    this.mirroredValue = out.parity === 1;
    return buttons;
  }
}
