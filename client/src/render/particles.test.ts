// Explosion debris: the pool's counts, lifetimes and recycling; the motion on geodesics of the
// κ shown (any κ, also between integers), wrapped and mirrored on the view surface; the frame
// builder drawing it in every view as discs among the bodies' items.

import { describe, expect, it } from 'vitest';
import { type Isometry, type MutIsometry, newIsometry, origin } from '../geom/isometry';
import { distance } from '../geom/metric';
import { fromPoseInto, rescalePoseInto } from '../geom/pose';
import { type SurfaceName, surface as surfaceOf } from '../geom/surface';
import { DemoMatchView, STANDARD_SHAPES } from './demo';
import { INSTANCE_FLOATS } from './instances';
import { PARTICLE_CAPACITY, PARTICLE_LIFE_MS, ParticlePool, burstCount } from './particles';
import { type PanelView, SceneBuilder, type ShapeTable } from './scene';
import { ShapeTables } from './shapetables';
import { mapToViewSurface, viewMapping, viewMappings } from './viewmap';

const ROCK = { kind: 'rock', size: 2, radius: 0.16, rgb: [0.86, 0.88, 0.92] } as const;
const SHIP = { kind: 'ship', size: 0, radius: 0.06, rgb: [0.35, 0.9, 1.0] } as const;

function pose(surface: SurfaceName, x: number, y: number, theta = 0.3): MutIsometry {
  return fromPoseInto(surfaceOf(surface).kappa, x, y, theta, 0, newIsometry());
}

describe('particle pool', () => {
  it('spawns a burst per kind, fewer with reduced motion, and recycles the oldest when full', () => {
    const pool = new ParticlePool();
    expect(pool.burst(pose('torus', 0, 0), ROCK, 0)).toBe(burstCount(ROCK));
    expect(pool.burst(pose('torus', 0, 0), SHIP, 0)).toBe(burstCount(SHIP));
    expect(burstCount(SHIP)).toBeGreaterThan(burstCount({ ...ROCK, size: 0 }));
    expect(pool.update(1)).toBe(burstCount(ROCK) + burstCount(SHIP));
    pool.reducedMotion = true;
    pool.clear();
    const few = pool.burst(pose('torus', 0, 0), ROCK, 0);
    expect(few).toBeLessThanOrEqual(Math.ceil(burstCount(ROCK) / 3));
    expect(few).toBeGreaterThan(0);
    pool.reducedMotion = false;
    pool.clear();
    for (let k = 0; k < 20; k++) pool.burst(pose('torus', 0, 0), SHIP, k);
    expect(pool.update(30)).toBe(PARTICLE_CAPACITY);
    expect(pool.bursts).toBe(23);
  });

  it('fades every particle out within its life and then retires it', () => {
    const pool = new ParticlePool();
    pool.burst(pose('genus2', 0.1, 0.1), SHIP, 100);
    let prev = new Float64Array(PARTICLE_CAPACITY).fill(2);
    for (let t = 100; t <= 100 + 1.2 * PARTICLE_LIFE_MS; t += 50) {
      const n = pool.update(t);
      const now = new Float64Array(PARTICLE_CAPACITY);
      for (let j = 0; j < n; j++) {
        const i = pool.live[j] as number;
        now[i] = pool.alpha[i] as number;
        expect(now[i]).toBeLessThanOrEqual(prev[i] as number);
        expect(now[i]).toBeGreaterThan(0);
      }
      prev = now;
      if (t >= 100 + 0.8 * PARTICLE_LIFE_MS) expect(n).toBeLessThan(burstCount(SHIP));
    }
    expect(pool.update(100 + 1.2 * PARTICLE_LIFE_MS)).toBe(0);
  });
});

/** Particle i's chart position in the shown κ at wall time t. */
function shownAt(pool: ParticlePool, i: number, t: number, sim: SurfaceName, kv: number): { re: number; im: number } {
  pool.update(t);
  const m = viewMapping(surfaceOf(sim), kv);
  const rec = newIsometry();
  expect(pool.viewPoseInto(i, m, kv, rec)).toBe(true);
  expect(rescalePoseInto(kv, 1, rec, rec)).toBe(true);
  return origin(rec);
}

