/**
 * Explosion debris: a fixed pool of particles (pure: no GL, no DOM, no allocation after
 * construction), drawn by the frame builder (`scene.ts`) as one-quad discs appended to the
 * bodies' items, so they cost no draw call.
 *
 * A burst starts at an event pose P (the sim chart: feedback.ts). Each particle moves on a
 * geodesic **of the κ shown** out of P: in a view of curvature κ with mapping m (viewmap.ts),
 * its record is `m(P)·exp_κ(d(t)·(0, u))` — P mapped onto the view surface and expressed in κ as
 * every body is, then the kernel's exp of a body twist on the right (u a unit direction in the
 * body frame, d(t) = d₀ + s·τ·(1 − e^{−t/τ}) the distance travelled: fast, then slowing, never
 * off its geodesic) — re-expressed on the view surface and reduced there like every body, so the
 * scene then wraps it, mirrors it across RP²'s rim, tiles it in the follow view and cross-fades
 * it across a κ morph exactly as it does a rock. Each particle fades out over its life (about
 * 1 s); fewer are spawned with `reducedMotion` (prefers-reduced-motion).
 */

import { type Isometry, type MutIsometry, composeInto, copyIsometry, newIsometry } from '../geom/isometry';
import { expInto } from '../geom/motion';
import { rescalePoseInto } from '../geom/pose';
import { VIEW_REDUCE_STEPS, type ViewMapping, mapToViewSurface } from './viewmap';

/** Particles alive at most (a full pool recycles the oldest). */
export const PARTICLE_CAPACITY = 192;
/** Mean life of a particle, ms (each lives 0.6–1.1 of it). */
export const PARTICLE_LIFE_MS = 1000;
/** Time constant of the particles' slowing, s. */
export const PARTICLE_DRAG_S = 0.55;
/** Particles in a burst with reduced motion, as a fraction of the full count. */
export const REDUCED_MOTION_FRACTION = 1 / 3;

/** What exploded: a rock by size (0 small … 2 large) or a ship. */
export interface BurstKind {
  readonly kind: 'rock' | 'ship';
  /** Rocks: 0, 1, 2. */
  readonly size: number;
  /** The body's metric radius (the debris starts within it). */
  readonly radius: number;
  /** Base colour (ships: the slot colour). */
  readonly rgb: readonly [number, number, number];
}

/** Particles of one burst (before reduced motion). */
export function burstCount(b: BurstKind): number {
  return b.kind === 'ship' ? 36 : ([14, 22, 30][Math.max(0, Math.min(2, b.size))] as number);
}

export class ParticlePool {
  readonly capacity: number;
  /** Spawn fewer particles (prefers-reduced-motion). */
  reducedMotion = false;
  /** Whether the scene draws the debris (the debug hook's with/without pixel check turns it off). */
  visible = true;
  private readonly origin: MutIsometry[];
  /** Unit direction in the body frame. */
  private readonly ux: Float64Array;
  private readonly uy: Float64Array;
  private readonly d0: Float64Array;
  private readonly speed: Float64Array;
  private readonly born: Float64Array;
  private readonly lifeMs: Float64Array;
  /** Per particle: metric radius, colour. */
  readonly radius: Float64Array;
  readonly r: Float32Array;
  readonly g: Float32Array;
  readonly b: Float32Array;
  /** Per particle, at the last `update`: age, s; opacity. */
  readonly ageS: Float64Array;
  readonly alpha: Float64Array;
  private readonly alive: Uint8Array;
  /** The live particles at the last `update` (indices into the pool), `liveCount` of them. */
  readonly live: Int32Array;
  liveCount = 0;
  /** The next slot to use (a ring: the oldest is recycled first). */
  private next = 0;
  private seed: number;
  /** Bursts spawned so far, and where the last one was (sim chart record). */
  bursts = 0;
  readonly lastBurst: MutIsometry = newIsometry();
  private readonly step = newIsometry();
  private readonly shown = newIsometry();

  constructor(capacity: number = PARTICLE_CAPACITY, seed = 0x2545f491) {
    this.capacity = capacity;
    this.origin = Array.from({ length: capacity }, newIsometry);
    this.ux = new Float64Array(capacity);
    this.uy = new Float64Array(capacity);
    this.d0 = new Float64Array(capacity);
    this.speed = new Float64Array(capacity);
    this.born = new Float64Array(capacity);
    this.lifeMs = new Float64Array(capacity);
    this.radius = new Float64Array(capacity);
    this.r = new Float32Array(capacity);
    this.g = new Float32Array(capacity);
    this.b = new Float32Array(capacity);
    this.ageS = new Float64Array(capacity);
    this.alpha = new Float64Array(capacity);
    this.alive = new Uint8Array(capacity);
    this.live = new Int32Array(capacity);
    this.seed = seed >>> 0 || 1;
  }

