/**
 * Test support: an in-memory server for the network layer's tests. It speaks the real wire
 * protocol (the kappa-proto codec) over a fake network with a one-way delay, on a fake clock,
 * and simulates what the client predicts: ships by the ship integrator with the inputs applied
 * at their ticks (as `kappa-server` does), rocks on geodesics; it publishes references with the
 * publisher's rules (re-issue on a button change, a deviation > REF_TOLERANCE, or old age) as
 * keyframes every snapshot interval, with the table CRC. Bullets fly on geodesics like rocks;
 * game events queued by a test (`emit`, `addBullet`, `destroy`, and a round's end and start:
 * `endRound`, `startRound`) go out in one Events message just before the next snapshot, stamped
 * with its tick, as `kappa-server` sends them.
 */

import {
  MAX_REF_AGE_SNAPSHOTS,
  PROTOCOL_VERSION,
  REF_TOLERANCE,
  ROCK_SIZES,
  ROUND_NO_WINNER,
  decodeClientMsg,
  quantizeShipVelocity,
  quantizeSpeed,
  serverMsgBytes,
} from 'kappa-proto';
import type { BulletRecord, ClientMsg, GameEvent, RockRecord, RoundEndReason, RoundStats, ServerMsg, ShipRecord } from 'kappa-proto';
import type { Isometry } from '../../geom/isometry';
import { surface as surfaceOf } from '../../geom/surface';
import type { SurfaceName } from '../../geom/surface';
import { wrapAngle } from '../../geom/pose';
import {
  type MutIsometry,
  type ShipState,
  copyIsometry,
  composeInto,
  copyShipState,
  fromPoseInto,
  heading,
  newIsometry,
  newShipState,
  positionInto,
} from '../../geom';
import { Predictor, constantsFromWire } from '../predict';
import type { Dialer, Transport, TransportSink } from '../transport';
import { computeTableCrc } from '../table';
import type { Reference } from '../table';
import { DEFAULT_LIVES, MAX_PLAYERS, SHAPES, TICKS_PER_SECOND, WIRE_CONSTANTS } from '../../content.generated';

/** A round's statistics before anything happened. */
const ZERO_STATS: RoundStats = { score: 0, rocks: [0, 0, 0], kills: 0, deaths: 0, shots: 0, hits: 0, ticksAlive: 0, crossings: 0, mirroredCrossings: 0 };

export class FakeClock {
  now = 0;
}

/** A FIFO with a delay (a TCP stream: messages keep their order). */
class Pipe {
  private readonly queue: { at: number; bytes: Uint8Array }[] = [];
  private last = 0;
  constructor(
    private readonly clock: FakeClock,
    private readonly delay: () => number,
  ) {}
  push(bytes: Uint8Array): void {
    const at = Math.max(this.last, this.clock.now + this.delay());
    this.last = at;
    this.queue.push({ at, bytes });
  }
  take(): Uint8Array[] {
    const out: Uint8Array[] = [];
    while (this.queue.length > 0 && (this.queue[0] as { at: number }).at <= this.clock.now) {
      out.push((this.queue.shift() as { bytes: Uint8Array }).bytes);
    }
    return out;
  }
}

/** One client connection as the server sees it. */
export class Conn {
  readonly up: Pipe;
  readonly down: Pipe;
  open = false;
  closed = false;
  openAt: number;
  slot: number | null = null;
  role: 'player' | 'spectator' = 'player';
  joined = false;
  /** Every client message received, decoded. */
  readonly received: ClientMsg[] = [];
  constructor(
    clock: FakeClock,
    delay: () => number,
    readonly sink: TransportSink,
  ) {
    this.up = new Pipe(clock, delay);
    this.down = new Pipe(clock, delay);
    this.openAt = clock.now + delay();
  }
}

interface Rock {
  readonly pose: MutIsometry;
  /** Units/s (a multiple of VEL_STEP, so the reference's speed is exact). */
  speed: number;
  readonly size: number;
}

interface Bullet {
  readonly pose: MutIsometry;
  /** Units/s (a multiple of VEL_STEP). */
  readonly speed: number;
  readonly owner: number;
}