describe('debris motion', () => {
  // (sim surface, κ shown): the sim's own κ, another surface's, and κ between integers
  for (const [sim, kv] of [
    ['torus', 0],
    ['genus2', -1],
    ['elliptic', 1],
    ['torus', -1],
    ['genus2', 0.3],
    ['torus', -0.42],
    ['elliptic', 0.66],
  ] as const) {
    it(`${sim} shown in κ = ${kv}: each particle moves on a geodesic of the shown κ, by its distance`, () => {
      const pool = new ParticlePool(64, 7);
      const at = pose(sim, 0.02, -0.03, 1.1);
      pool.burst(at, ROCK, 0);
      const m = viewMapping(surfaceOf(sim), kv);
      const centre = newIsometry();
      expect(mapToViewSurface(m, at, centre)).toBe(true);
      rescalePoseInto(kv, 1, centre, centre);
      const c = origin(centre);
      pool.update(0);
      for (let j = 0; j < 8; j++) {
        const i = pool.live[j] as number;
        const z1 = shownAt(pool, i, 50, sim, kv);
        const z2 = shownAt(pool, i, 250, sim, kv);
        const z3 = shownAt(pool, i, 550, sim, kv);
        const d12 = distance(kv, z1, z2);
        const d23 = distance(kv, z2, z3);
        const d13 = distance(kv, z1, z3);
        expect(d12).toBeGreaterThan(1e-3);
        // collinear on a geodesic: the triangle inequality is an equality
        expect(Math.abs(d13 - (d12 + d23))).toBeLessThan(1e-9);
        // and out of the burst's centre by the distance travelled
        expect(distance(kv, c, z3)).toBeCloseTo(pool.distance(i), 9);
      }
    });
  }

  it('wraps on the view surface: debris crossing RP²’s rim comes back mirrored inside D', () => {
    const pool = new ParticlePool(64, 11);
    const rim = pose('elliptic', 0.93, 0.0, 0);
    pool.burst(rim, SHIP, 0);
    pool.update(700);
    const m = viewMapping(surfaceOf('elliptic'), 1);
    let mirrored = 0;
    const rec = newIsometry();
    for (let j = 0; j < pool.liveCount; j++) {
      const i = pool.live[j] as number;
      expect(pool.viewPoseInto(i, m, 1, rec)).toBe(true);
      expect(surfaceOf('elliptic').contains(origin(rec))).toBe(true);
      if (rec.parity === 1) mirrored++;
    }
    expect(mirrored).toBeGreaterThan(0);
    expect(mirrored).toBeLessThan(pool.liveCount);
  });
});

function tables(panels: readonly PanelView[]): ShapeTable {
  const t = new ShapeTables();
  t.setBodyShapes(STANDARD_SHAPES);
  panels.forEach((p, i) => t.setPanelDomain(i, p.kappa));
  return t.shapes;
}

describe('the frame builder draws debris', () => {
  const views: [string, SurfaceName, PanelView[]][] = [
    ['domain', 'torus', [{ kappa: 0, projection: 0.5, camera: 'domain' }]],
    ['follow', 'genus2', [{ kappa: -1, projection: 0.5, camera: 'follow' }]],
    ['morph κ = 0.5', 'torus', [{ kappa: 0.5, projection: 0.5, camera: 'domain' }]],
    ['another κ', 'elliptic', [{ kappa: -1, projection: 0, camera: 'domain' }]],
    [
      'split',
      'genus2',
      [-1, 0, 1].map((kappa) => ({ kappa, projection: 0.5, camera: 'domain' as const, widthPx: 426, heightPx: 720 })),
    ],
  ];
  for (const [label, sim, panels] of views) {
    it(`${label}: every live particle drawn at least once per panel, as discs among the bodies`, () => {
      const view = new DemoMatchView({ surface: sim, ships: 2, rocks: 4, bullets: 0, seed: 3, mySlot: 0 });
      const shapes = tables(panels);
      const plain = new SceneBuilder();
      plain.build(view, panels, shapes, false, 1000);
      const pool = new ParticlePool();
      const at: Isometry = pose(sim, 0.1, 0.05);
      pool.burst(at, ROCK, 900);
      pool.burst(at, SHIP, 950);
      const s = new SceneBuilder();
      s.build(view, panels, shapes, false, 1000, pool);
      expect(pool.liveCount).toBe(burstCount(ROCK) + burstCount(SHIP));
      expect(s.debrisCount).toBeGreaterThanOrEqual(pool.liveCount * panels.length);
      expect(s.bodyCount - plain.bodyCount).toBe(s.debrisCount);
      expect(s.bodyQuads.count - plain.bodyQuads.count).toBe(s.debrisCount * shapes.rockDots[0].count);
      // the debris items point at the disc and their instances are translucent (fading)
      const dot = shapes.rockDots[0].first;
      let debris = 0;
      for (let k = 0; k < s.bodyQuads.count; k++) {
        const e = s.bodyQuads.items[k] as number;
        if ((e & 4095) !== dot) continue;
        const f = s.instances.floats.subarray((e >>> 12) * INSTANCE_FLOATS, (e >>> 12) * INSTANCE_FLOATS + INSTANCE_FLOATS);
        expect([...f].every(Number.isFinite)).toBe(true);
        debris++;
      }
      expect(debris).toBeGreaterThanOrEqual(s.debrisCount);
      expect(viewMappings(surfaceOf(sim), panels[0]?.kappa ?? 0).length).toBeGreaterThan(0);
    });
  }

  it('draws nothing once the debris has faded', () => {
    const view = new DemoMatchView({ surface: 'torus', ships: 1, rocks: 0, bullets: 0, seed: 3, mySlot: 0 });
    const panels: PanelView[] = [{ kappa: 0, projection: 0.5, camera: 'domain' }];
    const pool = new ParticlePool();
    pool.burst(pose('torus', 0, 0), ROCK, 0);
    const s = new SceneBuilder();
    s.build(view, panels, tables(panels), false, 2 * PARTICLE_LIFE_MS, pool);
    expect(s.debrisCount).toBe(0);
  });
});
