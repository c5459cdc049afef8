/**
 * The frame builder: reads a `MatchView` and fills the instance buffers for up to three panels
 * (pure: no GL, no DOM; `scene.test.ts` runs it on the demo view). Per panel:
 *
 * 1. every entity's sim pose is mapped into the shown geometry (`viewmap.ts`, §8 (i)): rescaled,
 *    reduced on the view surface, expressed in the shown κ;
 * 2. domain camera: the body and its ghosts near glued edges (mirrored across RP²'s rim);
 *    follow camera: `C·g·P` for g ∈ {id} ∪ N with `C = R_{π/2}·P_ship⁻¹`, and the tiles `C·g·D`
 *    (the {8,8} tiling on the genus-2 surface, 3×3 squares on the torus, both hemispheres on RP²);
 * 3. overlays: the ideal boundary (κ < 0) and, when teaching overlays are on, the followed ship's
 *    heading geodesic (wrapped on the surface in the domain view) and a geodesic circle around it.
 */

import { geodesicCircle } from '../geom/constructions';
import type { Surface } from '../geom/surface';
import { surface as surfaceOf } from '../geom/surface';
import { tanK } from '../geom/trig';
import type { MatchView, ViewEntity } from '../net/view';
import { type CameraMode, followCamera } from './camera';
import { InstanceBuffer, NO_SHAPE, SegmentBuffer, type ShapeRange, packRgba } from './instances';
import { ISO, applyIso, composeIso, identityIso, originOf, rescaleIso, storeIso } from './iso';
import { type ViewMapping, ghostImages, mapToViewSurface, viewMapping } from './viewmap';

/** What one panel shows. */
export interface PanelView {
  /** The curvature shown (−1 … 1, continuous). */
  readonly kappa: number;
  /** Projection parameter u: 0 Klein/gnomonic, ½ Poincaré/stereographic, 1 Gans/hemisphere. */
  readonly projection: number;
  readonly camera: CameraMode;
}

/** Where the shapes are in the renderer's tables. */
export interface ShapeTable {
  readonly ship: ShapeRange;
  readonly flame: ShapeRange;
  /** By rock size 0 small, 1 medium, 2 large. */
  readonly rocks: readonly [ShapeRange, ShapeRange, ShapeRange];
  readonly bullet: ShapeRange;
  /** Per panel: the domain outline (segments) and fill (triangles). */
  readonly domainOutline: readonly ShapeRange[];
  readonly domainFill: readonly ShapeRange[];
}

/** One entity as the debug hook reports it (sim chart). */
export interface DebugEntity {
  id: number;
  kind: string;
  x: number;
  y: number;
  theta: number;
  parity: number;
  slot: number;
}

/** Ship colours by slot. */
export const SLOT_COLORS: readonly (readonly [number, number, number])[] = [
  [0.35, 0.9, 1.0],
  [1.0, 0.55, 0.3],
  [0.6, 1.0, 0.45],
  [1.0, 0.45, 0.85],
  [1.0, 0.95, 0.4],
  [0.6, 0.6, 1.0],
  [0.4, 1.0, 0.8],
  [1.0, 0.7, 0.7],
];

function slotColor(slot: number): readonly [number, number, number] {
  return SLOT_COLORS[((slot % SLOT_COLORS.length) + SLOT_COLORS.length) % SLOT_COLORS.length] as readonly [number, number, number];
}

const ROCK_RGBA = packRgba(0.86, 0.88, 0.92, 1);
const FLAME_RGBA = packRgba(1.0, 0.62, 0.2, 1);
const BOUNDARY_RGBA = packRgba(0.75, 0.78, 0.85, 0.9);
const HEADING_RGBA = packRgba(1.0, 1.0, 1.0, 0.55);
const CIRCLE_RGBA = packRgba(0.55, 1.0, 0.75, 0.8);
const TILE_OUTLINE_HOME = packRgba(1, 1, 1, 1);
const TILE_OUTLINE_OTHER = packRgba(1, 1, 1, 0.4);

/** Radius of the teaching overlay's geodesic circle, metric units. */
export const TEACHING_CIRCLE_RADIUS = 0.5;

/** Most images of one body (itself and N: 49 on the octagon). */
const MAX_IMAGES = 64;

export class SceneBuilder {
  readonly tiles = new InstanceBuffer(1024);
  readonly bodies = new InstanceBuffer(24576);
  readonly segments = new SegmentBuffer(8192);
  /** The entities of this frame (reused objects). */
  readonly entities: ViewEntity[] = [];
  entityCount = 0;
  /** Per panel: instances of bodies drawn (ghosts and tiles included). */
  readonly panelBodies = [0, 0, 0];
  /** Per panel: the index of the entity the camera and overlays follow, −1 if none. */
  readonly followed = [-1, -1, -1];
  private readonly mappings: (ViewMapping | null)[] = [null, null, null];
  private readonly sim = new Float64Array(ISO);
  private readonly base = new Float64Array(ISO);
  private readonly images = new Float64Array(ISO * MAX_IMAGES);
  private readonly rec = new Float64Array(ISO);
  private readonly cam = new Float64Array(ISO);
  private readonly target = new Float64Array(ISO);
  private readonly pt = new Float64Array(2);