interface Ship {
  readonly id: number;
  readonly state: ShipState;
  held: number;
  readonly inputs: Map<number, number>;
  inputAck: number;
  token: Uint8Array;
  conn: Conn | null;
}

export interface FakeServerOptions {
  readonly surface: SurfaceName;
  readonly clock: FakeClock;
  /** One-way delay, ms (called per message: jitter allowed). */
  readonly delayMs: () => number;
  readonly startTick?: number;
  readonly snapshotRate?: number;
}

export class FakeServer {
  readonly clock: FakeClock;
  readonly predictor: Predictor;
  readonly surfaceName: SurfaceName;
  readonly tickMs = 1000 / TICKS_PER_SECOND;
  readonly interval: number;
  tick: number;
  private nextTickMs: number;
  private readonly delayMs: () => number;
  readonly conns: Conn[] = [];
  readonly rocks = new Map<number, Rock>();
  readonly ships = new Map<number, Ship>();
  readonly bullets = new Map<number, Bullet>();
  /** Score by slot (players' records). */
  readonly scores = new Map<number, number>();
  /** Game events to send before the next snapshot. */
  private pendingEvents: GameEvent[] = [];
  private nextId = 1;
  /** The published references. */
  readonly refs = new Map<number, Reference>();
  /** Truth history: entity id → tick → pose (copies). */
  readonly history = new Map<number, Map<number, Isometry>>();
  /** Answer Joins (false: stay silent, to test timeouts). */
  answering = true;
  /** Publish snapshots (false: a stalled stream). */
  publishing = true;
  /** Inputs that arrived after their tick was simulated, and ticks stepped without an input. */
  lateInputs = 0;
  missedTicks = 0;
  /** Inputs arriving before this time are dropped (a network hiccup), ms. */
  ignoreInputsUntilMs = -Infinity;
  /** Ships spawn here. */
  spawnPose: Isometry;
  /** A hook run after each server tick. */
  afterTick: ((tick: number) => void) | null = null;

  constructor(o: FakeServerOptions) {
    this.clock = o.clock;
    this.surfaceName = o.surface;
    const constants = constantsFromWire(WIRE_CONSTANTS);
    if (constants === null) throw new Error('constants');
    const rate = o.snapshotRate ?? 30;
    this.interval = TICKS_PER_SECOND / rate;
    this.predictor = new Predictor(surfaceOf(o.surface), this.interval, constants);
    this.tick = o.startTick ?? 1000;
    this.nextTickMs = o.clock.now + this.tickMs;
    this.delayMs = o.delayMs;
    this.spawnPose = fromPoseInto(this.predictor.kappa, 0.1, -0.05, 0.3, 0, newIsometry());
  }

  /** The client side: dial a connection. */
  readonly dial: Dialer = (sink: TransportSink): Transport => {
    const conn = new Conn(this.clock, this.delayMs, sink);
    this.conns.push(conn);
    return {
      send: (bytes: Uint8Array) => {
        if (!conn.closed) conn.up.push(bytes.slice());
      },
      close: () => {
        conn.closed = true;
        this.leave(conn);
      },
    };
  };

  addRock(x: number, y: number, theta: number, speed: number, size = 2): number {
    const id = this.nextId++;
    const pose = fromPoseInto(this.predictor.kappa, x, y, theta, 0, newIsometry());
    this.rocks.set(id, { pose, speed, size });
    return id;
  }

  /** A bullet of `owner` (its Spawn event goes out with the next snapshot). */
  addBullet(x: number, y: number, theta: number, speed: number, owner: number): number {
    const id = this.nextId++;
    const pose = fromPoseInto(this.predictor.kappa, x, y, theta, 0, newIsometry());
    this.bullets.set(id, { pose, speed, owner });
    this.emit({ kind: 'spawn', id, entityKind: 'bullet' });
    return id;
  }

  /** Remove a rock or bullet, or the ship of a slot's id, with its Destroy event. */
  destroy(id: number): void {
    this.rocks.delete(id);
    this.bullets.delete(id);
    for (const [slot, s] of this.ships) if (s.id === id) this.ships.delete(slot);
    this.emit({ kind: 'destroy', id });
  }

