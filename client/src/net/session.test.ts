// The session state machine over fake transports: the join handshake, the ack flow (keyframe
// requests on a missing baseline and a CRC mismatch), input repetition and trimming, the input
// lead, ping/RTT, reconnect with the rejoin token and backoff, error and kick codes.

import { describe, expect, it } from 'vitest';
import { ACK_INTERVAL_SNAPSHOTS, PROTOCOL_VERSION, decodeClientMsg, serverMsgBytes } from 'kappa-proto';
import type { ClientMsg, Input, ServerMsg, ShipRecord, Snapshot } from 'kappa-proto';
import { surface } from '../geom/surface';
import { Predictor, constantsFromWire } from './predict';
import { Session } from './session';
import type { SessionState } from './session';
import type { Dialer, TransportSink } from './transport';
import { computeTableCrc } from './table';
import type { Reference } from './reference';
import { SHAPES, WIRE_CONSTANTS } from '../content.generated';
import { Sim } from './testing/harness';

interface Dialled {
  readonly sink: TransportSink;
  readonly sent: ClientMsg[];
  closed: boolean;
}

/** A transport the test scripts by hand: it records what the session sends. */
function scripted() {
  const clock = { now: 0 };
  const dials: Dialled[] = [];
  const dial: Dialer = (sink) => {
    const d: Dialled = { sink, sent: [], closed: false };
    dials.push(d);
    return {
      send: (b) => d.sent.push(decodeClientMsg(b)),
      close: () => {
        d.closed = true;
      },
    };
  };
  const last = (): Dialled => dials[dials.length - 1] as Dialled;
  const deliver = (m: ServerMsg): void => last().sink.received(serverMsgBytes(m));
  const sent = <T extends ClientMsg['type']>(type: T): Extract<ClientMsg, { type: T }>[] =>
    last().sent.filter((m): m is Extract<ClientMsg, { type: T }> => m.type === type);
  return { clock, dials, dial, last, deliver, sent };
}

const TOKEN = new Uint8Array(16).map((_, i) => i + 1);

function welcome(tick = 500, role: 'player' | 'spectator' = 'player'): ServerMsg {
  return {
    type: 'Welcome',
    version: PROTOCOL_VERSION,
    role,
    slot: role === 'player' ? 3 : 0xff,
    token: role === 'player' ? TOKEN : new Uint8Array(16),
    tick,
    surface: 'genus2',
    tickRate: 60,
    snapshotRate: 30,
    maxPlayers: 16,
    options: 0,
    constants: WIRE_CONSTANTS,
    shapes: SHAPES,
  };
}

const predictor = new Predictor(surface('genus2'), 2, constantsFromWire(WIRE_CONSTANTS) as NonNullable<ReturnType<typeof constantsFromWire>>);

/** A keyframe of one ship (slot 3) at `tick`, with the right CRC unless `crc` is given. */
function keyframe(tick: number, inputAck = 0, crc?: number, moreParts = false, part = 0): Snapshot {
  const ref: Reference = {
    anchor: tick,
    pose: { qx: 1000, qy: -2000, h: 5, parity: 0 },
    body: { kind: 'ship', slot: 3, flags: 0, buttons: 0, ux: 10, uy: 0 },
  };
  const ship: ShipRecord = { id: 7, slot: 3, flags: 0, buttons: 0, age: 0, mode: 'absolute', qx: 1000, qy: -2000, h: 5, parity: 0, ux: 10, uy: 0 };
  const good = computeTableCrc(predictor, tick, new Map([[7, ref]])) as number;
  return {
    type: 'Snapshot',
    tick,
    baseline: 0xffff_ffff,
    moreParts,
    part,
    hash: null,
    tableCrc: crc ?? good,
    inputAck,
    ships: part === 0 ? [ship] : [],
    rocks: [],
    bullets: [],
    removed: [],
    players: [{ slot: 3, lives: 3, alive: true, score: 0 }],
  };
}

function delta(tick: number, baseline: number): Snapshot {
  const k = keyframe(tick);
  return { ...k, baseline, ships: [], players: [] , tableCrc: computeTableCrc(predictor, tick, new Map([[7, { anchor: baseline, pose: { qx: 1000, qy: -2000, h: 5, parity: 0 }, body: { kind: 'ship', slot: 3, flags: 0, buttons: 0, ux: 10, uy: 0 } }]])) as number };
}

function joined(role: 'player' | 'spectator' = 'player') {
  const t = scripted();
  const s = new Session({ role, name: 'Ada', dial: t.dial, now: () => t.clock.now });
  s.start();
  t.last().sink.opened();
  t.clock.now = 80;
  t.deliver(welcome(500, role));
  return { ...t, s };
}

