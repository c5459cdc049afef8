/**
 * The frame builder: reads a `MatchView` and fills the per-frame tables (`instances.ts`) for up to
 * three panels (pure: no GL, no DOM; `scene.test.ts` runs it on the demo view). Per panel and per
 * layer of its κ (one surface, or two cross-fading ones between integer κ: `viewLayers`):
 *
 * 1. every entity's sim pose is mapped into the shown geometry (`viewmap.ts`, §8 (i)): rescaled,
 *    reduced on the layer's surface, expressed in the shown κ;
 * 2. domain camera: the body and its ghosts near glued edges (mirrored across RP²'s rim);
 *    follow camera: `C·g·P` for g ∈ {id} ∪ N with `C = R_{π/2}·P_ship⁻¹`, and the tiles `C·g·D`
 *    (the {8,8} tiling on the genus-2 surface, 3×3 squares on the torus, both hemispheres on RP²).
 *    A tile is drawn only if its footprint on screen is in the panel and at least
 *    {@link TILE_MIN_PX} across, at a level of detail chosen by that size; a body's image only if
 *    its tile is drawn and the body is at least {@link BODY_MIN_PX} in radius, small ones with
 *    fewer segments or as one-quad dots (a copy a pixel across costs SwiftShader as many
 *    triangles as a near one); in a κ morph the copies fade out ({@link copyFade}).
 *    Explosion debris (`particles.ts`) is placed the same way, on geodesics of the shown κ, as
 *    one-quad discs in the bodies' items (no draw call of its own);
 * 3. overlays (`overlays.ts`): the ideal boundary (κ < 0) and, when teaching overlays are on,
 *    the followed ship's heading geodesic and a geodesic circle around it.
 */

import { smoothstep } from '../geom/interpolate';
import {
  type Isometry,
  type MutIsometry,
  composeInto,
  copyIsometry,
  newIsometry,
  positionInto,
  setIdentity,
} from '../geom/isometry';
import { rescalePoseInto, samePlacement } from '../geom/pose';
import type { Surface } from '../geom/surface';
import { surface as surfaceOf } from '../geom/surface';
import { arctanK } from '../geom/trig';
import type { MatchView, ViewEntity } from '../net/view';
import type { MutComplex } from '../geom/complex';
import { type CameraMode, fitDisplayRadius, followCamera, project } from './camera';
import { followedIndex } from './follow';
import { InstanceBuffer, ItemBuffer, SegmentBuffer, type ShapeRange, packRgba } from './instances';
import { OverlayBuilder } from './overlays';
import type { ParticlePool } from './particles';
import { PanelScale } from './screensize';
import { MORPH_BAND, type ViewMapping, mapToViewSurface, viewChartRadius, viewMappings } from './viewmap';

/** What one panel shows. */
export interface PanelView {
  /** The curvature shown (−1 … 1, continuous). */
  readonly kappa: number;
  /** Projection parameter u: 0 Klein/gnomonic, ½ Poincaré/stereographic, 1 Gans/hemisphere. */
  readonly projection: number;
  readonly camera: CameraMode;
  /** The panel's size in framebuffer pixels (culling, levels of detail); 720 × 720 if left out. */
  readonly widthPx?: number;
  readonly heightPx?: number;
}

/** One level of detail of a drawn domain in the renderer's tables. */
export interface DomainLod {
  readonly outline: ShapeRange;
  readonly fill: ShapeRange;
  /** Side j's segments are `outline.first + [sides[j], sides[j+1])` (one entry per side and the end). */
  readonly sides: readonly number[];
}

