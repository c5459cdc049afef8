/**
 * The match's feedback on screen: it drains the view's feedback events (`net/feedback.ts`) once
 * a frame and turns them into
 * - explosions: debris bursts at the event pose (`render/particles.ts`, drawn by the scene);
 * - a kill feed (`#killfeed`, the last lines, fading) mirrored into an `aria-live="polite"` log
 *   (`#killfeed-live`) for screen readers;
 * - score pop-ups ("+20") where the points were won, placed through the scene's projection in
 *   every view (`#popups-placed`, popups.ts), or in a column at the top when the event has no
 *   place (`#popups`); a wave banner (`#wave-banner`, "Wave 3");
 * - the respawn countdown of this viewer's downed ship (`#respawn`, from the death's tick and
 *   `RESPAWN_TICKS`), "Out of lives — watching" at none left;
 * - name tags next to every ship (`#tags`: HTML placed where the scene draws the ship), so ships
 *   are told apart by more than colour;
 * - the round's results table with its "next round in N s" (`#results`, `results.ts`).
 * Other parts (sound) subscribe with {@link Hud.listen}: every event, with its kind and pose.
 * The words are `feed.ts`'s.
 */

import { ROCK_RADII, RESPAWN_TICKS, SHIP_RADIUS, TICKS_PER_SECOND } from '../content.generated';
import { type Isometry, newIsometry, positionInto } from '../geom/isometry';
import { fromPoseInto } from '../geom/pose';
import { surface as surfaceOf } from '../geom/surface';
import { type FeedbackEvent, copyFeedbackEvent, newFeedbackEvent } from '../net/feedback';
import type { MatchView } from '../net/view';
import type { PanelRect } from '../render/camera';
import { ParticlePool } from '../render/particles';
import { SLOT_COLORS, type SceneBuilder } from '../render/scene';
import { killLine, respawnLine, scorePopup, waveBanner } from './feed';
import { POPUP_MS, PopupLayer, panelToCss } from './popups';
import { ResultsOverlay } from './results';

/** Kill-feed lines shown at most, and for how long, ms. */
const FEED_LINES = 5;
const FEED_MS = 8000;
/** Lines kept in the aria-live log. */
const LIVE_LINES = 20;
const BANNER_MS = 2500;
const ROCK_RGB = [0.86, 0.88, 0.92] as const;

function div(cls: string, id: string): HTMLDivElement {
  const e = document.createElement('div');
  e.className = cls;
  e.id = id;
  return e;
}

function slotRgb(slot: number): readonly [number, number, number] {
  const n = SLOT_COLORS.length;
  return SLOT_COLORS[((slot % n) + n) % n] as readonly [number, number, number];
}

function css([r, g, b]: readonly [number, number, number]): string {
  return `rgb(${Math.round(r * 255)}, ${Math.round(g * 255)}, ${Math.round(b * 255)})`;
}

/** Where the last explosion was: the sim chart position and the event. */
export interface ExplosionInfo {
  readonly tick: number;
  readonly kind: 'rock' | 'ship';
  readonly size: number;
  readonly x: number;
  readonly y: number;
}

export class Hud {
  readonly particles = new ParticlePool();
  /** The kill feed's lines, oldest first (shown and not). */
  readonly feed: string[] = [];
  /** Explosions so far, and the last one. */
  explosions = 0;
  lastExplosion: ExplosionInfo | null = null;
  private readonly events: FeedbackEvent[] = [];
  private readonly listeners: ((e: FeedbackEvent) => void)[] = [];
  private readonly feedEl = div('killfeed', 'killfeed');
  private readonly liveEl = div('sr-only', 'killfeed-live');
  private readonly popupsEl = div('popups', 'popups');
  /** Score pop-ups placed where the points were won. */
  readonly popups = new PopupLayer();
  private readonly bannerEl = div('wave-banner hidden', 'wave-banner');
  private readonly respawnEl = div('respawn hidden', 'respawn');
  private readonly tagsEl = div('tags', 'tags');
  /** The round's results table. */
  readonly results = new ResultsOverlay(TICKS_PER_SECOND);
  private readonly tags: HTMLDivElement[] = [];
  private feedTimes: number[] = [];
  private bannerUntil = 0;
  private deathTick = Number.NaN;
  private respawnText = '';
  private readonly at = new Float64Array(2);
  private readonly scratch = newFeedbackEvent();
  private readonly point = { re: 0, im: 0 };
  private readonly css = { x: 0, y: 0, opacity: 1 };
  /** The time of the last {@link Hud.beforeFrame}, ms. */
  private nowMs = 0;

