/**
 * The client's protocol state machine (SPEC §2–§5), transport-agnostic and pure: bytes in
 * through a `TransportSink`, bytes out through a `Transport`, time from an injected clock, and
 * `update()` called regularly (every few ms) to send inputs, pings and to reconnect.
 *
 * States: `connecting` (dialling) → `joining` (Join sent) → `live` (Welcome received; snapshots
 * flow, every completed table is acknowledged) → `reconnecting` (after a drop: exponential
 * backoff, then a rejoin with the Welcome's token) → … ; `closed` is final (an Error, a Kick
 * other than TIMEOUT, `close()`, or too many failed attempts), with the reason in `problem`.
 *
 * Inputs (players): one per server tick, for the tick `estimated server tick + lead`, the lead
 * adapting to RTT/2 + `INPUT_MARGIN_TICKS`; every input not yet acknowledged (`input_ack` of
 * the snapshots) is repeated in each `Input`, at most `MAX_INPUTS_PER_MESSAGE` (SPEC §3).
 *
 * ## Layout
 * - here: `Session` — the connection lifecycle (dial, Join, Welcome, backoff and rejoin, final
 *   problems), the incoming messages (Welcome, Snapshot → `Assembler` → Ack, Pong → RTT and
 *   server clock; every table → the arrival clock), pings and the timers of `update()`.
 * - `transport.ts`: `Transport`, `TransportSink`, `Dialer` (what a connection looks like to it).
 * - `problem.ts`: `SessionProblem` and the SPEC §5 code names.
 * - `inputs.ts`: `InputLead` and `InputQueue` (the lead, the unacknowledged run, the history).
 * - `clock.ts`: `RttEstimator`, `ServerClock`.
 */

import {
  ACK_INTERVAL_SNAPSHOTS,
  ERR_BAD_MESSAGE,
  ERR_JOIN_EXPECTED,
  KICK_TIMEOUT,
  PROTOCOL_VERSION,
  TOKEN_BYTES,
  DecodeError,
  clientMsgBytes,
  decodeServerMsg,
  errorCode,
  toHex,
} from 'kappa-proto';
import type { ClientMsg, Events, MatchLog, Role, Roster, ServerMsg, Snapshot, Welcome } from 'kappa-proto';
import { TICKS_PER_SECOND } from '../content.generated';
import { surface as surfaceOf } from '../geom/surface';
import { ARRIVAL_GAIN, RttEstimator, ServerClock } from './clock';
import { InputLead, InputQueue, targetLead } from './inputs';
import type { PendingInput } from './inputs';
import { Predictor, constantsFromWire } from './predict';
import { Assembler, needsKeyframe } from './table';
import type { ApplyError, Table } from './table';
import { codeName } from './problem';
import type { SessionProblem } from './problem';
import type { Dialer, Transport, TransportSink } from './transport';
import type { ConnectionStateName } from './view';

export type SessionState = ConnectionStateName;

export interface SessionStatus {
  readonly state: SessionState;
  readonly problem: SessionProblem | null;
  /** Reconnect attempts since the last Welcome. */
  readonly attempt: number;
  /** When the next attempt starts (`reconnecting`), local ms. */
  readonly retryAtMs: number | null;
}

/** What the session reports; every method optional. */
export interface SessionListener {
  welcome?(w: Welcome, rejoined: boolean): void;
  table?(t: Table, nowMs: number): void;
  roster?(r: Roster): void;
  events?(e: Events, nowMs: number): void;
  /** A spectator's input log chunk (SPEC §4.6), for replay/live-log.ts. */
  matchLog?(m: MatchLog): void;
  status?(s: SessionStatus): void;
}

export interface BackoffOptions {
  /** First retry delay, ms. Example: 250. */
  readonly baseMs: number;
  /** Largest delay, ms. Example: 8000. */
  readonly maxMs: number;
  /** Attempts before giving up (REJOIN_GRACE_SECONDS = 30 s is over by then). Example: 10. */
  readonly maxAttempts: number;
}

export interface SessionOptions {
  readonly role: Role;
  /** 1..=24 bytes, SPEC §3 name rules. */
  readonly name: string;
  /** A rejoin token (16 bytes) from an earlier Welcome, e.g. after a page reload. */
  readonly token?: Uint8Array | null;
  readonly dial: Dialer;
  /** Local time, ms (`performance.now`). */
  readonly now: () => number;
  /** Example: 1000. */
  readonly pingIntervalMs?: number;
  /** No message for this long while joined is a dead connection. Example: 5000. */
  readonly silenceTimeoutMs?: number;
  /** Dialling or joining for this long without an answer is a failed attempt. Example: 10000. */
  readonly connectTimeoutMs?: number;
  readonly backoff?: BackoffOptions;
}

