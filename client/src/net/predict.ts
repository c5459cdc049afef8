/**
 * Dequantization and prediction (SPEC §6.3): the TypeScript mirror of `kappa_net::Predictor`.
 *
 * From a reference (anchor tick A, quantized pose, velocity, buttons) the state at tick A + n:
 * - rocks and bullets: `reduce(P·exp(n·h·(0, speed)))`, also for real n (drawing between ticks);
 * - ships: n steps of `kappa_sim::integrate::ship_step` with the reference's buttons held, each
 *   reduced, with the Welcome's constants (turn rate, thrust, speed cap, tick).
 *
 * Every operation on the wire path is the kernel's (`src/geom`), which is written in Rust's
 * operation order, so the quantized prediction — the base of a residual record — is the
 * server's to the bit.
 */

import type { Complex, MutComplex } from '../geom/complex';
import {
  type ShipState,
  type TurnStep,
  newShipState,
  shipStepInPlace,
  turnStep,
} from '../geom/integrate';
import {
  type Isometry,
  type MutIsometry,
  type Parity,
  cloneIsometry,
  composeInto,
  newIsometry,
  positionInto,
} from '../geom/isometry';
import { expInto } from '../geom/motion';
import { fromPoseInto, heading } from '../geom/pose';
import type { Surface } from '../geom/surface';
import {
  BUTTON_THRUST,
  BUTTON_TURN_LEFT,
  BUTTON_TURN_RIGHT,
  dequantizeCoordinate,
  dequantizeHeading,
  dequantizeShipVelocity,
  dequantizeSpeed,
  quantizeCoordinate,
  quantizeHeading,
  quantizeShipVelocity,
} from 'kappa-proto';
import type { QuantizedPose } from 'kappa-proto';
import type { Reference } from './reference';

/** The simulation constants of the Welcome, in `kappa_net::wire_constants` order. */
export interface MatchConstants {
  /** Metric units. Example: 0.06. */
  readonly shipRadius: number;
  /** Rock radii by size code (0 small, 1 medium, 2 large). Example: [0.05, 0.09, 0.16]. */
  readonly rockRadius: readonly [number, number, number];
  readonly bulletRadius: number;
  /** Rad/s while a turn button is held. Example: 3.5. */
  readonly turnRate: number;
  /** Acceleration along the nose, units/s². Example: 1.2. */
  readonly thrust: number;
  /** Units/s. Example: 0.8. */
  readonly speedCap: number;
  /** Units/s, added to the ship's velocity. Example: 1.4. */
  readonly muzzleSpeed: number;
  /** Units. Example: 3.4. */
  readonly bulletRange: number;
  /** Seconds per tick. Example: 1/60. */
  readonly tick: number;
}

/** How many constants `constantsFromWire` reads (a newer server may send more). */
export const WIRE_CONSTANTS = 11;

/**
 * The constants of a Welcome (`constants` array). Returns null when fewer than
 * `WIRE_CONSTANTS` are sent or one is not a positive finite number.
 */
export function constantsFromWire(c: readonly number[]): MatchConstants | null {
  if (c.length < WIRE_CONSTANTS || !c.slice(0, WIRE_CONSTANTS).every((x) => Number.isFinite(x) && x > 0)) {
    return null;
  }
  const at = (i: number): number => c[i] as number;
  return {
    shipRadius: at(0),
    rockRadius: [at(1), at(2), at(3)],
    bulletRadius: at(4),
    turnRate: at(5),
    thrust: at(6),
    speedCap: at(7),
    muzzleSpeed: at(8),
    bulletRange: at(9),
    tick: at(10),
  };
}

/** A predicted float state (fresh values, safe to keep). */
export interface Predicted {
  /** Pose, reduced into the domain. */
  readonly pose: Isometry;
  /** Body velocity: ships `u`; rocks and bullets `(speed, 0)`. */
  readonly velocity: Complex;
}

/** Dequantization and prediction for one match. */
export class Predictor {
  readonly surface: Surface;
  readonly kappa: number;
  /** The chart scale ρ (`chartCircumradius`). */
  readonly rho: number;
  /** Ticks per snapshot interval. Example: 2 (30 Hz snapshots at 60 Hz). */
  readonly interval: number;
  readonly constants: MatchConstants;
  /** Turn factors for turn() = −1 (right), 0, +1 (left). */
  private readonly turns: readonly [TurnStep, TurnStep, TurnStep];
  private readonly scratchPose: MutIsometry = newIsometry();
  private readonly scratchShip: ShipState = newShipState();
  private readonly scratchPoint: MutComplex = { re: 0, im: 0 };

  constructor(surface: Surface, interval: number, constants: MatchConstants) {
    if (!(interval >= 1) || !Number.isInteger(interval)) {
      throw new RangeError(`snapshot interval must be a positive integer, got ${interval}`);
    }
    this.surface = surface;
    this.kappa = surface.kappa;
    this.rho = surface.chartCircumradius;
    this.interval = interval;
    this.constants = constants;
    const turn = (s: number): TurnStep => turnStep(s * constants.turnRate, constants.tick);
    this.turns = [turn(-1), turn(0), turn(1)];
  }