  /** Add points to a slot's score, with its Score event. */
  award(slot: number, points: number): void {
    const total = (this.scores.get(slot) ?? 0) + points;
    this.scores.set(slot, total);
    this.emit({ kind: 'score', slot, score: total });
  }

  /** The round being played or shown (from 1). */
  round = 1;

  /**
   * End the round for `reason`: its RoundEnded (the best scorer wins, none without ships) and a
   * Standing per ship's slot, best score first, whose statistics hold the score and `stats`.
   */
  endRound(reason: RoundEndReason, nextInTicks: number, stats: Partial<RoundStats> = {}): void {
    const slots = [...this.ships.keys()].sort((a, b) => (this.scores.get(b) ?? 0) - (this.scores.get(a) ?? 0) || a - b);
    this.emit({ kind: 'roundEnded', round: this.round, reason, winner: slots[0] ?? ROUND_NO_WINNER, nextInTicks });
    slots.forEach((slot, i) => {
      const full: RoundStats = { ...ZERO_STATS, ...stats, score: this.scores.get(slot) ?? 0 };
      this.emit({ kind: 'standing', round: this.round, rank: i + 1, slot, stats: full });
    });
  }

  /** Start the next round as the simulation does: rocks and bullets destroyed, then its RoundStarted; scores reset. */
  startRound(): void {
    for (const id of [...this.rocks.keys(), ...this.bullets.keys()]) this.destroy(id);
    this.round++;
    this.scores.clear();
    this.emit({ kind: 'roundStarted', round: this.round });
  }

  /** Queue a game event for the next snapshot. */
  emit(ev: GameEvent): void {
    this.pendingEvents.push(ev);
  }

  /** The entity id of a slot's ship, or undefined. */
  shipId(slot: number): number | undefined {
    return this.ships.get(slot)?.id;
  }

  /** Turn a rock's velocity by `dtheta` (a perturbation: its reference must be re-issued). */
  turnRock(id: number, dtheta: number): void {
    const r = this.rocks.get(id);
    if (r === undefined) return;
    const rot = { alpha: { re: Math.cos(dtheta / 2), im: Math.sin(dtheta / 2) }, beta: { re: 0, im: 0 }, parity: 0 as const };
    composeInto(this.predictor.kappa, r.pose, rot, r.pose);
  }

  /** Drop a connection from the server side (a network failure). */
  drop(conn: Conn, reason = 'network down'): void {
    conn.closed = true;
    this.leave(conn);
    conn.sink.closed(reason);
  }

  /** Send a message to one connection. */
  sendTo(conn: Conn, m: ServerMsg): void {
    if (!conn.closed) conn.down.push(serverMsgBytes(m));
  }

  private leave(conn: Conn): void {
    for (const s of this.ships.values()) {
      if (s.conn === conn) {
        s.conn = null;
        s.inputs.clear();
        s.held = 0;
      }
    }
  }

  /** Advance the fake world to `clock.now`: deliver messages, step ticks. */
  pump(): void {
    const now = this.clock.now;
    for (const c of this.conns) {
      if (c.closed) continue;
      if (!c.open && now >= c.openAt) {
        c.open = true;
        c.sink.opened();
      }
      for (const bytes of c.up.take()) this.onClientBytes(c, bytes);
      for (const bytes of c.down.take()) {
        if (!c.closed) c.sink.received(bytes);
      }
    }
    while (now >= this.nextTickMs) {
      this.nextTickMs += this.tickMs;
      this.step();
    }
  }