const DEFAULT_BACKOFF: BackoffOptions = { baseMs: 250, maxMs: 8000, maxAttempts: 10 };

/** The client protocol state machine. */
export class Session {
  readonly role: Role;
  readonly name: string;
  private readonly dial: Dialer;
  private readonly now: () => number;
  private readonly pingIntervalMs: number;
  private readonly silenceTimeoutMs: number;
  private readonly connectTimeoutMs: number;
  private readonly backoff: BackoffOptions;
  private readonly listeners = new Set<SessionListener>();

  private stateValue: SessionState = 'connecting';
  private problemValue: SessionProblem | null = null;
  private attemptValue = 0;
  private retryAt: number | null = null;
  private started = false;

  private transport: Transport | null = null;
  /** Bumped per connection attempt: callbacks of older transports are ignored. */
  private generation = 0;
  private opened = false;
  private attemptStartMs = 0;
  private lastReceiveMs = 0;
  private joinSentMs = Number.NaN;
  private joinedOnce = false;
  private tokenValue: Uint8Array | null;

  private welcomeValue: Welcome | null = null;
  private predictorValue: Predictor | null = null;
  private assembler: Assembler | null = null;
  private latestTable: Table | null = null;
  private readonly rtt = new RttEstimator();
  private clock: ServerClock | null = null;
  /**
   * The arrival clock: a `ServerClock` fed only "table T arrived now" (age 0) with the same gain
   * both ways (`ARRIVAL_GAIN`), so it reads the tick tables arrive with here on average — the
   * server's clock less the path's mean one-way delay and the usual lateness of handling them.
   * Remote entities are drawn a delay behind it (`arrivalTime`), whatever the path's length.
   */
  private arrival: ServerClock | null = null;
  private readonly inputLead = new InputLead();

  private nextNonce = 1;
  private readonly pings = new Map<number, number>();
  private nextPingMs = 0;

  private readonly inputs = new InputQueue();

  /** Diagnostics: keyframes asked for (`Ack 0`), tables completed, last apply error. */
  keyframeRequests = 0;
  tablesReceived = 0;
  /** Tables completed since the last `Ack` (the first table, then one in `ACK_INTERVAL_SNAPSHOTS`). */
  private tablesSinceAck = ACK_INTERVAL_SNAPSHOTS - 1;
  lastApplyError: ApplyError | null = null;

  constructor(options: SessionOptions) {
    this.role = options.role;
    this.name = options.name;
    this.dial = options.dial;
    this.now = options.now;
    this.pingIntervalMs = options.pingIntervalMs ?? 1000;
    this.silenceTimeoutMs = options.silenceTimeoutMs ?? 5000;
    this.connectTimeoutMs = options.connectTimeoutMs ?? 10000;
    this.backoff = options.backoff ?? DEFAULT_BACKOFF;
    this.tokenValue = options.role === 'player' && options.token != null ? options.token.slice() : null;
  }

  // ---- public read side

  get state(): SessionState {
    return this.stateValue;
  }

  get status(): SessionStatus {
    return {
      state: this.stateValue,
      problem: this.problemValue,
      attempt: this.attemptValue,
      retryAtMs: this.retryAt,
    };
  }

  get problem(): SessionProblem | null {
    return this.problemValue;
  }

  /** The newest Welcome (null before the first). */
  get welcome(): Welcome | null {
    return this.welcomeValue;
  }

  get predictor(): Predictor | null {
    return this.predictorValue;
  }

  /** The newest complete table of this connection. */
  get table(): Table | null {
    return this.latestTable;
  }

  /** This player's slot, or null (spectator, or before the Welcome). */
  get slot(): number | null {
    const w = this.welcomeValue;
    return w === null || w.role !== 'player' ? null : w.slot;
  }

  /** The rejoin token as 32 hex digits (players, after a Welcome), for keeping across reloads. */
  get tokenHex(): string | null {
    return this.tokenValue === null ? null : toHex(this.tokenValue);
  }

  /** Smoothed RTT, ms (NaN before the first sample). */
  get rttMs(): number {
    return this.rtt.srttMs;
  }

  /** The transport's kind (`ws`, `wt`), `''` while none is open. */
  get transportKind(): string {
    return this.transport?.kind ?? '';
  }