  /** The mapping of panel `p` (cached while its κ and the sim surface stay the same). */
  mapping(p: number, sim: Surface, kappa: number): ViewMapping {
    const m = this.mappings[p];
    if (m !== undefined && m !== null && m.kappa === kappa && m.simKappa === sim.kappa && m.scale === m.tables.surface.chartCircumradius / sim.chartCircumradius) {
      return m;
    }
    const fresh = viewMapping(sim, kappa);
    this.mappings[p] = fresh;
    return fresh;
  }

  /** Fill every buffer for this frame. */
  build(view: MatchView, panels: readonly PanelView[], shapes: ShapeTable, overlays: boolean, nowMs: number): void {
    this.tiles.clear();
    this.bodies.clear();
    this.segments.clear();
    const n = view.entities(nowMs, this.entities);
    this.entityCount = n;
    const sim = surfaceOf(view.surface);
    const blinkOn = Math.floor(nowMs / 130) % 2 === 0;
    panels.forEach((panel, p) => {
      const m = this.mapping(p, sim, panel.kappa);
      const kv = panel.kappa;
      const tables = m.tables;
      // the followed ship: own, else the first ship
      let follow = -1;
      for (let i = 0; i < n; i++) {
        const e = this.entities[i] as ViewEntity;
        if (e.kind === 'ship' && (follow < 0 || e.slot === view.mySlot)) {
          follow = i;
          if (e.slot === view.mySlot) {
            break;
          }
        }
      }
      this.followed[p] = follow;
      let following = false;
      if (follow >= 0) {
        storeIso((this.entities[follow] as ViewEntity).pose, this.sim, 0);
        if (mapToViewSurface(m, this.sim, 0, this.base, 0) && rescaleIso(kv, 1, this.base, 0, this.target, 0)) {
          if (panel.camera === 'follow') {
            followCamera(kv, this.target, 0, this.cam, 0);
            following = true;
          }
        } else {
          this.followed[p] = -1;
        }
      }
      if (!following) {
        identityIso(this.cam, 0);
      }
      // tiled copies this close to the ideal boundary are under a pixel: not drawn
      const cullR2 = kv < 0 ? (0.995 * 0.995) / -kv : 9;
      const bodyCullR2 = kv < 0 ? (0.9 * 0.9) / -kv : 9;
      // tiles
      const outline = shapes.domainOutline[p] as ShapeRange;
      const fill = shapes.domainFill[p] as ShapeRange;
      const tileCount = following ? tables.liftCount : 1;
      for (let q = 0; q < tileCount; q++) {
        if (!rescaleIso(kv, 1, tables.lifts, ISO * q, this.rec, 0)) {
          continue;
        }
        composeIso(kv, this.cam, 0, this.rec, 0, this.rec, 0);
        originOf(this.rec, 0, this.pt, 0);
        const r2 = (this.pt[0] as number) ** 2 + (this.pt[1] as number) ** 2;
        if (q > 0 && !(r2 < cullR2 * 1.2)) {
          continue;
        }
        // a_color is the outline's tint; the fill shader derives the tile's shade from its alpha
        this.tiles.push(this.rec, 0, 1, p, q === 0 ? 1.6 : 1.0, outline, fill, q === 0 ? TILE_OUTLINE_HOME : TILE_OUTLINE_OTHER);
      }
      // bodies
      let drawn = 0;
      for (let i = 0; i < n; i++) {
        const e = this.entities[i] as ViewEntity;
        storeIso(e.pose, this.sim, 0);
        if (!mapToViewSurface(m, this.sim, 0, this.base, 0)) {
          continue;
        }
        let count: number;
        if (following) {
          count = Math.min(tables.liftCount, MAX_IMAGES);
          for (let q = 0; q < count; q++) {
            composeIso(tables.surface.kappa, tables.lifts, ISO * q, this.base, 0, this.images, ISO * q);
          }
        } else {
          for (let c = 0; c < ISO; c++) {
            this.images[c] = this.base[c] as number;
          }
          count = 1 + ghostImages(tables, this.base, 0, e.radius, this.images, ISO, MAX_IMAGES - 1);
        }
        const shape = e.kind === 'ship' ? shapes.ship : e.kind === 'bullet' ? shapes.bullet : (shapes.rocks[Math.min(2, Math.max(0, e.size))] as ShapeRange);
        let rgba = ROCK_RGBA;
        if (e.kind !== 'rock') {
          const c = slotColor(e.slot);
          const alpha = e.kind === 'ship' && e.invulnerable && !blinkOn ? 0.3 : 1;
          rgba = e.kind === 'bullet' ? packRgba(0.5 + 0.5 * c[0], 0.5 + 0.5 * c[1], 0.5 + 0.5 * c[2], 1) : packRgba(c[0], c[1], c[2], alpha);
        }
        const width = e.kind === 'ship' ? 1.25 : e.kind === 'bullet' ? 1.6 : 1;
        for (let q = 0; q < count; q++) {
          if (!rescaleIso(kv, 1, this.images, ISO * q, this.rec, 0)) {
            continue;
          }
          if (following) {
            composeIso(kv, this.cam, 0, this.rec, 0, this.rec, 0);
            originOf(this.rec, 0, this.pt, 0);
            const r2 = (this.pt[0] as number) ** 2 + (this.pt[1] as number) ** 2;
            if (!(r2 < bodyCullR2)) {
              continue;
            }
          }
          this.bodies.push(this.rec, 0, e.radius, p, width, shape, NO_SHAPE, rgba);
          drawn++;
          if (e.kind === 'ship' && e.thrusting) {
            this.bodies.push(this.rec, 0, e.radius, p, 1, shapes.flame, NO_SHAPE, FLAME_RGBA);
          }
        }
      }
      this.panelBodies[p] = drawn;
      // the ideal boundary of κ < 0
      if (kv < -1e-3) {
        this.circle(p, 0, 0, 0.9995 / Math.sqrt(-kv), 128, 1.5, BOUNDARY_RGBA);
      }
      if (overlays && this.followed[p] !== undefined && (this.followed[p] as number) >= 0) {
        this.teaching(p, kv, m, following);
      }
    });
  }

