/**
 * `DemoMatchView`: a purely local match for the lobby background, offline play and tests. Rocks
 * and bullets follow geodesics (`P ← P·exp(hξ)`, reduced on the surface: GEOMETRY.md §5, §7),
 * bot ships fly geodesic circles, and the own ship (if any) obeys the buttons with the ship
 * integrator of §6.7 (the kernel's `shipStepInPlace`). No game rules (no collisions, no score): it
 * only moves things. Allocation-free per tick and per frame (each body owns its pose record, the
 * kernel's `*Into` functions write them in place), so that the fps bench measures drawing, not
 * the garbage collector.
 */

import { BUTTON_FIRE, BUTTON_THRUST, BUTTON_TURN_LEFT, BUTTON_TURN_RIGHT } from 'kappa-proto';
import { composeInto, copyIsometry, type MutIsometry, newIsometry } from '../geom/isometry';
import { expInto } from '../geom/motion';
import { fromPoseInto } from '../geom/pose';
import { newShipState, type ShipState, shipStepInPlace, turnStep, type TurnStep } from '../geom/integrate';
import { type Surface, type SurfaceName, surface as surfaceOf } from '../geom/surface';
import type { EntityKindName, MatchView, ViewEntity, ViewPlayer } from '../net/view';
import {
  BULLET_RADIUS,
  BULLET_RANGE,
  BULLET_SPEED,
  DEFAULT_LIVES,
  FIRE_COOLDOWN_TICKS,
  ROCK_RADII,
  SHAPES,
  SHIP_MAX_SPEED,
  SHIP_RADIUS,
  SHIP_THRUST,
  SHIP_TURN_RATE,
  TICK,
} from '../content.generated';
import { mulberry32 } from '../random';

/** The server's outlines (kappa-net `shapes()`, SPEC §4.1), as fractions of the radius. */
export const STANDARD_SHAPES: readonly (readonly [number, number])[][] = SHAPES.map((s) => s.map(([x, y]) => [x / 127, y / 127] as const));

interface Body {
  id: number;
  kind: EntityKindName;
  /** Owned by the body, written in place every tick (entities hand it out read-only). */
  readonly pose: MutIsometry;
  radius: number;
  slot: number;
  size: number;
  /** Turn rate and body velocity (metric units/s); the own ship's velocity lives in `ship.u`. */
  omega: number;
  vr: number;
  vi: number;
  /** The body's motion over one tick, `exp(hξ)` (rocks, bullets, bot ships: constant). */
  readonly step: MutIsometry;
  /** Bullets: distance left. */
  left: number;
  thrusting: boolean;
}

/** How many of each, and whose ship is steered. */
export interface DemoOptions {
  readonly surface: SurfaceName;
  readonly ships?: number;
  readonly rocks?: number;
  readonly bullets?: number;
  readonly seed?: number;
  /** Slot of the ship the buttons steer (null: all bots, a spectator). */
  readonly mySlot?: number | null;
}

/** A local animation that implements the network layer's `MatchView`. */
export class DemoMatchView implements MatchView {
  readonly surface: SurfaceName;
  readonly mySlot: number | null;
  readonly live = true;
  readonly rttMs = Number.NaN;
  readonly spectators = 0;
  readonly shapes = STANDARD_SHAPES;
  displayTick = 0;
  private readonly surf: Surface;
  private readonly bodies: Body[] = [];
  private readonly rand: () => number;
  private readonly roster: ViewPlayer[] = [];
  private buttons = 0;
  private lastMs: number | null = null;
  private nextId = 1;
  private cooldown = 0;
  /** The bot ships (bullets respawn at one of them). */
  private readonly botShips: Body[] = [];
  /** The own ship's integrator state (pose and velocity), when there is one. */
  private readonly ship: ShipState = newShipState();
  /** The own ship's turn steps for left, none and right (`turnStep` of −1, 0, +1 × the rate). */
  private readonly turns: readonly TurnStep[] = [-1, 0, 1].map((d) => turnStep(d * SHIP_TURN_RATE, TICK));

  constructor(opts: DemoOptions) {
    this.surface = opts.surface;
    this.mySlot = opts.mySlot ?? null;
    this.surf = surfaceOf(opts.surface);
    this.rand = mulberry32(opts.seed ?? 7);
    const ships = opts.ships ?? 3;
    for (let s = 0; s < ships; s++) {
      const mine = s === this.mySlot;
      const speed = mine ? 0 : 0.35 + 0.25 * this.rand();
      this.add('ship', SHIP_RADIUS, s, 0, mine ? 0 : (this.rand() - 0.5) * 1.6, speed);
      this.roster.push({ slot: s, name: mine ? 'you' : `bot ${s}`, score: 0, lives: DEFAULT_LIVES, alive: true, connected: true });
    }
    for (let r = 0; r < (opts.rocks ?? 10); r++) {
      const size = r % 3;
      this.add('rock', ROCK_RADII[size] as number, -1, size, (this.rand() - 0.5) * 0.4, 0.12 + 0.2 * this.rand());
    }
    for (let b = 0; b < (opts.bullets ?? 0); b++) {
      const body = this.add('bullet', BULLET_RADIUS, ships > 0 ? b % ships : -1, 0, 0, BULLET_SPEED);
      body.left = BULLET_RANGE * this.rand();
    }
  }