/** Where the shapes are in the renderer's tables. */
export interface ShapeTable {
  readonly ship: ShapeRange;
  readonly flame: ShapeRange;
  /** By rock size 0 small, 1 medium, 2 large. */
  readonly rocks: readonly [ShapeRange, ShapeRange, ShapeRange];
  /** The rocks with 6 and with 4 of their vertices, for rocks a few pixels across. */
  readonly rocksMid: readonly [ShapeRange, ShapeRange, ShapeRange];
  readonly rocksLod: readonly [ShapeRange, ShapeRange, ShapeRange];
  readonly bullet: ShapeRange;
  /** A bullet as one smooth square (drawn when it is under {@link DOT_MAX_PX} in radius). */
  readonly bulletDot: ShapeRange;
  /** Rocks as one smooth disc (tiled copies under {@link DOT_MAX_PX} in radius). */
  readonly rockDots: readonly [ShapeRange, ShapeRange, ShapeRange];
  /** Per panel, per layer of its κ (`viewLayers` order): the domain's levels of detail, finest first. */
  readonly domains: readonly (readonly (readonly DomainLod[])[])[];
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
const TILE_OUTLINE_HOME = packRgba(1, 1, 1, 1);
const TILE_OUTLINE_OTHER = packRgba(1, 1, 1, 0.4);
/** Another tile's side drawn once where the two tiles that share it both drew it before (1 − 0.6²). */
const TILE_OUTLINE_SHARED = packRgba(1, 1, 1, 0.64);
/** Fill shades (times the renderer's fill colour): the home tile, the others. */
const SHADE_HOME = 1;
const SHADE_OTHER = 0.67;


/** Tiles smaller than this on screen (diameter, px) are not drawn, nor the bodies in them. */
export const TILE_MIN_PX = 4;
/**
 * Levels of detail of a tile by its footprint's diameter on screen (`DOMAIN_LODS`): at least
 * LOD0_PX 16 pieces a side and the chevrons (2 px and more), at least LOD1_PX 6 a side, at
 * least LOD2_PX 3, below that 2 (each piece's chord within ~0.4 px of the geodesic).
 */
export const LOD0_PX = 240;
export const LOD1_PX = 100;
export const LOD2_PX = 36;
/**
 * Tiled copies of bodies smaller than this (radius, px) are not drawn; bullets, a pixel or two
 * at home, down to BULLET_MIN_PX (as dots).
 */
export const BODY_MIN_PX = 1.5;
export const BULLET_MIN_PX = 0.6;
/** Tiled copies of rocks smaller than this (radius, px) are drawn with 6 segments, then 4. */
export const ROCK_MID_PX = 8;
export const ROCK_LOD_PX = 4;
/**
 * Bullets and tiled copies of rocks smaller than this (radius, px) are drawn as one smooth
 * square (bullets) or disc (rocks): their outline's line already closes the hole there, so the
 * dot is the same picture in one quad instead of four to eleven.
 */
export const DOT_MAX_PX = 2.2;

/** Most images of one body (itself and N: 49 on the octagon). */
const MAX_IMAGES = 64;
/** Most layers of a panel (a cross-fade of two surfaces). */
const MAX_LAYERS = 2;

const DEFAULT_PANEL_PX = 720;

/**
 * The opacity of the follow view's tiled copies of a surface of curvature κs shown in κ: 1 at
 * κ = κs, 0 from |κ − κs| = MORPH_BAND on (smoothstep between).
 */
export function copyFade(kappa: number, kappaS: number): number {
  return 1 - smoothstep(Math.min(1, Math.abs(kappa - kappaS) / MORPH_BAND));
}

/** Records compared by `samePlacement`: equal up to this (chart units). */
const SAME_PLACE_TOLERANCE = 1e-9;

function records(n: number): MutIsometry[] {
  return Array.from({ length: n }, newIsometry);
}

export class SceneBuilder {
  /** Every body/tile instance of the frame. */
  readonly instances = new InstanceBuffer(32768);
  /** Outline quads of the tiles (drawn under the free segments), then of the bodies. */
  readonly tileQuads = new ItemBuffer(32768);
  readonly bodyQuads = new ItemBuffer(262144);
  /** Fill triangles of the tiles, panel after panel. */
  readonly fillTriangles = new ItemBuffer(32768);
  /** Per panel: the end of its fill triangles in `fillTriangles` (the renderer scissors each panel). */
  readonly fillPanelEnd = [0, 0, 0];
  readonly segments = new SegmentBuffer(8192);
  /** The entities of this frame (reused objects). */
  readonly entities: ViewEntity[] = [];
  entityCount = 0;
  /** Tile and body instances of this frame. */
  tileCount = 0;
  bodyCount = 0;
  /** Debris instances of this frame (`particles.ts`; included in `bodyCount`). */
  debrisCount = 0;
  /** Whether a panel cross-fades two domains this frame (the fills are added, not overwritten). */
  fillAdditive = false;
  /** Per panel: instances of bodies drawn (ghosts and tiles included). */
  readonly panelBodies = [0, 0, 0];
  /** The slot whose ship the camera follows when the viewer has none (out of lives, spectating); −1: the first. */
  watch = -1;
  /** Per panel: the index of the entity the camera and overlays follow, −1 if none. */
  readonly followed = [-1, -1, -1];
  /** Per panel: the camera used (follow only with a followed ship) and the display radius. */
  readonly modes: CameraMode[] = ['domain', 'domain', 'domain'];
  readonly displayRadius = [1, 1, 1];
  private readonly mappings: ViewMapping[][] = [[], [], []];
  private readonly mappingKeys = ['', '', ''];
  /** Per layer: the body reduced on the layer's surface. */
  private readonly base = records(MAX_LAYERS);
  private readonly baseOk = [false, false];
  private readonly images = records(MAX_IMAGES);
  /** Which lift each image is (follow view), −1 for the body itself and its ghosts. */
  private readonly imageLift = new Int32Array(MAX_IMAGES);
  private readonly rec = newIsometry();
  /** Per layer: the camera and the followed ship in the shown κ. */
  private readonly cam = records(MAX_LAYERS);
  private readonly target = records(MAX_LAYERS);
  /** Per layer: the opacity of the follow view's tiled copies (`copyFade`). */
  private readonly copyFade = [1, 1];
  /** Per layer × lift: whether the tile is drawn (follow view). */
  private readonly tileDrawn = new Uint8Array(MAX_LAYERS * MAX_IMAGES);
  /** Per layer × lift: the most pixels per metric unit anywhere in the tile (follow view). */
  private readonly tileScale = new Float64Array(MAX_LAYERS * MAX_IMAGES);
  /** Per lift of the layer being built: level of detail, placed record. */
  private readonly tileLod = new Int8Array(MAX_IMAGES);
  private readonly tileInst = new Int32Array(MAX_IMAGES);
  private readonly tileRec = records(MAX_IMAGES);
  private readonly overlays = new OverlayBuilder(this.segments);
  /** Per panel of the last build: the first layer's camera; κ shown, projection u, px per unit. */
  private readonly panelCam = records(3);
  private readonly panelProj = new Float64Array(9);
  private readonly screenRec = newIsometry();
  private readonly screenPt: MutComplex = { re: 0, im: 0 };
  private readonly screenTmp = new Float64Array(3);
  /** Culling of the current panel: pixels per unit, half extents, screen sizes. */
  private readonly scale = new PanelScale();

