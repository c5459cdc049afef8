/**
 * The shape tables (pure: no GL): the CPU copies of the two float tables the shaders read with
 * `texelFetch` — segments (body models in metric units, domain outlines in chart coordinates)
 * and fill triangles — and where every shape sits in them (`ShapeTable`, for the scene builder).
 * The renderer uploads them when they change; the tests build scenes against the very same
 * ranges.
 */

import type { Surface } from '../geom/surface';
import type { ShapeRange } from './instances';
import type { DomainLod, ShapeTable } from './scene';
import { FLAME, SEGMENT_FLOATS, SegmentList, bodySegments, domainLevels, domainShape, dotSegment, type Outline } from './shapes';
import { viewLayers } from './viewmap';

/** Texels per row of the shape tables (the shaders' SEG_TEX_WIDTH / TRI_TEX_WIDTH). */
export const TABLE_WIDTH = 256;
/** Domain slots: one per panel and layer (two layers while κ cross-fades). */
export const DOMAIN_SLOTS = 6;
/** Segment table: body shapes first, then one slot per domain (every level of detail). */
export const BODY_SEGMENT_CAPACITY = 256;
export const SLOT_SEGMENT_CAPACITY = 320;
export const SEG_ROWS = Math.ceil(((BODY_SEGMENT_CAPACITY + DOMAIN_SLOTS * SLOT_SEGMENT_CAPACITY) * 2) / TABLE_WIDTH);
/** Triangle table: 2 rows (170 triangles) per domain slot. */
export const SLOT_TRIANGLE_CAPACITY = 170;
export const TRI_ROWS = 2 * DOMAIN_SLOTS;

const NONE: ShapeRange = { first: 0, count: 0 };

export class ShapeTables {
  /** Segment table: 2 texels (8 floats) per segment. */
  readonly segData = new Float32Array(TABLE_WIDTH * SEG_ROWS * 4);
  /** Triangle table: 1 texel (x, y, 0, 0) per vertex. */
  readonly triData = new Float32Array(TABLE_WIDTH * TRI_ROWS * 4);
  private bodyShapes: readonly Outline[] = [];
  private readonly panelKeys: string[] = ['', '', ''];
  /** Where the shapes are. */
  shapes: ShapeTable = {
    ship: NONE,
    flame: NONE,
    rocks: [NONE, NONE, NONE],
    rocksMid: [NONE, NONE, NONE],
    rocksLod: [NONE, NONE, NONE],
    rockDots: [NONE, NONE, NONE],
    bullet: NONE,
    bulletDot: NONE,
    domains: [[], [], []],
  };

  /**
   * Body outlines in the order ship, rock small/medium/large, bullet (MatchView.shapes), with
   * their coarser levels and dots. Returns whether the tables changed.
   */
  setBodyShapes(shapes: readonly Outline[]): boolean {
    if (shapes === this.bodyShapes) {
      return false;
    }
    this.bodyShapes = shapes;
    const list = new SegmentList();
    const range = (outline: Outline | undefined, open = false): ShapeRange => {
      const first = list.count;
      if (outline !== undefined && outline.length > 1) {
        bodySegments(list, outline, 1, open);
      }
      return { first, count: list.count - first };
    };
    // one straight piece per edge: bodies are ≤ 0.2 metric across, where a geodesic and the
    // chord of its ends differ by far less than a pixel at any κ and zoom
    const ship = range(shapes[0]);
    const rocks: [ShapeRange, ShapeRange, ShapeRange] = [range(shapes[1]), range(shapes[2]), range(shapes[3])];
    // rocks a few pixels across: 6, then 4 of their vertices
    const subsample = (o: Outline | undefined, m: number): Outline | undefined =>
      o === undefined || o.length <= m ? o : Array.from({ length: m }, (_, i) => o[Math.round((i * o.length) / m) % o.length] as readonly [number, number]);
    const rocksMid: [ShapeRange, ShapeRange, ShapeRange] = [range(subsample(shapes[1], 6)), range(subsample(shapes[2], 6)), range(subsample(shapes[3], 6))];
    const rocksLod: [ShapeRange, ShapeRange, ShapeRange] = [range(subsample(shapes[1], 4)), range(subsample(shapes[2], 4)), range(subsample(shapes[3], 4))];
    const bullet = range(shapes[4]);
    const dotFirst = list.count;
    if (shapes[4] !== undefined && shapes[4].length >= 4 && shapes[4].length % 2 === 0) {
      dotSegment(list, shapes[4]);
    }
    const bulletDot: ShapeRange = list.count > dotFirst ? { first: dotFirst, count: 1 } : bullet;
    const rockDot = (o: Outline | undefined, fallback: ShapeRange): ShapeRange => {
      if (o === undefined || o.length < 3) {
        return fallback;
      }
      const first = list.count;
      dotSegment(list, o, true);
      return { first, count: 1 };
    };
    const rockDots: [ShapeRange, ShapeRange, ShapeRange] = [rockDot(shapes[1], rocksLod[0]), rockDot(shapes[2], rocksLod[1]), rockDot(shapes[3], rocksLod[2])];
    const flame = range(FLAME, true);
    if (list.count > BODY_SEGMENT_CAPACITY) {
      throw new Error(`body shapes need ${list.count} segments, the table holds ${BODY_SEGMENT_CAPACITY}`);
    }
    this.segData.fill(0, 0, BODY_SEGMENT_CAPACITY * SEGMENT_FLOATS);
    this.segData.set(list.data, 0);
    this.shapes = { ...this.shapes, ship, rocks, rocksMid, rocksLod, rockDots, bullet, bulletDot, flame };
    return true;
  }