  /** Snapshots per `Ack`: the transport's (datagrams need every one acknowledged). */
  private get ackInterval(): number {
    return this.transport?.ackIntervalSnapshots ?? ACK_INTERVAL_SNAPSHOTS;
  }

  /** Ticks per second (the simulation's, 60, before the Welcome). */
  get tickRate(): number {
    return this.welcomeValue?.tickRate ?? TICKS_PER_SECOND;
  }

  /** The input lead, ticks (NaN before the Welcome). */
  get lead(): number {
    return this.inputLead.value;
  }

  /**
   * The server tick now, smoothed for rendering (fractional, monotone; NaN before the
   * Welcome). The renderer draws remote entities a little before it.
   */
  serverTime(nowMs: number): number {
    return this.clock === null ? Number.NaN : this.clock.smoothed(nowMs);
  }

  /**
   * The arrival timeline now: the tick a table arrives with at this moment (fractional,
   * smoothed and slewed like `serverTime`, NaN before the Welcome). Remote entities are drawn
   * `delayTicks` behind it, so the path's one-way delay never eats the interpolation margin.
   */
  arrivalTime(nowMs: number): number {
    return this.arrival === null ? Number.NaN : this.arrival.smoothed(nowMs);
  }

  /** The tick this client's inputs are for now: server time + lead (fractional). */
  clientTime(nowMs: number): number {
    const lead = this.inputLead.value;
    return this.serverTime(nowMs) + (Number.isNaN(lead) ? this.targetLead() : lead);
  }

  /** The buttons this client sent for `tick`, or null if none (prediction history). */
  inputAt(tick: number): number | null {
    return this.inputs.inputAt(tick);
  }

  /** The buttons held now (the likely input of the ticks not yet sent). */
  get buttons(): number {
    return this.inputs.buttons;
  }

  /** The newest tick an input was generated for (null: none yet on this connection). */
  get newestInputTick(): number | null {
    return this.inputs.newestTick;
  }

  /** Inputs not yet acknowledged (oldest first). */
  get pendingInputs(): readonly PendingInput[] {
    return this.inputs.pending;
  }

  subscribe(l: SessionListener): () => void {
    this.listeners.add(l);
    return () => {
      this.listeners.delete(l);
    };
  }

  // ---- controls

  /** Open the first connection. */
  start(): void {
    if (this.started) return;
    this.started = true;
    this.connect();
  }

  /** The buttons held from now on (bits: 0 left, 1 right, 2 thrust, 3 fire). */
  setButtons(bits: number): void {
    this.inputs.setButtons(bits);
  }

  /** Buttons pressed briefly: they count for the next input tick even if released before it. */
  press(bits: number): void {
    this.inputs.press(bits);
  }

  /** Leave: close the connection, no reconnect. */
  close(): void {
    this.dropTransport();
    this.setState('closed', this.problemValue);
  }

  /** Drive timers: inputs, pings, liveness, reconnects. Call every few ms. */
  update(): void {
    const now = this.now();
    this.clock?.advance(now);
    this.arrival?.advance(now);
    this.inputLead.advance(now, this.rtt.srttMs, this.tickRate);
    switch (this.stateValue) {
      case 'reconnecting':
        if (this.retryAt !== null && now >= this.retryAt) {
          this.connect();
        }
        return;
      case 'connecting':
      case 'joining':
        if (now - this.attemptStartMs > this.connectTimeoutMs) {
          this.lost({ source: 'local', code: 0, name: 'UNREACHABLE', text: 'no answer from the server' });
        }
        return;
      case 'live':
        if (now - this.lastReceiveMs > this.silenceTimeoutMs) {
          this.lost({ source: 'local', code: 0, name: 'SILENT', text: 'the server stopped sending' });
          return;
        }
        if (now >= this.nextPingMs) {
          this.sendPing(now);
        }
        if (this.role === 'player') {
          this.generateInputs(now);
        }
        return;
      case 'closed':
        return;
    }
  }

  // ---- connection lifecycle

  private connect(): void {
    this.dropTransport();
    const gen = ++this.generation;
    this.opened = false;
    this.retryAt = null;
    this.attemptStartMs = this.now();
    this.setState('connecting', this.problemValue);
    const sink: TransportSink = {
      opened: () => {
        if (gen === this.generation) this.onOpened();
      },
      received: (bytes) => {
        if (gen === this.generation) this.onBytes(bytes);
      },
      closed: (reason) => {
        if (gen === this.generation) this.onClosed(reason);
      },
    };
    try {
      this.transport = this.dial(sink);
    } catch (e: unknown) {
      this.transport = null;
      this.lost({ source: 'local', code: 0, name: 'UNREACHABLE', text: String(e) });
    }
  }

