/**
 * A replay as a live match: `ReplaySource` feeds the WASM engine's messages (Welcome, Snapshot,
 * Events: engine.ts) through a transport-like sink into the client's own `Session` and
 * `NetMatchView` — the pipeline a live spectator runs — on a virtual clock that plays, pauses,
 * runs 0.25–8× and jumps. The renderer draws the `MatchView` it exposes exactly as a live match
 * (every κ, split view, cameras, overlays).
 *
 * Time: the session's clock reads the virtual ms `head × tickMs`, where `head` is the engine's
 * tick (the "server" time); the view draws `DELAY_TICKS` behind it, so the tick shown is
 * `head − DELAY_TICKS`. A seek re-opens the session (a fresh Welcome and keyframe, like a
 * spectator joining at that moment) from the engine's nearest checkpoint.
 */

import { NetMatchView } from '../net/match-view';
import { Session } from '../net/session';
import type { TransportSink } from '../net/transport';
import type { FeedbackEvent } from '../net/feedback';
import type { MatchView, ViewConnection, ViewEntity, ViewPlayer } from '../net/view';
import type { SurfaceName } from '../geom/surface';
import type { Replay } from './engine';

/** Snapshot interval of the engine's messages, ticks (30 Hz at 60 Hz). */
export const INTERVAL_TICKS = 2;
/** The view draws this far behind the newest snapshot, ticks (two intervals). */
export const DELAY_TICKS = 2 * INTERVAL_TICKS;
/** Playback speeds offered. */
export const SPEEDS = [0.25, 0.5, 1, 2, 4, 8] as const;
const TICK_MS = 1000 / 60;
/** More than this much real time between two updates (a background tab) counts as this. */
const MAX_FRAME_MS = 250;

/** One session + view pair, opened at a tick. */
interface Feed {
  readonly session: Session;
  readonly view: NetMatchView;
  sink: TransportSink | null;
}

export class ReplaySource {
  readonly replay: Replay;
  /** The engine's tick as a fractional virtual time, ticks. */
  private head = 0;
  private feed: Feed;
  private playingValue = false;
  private speedValue = 1;
  private lastRealMs = Number.NaN;
  /** Called after every seek and at the end of play (the URL follows). */
  onChange: (() => void) | null = null;

  constructor(replay: Replay) {
    this.replay = replay;
    this.feed = this.openFeed();
  }

  /** The tick shown (0…ticks). */
  get tick(): number {
    return Math.max(0, Math.min(this.replay.ticks, this.head - DELAY_TICKS));
  }

  get ticks(): number {
    return this.replay.ticks;
  }

  get playing(): boolean {
    return this.playingValue;
  }

  get speed(): number {
    return this.speedValue;
  }

  /** The engine's state hash at its current tick. */
  hash(): string {
    return this.replay.hash();
  }

  /** The engine's tick (the shown tick + the view's delay, at most the end). */
  get engineTick(): number {
    return this.replay.tick;
  }

  setSpeed(s: number): void {
    this.speedValue = Math.max(0.25, Math.min(8, s));
  }

  play(): void {
    if (this.tick >= this.ticks) this.seek(0);
    this.playingValue = true;
    this.lastRealMs = Number.NaN;
  }

  pause(): void {
    this.playingValue = false;
    this.onChange?.();
  }

  /** Show tick `t` (clamped): the engine stands `DELAY_TICKS` ahead, the view draws `t`. */
  seek(t: number): void {
    const target = Math.max(0, Math.min(this.ticks, Math.round(t)));
    this.replay.seek(target);
    this.head = target;
    this.feed = this.openFeed();
    this.pump(target + DELAY_TICKS);
    this.head = target + DELAY_TICKS;
    this.onChange?.();
  }

  /** One tick forward (pauses). */
  stepTick(): void {
    this.playingValue = false;
    this.advanceTo(this.head + 1);
    this.onChange?.();
  }

  /** Drive playback to real time `realMs` (performance.now): call every frame. */
  update(realMs: number): void {
    if (this.playingValue) {
      const dt = Number.isNaN(this.lastRealMs) ? 0 : Math.min(MAX_FRAME_MS, Math.max(0, realMs - this.lastRealMs));
      this.advanceTo(this.head + (dt / TICK_MS) * this.speedValue);
      if (this.tick >= this.ticks) {
        this.playingValue = false;
        this.onChange?.();
      }
    }
    this.lastRealMs = realMs;
    this.feed.session.update();
  }

  private advanceTo(head: number): void {
    const end = this.ticks + DELAY_TICKS;
    this.head = Math.min(end, head);
    this.pump(Math.floor(this.head));
  }

  /** Step the engine to `tick` (≤ the end) one interval at a time, delivering each interval's messages at its virtual time. */
  private pump(tick: number): void {
    const to = Math.min(tick, this.ticks);
    while (this.replay.tick < to) {
      const next = Math.min(to, (Math.floor(this.replay.tick / INTERVAL_TICKS) + 1) * INTERVAL_TICKS);
      this.replay.step(next - this.replay.tick);
      this.deliver(this.replay.tick);
    }
  }

  private deliver(atTick: number): void {
    const saved = this.head;
    this.head = atTick;
    const sink = this.feed.sink;
    for (const m of this.replay.messages()) sink?.received(m);
    this.head = Math.max(saved, atTick);
  }

  private openFeed(): Feed {
    const feed: { sink: TransportSink | null } = { sink: null };
    const session = new Session({
      role: 'spectator',
      name: 'replay',
      dial: (sink) => {
        feed.sink = sink;
        return { send: () => undefined, close: () => undefined };
      },
      now: () => this.head * TICK_MS,
      pingIntervalMs: 1e12,
      silenceTimeoutMs: 1e12,
      connectTimeoutMs: 1e12,
    });
    const view = new NetMatchView(session, { delayTicks: DELAY_TICKS });
    session.start();
    feed.sink?.opened();
    const f: Feed = { session, view, sink: feed.sink };
    this.feed = f;
    // the Welcome and the keyframe of the tick the engine stands at
    this.deliver(this.replay.tick);
    return f;
  }

  /** The view the renderer reads (stable across seeks). */
  readonly view: MatchView = new ReplayView(
    () => this.feed.view,
    () => this.head * TICK_MS,
  );
}

/**
 * The `MatchView` of a replay: the current feed's `NetMatchView`, read at the virtual time
 * (the renderer's wall-clock argument is replaced), with no own ship and no connection worries.
 */
class ReplayView implements MatchView {
  private readonly inner: () => NetMatchView;
  private readonly nowMs: () => number;
  readonly mySlot = null;
  readonly rttMs = Number.NaN;
  readonly spectators = 0;

  constructor(inner: () => NetMatchView, nowMs: () => number) {
    this.inner = inner;
    this.nowMs = nowMs;
  }

  get surface(): SurfaceName {
    return this.inner().surface;
  }

  get live(): boolean {
    return this.inner().live;
  }

  get displayTick(): number {
    return this.inner().displayTick;
  }

  get shapes(): MatchView['shapes'] {
    return this.inner().shapes;
  }

  entities(_nowMs: number, out: ViewEntity[]): number {
    return this.inner().entities(this.nowMs(), out);
  }

  players(): readonly ViewPlayer[] {
    return this.inner().players();
  }

  mirrored(): boolean {
    return false;
  }

  connection(): ViewConnection {
    return this.inner().connection(this.nowMs());
  }

  drainFeedback(out: FeedbackEvent[]): number {
    return this.inner().drainFeedback(out);
  }
}