describe('session: join', () => {
  it('sends Join first, goes live on the Welcome, pings at once and reports the roster', () => {
    const t = scripted();
    const s = new Session({ role: 'player', name: 'Ada', dial: t.dial, now: () => t.clock.now });
    const states: SessionState[] = [];
    let roster = 0;
    s.subscribe({ status: (st) => states.push(st.state), roster: (r) => (roster = r.players.length) });
    s.start();
    expect(s.state).toBe('connecting');
    expect(t.dials.length).toBe(1);
    t.last().sink.opened();
    expect(s.state).toBe('joining');
    const [join] = t.last().sent;
    expect(join).toMatchObject({ type: 'Join', version: PROTOCOL_VERSION, role: 'player', name: 'Ada' });
    expect([...(join as { token: Uint8Array }).token]).toEqual(new Array(16).fill(0));
    t.clock.now = 80;
    t.deliver(welcome());
    expect(s.state).toBe('live');
    expect(s.slot).toBe(3);
    expect(s.tokenHex).toBe('0102030405060708090a0b0c0d0e0f10');
    expect(t.sent('Ping').length).toBe(1);
    // Join → Welcome is the first RTT sample.
    expect(s.rttMs).toBe(80);
    t.deliver({ type: 'Roster', spectators: 2, players: [{ slot: 3, connected: true, name: 'Ada' }] });
    expect(roster).toBe(1);
    expect(states).toEqual(['connecting', 'joining', 'live']);
  });

  it('ignores a message of an unknown type (a newer server), stays live', () => {
    const t = joined();
    t.last().sink.received(new Uint8Array([0x99, 1, 2]));
    expect(t.s.state).toBe('live');
  });
});

describe('session: snapshots and acks', () => {
  it('acknowledges the first completed table, then one in ACK_INTERVAL_SNAPSHOTS', () => {
    const t = joined();
    t.deliver(keyframe(502));
    t.deliver(keyframe(504));
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([502]);
    expect(t.s.table?.tick).toBe(504);
    expect(t.s.tablesReceived).toBe(2);
    for (let i = 2; i <= ACK_INTERVAL_SNAPSHOTS; i++) t.deliver(keyframe(502 + 2 * i));
    const last = 502 + 2 * ACK_INTERVAL_SNAPSHOTS;
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([502, last]);
  });

  it('applies a delta against a held baseline without waiting for an ack', () => {
    const t = joined();
    t.deliver(keyframe(502));
    t.deliver(delta(504, 502));
    expect(t.s.table?.tick).toBe(504);
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([502]);
    expect(t.s.keyframeRequests).toBe(0);
  });

  it('asks for a keyframe (Ack 0) on a missing baseline and on a CRC mismatch', () => {
    const t = joined();
    t.deliver(delta(504, 490));
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([0]);
    expect(t.s.lastApplyError).toEqual({ kind: 'missing-baseline', baseline: 490 });
    t.deliver(keyframe(506, 0, 12345));
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([0, 0]);
    expect(t.s.lastApplyError?.kind).toBe('crc-mismatch');
    expect(t.s.keyframeRequests).toBe(2);
    expect(t.s.table).toBeNull();
    // The keyframe that follows is applied and acknowledged.
    t.deliver(keyframe(508));
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([0, 0, 508]);
  });

  it('acks a multi-part snapshot once, after its last part', () => {
    const t = joined();
    t.deliver(keyframe(510, 0, undefined, true, 0));
    expect(t.sent('Ack')).toEqual([]);
    t.deliver(keyframe(510, 0, undefined, false, 1));
    expect(t.sent('Ack').map((a) => a.tick)).toEqual([510]);
  });
});