  /** The mappings of panel `p` onto the layers of κ (cached while κ and the sim surface stay). */
  mappingsOf(p: number, sim: Surface, kappa: number): ViewMapping[] {
    const key = `${sim.name}:${kappa}`;
    if (this.mappingKeys[p] !== key) {
      this.mappingKeys[p] = key;
      this.mappings[p] = viewMappings(sim, kappa);
    }
    return this.mappings[p] as ViewMapping[];
  }

  /** Fill every table for this frame. */
  build(view: MatchView, panels: readonly PanelView[], shapes: ShapeTable, overlays: boolean, nowMs: number, particles: ParticlePool | null = null): void {
    this.instances.clear();
    this.tileQuads.clear();
    this.bodyQuads.clear();
    this.fillTriangles.clear();
    this.segments.clear();
    this.tileCount = 0;
    this.bodyCount = 0;
    this.debrisCount = 0;
    this.fillAdditive = false;
    const n = view.entities(nowMs, this.entities);
    this.entityCount = n;
    particles?.update(nowMs);
    const sim = surfaceOf(view.surface);
    const blinkOn = Math.floor(nowMs / 130) % 2 === 0;
    panels.forEach((panel, p) => {
      const layers = this.mappingsOf(p, sim, panel.kappa);
      const nl = layers.length;
      if (nl > 1) {
        this.fillAdditive = true;
      }
      const kv = panel.kappa;
      const u = panel.projection;
      // the followed ship: own, else the watched one, else the first ship (follow.ts)
      const follow = followedIndex(this.entities, n, view.mySlot, this.watch);
      let placed = follow >= 0;
      if (follow >= 0) {
        const pose = (this.entities[follow] as ViewEntity).pose;
        for (let l = 0; l < nl && placed; l++) {
          const base = this.base[l] as MutIsometry;
          placed =
            mapToViewSurface(layers[l] as ViewMapping, pose, base) &&
            rescalePoseInto(kv, 1, base, this.target[l] as MutIsometry);
        }
      }
      this.followed[p] = placed ? follow : -1;
      const following = placed && panel.camera === 'follow';
      for (let l = 0; l < nl; l++) {
        if (following) {
          followCamera(kv, this.target[l] as MutIsometry, this.cam[l] as MutIsometry);
        } else {
          setIdentity(this.cam[l] as MutIsometry);
        }
      }
      // the tiled copies of the follow view exist only at the surface's own κ (elsewhere the
      // lifts neither tile nor cover the κ-plane: gaps and overlaps that grow with the distance):
      // they fade out over MORPH_BAND from it, and a morph in between shows the home tile only
      for (let l = 0; l < nl; l++) {
        this.copyFade[l] = following ? copyFade(kv, (layers[l] as ViewMapping).surface.kappa) : 1;
      }
      // both layers see the followed ship at the same place: their cameras agree
      const sameCamera = nl < 2 || samePlacement(this.cam[0] as MutIsometry, this.cam[1] as MutIsometry, SAME_PLACE_TOLERANCE);
      const mode: CameraMode = following ? 'follow' : 'domain';
      const dispR = fitDisplayRadius(mode, kv, u, viewChartRadius(kv));
      const w = panel.widthPx ?? DEFAULT_PANEL_PX;
      const h = panel.heightPx ?? DEFAULT_PANEL_PX;
      this.modes[p] = mode;
      this.displayRadius[p] = dispR;
      this.scale.set(w, h, dispR);
      copyIsometry(this.panelCam[p] as MutIsometry, this.cam[0] as MutIsometry);
      this.panelProj[3 * p] = kv;
      this.panelProj[3 * p + 1] = u;
      this.panelProj[3 * p + 2] = this.scale.pxPerUnit;

      // tiles
      for (let l = 0; l < nl; l++) {
        this.tiles(p, l, layers[l] as ViewMapping, kv, u, following, shapes);
      }
      this.fillPanelEnd[p] = this.fillTriangles.count;

      // bodies
      let drawn = 0;
      for (let i = 0; i < n; i++) {
        const e = this.entities[i] as ViewEntity;
        for (let l = 0; l < nl; l++) {
          this.baseOk[l] = mapToViewSurface(layers[l] as ViewMapping, e.pose, this.base[l] as MutIsometry);
        }
        // drawn once (at full opacity) where both layers put the body at the same place
        const shared =
          nl === 2 &&
          this.baseOk[0] === true &&
          this.baseOk[1] === true &&
          sameCamera &&
          samePlacement(this.base[0] as MutIsometry, this.base[1] as MutIsometry, SAME_PLACE_TOLERANCE);
        const shape = e.kind === 'ship' ? shapes.ship : e.kind === 'bullet' ? shapes.bullet : (shapes.rocks[Math.min(2, Math.max(0, e.size))] as ShapeRange);
        const size = Math.min(2, Math.max(0, e.size));
        const small = e.kind === 'rock' ? (shapes.rocksLod[size] as ShapeRange) : e.kind === 'bullet' ? shapes.bulletDot : shape;
        const mid = e.kind === 'rock' ? (shapes.rocksMid[size] as ShapeRange) : shape;
        const dot = e.kind === 'rock' ? (shapes.rockDots[size] as ShapeRange) : shapes.bulletDot;
        const dotted = e.kind === 'bullet';
        const minPx = dotted ? BULLET_MIN_PX : BODY_MIN_PX;
        let rgba = ROCK_RGBA;
        let alpha = 1;
        if (e.kind !== 'rock') {
          const c = slotColor(e.slot);
          alpha = e.kind === 'ship' && e.invulnerable && !blinkOn ? 0.3 : 1;
          rgba = e.kind === 'bullet' ? packRgba(0.5 + 0.5 * c[0], 0.5 + 0.5 * c[1], 0.5 + 0.5 * c[2], 1) : packRgba(c[0], c[1], c[2], 1);
        }
        const width = e.kind === 'ship' ? 1.25 : e.kind === 'bullet' ? 1.6 : 1;
        for (let l = 0; l < nl; l++) {
          if (this.baseOk[l] !== true) {
            continue;
          }
          const m = layers[l] as ViewMapping;
          const view = m.surface;
          const base = this.base[l] as MutIsometry;
          const fade = this.copyFade[l] as number;
          const count = this.placeImages(l, view, base, e.radius, minPx, following);
          for (let q = 0; q < count; q++) {
            const itself = this.imageLift[q] === 0;
            // a shared body itself is drawn by the first layer; its ghosts and copies by both
            if (shared && itself && l > 0) {
              continue;
            }
            const a = alpha * (shared && itself ? 1 : m.weight) * (itself ? 1 : fade);
            if (!rescalePoseInto(kv, 1, this.images[q] as MutIsometry, this.rec)) {
              continue;
            }
            let use = shape;
            if (following) {
              composeInto(kv, this.cam[l] as MutIsometry, this.rec, this.rec);
            }
            if (following && !itself) {
              const rpx = this.scale.bodyPixels(kv, u, e.radius, this.rec);
              if (!(rpx >= minPx)) {
                continue;
              }
              if (rpx < DOT_MAX_PX && e.kind !== 'ship') {
                use = dot;
              } else if (rpx < ROCK_LOD_PX) {
                use = small;
              } else if (rpx < ROCK_MID_PX) {
                use = mid;
              }
            } else if (dotted && this.scale.bodyPixels(kv, u, e.radius, this.rec) < DOT_MAX_PX) {
              use = dot;
            }
            const inst = this.instances.push(this.rec, e.radius, p, width, rgba, a);
            if (inst < 0 || !this.bodyQuads.push(inst, use.first, use.count)) {
              continue;
            }
            this.bodyCount++;
            drawn++;
            if (e.kind === 'ship' && e.thrusting) {
              const f = this.instances.push(this.rec, e.radius, p, 1, FLAME_RGBA, a);
              if (f >= 0 && this.bodyQuads.push(f, shapes.flame.first, shapes.flame.count)) {
                this.bodyCount++;
              }
            }
          }
        }
      }
      if (particles !== null && particles.visible) {
        drawn += this.debris(p, particles, layers, kv, u, following, sameCamera, shapes);
      }
      this.panelBodies[p] = drawn;
      // the ideal boundary of κ < 0
      if (kv < -1e-3) {
        this.overlays.circle(p, 0, 0, 0.9995 / Math.sqrt(-kv), 128, 1.5, BOUNDARY_RGBA);
      }
      if (overlays && placed) {
        this.overlays.teaching(p, kv, u, layers[0] as ViewMapping, following, this.target[0] as MutIsometry, this.cam[0] as MutIsometry, this.scale.pxPerUnit);
      }
    });
  }

