/**
 * Instance buffers: caller-owned typed arrays filled in place every frame (no allocation), then
 * uploaded with one `bufferSubData` each.
 *
 * Body / tile instance (13 floats = 52 bytes), shaders' `a_pose a_misc a_shape a_color`:
 * `α.re α.im β.re β.im | parity scale panel width | outlineFirst outlineCount fillFirst fillCount | rgba8`.
 * Segment instance (9 floats = 36 bytes), `a_ends a_info a_color`:
 * `A.x A.y B.x B.y | panel width 0 0 | rgba8`.
 */

/** Floats per body/tile instance. */
export const INSTANCE_FLOATS = 13;
/** Floats per segment instance. */
export const SEGMENT_INSTANCE_FLOATS = 9;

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
  private readonly words: Uint32Array;
  /** Instances written this frame. */
  count = 0;
  /** The largest outline segment count among them (vertices per instance = 6× this). */
  maxSegments = 0;
  /** The largest fill triangle count among them. */
  maxTriangles = 0;

  constructor(readonly capacity: number) {
    this.floats = new Float32Array(capacity * INSTANCE_FLOATS);
    this.words = new Uint32Array(this.floats.buffer);
  }

  clear(): void {
    this.count = 0;
    this.maxSegments = 0;
    this.maxTriangles = 0;
  }

  /**
   * Append an instance: the pose record `g[i..i+5]` (normalised for the panel's κ), the body's
   * scale (metric radius; 1 for chart shapes), panel, line width factor, shapes and colour.
   * Returns false when full (the instance is dropped).
   */
  push(
    g: Float64Array,
    i: number,
    scale: number,
    panel: number,
    width: number,
    outline: ShapeRange,
    fill: ShapeRange,
    rgba: number,
  ): boolean {
    if (this.count >= this.capacity) {
      return false;
    }
    const f = this.floats;
    const o = this.count * INSTANCE_FLOATS;
    f[o] = g[i] as number;
    f[o + 1] = g[i + 1] as number;
    f[o + 2] = g[i + 2] as number;
    f[o + 3] = g[i + 3] as number;
    f[o + 4] = g[i + 4] as number;
    f[o + 5] = scale;
    f[o + 6] = panel;
    f[o + 7] = width;
    f[o + 8] = outline.first;
    f[o + 9] = outline.count;
    f[o + 10] = fill.first;
    f[o + 11] = fill.count;
    this.words[o + 12] = rgba;
    this.count++;
    if (outline.count > this.maxSegments) {
      this.maxSegments = outline.count;
    }
    if (fill.count > this.maxTriangles) {
      this.maxTriangles = fill.count;
    }
    return true;
  }
}

/** Free segments (chart coordinates of a panel). */
export class SegmentBuffer {
  readonly floats: Float32Array;
  private readonly words: Uint32Array;
  count = 0;

  constructor(readonly capacity: number) {
    this.floats = new Float32Array(capacity * SEGMENT_INSTANCE_FLOATS);
    this.words = new Uint32Array(this.floats.buffer);
  }

  clear(): void {
    this.count = 0;
  }

  push(ax: number, ay: number, bx: number, by: number, panel: number, width: number, rgba: number): boolean {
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
    this.words[o + 8] = rgba;
    this.count++;
    return true;
  }
}