  /** A chart circle as segments. */
  private circle(p: number, cx: number, cy: number, r: number, steps: number, width: number, rgba: number): void {
    let px = cx + r;
    let py = cy;
    for (let s = 1; s <= steps; s++) {
      const a = (2 * Math.PI * s) / steps;
      const x = cx + r * Math.cos(a);
      const y = cy + r * Math.sin(a);
      this.segments.push(px, py, x, y, p, width, rgba);
      px = x;
      py = y;
    }
  }

  /** The heading geodesic and a geodesic circle of the followed ship. */
  private teaching(p: number, kv: number, m: ViewMapping, following: boolean): void {
    const surf = m.tables.surface;
    // the body's forward geodesic: P(tan_κ(t/2)), t ∈ [0, L]
    const L = kv > 0.05 ? (0.985 * Math.PI) / Math.sqrt(kv) : 2.4 * surf.circumradius;
    const steps = 160;
    let prevX = 0;
    let prevY = 0;
    let prevG = '';
    for (let s = 0; s <= steps; s++) {
      const t = (L * s) / steps;
      applyIso(kv, this.target, 0, tanK(kv, t / 2), 0, this.pt, 0);
      let x = this.pt[0] as number;
      let y = this.pt[1] as number;
      let g = '';
      if (following) {
        applyIso(kv, this.cam, 0, x, y, this.pt, 0);
        x = this.pt[0] as number;
        y = this.pt[1] as number;
      } else if (Number.isFinite(x) && Number.isFinite(y) && 1 + kv * (x * x + y * y) > 1e-3) {
        try {
          const r = surf.reducePoint({ re: x, im: y });
          x = r.value.re;
          y = r.value.im;
          g = `${r.g.alpha.re.toFixed(5)},${r.g.alpha.im.toFixed(5)},${r.g.beta.re.toFixed(5)},${r.g.beta.im.toFixed(5)}`;
        } catch {
          continue;
        }
      }
      if (s > 0 && g === prevG && Number.isFinite(x) && Number.isFinite(prevX)) {
        this.segments.push(prevX, prevY, x, y, p, 1.2, HEADING_RGBA);
      }
      prevX = x;
      prevY = y;
      prevG = g;
    }
    // the geodesic circle of radius R around the ship (paper III.C)
    originOf(this.target, 0, this.pt, 0);
    let cx = this.pt[0] as number;
    let cy = this.pt[1] as number;
    if (following) {
      cx = 0;
      cy = 0;
    }
    const c = geodesicCircle(kv, { re: cx, im: cy }, TEACHING_CIRCLE_RADIUS);
    if (c !== null) {
      this.circle(p, c.center.re, c.center.im, c.radius, 72, 1.2, CIRCLE_RGBA);
    }
  }

  /** The entities of this frame for the debug hook (sim chart poses). */
  debugEntities(): DebugEntity[] {
    const out: DebugEntity[] = [];
    for (let i = 0; i < this.entityCount; i++) {
      const e = this.entities[i] as ViewEntity;
      const a = e.pose.alpha;
      const b = e.pose.beta;
      const d2 = a.re * a.re + a.im * a.im;
      out.push({
        id: e.id,
        kind: e.kind,
        x: (b.re * a.re - b.im * a.im) / d2,
        y: (b.re * a.im + b.im * a.re) / d2,
        theta: 2 * Math.atan2(a.im, a.re),
        parity: e.pose.parity,
        slot: e.slot,
      });
    }
    return out;
  }
}