  /**
   * The images of a body at `base` (reduced on layer l's surface `view`) into `images` (and which
   * lift each is into `imageLift`); returns their count. Follow view: its copy in every drawn tile
   * where it might be `minPx` in radius; domain view: itself and its ghosts near glued sides.
   */
  private placeImages(l: number, view: Surface, base: MutIsometry, radius: number, minPx: number, following: boolean): number {
    let count = 0;
    if (following) {
      const fade = this.copyFade[l] as number;
      for (let q = 0; q < (fade > 0 ? view.lifts.length : 1) && count < MAX_IMAGES; q++) {
        // a copy in tile q is drawn if the tile is, and might be minPx in radius there
        if (this.tileDrawn[l * MAX_IMAGES + q] !== 0 && (q === 0 || radius * (this.tileScale[l * MAX_IMAGES + q] as number) >= minPx)) {
          composeInto(view.kappa, view.lifts[q] as Isometry, base, this.images[count] as MutIsometry);
          this.imageLift[count] = q;
          count++;
        }
      }
      return count;
    }
    copyIsometry(this.images[0] as MutIsometry, base);
    this.imageLift[0] = 0;
    count = 1 + view.ghostsInto(base, radius, this.images, 1, MAX_IMAGES - 1);
    for (let q = 1; q < count; q++) {
      this.imageLift[q] = -1;
    }
    return count;
  }

