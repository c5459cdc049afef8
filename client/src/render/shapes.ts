/**
 * The shapes the renderer draws, as plain arrays (pure: no GL), uploaded once into the segment
 * and triangle tables of the shaders:
 *
 * - **Body models** (ship, rocks, bullet, flame): outlines in metric units of the body frame
 *   (fractions of the body's radius, times the instance's scale), each edge subdivided, mapped
 *   to the chart by `tan_κ(r/2)` in the vertex shader in whatever κ is shown.
 * - **The fundamental domain** of a surface shown in curvature κ: its vertices where the surface
 *   has them (the side lines meet at `X ∝ n_j × n_{j+1}`), edges as κ-geodesics between them
 *   (exact subdivision in the chart), glued sides in matching colours with matching arrows
 *   (1, 2, 3, 4 chevrons per pair); RP²'s rim as four arcs, antipodal arcs glued. And its fill,
 *   a fan of triangles from the centre.
 * - **Gauss–Bonnet** numbers of the drawn domain: area, angle sum, and both sides of the formula.
 *
 * A segment record is 8 floats: `A.x, A.y, B.x, B.y, r, g, b, flags`, flags a sum of
 * {@link SEG_METRIC} (a body model, metric units), {@link SEG_JOIN_PREV} and {@link SEG_JOIN_NEXT}
 * (the segment continues the previous record / is continued by the next one: the shader mitres
 * the shared end instead of capping it, so that joined pieces of a translucent line neither
 * overlap nor leave a gap).
 */

import { geodesicPointInto, toOriginInto } from '../geom/constructions';
import { apply } from '../geom/isometry';
import type { Surface } from '../geom/surface';
import { arctanK, cosK } from '../geom/trig';

/** Floats per segment record. */
export const SEGMENT_FLOATS = 8;

/** Segment flags (the record's 8th float). */
export const SEG_METRIC = 1;
export const SEG_JOIN_PREV = 2;
export const SEG_JOIN_NEXT = 4;
/** A body drawn as one smooth square (a bullet a few pixels across): A, B opposite side midpoints. */
export const SEG_DOT = 8;
/** With SEG_DOT: a disc (A, B opposite ends of a diameter) instead of a square. */
export const SEG_ROUND = 16;

/** RGB, 0…1. */
export type Rgb = readonly [number, number, number];

/** The colours of glued pairs: pair j of sides (or of RP² rim arcs). */
export const PAIR_COLORS: readonly Rgb[] = [
  [1.0, 0.36, 0.36],
  [0.31, 0.77, 1.0],
  [1.0, 0.84, 0.29],
  [0.49, 1.0, 0.48],
];

/** A list of segments under construction. */
export class SegmentList {
  readonly data: number[] = [];
  get count(): number {
    return this.data.length / SEGMENT_FLOATS;
  }
  /**
   * Append a segment. `join`: it starts where the previous record ends and continues it (both
   * records get their join flag).
   */
  push(ax: number, ay: number, bx: number, by: number, c: Rgb, metric: boolean, join = false, extraFlags = 0): void {
    let flags = (metric ? SEG_METRIC : 0) | extraFlags;
    if (join && this.count > 0) {
      const prev = this.data.length - 1;
      this.data[prev] = (this.data[prev] as number) | SEG_JOIN_NEXT;
      flags |= SEG_JOIN_PREV;
    }
    this.data.push(ax, ay, bx, by, c[0], c[1], c[2], flags);
  }
}

const pointScratch = { re: 0, im: 0 };

/**
 * The point at fraction t of the κ-geodesic from p1 to p2 (chart points) as a pair: the kernel's
 * `geodesicPointInto`.
 */
export function geodesicPoint(k: number, p1x: number, p1y: number, p2x: number, p2y: number, t: number): [number, number] {
  const p = geodesicPointInto(k, p1x, p1y, p2x, p2y, t, pointScratch);
  return [p.re, p.im];
}

/** A body outline: closed polygon vertices as fractions of the radius. */
export type Outline = readonly (readonly [number, number])[];

/** The exhaust flame behind a ship (open polyline, fractions of the ship's radius). */
export const FLAME: Outline = [
  [-0.5, 0.3],
  [-1.25, 0],
  [-0.5, -0.3],
];

