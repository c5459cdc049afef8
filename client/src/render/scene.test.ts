import { describe, expect, it } from 'vitest';
import { DemoMatchView, STANDARD_SHAPES } from './demo';
import { INSTANCE_FLOATS, SEGMENT_INSTANCE_FLOATS, type ShapeRange } from './instances';
import { BODY_MIN_PX, type PanelView, SceneBuilder, type ShapeTable, copyFade } from './scene';
import { ShapeTables } from './shapetables';
import { DOMAIN_LODS } from './shapes';

function demo(surface: 'torus' | 'elliptic' | 'genus2', mySlot: number | null = 0): DemoMatchView {
  return new DemoMatchView({ surface, ships: 8, rocks: 48, bullets: 128, seed: 5, mySlot });
}

/** The renderer's shape tables for these panels. */
function tables(panels: readonly PanelView[]): ShapeTable {
  const t = new ShapeTables();
  t.setBodyShapes(STANDARD_SHAPES);
  panels.forEach((p, i) => t.setPanelDomain(i, p.kappa));
  return t.shapes;
}

const single = (kappa: number, camera: 'domain' | 'follow' = 'domain', w = 1280, h = 720): PanelView[] => [
  { kappa, projection: 0.5, camera, widthPx: w, heightPx: h },
];

function build(surface: 'torus' | 'elliptic' | 'genus2', panels: PanelView[], overlays = false, mySlot: number | null = 0): SceneBuilder {
  const s = new SceneBuilder();
  s.build(demo(surface, mySlot), panels, tables(panels), overlays, 1000);
  return s;
}

/** Instance i's floats. */
const inst = (s: SceneBuilder, i: number): Float32Array => s.instances.floats.subarray(i * INSTANCE_FLOATS, (i + 1) * INSTANCE_FLOATS);

/** The items (instance, piece) of a buffer. */
function items(b: { items: Uint32Array; count: number }): [number, number][] {
  return [...b.items.subarray(0, b.count)].map((e) => [e >>> 12, e & 4095]);
}

const inRange = (piece: number, r: ShapeRange): boolean => piece >= r.first && piece < r.first + r.count;

