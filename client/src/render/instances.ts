/**
 * The per-frame tables the shaders pull their vertices from (`shaders/tables.glsl`): caller-owned
 * typed arrays filled in place every frame (no allocation), then uploaded with one
 * `texSubImage2D` each.
 *
 * - **Instances** (16 floats = 4 RGBA32F texels): every body, ghost and tiled copy, and every tile
 *   of the domain: `α.re α.im β.re β.im | parity scale panel width | r g b a |
 *   fillShade fillWeight 0 0`.
 * - **Items** (one uint32 each): the pieces drawn, `instance << 12 | piece`, the piece being the
 *   index of a segment (one quad) or a fill triangle in the shape tables. A frame draws exactly
 *   the pieces it lists, so tiles at different levels of detail and bodies with 4 or 11 segments
 *   share one draw without padding.
 * - **Free segments** (12 floats = 3 texels): `A.x A.y B.x B.y | panel width prev next | r g b a`,
 *   `prev`/`next` the offset of the joined neighbour record (0: a capped end).
 */

import type { Isometry } from '../geom/isometry';

/** Floats per body/tile instance. */
export const INSTANCE_FLOATS = 16;
/** Floats per free segment. */
export const SEGMENT_INSTANCE_FLOATS = 12;
/** Segments and triangles the shape tables may hold: an item keeps the piece in 12 bits. */
export const MAX_PIECES = 4096;
/** Instances a frame may have: an item keeps the instance in 20 bits. */
export const MAX_INSTANCES = 1 << 20;

/** `rgba` (0…1 each) as the little-endian uint32 of four normalised bytes. */
export function packRgba(r: number, g: number, b: number, a: number): number {
  const c = (x: number): number => Math.max(0, Math.min(255, Math.round(x * 255)));
  return (c(r) | (c(g) << 8) | (c(b) << 16) | (c(a) << 24)) >>> 0;
}

/** A shape's range in a table: first item and count. */
export interface ShapeRange {
  readonly first: number;
  readonly count: number;
}

export const NO_SHAPE: ShapeRange = { first: 0, count: 0 };

/** Body and tile instances. */
export class InstanceBuffer {
  readonly floats: Float32Array;
  /** Instances written this frame. */
  count = 0;

  constructor(readonly capacity: number) {
    this.floats = new Float32Array(capacity * INSTANCE_FLOATS);
  }

  clear(): void {
    this.count = 0;
  }

  /**
   * Append an instance: the pose record `g` (normalised for the panel's κ), the body's
   * scale (metric radius; 1 for chart shapes), panel, line width factor, the colour (packed rgba)
   * with its alpha multiplied by `alpha`, and the fill's shade and weight (tiles). Returns the
   * instance's index, or −1 when full (the instance is dropped).
   */
  push(
    g: Isometry,
    scale: number,
    panel: number,
    width: number,
    rgba: number,
    alpha = 1,
    fillShade = 0,
    fillWeight = 0,
  ): number {
    if (this.count >= this.capacity || this.count >= MAX_INSTANCES) {
      return -1;
    }
    const f = this.floats;
    const o = this.count * INSTANCE_FLOATS;
    f[o] = g.alpha.re;
    f[o + 1] = g.alpha.im;
    f[o + 2] = g.beta.re;
    f[o + 3] = g.beta.im;
    f[o + 4] = g.parity;
    f[o + 5] = scale;
    f[o + 6] = panel;
    f[o + 7] = width;
    f[o + 8] = (rgba & 0xff) / 255;
    f[o + 9] = ((rgba >>> 8) & 0xff) / 255;
    f[o + 10] = ((rgba >>> 16) & 0xff) / 255;
    f[o + 11] = (((rgba >>> 24) & 0xff) / 255) * alpha;
    f[o + 12] = fillShade;
    f[o + 13] = fillWeight;
    f[o + 14] = 0;
    f[o + 15] = 0;
    return this.count++;
  }
}

/** The pieces to draw: `instance << 12 | piece`. */
export class ItemBuffer {
  readonly items: Uint32Array;
  count = 0;

  constructor(readonly capacity: number) {
    this.items = new Uint32Array(capacity);
  }

  clear(): void {
    this.count = 0;
  }

  /** Pieces `first … first + count − 1` (table indices) of `instance`. False (nothing added) when they do not fit. */
  push(instance: number, first: number, count: number): boolean {
    if (instance < 0 || instance >= MAX_INSTANCES || first < 0 || this.count + count > this.capacity || first + count > MAX_PIECES) {
      return false;
    }
    const it = this.items;
    const base = (instance << 12) >>> 0;
    let n = this.count;
    for (let s = 0; s < count; s++) {
      it[n++] = (base | (first + s)) >>> 0;
    }
    this.count = n;
    return true;
  }
}

/** Free segments (chart coordinates of a panel). */
export class SegmentBuffer {
  readonly floats: Float32Array;
  count = 0;

  constructor(readonly capacity: number) {
    this.floats = new Float32Array(capacity * SEGMENT_INSTANCE_FLOATS);
  }

  clear(): void {
    this.count = 0;
  }

  /**
   * Append a segment; `join`: it starts where the previous one ends and continues it (the shared
   * end is mitred on both). Returns false when full.
   */
  push(ax: number, ay: number, bx: number, by: number, panel: number, width: number, rgba: number, join = false): boolean {
    if (this.count >= this.capacity) {
      return false;
    }
    const f = this.floats;
    const o = this.count * SEGMENT_INSTANCE_FLOATS;
    f[o] = ax;
    f[o + 1] = ay;
    f[o + 2] = bx;
    f[o + 3] = by;
    f[o + 4] = panel;
    f[o + 5] = width;
    f[o + 6] = 0;
    f[o + 7] = 0;
    f[o + 8] = (rgba & 0xff) / 255;
    f[o + 9] = ((rgba >>> 8) & 0xff) / 255;
    f[o + 10] = ((rgba >>> 16) & 0xff) / 255;
    f[o + 11] = ((rgba >>> 24) & 0xff) / 255;
    if (join && this.count > 0) {
      f[o - SEGMENT_INSTANCE_FLOATS + 7] = 1;
      f[o + 6] = -1;
    }
    this.count++;
    return true;
  }

  /** Join the last segment to segment `first` (a closed loop: its end meets `first`'s start). */
  closeLoop(first: number): void {
    const last = this.count - 1;
    if (last <= first) {
      return;
    }
    this.floats[last * SEGMENT_INSTANCE_FLOATS + 7] = first - last;
    this.floats[first * SEGMENT_INSTANCE_FLOATS + 6] = last - first;
  }
}