  /**
   * The explosion debris of panel p (`particles.ts`): each live particle placed on every layer
   * as a body is (its geodesic in the shown κ, reduced on the layer's surface), its images as
   * bodies' (ghosts, tiled copies, the cross-fade), each one disc appended to the bodies' items:
   * no draw call of its own. Returns the instances drawn.
   */
  private debris(p: number, pool: ParticlePool, layers: readonly ViewMapping[], kv: number, u: number, following: boolean, sameCamera: boolean, shapes: ShapeTable): number {
    const nl = layers.length;
    const dot = shapes.rockDots[0];
    let drawn = 0;
    for (let j = 0; j < pool.liveCount; j++) {
      const i = pool.live[j] as number;
      const radius = pool.radius[i] as number;
      for (let l = 0; l < nl; l++) {
        this.baseOk[l] = pool.viewPoseInto(i, layers[l] as ViewMapping, kv, this.base[l] as MutIsometry);
      }
      const shared =
        nl === 2 &&
        this.baseOk[0] === true &&
        this.baseOk[1] === true &&
        sameCamera &&
        samePlacement(this.base[0] as MutIsometry, this.base[1] as MutIsometry, SAME_PLACE_TOLERANCE);
      const rgba = packRgba(pool.r[i] as number, pool.g[i] as number, pool.b[i] as number, 1);
      for (let l = 0; l < nl; l++) {
        if (this.baseOk[l] !== true) {
          continue;
        }
        const m = layers[l] as ViewMapping;
        const fade = this.copyFade[l] as number;
        const count = this.placeImages(l, m.surface, this.base[l] as MutIsometry, radius, BODY_MIN_PX, following);
        for (let q = 0; q < count; q++) {
          const itself = this.imageLift[q] === 0;
          if ((shared && itself && l > 0) || !rescalePoseInto(kv, 1, this.images[q] as MutIsometry, this.rec)) {
            continue;
          }
          if (following) {
            composeInto(kv, this.cam[l] as MutIsometry, this.rec, this.rec);
            if (!itself && !(this.scale.bodyPixels(kv, u, radius, this.rec) >= BODY_MIN_PX)) {
              continue;
            }
          }
          const a = (pool.alpha[i] as number) * (shared && itself ? 1 : m.weight) * (itself ? 1 : fade);
          const inst = this.instances.push(this.rec, radius, p, 1, rgba, a);
          if (inst >= 0 && this.bodyQuads.push(inst, dot.first, dot.count)) {
            this.bodyCount++;
            this.debrisCount++;
            drawn++;
          }
        }
      }
    }
    return drawn;
  }