  private dropTransport(): void {
    this.generation++;
    const t = this.transport;
    this.transport = null;
    this.opened = false;
    if (t !== null) {
      try {
        t.close();
      } catch {
        // Closing a broken transport: nothing left to do.
      }
    }
  }

  private onOpened(): void {
    this.opened = true;
    const now = this.now();
    this.lastReceiveMs = now;
    this.joinSentMs = now;
    this.setState('joining', this.problemValue);
    this.send({
      type: 'Join',
      version: PROTOCOL_VERSION,
      role: this.role,
      token: this.tokenValue ?? new Uint8Array(TOKEN_BYTES),
      name: this.name,
    });
  }

  private onClosed(reason: string): void {
    this.transport = null;
    this.lost({ source: 'local', code: 0, name: 'DROPPED', text: reason });
  }

  /** The connection is gone without a final word: reconnect after a backoff, or give up. */
  private lost(problem: SessionProblem): void {
    this.dropTransport();
    this.resetConnectionState();
    this.attemptValue++;
    if (this.attemptValue > this.backoff.maxAttempts) {
      this.setState('closed', {
        source: 'local',
        code: problem.code,
        name: 'UNREACHABLE',
        text: `gave up after ${this.backoff.maxAttempts} attempts (${problem.name}: ${problem.text})`,
      });
      return;
    }
    const delay = Math.min(this.backoff.maxMs, this.backoff.baseMs * 2 ** (this.attemptValue - 1));
    this.retryAt = this.now() + delay;
    this.setState('reconnecting', problem);
  }

  /** A final word (Error, a Kick): stop. */
  private finish(problem: SessionProblem): void {
    this.dropTransport();
    this.resetConnectionState();
    this.retryAt = null;
    this.setState('closed', problem);
  }

  private resetConnectionState(): void {
    this.assembler?.reset();
    this.latestTable = null;
    this.clock?.reset();
    this.arrival?.reset();
    this.pings.clear();
    this.inputs.reset();
    this.inputLead.reset();
  }

  private setState(state: SessionState, problem: SessionProblem | null): void {
    this.stateValue = state;
    this.problemValue = problem;
    const s = this.status;
    for (const l of this.listeners) l.status?.(s);
  }

  private send(m: ClientMsg): void {
    if (this.transport === null || !this.opened) return;
    this.transport.send(clientMsgBytes(m));
  }

  // ---- incoming

  private onBytes(bytes: Uint8Array): void {
    const now = this.now();
    this.lastReceiveMs = now;
    let m: ServerMsg;
    try {
      m = decodeServerMsg(bytes);
    } catch (e: unknown) {
      if (e instanceof DecodeError) {
        // A newer server's message type: skip it (forward compatible).
        if (e.kind === 'UNKNOWN_TYPE') return;
        this.lost({ source: 'local', code: errorCode(e.kind), name: e.kind, text: 'malformed server message' });
        return;
      }
      throw e;
    }
    switch (m.type) {
      case 'Welcome':
        this.onWelcome(m, now);
        return;
      case 'Snapshot':
        this.onSnapshot(m, now);
        return;
      case 'Roster':
        for (const l of this.listeners) l.roster?.(m);
        return;
      case 'Events':
        for (const l of this.listeners) l.events?.(m, now);
        return;
      case 'MatchLog':
        for (const l of this.listeners) l.matchLog?.(m);
        return;
      case 'Pong':
        this.onPong(m.nonce, m.tick, now);
        return;
      case 'Error':
        this.finish({ source: 'error', code: m.code, name: codeName(m.code), text: m.text });
        return;
      case 'Kick':
        if (m.code === KICK_TIMEOUT) {
          // The server heard nothing for a while: the network stalled, not the player's fault.
          this.lost({ source: 'kick', code: m.code, name: codeName(m.code), text: m.text });
        } else {
          this.finish({ source: 'kick', code: m.code, name: codeName(m.code), text: m.text });
        }
        return;
    }
  }

