/**
 * Score pop-ups ("+20", "+100 ann") drawn where the points were won: each holds the sim pose of
 * what was hit (the feedback event's pose) and is placed every frame through the scene's own
 * projection (`SceneBuilder.screenOf`: the view's κ, projection, domain/follow camera), once per
 * panel that shows the point (split view), rising and fading over its life; with
 * `prefers-reduced-motion` it stays put and only fades.
 *
 * - {@link panelToCss}: framebuffer pixels from a panel's centre → CSS pixels from the canvas's
 *   top left (also the name tags' and the debug hook's placement).
 * - {@link popupPlace}: the pure placement of one pop-up at an age (tested in popups.test.ts).
 * - {@link PopupLayer}: the live pop-ups and their elements (`#popups-placed`).
 */

import { type Isometry, type MutIsometry, copyIsometry, newIsometry } from '../geom/isometry';
import type { Surface } from '../geom/surface';
import type { PanelRect } from '../render/camera';
import type { SceneBuilder } from '../render/scene';

/** How long a pop-up lives, ms. */
export const POPUP_MS = 1200;
/** How far it rises over its life, CSS px. */
export const POPUP_RISE_PX = 40;
/** The share of its life it stays fully opaque before fading out. */
const HOLD = 0.4;
/** Pop-ups shown at once at most (the oldest go first). */
const MAX_POPUPS = 24;

/** A place on the page: CSS px from the canvas's top left, and an opacity. */
export interface Place {
  x: number;
  y: number;
  opacity: number;
}

/**
 * `at` (framebuffer px from panel `r`'s centre, x right, y up) in CSS px from the canvas's top
 * left into `out` (`canvasHeight` in framebuffer px, `dpr` framebuffer px per CSS px).
 */
export function panelToCss(r: PanelRect, at: ArrayLike<number>, canvasHeight: number, dpr: number, out: Place): Place {
  out.x = (r.x + r.w / 2 + (at[0] as number)) / dpr;
  out.y = (canvasHeight - (r.y + r.h / 2 + (at[1] as number))) / dpr;
  return out;
}

/**
 * Where a pop-up `ageMs` old, anchored at `at` in panel `r`, is shown, into `out`: above its
 * anchor by its rise so far (eased out; none with `reducedMotion`), fully opaque for the first
 * part of its life, then fading to 0. False when it is over or its anchor is outside the panel.
 */
export function popupPlace(r: PanelRect, at: ArrayLike<number>, canvasHeight: number, dpr: number, ageMs: number, reducedMotion: boolean, out: Place): boolean {
  if (!(ageMs >= 0 && ageMs < POPUP_MS)) return false;
  const ax = at[0] as number;
  const ay = at[1] as number;
  if (!(Math.abs(ax) <= r.w / 2 && Math.abs(ay) <= r.h / 2)) return false;
  const t = ageMs / POPUP_MS;
  panelToCss(r, at, canvasHeight, dpr, out);
  if (!reducedMotion) out.y -= POPUP_RISE_PX * (1 - (1 - t) * (1 - t));
  out.opacity = t <= HOLD ? 1 : (1 - t) / (1 - HOLD);
  return true;
}

interface Popup {
  readonly pose: MutIsometry;
  born: number;
  text: string;
  color: string;
  /** Its element in each panel (created as needed). */
  readonly els: HTMLDivElement[];
}

export class PopupLayer {
  /** The layer over the canvas holding every placed pop-up. */
  readonly root: HTMLDivElement;
  /** No rise (the page's `prefers-reduced-motion`). */
  reducedMotion = false;
  private readonly live: Popup[] = [];
  private readonly at = new Float64Array(2);
  private readonly place: Place = { x: 0, y: 0, opacity: 0 };

  constructor() {
    this.root = document.createElement('div');
    this.root.className = 'popups-placed';
    this.root.id = 'popups-placed';
  }

  /** Pop-ups live now. */
  get count(): number {
    return this.live.length;
  }

  /** A pop-up of `text` in `color` at the sim pose `pose`, born at `nowMs`. */
  add(text: string, color: string, pose: Isometry, nowMs: number): void {
    if (this.live.length >= MAX_POPUPS) this.remove(0);
    this.live.push({ pose: copyIsometry(newIsometry(), pose), born: nowMs, text, color, els: [] });
  }

  clear(): void {
    while (this.live.length > 0) this.remove(this.live.length - 1);
  }

  /** Place every live pop-up in every panel of the last built frame at `nowMs`; drop the old ones. */
  frame(scene: SceneBuilder, sim: Surface, rects: readonly PanelRect[], canvas: HTMLCanvasElement, nowMs: number): void {
    const dpr = canvas.width / Math.max(1, canvas.clientWidth);
    for (let i = this.live.length - 1; i >= 0; i--) {
      const p = this.live[i] as Popup;
      if (nowMs - p.born >= POPUP_MS) {
        this.remove(i);
        continue;
      }
      for (let k = 0; k < rects.length; k++) {
        const r = rects[k] as PanelRect;
        const shown = scene.screenOf(k, sim, p.pose, this.at) && popupPlace(r, this.at, canvas.height, dpr, nowMs - p.born, this.reducedMotion, this.place);
        const el = shown ? this.element(p, k) : p.els[k];
        if (el === undefined) continue;
        el.hidden = !shown;
        if (!shown) continue;
        el.style.transform = `translate(${this.place.x.toFixed(1)}px, ${this.place.y.toFixed(1)}px) translate(-50%, -50%)`;
        el.style.opacity = this.place.opacity.toFixed(2);
      }
      for (let k = rects.length; k < p.els.length; k++) (p.els[k] as HTMLDivElement).hidden = true;
    }
  }

  private element(p: Popup, k: number): HTMLDivElement {
    let el = p.els[k];
    if (el === undefined) {
      el = document.createElement('div');
      el.className = 'popup';
      el.textContent = p.text;
      el.style.color = p.color;
      el.dataset['panel'] = String(k);
      this.root.append(el);
      p.els[k] = el;
    }
    return el;
  }

  private remove(i: number): void {
    const p = this.live[i];
    if (p === undefined) return;
    for (const el of p.els) el.remove();
    this.live.splice(i, 1);
  }
}