  private turnOf(buttons: number): TurnStep {
    const t = ((buttons & BUTTON_TURN_LEFT) !== 0 ? 1 : 0) - ((buttons & BUTTON_TURN_RIGHT) !== 0 ? 1 : 0);
    return this.turns[t + 1] as TurnStep;
  }

  private thrustOf(buttons: number): number {
    return (buttons & BUTTON_THRUST) !== 0 ? this.constants.thrust : 0;
  }

  /**
   * The isometry of a quantized pose into `out`: `(α, β)` from `(a, θ)`, renormalised, reduced
   * (`kappa_net::quant::pose_isometry`). A pose outside the chart (κ < 0, |a| ≥ 1: only a
   * broken server sends one) comes out non-finite.
   */
  poseInto(q: QuantizedPose, out: MutIsometry): MutIsometry {
    const ax = dequantizeCoordinate(q.qx, this.rho);
    const ay = dequantizeCoordinate(q.qy, this.rho);
    const parity: Parity = q.parity === 0 ? 0 : 1;
    fromPoseInto(this.kappa, ax, ay, dequantizeHeading(q.h), parity, out);
    this.surface.reducePoseInPlace(out);
    return out;
  }

  /** `poseInto` as a fresh value. */
  pose(q: QuantizedPose): Isometry {
    return cloneIsometry(this.poseInto(q, newIsometry()));
  }

  /** Quantize a pose (in the domain). */
  quantize(pose: Isometry): QuantizedPose {
    const a = positionInto(pose, this.scratchPoint);
    return {
      qx: quantizeCoordinate(a.re, this.rho),
      qy: quantizeCoordinate(a.im, this.rho),
      h: quantizeHeading(heading(pose)),
      parity: pose.parity,
    };
  }

  /**
   * A rock or bullet at `pose` moving at `speed` (units/s) along its heading, `ticks` later
   * (any real number), reduced, into `out` (which may be `pose`).
   */
  bodyInto(pose: Isometry, speed: number, ticks: number, out: MutIsometry): MutIsometry {
    const step = expInto(this.kappa, 0, speed, 0, ticks * this.constants.tick, this.scratchPose);
    composeInto(this.kappa, pose, step, out);
    this.surface.reducePoseInPlace(out);
    return out;
  }

  /** The ship state of a ship reference at its anchor (dequantized) into `out`. */
  shipStartInto(r: Reference, out: ShipState): ShipState {
    this.poseInto(r.pose, out.pose);
    if (r.body.kind === 'ship') {
      const [ux, uy] = dequantizeShipVelocity(r.body.ux, r.body.uy);
      out.u.re = ux;
      out.u.im = uy;
    } else {
      out.u.re = 0;
      out.u.im = 0;
    }
    return out;
  }

  /** One tick of the ship integrator with `buttons` held, reduced, in place. */
  shipStep(s: ShipState, buttons: number): void {
    const c = this.constants;
    shipStepInPlace(this.kappa, s, this.turnOf(buttons), this.thrustOf(buttons), c.speedCap, c.tick);
    this.surface.reducePoseInPlace(s.pose);
  }

  /** One tick of the ship integrator with `buttons` held, not reduced (for interpolating). */
  shipStepUnreduced(s: ShipState, buttons: number): void {
    const c = this.constants;
    shipStepInPlace(this.kappa, s, this.turnOf(buttons), this.thrustOf(buttons), c.speedCap, c.tick);
  }

  /**
   * The state predicted from `r` at `tick` (≥ the anchor; ships step whole ticks) into `out`.
   * Rocks and bullets: `out.u` is `(speed, 0)`.
   */
  predictInto(r: Reference, tick: number, out: ShipState): ShipState {
    const n = Math.max(0, tick - r.anchor);
    const b = r.body;
    if (b.kind === 'ship') {
      this.shipStartInto(r, out);
      for (let i = 0; i < n; i++) {
        this.shipStep(out, b.buttons);
      }
      return out;
    }
    const speed = dequantizeSpeed(b.speed);
    this.poseInto(r.pose, out.pose);
    this.bodyInto(out.pose, speed, n, out.pose);
    out.u.re = speed;
    out.u.im = 0;
    return out;
  }

  /** `predictInto` as fresh values. */
  predict(r: Reference, tick: number): Predicted {
    const s = this.predictInto(r, tick, this.scratchShip);
    return { pose: cloneIsometry(s.pose), velocity: { re: s.u.re, im: s.u.im } };
  }

  /** The quantized prediction of `r` at `tick` (anchor = tick): the base of a residual record. */
  predictQuantized(r: Reference, tick: number): Reference {
    const s = this.predictInto(r, tick, this.scratchShip);
    const pose = this.quantize(s.pose);
    const b = r.body;
    if (b.kind === 'ship') {
      const [ux, uy] = quantizeShipVelocity([s.u.re, s.u.im]);
      return { anchor: tick, pose, body: { ...b, ux, uy } };
    }
    return { anchor: tick, pose, body: b };
  }

  /** Snapshot intervals from `anchor` to `tick` (the wire `age`), clamped to u32. */
  age(anchor: number, tick: number): number {
    return Math.min(0xffff_ffff, Math.floor(Math.max(0, tick - anchor) / this.interval));
  }
}
