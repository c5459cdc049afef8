/**
 * The free-segment overlays of a panel (`SegmentBuffer`, chart coordinates of the shown κ): chart
 * circles (the ideal boundary of κ < 0) and the teaching overlays of the followed ship — its
 * heading geodesic (wrapped on the surface in the domain view, in pieces of about
 * {@link OVERLAY_STEP_PX} on screen, mitred) and a geodesic circle of radius
 * {@link TEACHING_CIRCLE_RADIUS} around it. Used by the frame builder (`scene.ts`); allocates
 * nothing per call but the circle's construction.
 */

import type { MutComplex } from '../geom/complex';
import { geodesicCircle } from '../geom/constructions';
import { type Isometry, applyInto, copyIsometry, isometryGap, newIsometry, positionInto } from '../geom/isometry';
import { tanK } from '../geom/trig';
import { project } from './camera';
import type { SegmentBuffer } from './instances';
import { packRgba } from './instances';
import type { ViewMapping } from './viewmap';

const HEADING_RGBA = packRgba(1.0, 1.0, 1.0, 0.55);
const CIRCLE_RGBA = packRgba(0.55, 1.0, 0.75, 0.8);

/** Radius of the teaching overlay's geodesic circle, metric units. */
export const TEACHING_CIRCLE_RADIUS = 0.5;
/** Screen length of the heading geodesic's pieces, px. */
export const OVERLAY_STEP_PX = 3;
/** Deck elements are discrete: two closer than this (`isometryGap`) are the same one. */
const SAME_DECK_TOLERANCE = 1e-6;

export class OverlayBuilder {
  private readonly pt: MutComplex = { re: 0, im: 0 };
  private readonly tmp = new Float64Array(3);
  /** The teaching overlay's deck elements (this sample's, the current piece's). */
  private readonly deck = newIsometry();
  private readonly prevDeck = newIsometry();

  constructor(private readonly segments: SegmentBuffer) {}

  /** A chart circle as one closed, mitred polyline. */
  circle(p: number, cx: number, cy: number, r: number, steps: number, width: number, rgba: number): void {
    const first = this.segments.count;
    let px = cx + r;
    let py = cy;
    for (let s = 1; s <= steps; s++) {
      const a = (2 * Math.PI * s) / steps;
      const x = s === steps ? cx + r : cx + r * Math.cos(a);
      const y = s === steps ? cy : cy + r * Math.sin(a);
      this.segments.push(px, py, x, y, p, width, rgba, s > 1);
      px = x;
      py = y;
    }
    this.segments.closeLoop(first);
  }

  /** The heading geodesic and a geodesic circle of the followed ship. */
  teaching(p: number, kv: number, u: number, m: ViewMapping, following: boolean, target: Isometry, cam: Isometry, pxPerUnit: number): void {
    const surf = m.surface;
    // the body's forward geodesic: P(tan_κ(t/2)), t ∈ [0, L], sampled finely and drawn in pieces
    // of about OVERLAY_STEP_PX on screen (mitred, so the translucent line has no dots)
    const L = kv > 0.05 ? (0.985 * Math.PI) / Math.sqrt(kv) : 2.4 * surf.circumradius;
    const steps = 640;
    const step2 = (OVERLAY_STEP_PX / pxPerUnit) ** 2;
    let prevX = 0;
    let prevY = 0;
    let prevPx = 0;
    let prevPy = 0;
    // the deck element that brought the current sample into D (domain view), and the previous one's
    const deck = this.deck;
    const prevDeck = this.prevDeck;
    let prevReduced = false;
    let have = false;
    let joined = false;
    for (let s = 0; s <= steps; s++) {
      const t = (L * s) / steps;
      applyInto(kv, target, tanK(kv, t / 2), 0, this.pt);
      let x = this.pt.re;
      let y = this.pt.im;
      let reduced = false;
      if (following) {
        applyInto(kv, cam, x, y, this.pt);
        x = this.pt.re;
        y = this.pt.im;
      } else if (Number.isFinite(x) && Number.isFinite(y) && 1 + kv * (x * x + y * y) > 1e-3) {
        if (surf.reducePointInto(x, y, this.pt, deck) < 0) {
          have = false;
          continue;
        }
        x = this.pt.re;
        y = this.pt.im;
        reduced = true;
      }
      if (!Number.isFinite(x) || !Number.isFinite(y)) {
        have = false;
        continue;
      }
      project(kv, u, x, y, this.tmp);
      const qx = this.tmp[0] as number;
      const qy = this.tmp[1] as number;
      if (!have || reduced !== prevReduced || (reduced && isometryGap(deck, prevDeck) > SAME_DECK_TOLERANCE)) {
        // a new piece of the polyline (the start, or the geodesic re-entered through a glued side)
        have = true;
        joined = false;
        prevX = x;
        prevY = y;
        prevPx = qx;
        prevPy = qy;
        prevReduced = reduced;
        copyIsometry(prevDeck, deck);
        continue;
      }
      if (s < steps && (qx - prevPx) ** 2 + (qy - prevPy) ** 2 < step2) {
        continue;
      }
      this.segments.push(prevX, prevY, x, y, p, 1.2, HEADING_RGBA, joined);
      joined = true;
      prevX = x;
      prevY = y;
      prevPx = qx;
      prevPy = qy;
    }
    // the geodesic circle of radius R around the ship (paper III.C)
    positionInto(target, this.pt);
    let cx = this.pt.re;
    let cy = this.pt.im;
    if (following) {
      cx = 0;
      cy = 0;
    }
    const c = geodesicCircle(kv, { re: cx, im: cy }, TEACHING_CIRCLE_RADIUS);
    if (c !== null) {
      this.circle(p, c.center.re, c.center.im, c.radius, 72, 1.2, CIRCLE_RGBA);
    }
  }
}