describe('session: inputs', () => {
  it('sends one input per tick, every unacknowledged one repeated (≤ 32, consecutive), trimmed by input_ack', () => {
    const t = joined();
    t.s.setButtons(0b0101);
    let newest = 0;
    for (let i = 0; i < 60; i++) {
      t.clock.now += 1000 / 60;
      t.s.update();
    }
    const inputs = t.sent('Input');
    expect(inputs.length).toBeGreaterThanOrEqual(58);
    for (const m of inputs) {
      expect(m.buttons.length).toBeGreaterThanOrEqual(1);
      expect(m.buttons.length).toBeLessThanOrEqual(32);
      expect(m.buttons.every((b) => b === 0b0101)).toBe(true);
      expect(m.tick).toBeGreaterThan(newest);
      newest = m.tick;
    }
    // Nothing acknowledged yet: the last message repeats the 32 newest.
    const lastMsg = inputs[inputs.length - 1] as Input;
    expect(lastMsg.buttons.length).toBe(32);
    expect(lastMsg.seq).toBe(inputs.reduce((n, m, i) => (i === 0 ? m.buttons.length : n + (m.tick - (inputs[i - 1] as Input).tick)), 0));
    // An input_ack trims the buffer: only later ticks are repeated.
    const ackTick = lastMsg.tick - 5;
    const now = Math.floor(t.s.serverTime(t.clock.now) / 2) * 2;
    t.deliver(keyframe(now, ackTick));
    expect(t.s.pendingInputs.every((i) => i.tick > ackTick)).toBe(true);
    t.clock.now += 1000 / 60;
    t.s.update();
    const after = t.sent('Input').at(-1) as Input;
    expect(after.tick - after.buttons.length + 1).toBe(ackTick + 1);
  });

  it('counts a short press for the next tick even when released before it', () => {
    const t = joined();
    t.clock.now += 1000 / 60;
    t.s.update();
    t.s.setButtons(8);
    t.s.setButtons(0);
    t.clock.now += 1000 / 60;
    t.s.update();
    const last = t.sent('Input').at(-1) as Input;
    expect(last.buttons.at(-1)).toBe(8);
    t.clock.now += 1000 / 60;
    t.s.update();
    expect((t.sent('Input').at(-1) as Input).buttons.at(-1)).toBe(0);
  });

  it('spectators send no inputs', () => {
    const t = joined('spectator');
    t.s.setButtons(4);
    for (let i = 0; i < 10; i++) {
      t.clock.now += 20;
      t.s.update();
    }
    expect(t.sent('Input')).toEqual([]);
    expect(t.s.slot).toBeNull();
  });

  for (const owd of [25, 50, 100]) {
    it(`every input arrives in time at ${2 * owd} ms RTT; the lead is RTT/2 + 2 ticks`, () => {
      const sim = new Sim({ surface: 'torus', delayMs: () => owd });
      const s = sim.add(new Session({ role: 'player', name: 'Ada', dial: sim.server.dial, now: () => sim.clock.now }));
      s.setButtons(4);
      sim.advance(4000);
      expect(s.state).toBe('live');
      const late = sim.server.lateInputs;
      const missed = sim.server.missedTicks;
      sim.advance(4000);
      expect(sim.server.lateInputs - late).toBe(0);
      expect(sim.server.missedTicks - missed).toBe(0);
      expect(Math.abs(s.rttMs - 2 * owd)).toBeLessThan(3);
      const want = owd / (1000 / 60) + 2;
      expect(Math.abs(s.lead - want), `lead ${s.lead} vs ${want}`).toBeLessThan(0.3);
      // The server-tick estimate is within a tick of the truth.
      const est = s.serverTime(sim.clock.now);
      expect(Math.abs(est - sim.server.tick), `estimate ${est} vs ${sim.server.tick}`).toBeLessThan(1.5);
      // The messages the server got repeat every unacknowledged input, at most 32.
      const inputs = (sim.server.conns[0]?.received ?? []).filter((m): m is Input => m.type === 'Input');
      expect(inputs.every((m) => m.buttons.length <= 32)).toBe(true);
      expect(Math.max(...inputs.slice(-50).map((m) => m.buttons.length))).toBeLessThanOrEqual(Math.ceil((2 * owd) / (1000 / 60)) + 8);
    });
  }
});

describe('session: ping and RTT', () => {
  it('pings every second and keeps an EWMA of the round trips', () => {
    const t = joined();
    expect(t.s.rttMs).toBe(80);
    const ping1 = t.sent('Ping')[0] as { nonce: number };
    t.clock.now += 160;
    t.deliver({ type: 'Pong', nonce: ping1.nonce, tick: 510 });
    expect(t.s.rttMs).toBeCloseTo(80 + (160 - 80) / 8, 9);
    // An unknown nonce is ignored.
    t.deliver({ type: 'Pong', nonce: 999, tick: 511 });
    expect(t.s.rttMs).toBeCloseTo(90, 9);
    t.clock.now += 1000;
    t.s.update();
    const pings = t.sent('Ping');
    expect(pings.length).toBe(2);
    t.clock.now += 40;
    t.deliver({ type: 'Pong', nonce: (pings[1] as { nonce: number }).nonce, tick: 600 });
    expect(t.s.rttMs).toBeCloseTo(90 + (40 - 90) / 8, 9);
  });
});