  /**
   * The tiles of layer l of panel p: the domain, and in the follow view its neighbours that are
   * on screen and at least TILE_MIN_PX across, each at the level of detail of its size. A side
   * shared by two drawn tiles is drawn once, by the finer (then the lower-numbered) of the two.
   */
  private tiles(p: number, l: number, m: ViewMapping, kv: number, u: number, following: boolean, shapes: ShapeTable): void {
    const view = m.surface;
    const lods = shapes.domains[p]?.[l];
    const fade = this.copyFade[l] as number;
    const count = following && fade > 0 ? Math.min(view.lifts.length, MAX_IMAGES) : 1;
    const drawn = this.tileDrawn;
    const base = l * MAX_IMAGES;
    drawn.fill(0, base, base + MAX_IMAGES);
    // the drawn domain's metric circumradius in the shown κ (its vertices keep their chart places)
    const R = 2 * arctanK(kv, view.chartCircumradius);
    for (let q = 0; q < count; q++) {
      this.tileInst[q] = -1;
      if (!rescalePoseInto(kv, 1, view.lifts[q] as Isometry, this.rec)) {
        // a tile around the point at infinity (RP²'s far hemisphere in the follow view): not
        // drawn itself, but the bodies on it are
        if (following) {
          drawn[base + q] = 2;
          this.tileScale[base + q] = Infinity;
        }
        continue;
      }
      composeInto(kv, this.cam[l] as MutIsometry, this.rec, this.rec);
      let lod = 0;
      if (following) {
        const size = this.scale.footprint(kv, u, R, this.rec);
        if (q > 0 && !(size >= TILE_MIN_PX)) {
          continue;
        }
        lod = size >= LOD0_PX ? 0 : size >= LOD1_PX ? 1 : size >= LOD2_PX ? 2 : 3;
      }
      drawn[base + q] = 1;
      this.tileScale[base + q] = following ? this.scale.footprintScale : Infinity;
      this.tileLod[q] = lod;
      copyIsometry(this.tileRec[q] as MutIsometry, this.rec);
    }
    if (lods === undefined || lods.length === 0) {
      return;
    }
    const sides = view.sides.length;
    const dedupe = view.across.length > 0;
    for (let q = 0; q < count; q++) {
      if (drawn[base + q] !== 1) {
        continue;
      }
      const lod = this.tileLod[q] as number;
      const level = lods[Math.min(lod, lods.length - 1)] as DomainLod;
      const home = q === 0;
      const rgba = home ? TILE_OUTLINE_HOME : dedupe ? TILE_OUTLINE_SHARED : TILE_OUTLINE_OTHER;
      const w = home ? m.weight : m.weight * fade;
      const inst = this.instances.push(this.tileRec[q] as MutIsometry, 1, p, home ? 1.6 : 1.0, rgba, w, home ? SHADE_HOME : SHADE_OTHER, w);
      if (inst < 0) {
        continue;
      }
      this.tileCount++;
      this.tileInst[q] = inst;
      const ends = level.sides;
      if (!dedupe || ends.length !== sides + 1) {
        this.tileQuads.push(inst, level.outline.first, level.outline.count);
        continue;
      }
      for (let j = 0; j < sides; j++) {
        const r = view.across[q * sides + j] as number;
        if (r >= 0 && r < count && drawn[base + r] === 1) {
          const lr = this.tileLod[r] as number;
          if (lr < lod || (lr === lod && r < q)) {
            continue; // the neighbour draws this side
          }
        }
        const a = ends[j] as number;
        const b = ends[j + 1] as number;
        this.tileQuads.push(inst, level.outline.first + a, b - a);
      }
    }
    // fills, the home tile last: where off-κ copies overlap it (a morph) it stays on top
    for (let q = count - 1; q >= 0; q--) {
      const inst = this.tileInst[q] as number;
      if (inst >= 0) {
        const level = lods[Math.min(this.tileLod[q] as number, lods.length - 1)] as DomainLod;
        this.fillTriangles.push(inst, level.fill.first, level.fill.count);
      }
    }
  }