/** Append a body outline (closed unless `open`), each edge cut into `sub` pieces. */
export function bodySegments(out: SegmentList, outline: Outline, sub: number, open = false): void {
  const n = outline.length;
  const edges = open ? n - 1 : n;
  for (let e = 0; e < edges; e++) {
    const a = outline[e] as readonly [number, number];
    const b = outline[(e + 1) % n] as readonly [number, number];
    for (let s = 0; s < sub; s++) {
      const t0 = s / sub;
      const t1 = (s + 1) / sub;
      out.push(
        a[0] + (b[0] - a[0]) * t0,
        a[1] + (b[1] - a[1]) * t0,
        a[0] + (b[0] - a[0]) * t1,
        a[1] + (b[1] - a[1]) * t1,
        [1, 1, 1],
        true,
      );
    }
  }
}

/**
 * Append the "dot" of a small body: one segment between the midpoints of two opposite edges of
 * its outline (edges 0 and n/2 of an even polygon: the bullet's diamond), drawn as the square
 * that covers the outline and its line width; `round`: a diameter of its mean radius, drawn as
 * a disc.
 */
export function dotSegment(out: SegmentList, outline: Outline, round = false): void {
  if (round) {
    // the mean vertex radius: a disc of the rock's size
    let r = 0;
    for (const [x, y] of outline) {
      r += Math.hypot(x, y);
    }
    r /= Math.max(1, outline.length);
    out.push(r, 0, -r, 0, [1, 1, 1], true, false, SEG_DOT | SEG_ROUND);
    return;
  }
  const n = outline.length;
  const mid = (e: number): [number, number] => {
    const a = outline[e % n] as readonly [number, number];
    const b = outline[(e + 1) % n] as readonly [number, number];
    return [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
  };
  const a = mid(0);
  const b = mid(Math.floor(n / 2));
  out.push(a[0], a[1], b[0], b[1], [1, 1, 1], true, false, SEG_DOT);
}

/** A side of the drawn domain: its ends and how it is glued. */
export interface DomainSide {
  readonly start: readonly [number, number];
  readonly end: readonly [number, number];
  /** Which glued pair (colour, number of chevrons). */
  readonly pair: number;
  /** Whether its arrow runs start → end (so that glued arrows match under the pairing). */
  readonly forward: boolean;
}

/** The domain of a surface as a polygon (`sides`) or, for RP², a circle of radius `radius`. */
export interface DomainShape {
  readonly kind: 'polygon' | 'circle';
  readonly vertices: readonly (readonly [number, number])[];
  readonly sides: readonly DomainSide[];
  readonly radius: number;
}

/**
 * The drawn domain of a surface: polygon vertices from its side normals (computed in the
 * surface's own κ, the chart positions kept in every shown κ), pairs and arrow directions from
 * its side pairings. A surface with one side (RP²) is the circle `n·X = 0`.
 */
export function domainShape(s: Surface): DomainShape {
  const k = s.kappa;
  const n = s.sides.length;
  if (n < 3) {
    return { kind: 'circle', vertices: [], sides: [], radius: s.chartCircumradius };
  }
  const vertices: [number, number][] = [];
  for (let j = 0; j < n; j++) {
    const a = s.sides[j]?.normal as readonly [number, number, number];
    const b = s.sides[(j + 1) % n]?.normal as readonly [number, number, number];
    let x0 = a[1] * b[2] - a[2] * b[1];
    let x1 = a[2] * b[0] - a[0] * b[2];
    let x2 = a[0] * b[1] - a[1] * b[0];
    const norm = Math.sqrt(x0 * x0 + k * (x1 * x1 + x2 * x2)) * Math.sign(x0);
    x0 /= norm;
    x1 /= norm;
    x2 /= norm;
    vertices.push([x1 / (1 + x0), x2 / (1 + x0)]);
  }
  const startOf = (j: number): [number, number] => vertices[(j + n - 1) % n] as [number, number];
  const endOf = (j: number): [number, number] => vertices[j] as [number, number];
  const mid = (j: number): [number, number] => {
    const a = startOf(j);
    const b = endOf(j);
    return geodesicPoint(k, a[0], a[1], b[0], b[1], 0.5);
  };
  const near = (p: { re: number; im: number }, q: readonly [number, number]): boolean =>
    Math.hypot(p.re - q[0], p.im - q[1]) < 1e-6;
  const pair = new Array<number>(n).fill(-1);
  const forward = new Array<boolean>(n).fill(true);
  let pairs = 0;
  for (let j = 0; j < n; j++) {
    if (pair[j] !== -1) {
      continue;
    }
    const g = s.sides[j]?.pairing;
    if (g === undefined) {
      continue;
    }
    pair[j] = pairs;
    for (let q = 0; q < n; q++) {
      const m = mid(q);
      if (q !== j && near(apply(k, g, { re: m[0], im: m[1] }), mid(j))) {
        pair[q] = pairs;
        // g maps side q onto side j: the arrow on q is the preimage of j's (start → end).
        const st = startOf(q);
        forward[q] = near(apply(k, g, { re: st[0], im: st[1] }), startOf(j));
      }
    }
    pairs++;
  }
  return {
    kind: 'polygon',
    vertices,
    sides: vertices.map((_, j) => ({ start: startOf(j), end: endOf(j), pair: Math.max(0, pair[j] as number), forward: forward[j] as boolean })),
    radius: s.chartCircumradius,
  };
}

/** Segments per domain side, and per RP² rim arc (the finest level of detail). */
export const SIDE_SUBDIVISION = 16;
export const ARC_SUBDIVISION = 24;

/**
 * Levels of detail of a drawn domain, finest first: segments per side (polygon) and per rim arc
 * (RP²), and whether the glued-pair chevrons are drawn. The scene picks a level by the tile's
 * size on screen (`scene.ts` LOD*_PX): a far tile of the {8,8} tiling a few dozen pixels wide
 * needs two segments per side (the chord of a piece strays < 0.4 px from the geodesic), not
 * sixteen and forty chevron strokes.
 */
export const DOMAIN_LODS: readonly DomainLodSpec[] = [
  { side: SIDE_SUBDIVISION, arc: ARC_SUBDIVISION, chevrons: true, fillSide: 8, fillArc: 12 },
  { side: 6, arc: 9, chevrons: false, fillSide: 4, fillArc: 6 },
  { side: 3, arc: 5, chevrons: false, fillSide: 2, fillArc: 3 },
  { side: 2, arc: 3, chevrons: false, fillSide: 1, fillArc: 2 },
];

/**
 * A level of detail: outline pieces per side / rim arc, chevrons, and fill pieces per side / arc
 * (the fill's edge hides under the outline, which is at least 2.6 px wide: a coarser fan is
 * within a fraction of a pixel of the curved side — fewer, fatter triangles).
 */
export interface DomainLodSpec {
  readonly side: number;
  readonly arc: number;
  readonly chevrons: boolean;
  readonly fillSide: number;
  readonly fillArc: number;
}

/** Chevrons of a glued pair along a chart polyline direction at point (x, y), tangent (dx, dy). */
function chevrons(out: SegmentList, x: number, y: number, dx: number, dy: number, count: number, size: number, c: Rgb): void {
  const l = Math.hypot(dx, dy);
  const ux = dx / l;
  const uy = dy / l;
  const px = -uy;
  const py = ux;
  for (let i = 0; i < count; i++) {
    const off = (i - (count - 1) / 2) * size * 0.9 + size * 0.5;
    const tx = x + ux * off;
    const ty = y + uy * off;
    out.push(tx, ty, tx - ux * size + px * size * 0.7, ty - uy * size + py * size * 0.7, c, false);
    out.push(tx, ty, tx - ux * size - px * size * 0.7, ty - uy * size - py * size * 0.7, c, false);
  }
}

/**
 * The outline of the domain drawn in curvature κ (segments in chart coordinates; the pieces of
 * one side or rim arc joined) and its fill triangles (6 floats each: three chart points), a fan
 * from the centre. `side`/`arc` pieces per side/arc, chevrons on or off (a level of
 * {@link DOMAIN_LODS}; the finest by default).
 */
export function domainGeometry(
  shape: DomainShape,
  kappa: number,
  side = SIDE_SUBDIVISION,
  arc = ARC_SUBDIVISION,
  withChevrons = true,
  outline: SegmentList = new SegmentList(),
  fillSide = side,
  fillArc = arc,
): { outline: SegmentList; fill: number[]; sides: number[] } {
  const fill: number[] = [];
  const arrow = 0.045 * shape.radius;
  const boundary: [number, number][] = [];
  // where each side's (rim arc's) pieces and chevrons start in `outline`, and the end
  const sides: number[] = [];
  if (shape.kind === 'circle') {
    const r = shape.radius;
    for (let a = 0; a < 4; a++) {
      sides.push(outline.count);
      const c = PAIR_COLORS[a % 2] as Rgb;
      for (let s = 0; s < arc; s++) {
        const a0 = ((a + s / arc) * Math.PI) / 2;
        const a1 = ((a + (s + 1) / arc) * Math.PI) / 2;
        outline.push(r * Math.cos(a0), r * Math.sin(a0), r * Math.cos(a1), r * Math.sin(a1), c, false, s > 0);
      }
      for (let s = 0; s < fillArc; s++) {
        const a0 = ((a + s / fillArc) * Math.PI) / 2;
        boundary.push([r * Math.cos(a0), r * Math.sin(a0)]);
      }
      if (withChevrons) {
        const am = ((a + 0.5) * Math.PI) / 2;
        // z ↦ −z maps arc i onto arc i+2 keeping the rotation sense: both arrows counter-clockwise.
        chevrons(outline, r * Math.cos(am), r * Math.sin(am), -Math.sin(am), Math.cos(am), (a % 2) + 1, arrow, c);
      }
    }
  } else {
    for (const sd of shape.sides) {
      sides.push(outline.count);
      const c = PAIR_COLORS[sd.pair % PAIR_COLORS.length] as Rgb;
      const [ax, ay] = sd.start;
      const [bx, by] = sd.end;
      let prev = geodesicPoint(kappa, ax, ay, bx, by, 0);
      for (let s = 1; s <= side; s++) {
        const p = geodesicPoint(kappa, ax, ay, bx, by, s / side);
        outline.push(prev[0], prev[1], p[0], p[1], c, false, s > 1);
        prev = p;
      }
      for (let s = 0; s < fillSide; s++) {
        boundary.push(geodesicPoint(kappa, ax, ay, bx, by, s / fillSide));
      }
      if (withChevrons) {
        const m = geodesicPoint(kappa, ax, ay, bx, by, 0.5);
        const m1 = geodesicPoint(kappa, ax, ay, bx, by, 0.52);
        const sign = sd.forward ? 1 : -1;
        chevrons(outline, m[0], m[1], sign * (m1[0] - m[0]), sign * (m1[1] - m[1]), sd.pair + 1, arrow, c);
      }
    }
  }
  sides.push(outline.count);
  for (let i = 0; i < boundary.length; i++) {
    const a = boundary[i] as [number, number];
    const b = boundary[(i + 1) % boundary.length] as [number, number];
    fill.push(0, 0, a[0], a[1], b[0], b[1]);
  }
  return { outline, fill, sides };
}

/** One level of detail of a domain in the tables: its outline segments and fill triangles. */
export interface DomainLevel {
  /** First segment and count, relative to the start of the domain's outline. */
  readonly outlineFirst: number;
  readonly outlineCount: number;
  /**
   * Side j's pieces and chevrons (rim arc j's, for RP²) are `[sides[j], sides[j+1])`, relative
   * to the start of the domain's outline: a tile draws only the sides no better-drawn neighbour
   * tile draws too.
   */
  readonly sides: readonly number[];
  /** First triangle and count, relative to the start of the domain's fill. */
  readonly fillFirst: number;
  readonly fillCount: number;
}

/**
 * Every level of {@link DOMAIN_LODS} of the domain drawn in κ, concatenated: one outline list, one
 * fill array (6 floats per triangle), and where each level sits in them.
 */
export function domainLevels(shape: DomainShape, kappa: number): { outline: SegmentList; fill: number[]; levels: DomainLevel[] } {
  const outline = new SegmentList();
  const fill: number[] = [];
  const levels: DomainLevel[] = [];
  for (const lod of DOMAIN_LODS) {
    const outlineFirst = outline.count;
    const fillFirst = fill.length / 6;
    const g = domainGeometry(shape, kappa, lod.side, lod.arc, lod.chevrons, outline, lod.fillSide, lod.fillArc);
    fill.push(...g.fill);
    levels.push({ outlineFirst, outlineCount: outline.count - outlineFirst, sides: g.sides, fillFirst, fillCount: fill.length / 6 - fillFirst });
  }
  return { outline, fill, levels };
}

/** The Gauss–Bonnet numbers of the domain as drawn in curvature κ. */
export interface GaussBonnet {
  /** Metric area of the drawn domain. */
  readonly area: number;
  /** Sum of the interior angles (polygon), 0 for the circle. */
  readonly angleSum: number;
  /** Vertices of the polygon (0 for the circle). */
  readonly corners: number;
  /** κ·A. */
  readonly curvatureIntegral: number;
  /** The boundary side: Σangles − (n−2)π for a geodesic polygon; 2π − ∮k_g for the circle. */
  readonly boundaryTerm: number;
  /** 2πχ of the surface (what κA equals at the surface's own κ, where the gluing is isometric). */
  readonly twoPiChi: number;
}

/** Gauss–Bonnet for the domain drawn in curvature κ (area by polar quadrature of λ²). */
export function gaussBonnet(s: Surface, shape: DomainShape, kappa: number): GaussBonnet {
  const k = kappa;
  const twoPiChi = 2 * Math.PI * s.chi;
  if (shape.kind === 'circle') {
    const r = shape.radius;
    const area = (2 * Math.PI * 2 * r * r) / (1 + k * r * r); // ∫∫ 4/(1+κρ²)² ρ dρ dφ
    const R = 2 * arctanK(k, r);
    const kgIntegral = 2 * Math.PI * cosK(k, R); // k_g = cos_κR/sin_κR along a length 2π sin_κR
    return { area, angleSum: 0, corners: 0, curvatureIntegral: k * area, boundaryTerm: 2 * Math.PI - kgIntegral, twoPiChi };
  }
  const n = shape.vertices.length;
  let angleSum = 0;
  for (let j = 0; j < n; j++) {
    const v = shape.vertices[j] as readonly [number, number];
    const prev = shape.vertices[(j + n - 1) % n] as readonly [number, number];
    const next = shape.vertices[(j + 1) % n] as readonly [number, number];
    // the geodesic from v towards p leaves v in the direction of T_v(p) = (p − v)/(1 + κ v̄ p)
    // (T_v⁻¹ has a real positive derivative at 0), so the angle is exact
    const dir = (p: readonly [number, number]): number => {
      const t = toOriginInto(k, v[0], v[1], p[0], p[1], pointScratch);
      return Math.atan2(t.im, t.re);
    };
    let ang = Math.abs(dir(prev) - dir(next));
    if (ang > Math.PI) {
      ang = 2 * Math.PI - ang;
    }
    angleSum += ang;
  }
  // polar quadrature: area = Σ Δφ·2R²/(1+κR²) with R(φ) on the κ-geodesic boundary
  const perSide = 512;
  let area = 0;
  for (const side of shape.sides) {
    let p = geodesicPoint(k, side.start[0], side.start[1], side.end[0], side.end[1], 0);
    for (let i = 1; i <= perSide; i++) {
      const q = geodesicPoint(k, side.start[0], side.start[1], side.end[0], side.end[1], i / perSide);
      const dphi = Math.atan2(p[0] * q[1] - p[1] * q[0], p[0] * q[0] + p[1] * q[1]);
      const mx = (p[0] + q[0]) / 2;
      const my = (p[1] + q[1]) / 2;
      const R2 = mx * mx + my * my;
      area += (dphi * 2 * R2) / (1 + k * R2);
      p = q;
    }
  }
  return {
    area,
    angleSum,
    corners: n,
    curvatureIntegral: k * area,
    boundaryTerm: angleSum - (n - 2) * Math.PI,
    twoPiChi,
  };
}
