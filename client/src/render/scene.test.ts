import { describe, expect, it } from 'vitest';
import { DemoMatchView } from './demo';
import { INSTANCE_FLOATS } from './instances';
import { type PanelView, SceneBuilder, type ShapeTable } from './scene';

const R = (first: number, count: number) => ({ first, count });
const SHAPES: ShapeTable = {
  ship: R(0, 12),
  flame: R(12, 2),
  rocks: [R(14, 7), R(21, 9), R(30, 11)],
  bullet: R(41, 4),
  domainOutline: [R(256, 150), R(512, 60), R(768, 100)],
  domainFill: [R(0, 128), R(170, 64), R(340, 96)],
};

function demo(surface: 'torus' | 'elliptic' | 'genus2', mySlot: number | null = 0): DemoMatchView {
  return new DemoMatchView({ surface, ships: 8, rocks: 48, bullets: 128, seed: 5, mySlot });
}

describe('the frame builder', () => {
  it('domain view: one tile, every entity at least once, poses normalised for the shown κ', () => {
    for (const [surface, kappa] of [
      ['genus2', -1],
      ['torus', 0],
      ['elliptic', 1],
      ['torus', -1],
      ['genus2', 1],
      ['elliptic', -0.3],
    ] as const) {
      const s = new SceneBuilder();
      s.build(demo(surface), [{ kappa, projection: 0.5, camera: 'domain' }], SHAPES, false, 1000);
      expect(s.entityCount).toBe(184);
      expect(s.tiles.count).toBe(1);
      expect(s.bodies.count).toBeGreaterThanOrEqual(184);
      for (let i = 0; i < s.bodies.count; i++) {
        const f = s.bodies.floats.subarray(i * INSTANCE_FLOATS);
        const det = (f[0] as number) ** 2 + (f[1] as number) ** 2 + kappa * ((f[2] as number) ** 2 + (f[3] as number) ** 2);
        expect(det).toBeCloseTo(1, 4);
      }
      // the debug hook reports the sim poses
      expect(s.debugEntities().filter((e) => e.kind === 'ship')).toHaveLength(8);
    }
  });

  it('follow view on the genus-2 surface tiles the {8,8} neighbourhood', () => {
    const s = new SceneBuilder();
    s.build(demo('genus2'), [{ kappa: -1, projection: 0.5, camera: 'follow' }], SHAPES, true, 1000);
    expect(s.tiles.count).toBeGreaterThan(30);
    expect(s.tiles.count).toBeLessThanOrEqual(49);
    expect(s.bodies.count).toBeGreaterThan(184);
    expect(s.segments.count).toBeGreaterThan(100); // boundary + heading geodesic + circle
    // the followed (own) ship sits at the centre: some body instance has β ≈ 0 with the ship shape
    let centred = false;
    for (let i = 0; i < s.bodies.count; i++) {
      const f = s.bodies.floats.subarray(i * INSTANCE_FLOATS);
      if (f[9] === 12 && Math.hypot(f[2] as number, f[3] as number) < 1e-6) {
        centred = true;
      }
    }
    expect(centred).toBe(true);
  });

  it('split view: three panels in one set of buffers', () => {
    const s = new SceneBuilder();
    const panels: PanelView[] = [-1, 0, 1].map((kappa) => ({ kappa, projection: 0.5, camera: 'domain' }));
    s.build(demo('torus', null), panels, SHAPES, false, 1000);
    expect(s.tiles.count).toBe(3);
    expect(s.panelBodies.every((n) => n >= 184)).toBe(true);
    const panelsSeen = new Set<number>();
    for (let i = 0; i < s.bodies.count; i++) {
      panelsSeen.add(s.bodies.floats[i * INSTANCE_FLOATS + 6] as number);
    }
    expect([...panelsSeen].sort()).toEqual([0, 1, 2]);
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