describe('session: reconnect', () => {
  it('rejoins with the token after a drop, keeping its slot', () => {
    const sim = new Sim({ surface: 'elliptic', delayMs: () => 30 });
    const s = new Session({ role: 'player', name: 'Ada', dial: sim.server.dial, now: () => sim.clock.now });
    const seen: string[] = [];
    s.subscribe({ status: (st) => seen.push(st.state + (st.problem === null ? '' : `:${st.problem.name}`)) });
    sim.add(s);
    sim.advance(1000);
    expect(s.state).toBe('live');
    const slot = s.slot;
    const token = s.tokenHex;
    const first = sim.server.conns[0];
    if (first === undefined) throw new Error('no connection');
    sim.server.drop(first);
    expect(s.state).toBe('reconnecting');
    expect(s.problem?.name).toBe('DROPPED');
    expect(s.status.retryAtMs).toBe(sim.clock.now + 250);
    sim.advance(1500);
    expect(s.state).toBe('live');
    expect(sim.server.conns.length).toBe(2);
    const join = sim.server.conns[1]?.received[0];
    expect(join?.type).toBe('Join');
    expect(join?.type === 'Join' ? Buffer.from(join.token).toString('hex') : '').toBe(token);
    expect(s.slot).toBe(slot);
    expect(s.status.attempt).toBe(0);
    const tables = s.tablesReceived;
    sim.advance(500);
    expect(s.tablesReceived).toBeGreaterThan(tables + 10);
    expect(seen).toEqual(['connecting', 'joining', 'live', 'reconnecting:DROPPED', 'connecting:DROPPED', 'joining:DROPPED', 'live']);
  });

  it('backs off exponentially and gives up after the last attempt', () => {
    const t = scripted();
    const s = new Session({
      role: 'player',
      name: 'Ada',
      dial: t.dial,
      now: () => t.clock.now,
      backoff: { baseMs: 100, maxMs: 1000, maxAttempts: 6 },
    });
    s.start();
    const delays: number[] = [];
    for (let i = 0; i < 6; i++) {
      t.last().sink.closed('refused');
      expect(s.state).toBe('reconnecting');
      const at = s.status.retryAtMs as number;
      delays.push(at - t.clock.now);
      t.clock.now = at - 1;
      s.update();
      expect(t.dials.length).toBe(i + 1);
      t.clock.now = at;
      s.update();
      expect(t.dials.length).toBe(i + 2);
    }
    expect(delays).toEqual([100, 200, 400, 800, 1000, 1000]);
    t.last().sink.closed('refused');
    expect(s.state).toBe('closed');
    expect(s.problem?.name).toBe('UNREACHABLE');
  });

  it('drops and reconnects a connection that went silent', () => {
    const t = joined();
    t.clock.now += 5001;
    t.s.update();
    expect(t.s.state).toBe('reconnecting');
    expect(t.s.problem?.name).toBe('SILENT');
    expect(t.dials[0]?.closed).toBe(true);
  });

  it('ignores callbacks of a transport it has replaced', () => {
    const t = joined();
    const old = t.last();
    t.clock.now += 5001;
    t.s.update();
    t.clock.now += 300;
    t.s.update();
    expect(t.dials.length).toBe(2);
    old.sink.received(serverMsgBytes(welcome()));
    old.sink.closed('late');
    expect(t.s.state).toBe('connecting');
  });
});

describe('session: errors and kicks', () => {
  const cases: [ServerMsg, SessionState, string][] = [
    [{ type: 'Error', code: 8, text: 'no free slot' }, 'closed', 'MATCH_FULL'],
    [{ type: 'Error', code: 6, text: 'grace over' }, 'closed', 'BAD_TOKEN'],
    [{ type: 'Error', code: 7, text: 'slow down' }, 'closed', 'FLOOD'],
    [{ type: 'Kick', code: 102, text: 'rejoined elsewhere' }, 'closed', 'REPLACED'],
    [{ type: 'Kick', code: 101, text: 'game over' }, 'closed', 'MATCH_ENDED'],
    [{ type: 'Kick', code: 100, text: 'bye' }, 'closed', 'SHUTTING_DOWN'],
    [{ type: 'Kick', code: 103, text: 'idle' }, 'reconnecting', 'TIMEOUT'],
  ];
  for (const [msg, state, name] of cases) {
    it(`${msg.type} ${name} → ${state}`, () => {
      const t = joined();
      t.deliver(msg);
      expect(t.s.state).toBe(state);
      expect(t.s.problem).toMatchObject({ source: msg.type === 'Error' ? 'error' : 'kick', name });
      expect(t.dials[0]?.closed).toBe(true);
      t.clock.now += 60_000;
      t.s.update();
      expect(t.dials.length).toBe(state === 'closed' ? 1 : 2);
    });
  }

  it('an Error before the Welcome (UNKNOWN_MATCH) closes with that code', () => {
    const t = scripted();
    const s = new Session({ role: 'spectator', name: 'Bo', dial: t.dial, now: () => t.clock.now });
    s.start();
    t.last().sink.opened();
    t.deliver({ type: 'Error', code: 9, text: 'no such match' });
    expect(s.status).toMatchObject({ state: 'closed', problem: { code: 9, name: 'UNKNOWN_MATCH', text: 'no such match' } });
  });

  it('close() ends the session without reconnecting', () => {
    const t = joined();
    t.s.close();
    expect(t.s.state).toBe('closed');
    t.clock.now += 60_000;
    t.s.update();
    expect(t.dials.length).toBe(1);
  });
});