  private onWelcome(w: Welcome, now: number): void {
    if (this.stateValue !== 'joining') {
      this.lost({ source: 'local', code: ERR_JOIN_EXPECTED, name: 'JOIN_EXPECTED', text: 'unexpected Welcome' });
      return;
    }
    const constants = constantsFromWire(w.constants);
    const interval = w.tickRate / w.snapshotRate;
    if (constants === null || !Number.isInteger(interval) || interval < 1) {
      this.finish({
        source: 'local',
        code: ERR_BAD_MESSAGE,
        name: 'BAD_MESSAGE',
        text: `unusable Welcome (tick rate ${w.tickRate}, snapshot rate ${w.snapshotRate}, ${w.constants.length} constants)`,
      });
      return;
    }
    const rejoined = this.joinedOnce;
    this.joinedOnce = true;
    const p = this.predictorValue;
    if (
      p === null ||
      p.surface.name !== w.surface ||
      p.interval !== interval ||
      JSON.stringify(p.constants) !== JSON.stringify(constants)
    ) {
      this.predictorValue = new Predictor(surfaceOf(w.surface), interval, constants);
      this.assembler = new Assembler(this.predictorValue);
    } else {
      this.assembler?.reset();
    }
    this.welcomeValue = w;
    if (w.role === 'player') {
      this.tokenValue = w.token.slice();
    }
    const tickMs = 1000 / w.tickRate;
    if (this.clock === null || this.clock.tickMs !== tickMs) {
      this.clock = new ServerClock(tickMs);
      this.arrival = new ServerClock(tickMs, ARRIVAL_GAIN, ARRIVAL_GAIN);
    }
    // Join → Welcome is a first round trip.
    const sample = now - this.joinSentMs;
    this.rtt.sample(sample);
    this.clock.observe(w.tick, now, sample / 2);
    this.arrival?.observe(w.tick, now, 0);
    this.inputLead.start(this.targetLead(), now);
    this.attemptValue = 0;
    this.setState('live', null);
    for (const l of this.listeners) l.welcome?.(w, rejoined);
    this.sendPing(now);
  }

  private onSnapshot(s: Snapshot, now: number): void {
    const asm = this.assembler;
    if (this.stateValue !== 'live' || asm === null) return;
    const res = asm.push(s);
    if (res.status === 'partial') return;
    if (res.status === 'error') {
      this.lastApplyError = res.error;
      if (needsKeyframe(res.error)) {
        this.keyframeRequests++;
        this.send({ type: 'Ack', tick: 0 });
        // The keyframe that answers is acknowledged.
        this.tablesSinceAck = this.ackInterval - 1;
      }
      return;
    }
    const t = res.table;
    this.tablesReceived++;
    // Over WebSocket deltas do not wait for acknowledgements (SPEC §3, §4.2): one Ack a second
    // is enough; over datagrams every table is acknowledged (the transport says so).
    this.tablesSinceAck++;
    if (this.tablesSinceAck >= this.ackInterval) {
      this.tablesSinceAck = 0;
      this.send({ type: 'Ack', tick: t.tick });
    }
    const owd = Number.isNaN(this.rtt.srttMs) ? 0 : this.rtt.srttMs / 2;
    this.clock?.observe(t.tick, now, owd);
    this.arrival?.observe(t.tick, now, 0);
    if (this.latestTable === null || t.tick > this.latestTable.tick) {
      this.latestTable = t;
    }
    this.inputs.acknowledge(t.inputAck);
    for (const l of this.listeners) l.table?.(t, now);
  }

  private onPong(nonce: number, tick: number, now: number): void {
    const sent = this.pings.get(nonce);
    if (sent === undefined) return;
    this.pings.delete(nonce);
    const rtt = now - sent;
    this.rtt.sample(rtt);
    this.clock?.observe(tick, now, rtt / 2);
  }

  // ---- outgoing

  private sendPing(now: number): void {
    const nonce = this.nextNonce;
    this.nextNonce = (this.nextNonce + 1) >>> 0 || 1;
    this.pings.set(nonce, now);
    // Forget pings whose pong never came (10 intervals).
    for (const [n, t] of this.pings) {
      if (now - t > 10 * this.pingIntervalMs) this.pings.delete(n);
    }
    this.nextPingMs = now + this.pingIntervalMs;
    this.send({ type: 'Ping', nonce });
  }

  /** The lead the session aims for now (RTT/2 + margin), ticks. */
  private targetLead(): number {
    return targetLead(this.rtt.srttMs, this.tickRate);
  }

  /** The inputs up to the client's tick, sent with the unacknowledged run (players, `live`). */
  private generateInputs(now: number): void {
    if (this.clock === null || !this.clock.ready) return;
    const target = Math.floor(this.clientTime(now));
    if (!Number.isFinite(target)) return;
    const input = this.inputs.generate(target);
    if (input !== null) this.send(input);
  }
}