  private add(kind: EntityKindName, radius: number, slot: number, size: number, omega: number, speed: number): Body {
    const k = this.surf.kappa;
    const rho = this.surf.chartCircumradius * 0.8 * Math.sqrt(this.rand());
    const phi = 2 * Math.PI * this.rand();
    const pose = fromPoseInto(k, rho * Math.cos(phi), rho * Math.sin(phi), 2 * Math.PI * this.rand(), 0, newIsometry());
    this.surf.reducePoseInPlace(pose);
    const step = expInto(k, omega, speed, 0, TICK, newIsometry());
    const b: Body = { id: this.nextId++, kind, pose, radius, slot, size, omega, vr: speed, vi: 0, step, left: BULLET_RANGE, thrusting: false };
    this.bodies.push(b);
    if (kind === 'ship') {
      if (slot === this.mySlot) {
        copyIsometry(this.ship.pose, pose);
      } else {
        this.botShips.push(b);
      }
    }
    return b;
  }

  /** The buttons of the own ship (bits: 1 left, 2 right, 4 thrust, 8 fire). */
  setButtons(bits: number): void {
    this.buttons = bits;
  }

  /** Advance by one tick. */
  step(): void {
    const k = this.surf.kappa;
    this.displayTick++;
    if (this.cooldown > 0) {
      this.cooldown--;
    }
    for (const b of this.bodies) {
      if (b.kind === 'ship' && b.slot === this.mySlot) {
        this.steer(b);
        continue;
      }
      composeInto(k, b.pose, b.step, b.pose);
      this.surf.reducePoseInPlace(b.pose);
      if (b.kind === 'bullet') {
        b.left -= BULLET_SPEED * TICK;
        if (b.left <= 0) {
          this.respawnBullet(b);
        }
      }
    }
  }

  /** §6.7 with the kernel's ship step (the simulation's integrator), then reduce. */
  private steer(b: Body): void {
    const k = this.surf.kappa;
    const bits = this.buttons;
    const turn = (bits & BUTTON_TURN_LEFT ? 1 : 0) - (bits & BUTTON_TURN_RIGHT ? 1 : 0);
    const thrust = bits & BUTTON_THRUST ? SHIP_THRUST : 0;
    b.thrusting = thrust > 0;
    shipStepInPlace(k, this.ship, this.turns[turn + 1] as TurnStep, thrust, SHIP_MAX_SPEED, TICK);
    this.surf.reducePoseInPlace(this.ship.pose);
    copyIsometry(b.pose, this.ship.pose);
    if (bits & BUTTON_FIRE && this.cooldown === 0) {
      this.cooldown = FIRE_COOLDOWN_TICKS;
      const bullet = this.bodies.find((x) => x.kind === 'bullet' && x.slot === b.slot);
      if (bullet !== undefined) {
        copyIsometry(bullet.pose, b.pose);
        bullet.left = BULLET_RANGE;
      }
    }
  }

  private respawnBullet(b: Body): void {
    const from = this.botShips[Math.floor(this.rand() * this.botShips.length)];
    b.left = BULLET_RANGE;
    if (from !== undefined) {
      copyIsometry(b.pose, from.pose);
      b.slot = from.slot;
    }
  }

  entities(nowMs: number, out: ViewEntity[]): number {
    if (this.lastMs === null) {
      this.lastMs = nowMs;
    }
    let ticks = Math.floor((nowMs - this.lastMs) / (1000 * TICK));
    if (ticks > 30) {
      // a hidden tab or a slow frame: skip ahead rather than spiral
      this.lastMs = nowMs - 1000 * TICK * 30;
      ticks = 30;
    }
    for (let i = 0; i < ticks; i++) {
      this.step();
    }
    this.lastMs += ticks * 1000 * TICK;
    for (let i = 0; i < this.bodies.length; i++) {
      const b = this.bodies[i] as Body;
      const e = out[i];
      if (e === undefined) {
        out[i] = { id: b.id, kind: b.kind, pose: b.pose, radius: b.radius, slot: b.slot, size: b.size, invulnerable: false, thrusting: b.thrusting };
      } else {
        e.id = b.id;
        e.kind = b.kind;
        e.pose = b.pose;
        e.radius = b.radius;
        e.slot = b.slot;
        e.size = b.size;
        e.invulnerable = false;
        e.thrusting = b.thrusting;
      }
    }
    return this.bodies.length;
  }

  players(): readonly ViewPlayer[] {
    return this.roster;
  }

  mirrored(): boolean {
    const me = this.bodies.find((b) => b.kind === 'ship' && b.slot === this.mySlot);
    return me !== undefined && me.pose.parity === 1;
  }
}