  constructor(root: HTMLElement) {
    this.liveEl.setAttribute('aria-live', 'polite');
    this.liveEl.setAttribute('role', 'log');
    root.append(this.tagsEl, this.feedEl, this.liveEl, this.popups.root, this.popupsEl, this.bannerEl, this.respawnEl, this.results.root);
    const motion = typeof window.matchMedia === 'function' ? window.matchMedia('(prefers-reduced-motion: reduce)') : null;
    if (motion !== null) {
      this.particles.reducedMotion = motion.matches;
      this.popups.reducedMotion = motion.matches;
      motion.addEventListener('change', () => {
        this.particles.reducedMotion = motion.matches;
        this.popups.reducedMotion = motion.matches;
      });
    }
  }

  /** Hear every feedback event as it is shown (the record is reused: copy what you keep). */
  listen(fn: (e: FeedbackEvent) => void): () => void {
    this.listeners.push(fn);
    return () => {
      const i = this.listeners.indexOf(fn);
      if (i >= 0) this.listeners.splice(i, 1);
    };
  }

  /** A new view: the feed, pop-ups, debris and countdown start over; shown only in a match. */
  reset(inMatch: boolean): void {
    this.particles.clear();
    this.feed.length = 0;
    this.feedTimes = [];
    this.feedEl.replaceChildren();
    this.popupsEl.replaceChildren();
    this.popups.clear();
    this.bannerEl.classList.add('hidden');
    this.deathTick = Number.NaN;
    this.respawnText = '';
    this.respawnEl.classList.add('hidden');
    this.results.reset();
    for (const e of [this.feedEl, this.popupsEl, this.popups.root, this.tagsEl]) e.classList.toggle('hidden', !inMatch);
  }

  /** Before the scene is built: take the view's new events (bursts, feed, banner, countdown). */
  beforeFrame(view: MatchView, nowMs: number): void {
    this.nowMs = nowMs;
    const n = view.drainFeedback?.(this.events) ?? 0;
    for (let i = 0; i < n; i++) {
      const e = this.events[i] as FeedbackEvent;
      this.onEvent(view, e, nowMs);
      this.results.onEvent(e, view.mySlot);
      for (const fn of this.listeners) fn(copyFeedbackEvent(this.scratch, e));
    }
    this.results.frame(view.displayTick);
    this.expire(nowMs);
    const me = view.mySlot === null ? undefined : view.players().find((p) => p.slot === view.mySlot);
    const line = me === undefined ? null : respawnLine(me.alive, me.lives, this.deathTick, RESPAWN_TICKS, view.displayTick, TICKS_PER_SECOND);
    if ((line ?? '') !== this.respawnText) {
      this.respawnText = line ?? '';
      this.respawnEl.textContent = this.respawnText;
      this.respawnEl.classList.toggle('hidden', line === null);
    }
  }

  /** After the scene is built: place the name tags where the ships are drawn, and the pop-ups. */
  afterFrame(view: MatchView, scene: SceneBuilder, rects: readonly PanelRect[], canvas: HTMLCanvasElement): void {
    const dpr = canvas.width / Math.max(1, canvas.clientWidth);
    const sim = surfaceOf(view.surface);
    this.popups.frame(scene, sim, rects, canvas, this.nowMs);
    const players = view.players();
    const p = tagPanel(rects.length, (q) => scene.panelKappa(q), sim.kappa);
    const r = rects[p] as PanelRect;
    let k = 0;
    for (let i = 0; i < scene.entityCount; i++) {
      const e = scene.entities[i];
      if (e === undefined || e.kind !== 'ship' || !scene.screenOf(p, sim, e.pose, this.at)) continue;
      const { x, y } = panelToCss(r, this.at, canvas.height, dpr, this.css);
      const tag = this.tag(k++);
      const name = players.find((q) => q.slot === e.slot)?.name ?? `player ${e.slot + 1}`;
      if (tag.textContent !== name) tag.textContent = name;
      const slot = String(e.slot);
      if (tag.dataset['slot'] !== slot) {
        tag.dataset['slot'] = slot;
        tag.style.color = css(slotRgb(e.slot));
      }
      tag.style.transform = `translate(${(x + 10).toFixed(1)}px, ${(y + 8).toFixed(1)}px)`;
      if (tag.hidden) tag.hidden = false;
    }
    for (let j = k; j < this.tags.length; j++) {
      const t = this.tags[j] as HTMLDivElement;
      if (!t.hidden) t.hidden = true;
    }
  }

  /**
   * Where the sim chart point (x, y) is drawn in panel 0 of the last frame, CSS pixels from the
   * canvas's top left, or null (the debug hook's explosion check).
   */
  screenOfPoint(view: MatchView, scene: SceneBuilder, rects: readonly PanelRect[], canvas: HTMLCanvasElement, x: number, y: number): { x: number; y: number } | null {
    const r = rects[0];
    const k = surfaceOf(view.surface).kappa;
    if (r === undefined || !scene.screenOf(0, surfaceOf(view.surface), fromPoseInto(k, x, y, 0, 0, newIsometry()), this.at)) return null;
    const c = panelToCss(r, this.at, canvas.height, canvas.width / Math.max(1, canvas.clientWidth), this.css);
    return { x: c.x, y: c.y };
  }