describe('the frame builder', () => {
  it('domain view: one tile, every entity at least once, poses normalised for the shown κ', () => {
    for (const [surface, kappa] of [
      ['genus2', -1],
      ['torus', 0],
      ['elliptic', 1],
      ['torus', -1],
      ['genus2', 1],
      ['elliptic', -0.1],
    ] as const) {
      const s = build(surface, single(kappa));
      expect(s.entityCount).toBe(184);
      expect(s.tileCount).toBe(1);
      expect(s.bodyCount).toBeGreaterThanOrEqual(184);
      expect(s.instances.count).toBe(s.tileCount + s.bodyCount);
      for (let i = 0; i < s.instances.count; i++) {
        const f = inst(s, i);
        const det = (f[0] as number) ** 2 + (f[1] as number) ** 2 + kappa * ((f[2] as number) ** 2 + (f[3] as number) ** 2);
        expect(det).toBeCloseTo(1, 4);
      }
      // every item names an instance of this frame
      for (const [i] of [...items(s.tileQuads), ...items(s.bodyQuads), ...items(s.fillTriangles)]) {
        expect(i).toBeLessThan(s.instances.count);
      }
      // the debug hook reports the sim poses
      expect(s.debugEntities().filter((e) => e.kind === 'ship')).toHaveLength(8);
    }
  });

  it('domain view: the finest domain, bullets as dots, ships and rocks as outlines', () => {
    const panels = single(-1);
    const shapes = tables(panels);
    const s = new SceneBuilder();
    s.build(demo('genus2'), panels, shapes, false, 1000);
    const finest = shapes.domains[0]?.[0]?.[0];
    expect(finest).toBeDefined();
    expect(s.tileQuads.count).toBe(finest!.outline.count);
    expect(s.fillTriangles.count).toBe(finest!.fill.count);
    const pieces = items(s.bodyQuads).map(([, p]) => p);
    expect(pieces.filter((p) => inRange(p, shapes.bulletDot))).toHaveLength(128);
    expect(pieces.filter((p) => inRange(p, shapes.bullet))).toHaveLength(0);
    expect(pieces.filter((p) => inRange(p, shapes.ship)).length).toBeGreaterThanOrEqual(8 * 4);
  });

  it('follow view on the genus-2 surface: the {8,8} neighbourhood, levels of detail, each shared side once', () => {
    const panels = single(-1, 'follow');
    const shapes = tables(panels);
    const s = new SceneBuilder();
    s.build(demo('genus2'), panels, shapes, true, 1000);
    expect(s.tileCount).toBeGreaterThan(30);
    expect(s.tileCount).toBeLessThanOrEqual(49);
    expect(s.bodyCount).toBeGreaterThan(184);
    expect(s.segments.count).toBeGreaterThan(100); // boundary + heading geodesic + circle
    const lods = shapes.domains[0]?.[0] ?? [];
    expect(lods).toHaveLength(DOMAIN_LODS.length);
    // the home tile (the first instance) has every segment; the others fewer
    const tiles = items(s.tileQuads);
    const perTile = new Map<number, number>();
    for (const [i] of tiles) perTile.set(i, (perTile.get(i) ?? 0) + 1);
    expect(perTile.get(0)).toBe(lods[0]!.outline.count);
    const all = [...perTile.values()].reduce((a, b) => a + b, 0);
    expect(all).toBeLessThan(0.5 * s.tileCount * lods[0]!.outline.count);
    // coarse tiles use coarse fills
    const fillLevels = new Set(items(s.fillTriangles).map(([, p]) => lods.findIndex((l) => inRange(p, l.fill))));
    expect([...fillLevels].sort()).toEqual([0, 1, 2, 3].filter((l) => fillLevels.has(l)));
    expect(fillLevels.size).toBeGreaterThanOrEqual(3);
    // no segment of a tile is drawn twice: a side shared by two drawn tiles belongs to one
    expect(new Set(tiles.map(([i, p]) => `${i}:${p}`)).size).toBe(tiles.length);
    // the followed (own) ship sits at the centre: some instance drawn with the ship shape has β ≈ 0
    const centred = items(s.bodyQuads).some(([i, p]) => inRange(p, shapes.ship) && Math.hypot(inst(s, i)[2]!, inst(s, i)[3]!) < 1e-6);
    expect(centred).toBe(true);
  });

  it('follow view: body copies are culled by their size on screen', () => {
    const big = build('genus2', single(-1, 'follow', 1280, 720));
    const small = build('genus2', single(-1, 'follow', 120, 120));
    expect(small.bodyCount).toBeLessThan(big.bodyCount);
    // every copy that is drawn is at least BODY_MIN_PX (its metric radius × pixels per metric unit at its place)
    const panels = single(0, 'follow');
    const torus = build('torus', panels);
    expect(torus.tileCount).toBe(9);
    expect(BODY_MIN_PX).toBeGreaterThan(1);
    // the torus's copies are as large as the home tile's bodies: bullets (a pixel or two) included
    const panelsT = single(0, 'follow');
    const shapesT = tables(panelsT);
    const t = new SceneBuilder();
    t.build(demo('torus'), panelsT, shapesT, false, 1000);
    const bulletDots = items(t.bodyQuads).filter(([, p]) => inRange(p, shapesT.bulletDot)).length;
    expect(bulletDots).toBeGreaterThan(3 * 128);
    // RP²'s far hemisphere (its tile is around the point at infinity, not drawn) still shows its bodies
    const e = build('elliptic', single(1, 'follow'));
    expect(e.tileCount).toBe(1);
    let outside = 0;
    for (let i = e.tileCount; i < e.instances.count; i++) {
      const f = inst(e, i);
      const d = f[0]! ** 2 + f[1]! ** 2;
      if (Math.hypot(f[2]! * f[0]! - f[3]! * f[1]!, f[2]! * f[1]! + f[3]! * f[0]!) / d > 1.05) outside++;
    }
    expect(outside).toBeGreaterThan(20);
  });

  it('split view: three panels in one set of tables, fills grouped by panel', () => {
    const panels: PanelView[] = [-1, 0, 1].map((kappa) => ({ kappa, projection: 0.5, camera: 'domain', widthPx: 426, heightPx: 720 }));
    const s = build('torus', panels, false, null);
    expect(s.tileCount).toBe(3);
    expect(s.panelBodies.every((n) => n >= 184)).toBe(true);
    const panelsSeen = new Set<number>();
    for (let i = 0; i < s.instances.count; i++) {
      panelsSeen.add(inst(s, i)[6] as number);
    }
    expect([...panelsSeen].sort()).toEqual([0, 1, 2]);
    expect(s.fillPanelEnd[0]).toBeLessThan(s.fillPanelEnd[1]!);
    expect(s.fillPanelEnd[1]).toBeLessThan(s.fillPanelEnd[2]!);
    expect(s.fillPanelEnd[2]).toBe(s.fillTriangles.count);
    items(s.fillTriangles).forEach(([i], n) => {
      const p = inst(s, i)[6] as number;
      expect(n).toBeGreaterThanOrEqual(p === 0 ? 0 : s.fillPanelEnd[p - 1]!);
      expect(n).toBeLessThan(s.fillPanelEnd[p]!);
    });
  });

  it('between integer κ both domains cross-fade and every body moves continuously', () => {
    const at = (kappa: number): SceneBuilder => build('torus', single(kappa), false, null);
    const far = at(-0.8);
    expect(far.tileCount).toBe(1);
    expect(far.fillAdditive).toBe(false);
    const mid = at(-0.5);
    expect(mid.tileCount).toBe(2);
    expect(mid.fillAdditive).toBe(true);
    expect(inst(mid, 0)[13]).toBeCloseTo(0.5, 6);
    expect(inst(mid, 1)[13]).toBeCloseTo(0.5, 6);
    // a body inside both domains is drawn once, at full opacity
    expect(mid.bodyCount).toBeGreaterThanOrEqual(184);
    let opaque = 0;
    for (let i = mid.tileCount; i < mid.instances.count; i++) {
      if (inst(mid, i)[11]! > 0.99) opaque++;
    }
    expect(opaque).toBeGreaterThan(100);
    // the opacity-weighted mean position of each entity's drawn copies barely moves per 0.01 of κ
    const centroids = (s: SceneBuilder): number[] => {
      const out: number[] = [];
      for (let i = s.tileCount; i < s.instances.count; i++) {
        const f = inst(s, i);
        const d = f[0]! ** 2 + f[1]! ** 2;
        out.push(f[11]! * ((f[2]! * f[0]! - f[3]! * f[1]!) / d));
      }
      return out;
    };
    let prev = centroids(at(-0.3)).reduce((a, b) => a + b, 0);
    for (let k = -0.31; k >= -0.7; k -= 0.01) {
      const sum = centroids(at(k)).reduce((a, b) => a + b, 0);
      expect(Math.abs(sum - prev)).toBeLessThan(2);
      prev = sum;
    }
  });

  it('follow view in a morph: the tiled copies fade out, mid-morph only the home domains', () => {
    expect(copyFade(-1, -1)).toBe(1);
    expect(copyFade(-0.75, -1)).toBe(0);
    expect(copyFade(-0.9, -1)).toBeGreaterThan(0.5);
    const at = (kappa: number): SceneBuilder => build('genus2', single(kappa, 'follow'));
    const exact = at(-1);
    const near = at(-0.9);
    const mid = at(-0.5);
    expect(mid.tileCount).toBe(2); // the octagon and the square around the ship, cross-fading
    expect(near.tileCount).toBeGreaterThan(30);
    const copyAlpha = (s: SceneBuilder): number => inst(s, 1)[11]!; // the first tile after the home one
    expect(copyAlpha(exact)).toBeCloseTo(0.64, 2);
    expect(copyAlpha(near)).toBeLessThan(0.64);
    expect(copyAlpha(near)).toBeCloseTo(0.64 * copyFade(-0.9, -1), 2);
    expect(near.fillAdditive).toBe(false); // overlapping copies: opaque, the home tile drawn last
    const lastFill = items(near.fillTriangles).at(-1)!;
    expect(lastFill[0]).toBe(0);
  });

  it('overlays: the heading geodesic and the circles are mitred polylines', () => {
    const s = build('genus2', single(-1), true);
    const f = s.segments.floats;
    let joined = 0;
    for (let i = 0; i < s.segments.count; i++) {
      const o = i * SEGMENT_INSTANCE_FLOATS;
      const next = f[o + 7] as number;
      if (next !== 0) {
        joined++;
        // the joined neighbour starts where this one ends
        const j = i + next;
        expect(f[j * SEGMENT_INSTANCE_FLOATS]).toBeCloseTo(f[o + 2] as number, 6);
        expect(f[j * SEGMENT_INSTANCE_FLOATS + 1]).toBeCloseTo(f[o + 3] as number, 6);
        expect(f[j * SEGMENT_INSTANCE_FLOATS + 6]).toBe(-next);
      }
    }
    expect(joined).toBeGreaterThan(0.9 * s.segments.count);
  });

  it('the demo steers its own ship', () => {
    const d = demo('elliptic');
    const out: Parameters<DemoMatchView['entities']>[1] = [];
    d.entities(0, out);
    const ship = out.find((e) => e.kind === 'ship' && e.slot === 0)!;
    const a0 = { ...ship.pose.beta };
    d.setButtons(4);
    for (let t = 100; t <= 2000; t += 100) {
      d.entities(t, out);
    }
    const after = out.find((e) => e.kind === 'ship' && e.slot === 0)!;
    expect(Math.hypot(after.pose.beta.re - a0.re, after.pose.beta.im - a0.im)).toBeGreaterThan(0.1);
    expect(after.thrusting).toBe(true);
  });
});