  /**
   * The domains drawn in panel p: the surfaces of κ (`viewLayers`: one, or two while κ
   * cross-fades), edges as κ-geodesics, every level of detail. Returns whether the tables changed.
   */
  setPanelDomain(p: number, kappa: number): boolean {
    const layers = viewLayers(kappa);
    const key = `${layers.map((l) => l.surface.name).join('+')}:${kappa}`;
    if (this.panelKeys[p] === key) {
      return false;
    }
    this.panelKeys[p] = key;
    const perLayer: DomainLod[][] = layers.map((layer, l) => {
      const surf: Surface = layer.surface;
      const slot = 2 * p + l;
      const { outline, fill, levels } = domainLevels(domainShape(surf), kappa);
      const segFirst = BODY_SEGMENT_CAPACITY + slot * SLOT_SEGMENT_CAPACITY;
      const segCount = Math.min(outline.count, SLOT_SEGMENT_CAPACITY);
      const s0 = segFirst * SEGMENT_FLOATS;
      this.segData.fill(0, s0, s0 + SLOT_SEGMENT_CAPACITY * SEGMENT_FLOATS);
      this.segData.set(outline.data.slice(0, segCount * SEGMENT_FLOATS), s0);
      const triFirst = slot * SLOT_TRIANGLE_CAPACITY;
      const triCount = Math.min(fill.length / 6, SLOT_TRIANGLE_CAPACITY);
      // the triangle table: one texel (x, y, 0, 0) per vertex
      const t0 = triFirst * 3 * 4;
      this.triData.fill(0, t0, t0 + SLOT_TRIANGLE_CAPACITY * 12);
      for (let v = 0; v < triCount * 3; v++) {
        this.triData[t0 + 4 * v] = fill[2 * v] as number;
        this.triData[t0 + 4 * v + 1] = fill[2 * v + 1] as number;
      }
      const clampRange = (first: number, count: number, base: number, cap: number): ShapeRange => {
        const f = Math.min(first, cap);
        return { first: base + f, count: Math.max(0, Math.min(count, cap - f)) };
      };
      return levels.map((lv) => {
        const outline = clampRange(lv.outlineFirst, lv.outlineCount, segFirst, segCount);
        return {
          outline,
          fill: clampRange(lv.fillFirst, lv.fillCount, triFirst, triCount),
          // side ends relative to the level's first segment, clamped into the level
          sides: lv.sides.map((e) => Math.max(0, Math.min(outline.count, e - lv.outlineFirst))),
        };
      });
    });
    const domains = [...this.shapes.domains];
    domains[p] = perLayer;
    this.shapes = { ...this.shapes, domains };
    return true;
  }
}