  private onClientBytes(c: Conn, bytes: Uint8Array): void {
    const m = decodeClientMsg(bytes);
    c.received.push(m);
    switch (m.type) {
      case 'Join': {
        if (!this.answering) return;
        c.joined = true;
        c.role = m.role;
        let slot = 0xff;
        let token: Uint8Array = new Uint8Array(16);
        if (m.role === 'player') {
          const known = [...this.ships.entries()].find(([, s]) => m.token.some((x) => x !== 0) && s.token.every((x, i) => x === m.token[i]));
          if (known !== undefined) {
            slot = known[0];
            known[1].conn = c;
            token = known[1].token;
          } else {
            slot = this.ships.size;
            token = new Uint8Array(16).map((_, i) => (i * 37 + slot * 11 + 1) & 0xff);
            const state = newShipState();
            copyIsometry(state.pose, this.spawnPose);
            this.ships.set(slot, { id: this.nextId++, state, held: 0, inputs: new Map(), inputAck: 0, token, conn: c });
          }
          c.slot = slot;
        }
        this.sendTo(c, {
          type: 'Welcome',
          version: PROTOCOL_VERSION,
          role: m.role,
          slot,
          token,
          tick: this.tick,
          surface: this.surfaceName,
          tickRate: TICKS_PER_SECOND,
          snapshotRate: TICKS_PER_SECOND / this.interval,
          maxPlayers: MAX_PLAYERS,
          options: 0,
          constants: WIRE_CONSTANTS,
          shapes: SHAPES,
        });
        // the roster changed: every joined connection hears it (as from kappa-server)
        const roster: ServerMsg = {
          type: 'Roster',
          spectators: this.conns.filter((x) => !x.closed && x.joined && x.role === 'spectator').length,
          players: [...this.ships.keys()].sort((a, b) => a - b).map((s) => ({ slot: s, connected: this.ships.get(s)?.conn != null, name: `p${s}` })),
        };
        for (const x of this.conns) if (x.joined && !x.closed) this.sendTo(x, roster);
        return;
      }
      case 'Input': {
        if (c.slot === null || this.clock.now < this.ignoreInputsUntilMs) return;
        const s = this.ships.get(c.slot);
        if (s === undefined) return;
        const n = m.buttons.length;
        m.buttons.forEach((b, i) => {
          const t = m.tick - n + 1 + i;
          if (t > this.tick) s.inputs.set(t, b);
          else if (t > s.inputAck) this.lateInputs++;
        });
        return;
      }
      case 'Ping':
        this.sendTo(c, { type: 'Pong', nonce: m.nonce, tick: this.tick });
        return;
      case 'Ack':
        return;
    }
  }

  private step(): void {
    const p = this.predictor;
    for (const s of this.ships.values()) {
      const b = s.inputs.get(this.tick + 1);
      if (b !== undefined) {
        s.held = b;
        s.inputAck = this.tick + 1;
        s.inputs.delete(this.tick + 1);
      } else if (s.inputAck > 0 && s.conn !== null) {
        this.missedTicks++;
      }
      p.shipStep(s.state, s.held);
    }
    for (const r of this.rocks.values()) {
      p.bodyInto(r.pose, r.speed, 1, r.pose);
    }
    for (const b of this.bullets.values()) {
      p.bodyInto(b.pose, b.speed, 1, b.pose);
    }
    this.tick++;
    for (const s of this.ships.values()) this.record(s.id, s.state.pose);
    for (const [id, r] of this.rocks) this.record(id, r.pose);
    for (const [id, b] of this.bullets) this.record(id, b.pose);
    if (this.tick % this.interval === 0 && this.publishing) this.publish();
    this.afterTick?.(this.tick);
  }

  private record(id: number, pose: Isometry): void {
    let h = this.history.get(id);
    if (h === undefined) {
      h = new Map();
      this.history.set(id, h);
    }
    h.set(this.tick, { alpha: { ...pose.alpha }, beta: { ...pose.beta }, parity: pose.parity });
  }

  /** Whether `old` still predicts the truth within the publisher's tolerances. */
  private valid(old: Reference, pose: Isometry, velRe: number, velIm: number): boolean {
    const p = this.predictor;
    if (this.tick - old.anchor >= MAX_REF_AGE_SNAPSHOTS * this.interval) return false;
    const pred = p.predict(old, this.tick);
    if (pred.pose.parity !== pose.parity) return false;
    const a = positionInto(pred.pose, { re: 0, im: 0 });
    const b = positionInto(pose, { re: 0, im: 0 });
    const d = p.surface.distanceReduced(a, b);
    const dh = Math.abs(wrapAngle(heading(pred.pose) - heading(pose)));
    const dv = Math.hypot(pred.velocity.re - velRe, pred.velocity.im - velIm);
    return d <= REF_TOLERANCE && dh <= 8e-3 && dv <= 2e-3;
  }