  /** The κ shown in panel `p` of the last frame (NaN if there is no such panel). */
  panelKappa(p: number): number {
    return p < this.panelProj.length / 3 ? (this.panelProj[3 * p] as number) : Number.NaN;
  }

  /**
   * Where the sim pose `pose` is drawn in panel p of the last build (its first layer's image of
   * the body itself: no ghost or tiled copy), in framebuffer pixels from the panel's centre
   * (x right, y up) into `out`; false if it is not placed or behind the projection's centre.
   * For HTML overlays (name tags) and the debug hook.
   */
  screenOf(p: number, sim: Surface, pose: Isometry, out: Float64Array): boolean {
    const m = this.mappings[p]?.[0];
    const rec = this.screenRec;
    const kv = this.panelProj[3 * p] as number;
    if (m === undefined || !mapToViewSurface(m, pose, rec) || !rescalePoseInto(kv, 1, rec, rec) || m.simKappa !== sim.kappa) {
      return false;
    }
    if (this.modes[p] === 'follow') {
      composeInto(kv, this.panelCam[p] as MutIsometry, rec, rec);
    }
    const z = positionInto(rec, this.screenPt);
    project(kv, this.panelProj[3 * p + 1] as number, z.re, z.im, this.screenTmp);
    const px = this.panelProj[3 * p + 2] as number;
    out[0] = (this.screenTmp[0] as number) * px;
    out[1] = (this.screenTmp[1] as number) * px;
    return (this.screenTmp[2] as number) > 1e-9 && Number.isFinite(out[0]) && Number.isFinite(out[1]);
  }

  /** The entities of this frame for the debug hook (sim chart poses). */
  debugEntities(): DebugEntity[] {
    const out: DebugEntity[] = [];
    for (let i = 0; i < this.entityCount; i++) {
      const e = this.entities[i] as ViewEntity;
      const a = positionInto(e.pose, { re: 0, im: 0 });
      out.push({
        id: e.id,
        kind: e.kind,
        x: a.re,
        y: a.im,
        theta: 2 * Math.atan2(e.pose.alpha.im, e.pose.alpha.re),
        parity: e.pose.parity,
        slot: e.slot,
      });
    }
    return out;
  }
}