  /** A uniform number in [0, 1) (xorshift32: bursts are reproducible in tests). */
  private random(): number {
    let x = this.seed;
    x ^= x << 13;
    x ^= x >>> 17;
    x ^= x << 5;
    this.seed = x >>> 0;
    return this.seed / 4294967296;
  }

  /** Spawn a burst at the sim pose `pose` at wall-clock `nowMs`; returns the particles spawned. */
  burst(pose: Isometry, kind: BurstKind, nowMs: number): number {
    const full = burstCount(kind);
    const n = this.reducedMotion ? Math.max(1, Math.round(full * REDUCED_MOTION_FRACTION)) : full;
    const ship = kind.kind === 'ship';
    for (let k = 0; k < n; k++) {
      const i = this.next;
      this.next = (this.next + 1) % this.capacity;
      copyIsometry(this.origin[i] as MutIsometry, pose);
      const phi = 2 * Math.PI * ((k + this.random()) / n);
      this.ux[i] = Math.cos(phi);
      this.uy[i] = Math.sin(phi);
      this.d0[i] = kind.radius * (0.2 + 0.6 * this.random());
      this.speed[i] = (ship ? 0.5 : 0.25 + 0.1 * kind.size) * (0.35 + 0.65 * this.random());
      this.born[i] = nowMs;
      this.lifeMs[i] = PARTICLE_LIFE_MS * (0.6 + 0.5 * this.random());
      this.radius[i] = (ship ? 0.012 : 0.008 + 0.003 * kind.size) * (0.7 + 0.6 * this.random());
      // rocks: their grey warmed toward orange; ships: their colour, some sparks white-hot
      const hot = this.random();
      const [cr, cg, cb] = kind.rgb;
      const w = ship ? (hot < 0.3 ? 0.7 : 0.15) : 0.35 * hot;
      this.r[i] = cr + (1 - cr) * w;
      this.g[i] = cg * (1 - 0.3 * w) + 0.6 * w;
      this.b[i] = cb * (1 - w) + 0.2 * w;
      this.alive[i] = 1;
      this.ageS[i] = 0;
      this.alpha[i] = 1;
    }
    copyIsometry(this.lastBurst, pose);
    this.bursts++;
    return n;
  }

  /** Age every particle to `nowMs`, retire the expired ones and list the live ones. */
  update(nowMs: number): number {
    let n = 0;
    for (let i = 0; i < this.capacity; i++) {
      if (this.alive[i] === 0) continue;
      const age = nowMs - (this.born[i] as number);
      const life = this.lifeMs[i] as number;
      if (!(age < life)) {
        this.alive[i] = 0;
        continue;
      }
      const a = Math.max(0, age);
      this.ageS[i] = a / 1000;
      const f = 1 - a / life;
      this.alpha[i] = f * Math.sqrt(f);
      this.live[n++] = i;
    }
    this.liveCount = n;
    return n;
  }

  /** Remove every particle. */
  clear(): void {
    this.alive.fill(0);
    this.liveCount = 0;
  }

  /** The distance particle i has travelled from its burst's centre at its current age (metric). */
  distance(i: number): number {
    const t = this.ageS[i] as number;
    return (this.d0[i] as number) + (this.speed[i] as number) * PARTICLE_DRAG_S * (1 - Math.exp(-t / PARTICLE_DRAG_S));
  }

  /**
   * Particle i at its current age in the view `m` of curvature `kv`, on the view surface (the
   * record `mapToViewSurface` gives a body: the scene takes it from there) into `out`; false if
   * it cannot be placed (its burst or its path leaves the chart of κ).
   */
  viewPoseInto(i: number, m: ViewMapping, kv: number, out: MutIsometry): boolean {
    const shown = this.shown;
    if (!mapToViewSurface(m, this.origin[i] as MutIsometry, shown) || !rescalePoseInto(kv, 1, shown, shown)) {
      return false;
    }
    expInto(kv, 0, this.ux[i] as number, this.uy[i] as number, this.distance(i), this.step);
    composeInto(kv, shown, this.step, shown);
    const view = m.surface;
    return rescalePoseInto(view.kappa, 1, shown, out) && view.reducePoseInPlace(out, VIEW_REDUCE_STEPS) >= 0;
  }
}