  private publish(): void {
    const p = this.predictor;
    const next = new Map<number, Reference>();
    for (const [slot, s] of this.ships) {
      const old = this.refs.get(s.id);
      const [ux, uy] = quantizeShipVelocity([s.state.u.re, s.state.u.im]);
      const fresh: Reference = {
        anchor: this.tick,
        pose: p.quantize(s.state.pose),
        body: { kind: 'ship', slot, flags: 0, buttons: s.held, ux, uy },
      };
      const keep =
        old !== undefined &&
        old.body.kind === 'ship' &&
        old.body.buttons === s.held &&
        this.valid(old, s.state.pose, s.state.u.re, s.state.u.im);
      next.set(s.id, keep ? old : fresh);
    }
    for (const [id, r] of this.rocks) {
      const old = this.refs.get(id);
      const speed = quantizeSpeed(r.speed);
      const fresh: Reference = { anchor: this.tick, pose: p.quantize(r.pose), body: { kind: 'rock', size: r.size, speed } };
      const keep = old !== undefined && old.body.kind === 'rock' && old.body.speed === speed && this.valid(old, r.pose, r.speed, 0);
      next.set(id, keep ? old : fresh);
    }
    for (const [id, b] of this.bullets) {
      const old = this.refs.get(id);
      const speed = quantizeSpeed(b.speed);
      const fresh: Reference = { anchor: this.tick, pose: p.quantize(b.pose), body: { kind: 'bullet', owner: b.owner, speed } };
      const keep = old !== undefined && old.body.kind === 'bullet' && old.body.speed === speed && this.valid(old, b.pose, b.speed, 0);
      next.set(id, keep ? old : fresh);
    }
    this.refs.clear();
    for (const [id, r] of next) this.refs.set(id, r);
    const crc = computeTableCrc(p, this.tick, next);
    if (crc === null) throw new Error('unencodable table');
    const ids = [...next.keys()].sort((a, b) => a - b);
    const ships: ShipRecord[] = [];
    const rocks: RockRecord[] = [];
    const bullets: BulletRecord[] = [];
    for (const id of ids) {
      const r = next.get(id) as Reference;
      const age = p.age(r.anchor, this.tick);
      const q = r.pose;
      if (r.body.kind === 'ship') {
        const b = r.body;
        ships.push({ id, slot: b.slot, flags: b.flags, buttons: b.buttons, age, mode: 'absolute', ...q, ux: b.ux, uy: b.uy });
      } else if (r.body.kind === 'rock') {
        rocks.push({ id, size: ROCK_SIZES[r.body.size] ?? 'large', age, mode: 'absolute', ...q, speed: r.body.speed });
      } else {
        bullets.push({ id, owner: r.body.owner, age, mode: 'absolute', ...q, speed: r.body.speed });
      }
    }
    const players = [...this.ships.keys()].sort((a, b) => a - b).map((slot) => ({ slot, lives: DEFAULT_LIVES, alive: true, score: this.scores.get(slot) ?? 0 }));
    const events = this.pendingEvents;
    this.pendingEvents = [];
    for (const c of this.conns) {
      if (c.closed || !c.joined) continue;
      if (events.length > 0) this.sendTo(c, { type: 'Events', tick: this.tick, events });
      const inputAck = c.slot === null ? 0 : (this.ships.get(c.slot)?.inputAck ?? 0);
      this.sendTo(c, {
        type: 'Snapshot',
        tick: this.tick,
        baseline: 0xffff_ffff,
        moreParts: false,
        part: 0,
        hash: null,
        tableCrc: crc,
        inputAck,
        ships,
        rocks,
        bullets,
        removed: [],
        players,
      });
    }
  }

  /** The true pose of entity `id` at `tick` (recorded), or undefined. */
  truth(id: number, tick: number): Isometry | undefined {
    return this.history.get(id)?.get(tick);
  }

  /** A copy of a ship's state (for tests). */
  shipState(slot: number): ShipState | undefined {
    const s = this.ships.get(slot);
    return s === undefined ? undefined : copyShipState(newShipState(), s.state);
  }
}