  /**
   * An explosion at the sim pose `pose`: a debris burst of a rock of `size` or of `slot`'s ship,
   * counted as the last explosion (`tick` its server tick). The debug hook's `explode` calls it
   * for the fps bench's scene of live debris.
   */
  explode(pose: Isometry, kind: 'rock' | 'ship', size: number, slot: number, tick: number, nowMs: number): void {
    const rock = kind === 'rock';
    const s = Math.max(0, Math.min(2, size));
    const radius = rock ? ROCK_RADII[s as 0 | 1 | 2] : SHIP_RADIUS;
    this.particles.burst(pose, { kind, size: s, radius, rgb: rock ? ROCK_RGB : slotRgb(slot) }, nowMs);
    const z = positionInto(pose, this.point);
    this.explosions++;
    this.lastExplosion = { tick, kind, size: rock ? s : 0, x: z.re, y: z.im };
  }

  private tag(k: number): HTMLDivElement {
    let t = this.tags[k];
    if (t === undefined) {
      t = document.createElement('div');
      t.className = 'tag';
      this.tagsEl.append(t);
      this.tags[k] = t;
    }
    return t;
  }

  private onEvent(view: MatchView, e: FeedbackEvent, nowMs: number): void {
    switch (e.kind) {
      case 'explode': {
        if (!e.hasPose || (e.entityKind !== 'rock' && e.entityKind !== 'ship')) return;
        this.explode(e.pose, e.entityKind, e.size, e.slot, e.tick, nowMs);
        return;
      }
      case 'death': {
        if (e.mine) this.deathTick = e.tick;
        const line = killLine(e, view.mySlot);
        if (line !== null) this.addLine(line, nowMs);
        return;
      }
      case 'score': {
        const text = scorePopup(e, view.mySlot);
        if (text === null) return;
        if (e.hasPose) {
          this.popups.add(text, css(slotRgb(e.slot)), e.pose, nowMs);
          return;
        }
        const pop = document.createElement('div');
        pop.className = 'popup';
        pop.textContent = text;
        pop.style.color = css(slotRgb(e.slot));
        pop.dataset['until'] = String(nowMs + POPUP_MS);
        this.popupsEl.append(pop);
        return;
      }
      case 'wave': {
        const text = waveBanner(e);
        if (text === null) return;
        this.bannerEl.textContent = text;
        this.bannerEl.classList.remove('hidden');
        this.bannerUntil = nowMs + BANNER_MS;
        return;
      }
      default:
        return;
    }
  }

  private addLine(line: string, nowMs: number): void {
    this.feed.push(line);
    this.feedTimes.push(nowMs);
    if (this.feed.length > 2 * LIVE_LINES) {
      this.feed.splice(0, LIVE_LINES);
      this.feedTimes.splice(0, LIVE_LINES);
    }
    const row = document.createElement('div');
    row.className = 'feed-line';
    row.textContent = line;
    this.feedEl.append(row);
    while (this.feedEl.childElementCount > FEED_LINES) this.feedEl.firstElementChild?.remove();
    const live = document.createElement('div');
    live.textContent = line;
    this.liveEl.append(live);
    while (this.liveEl.childElementCount > LIVE_LINES) this.liveEl.firstElementChild?.remove();
  }

  private expire(nowMs: number): void {
    const shown = this.feedEl.children;
    const first = this.feedTimes.length - shown.length;
    for (let i = shown.length - 1; i >= 0; i--) {
      const t = this.feedTimes[first + i];
      if (t !== undefined && nowMs - t > FEED_MS) shown[i]?.remove();
    }
    const pops = this.popupsEl.children;
    for (let i = pops.length - 1; i >= 0; i--) {
      const pop = pops[i] as HTMLElement;
      if (Number(pop.dataset['until']) < nowMs) pop.remove();
    }
    if (this.bannerUntil > 0 && nowMs > this.bannerUntil) {
      this.bannerUntil = 0;
      this.bannerEl.classList.add('hidden');
    }
  }
}

/**
 * The one panel that carries the name tags: the panel showing the simulated curvature (in the
 * split view the panel of the match's own geometry), else the first. One panel only: every tag is
 * a composited layer, and on a software GPU (SwiftShader) each costs the compositor about
 * 0.1–0.4 ms a frame, so three panels of tags cost the split view ~3 ms a frame (measured).
 */
export function tagPanel(panels: number, kappaOf: (p: number) => number, simKappa: number): number {
  for (let p = 0; p < panels; p++) {
    if (kappaOf(p) === simKappa) return p;
  }
  return 0;
}
