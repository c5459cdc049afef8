// fast-check: arbitrary valid messages round trip; arbitrary or mutated bytes throw nothing but
// DecodeError, and whatever decodes re-encodes to the same bytes (the encoding is canonical).

import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import vectors from '../../vectors/proto.json';
import { clientMsgBytes, decodeClientMsg, decodeServerMsg, encodeServerMsg, serverMsgBytes } from './codec';
import { nameDefect } from './fields';
import { MAX_SERVER_MESSAGE_BYTES, MAX_SPECTATORS_PER_MATCH, PROTOCOL_VERSION, Q } from './consts.generated';
import { DecodeError, EncodeError } from './errors';
import { fromHex, messageToJson } from './json';
import { ENTITY_KINDS, ROCK_SIZES, ROLES, ROUND_END_REASONS, SURFACES } from './messages';
import type {
  BodyMotion,
  BulletRecord,
  ClientMsg,
  GameEvent,
  PlayerRecord,
  RockRecord,
  ServerMsg,
  ShipMotion,
  ShipRecord,
  Snapshot,
} from './messages';

const u32 = fc.nat({ max: 0xffff_ffff });
const u16 = fc.nat({ max: 0xffff });
const slot = fc.nat({ max: 15 });
const token = fc.uint8Array({ minLength: 16, maxLength: 16 });
const role = fc.constantFrom(...ROLES);
const name = fc
  .string({ unit: fc.constantFrom('a', 'Z', '0', '_', '-', ' ', 'é', '✈', 'κ', '名'), minLength: 1, maxLength: 8 })
  .filter((s) => nameDefect(s) === null);

const clientMsg: fc.Arbitrary<ClientMsg> = fc.oneof(
  fc.record({ type: fc.constant('Join' as const), version: fc.constant(PROTOCOL_VERSION), role, token, name }),
  fc.record({
    type: fc.constant('Input' as const),
    seq: u32,
    tick: fc.integer({ min: 31, max: 0xffff_ffff }),
    buttons: fc.array(fc.nat({ max: 15 }), { minLength: 1, maxLength: 32 }),
  }),
  fc.record({ type: fc.constant('Ack' as const), tick: u32 }),
  fc.record({ type: fc.constant('Ping' as const), nonce: u32 }),
);

function sortedIds(max: number): fc.Arbitrary<number[]> {
  return fc
    .oneof(fc.uniqueArray(fc.nat({ max: 400 }), { maxLength: max }), fc.uniqueArray(u32, { maxLength: Math.min(max, 8) }))
    .map((a) => [...a].sort((x, y) => x - y));
}

const age = fc.oneof(fc.nat({ max: 120 }), u32);
const pos = fc.integer({ min: -Q, max: Q });
const res = fc.oneof(fc.integer({ min: -8, max: 8 }), fc.integer({ min: -2 * Q, max: 2 * Q }));
const parity = fc.nat({ max: 1 });
const h = fc.nat({ max: 2047 });
const dh = fc.integer({ min: -1024, max: 1023 });

function shipMotion(keyframe: boolean): fc.Arbitrary<ShipMotion> {
  const abs = fc.record({
    mode: fc.constant('absolute' as const),
    qx: pos,
    qy: pos,
    h,
    parity,
    ux: fc.integer({ min: -32768, max: 32767 }),
    uy: fc.integer({ min: -32768, max: 32767 }),
  });
  if (keyframe) return abs;
  const v = fc.integer({ min: -65535, max: 65535 });
  return fc.oneof(abs, fc.record({ mode: fc.constant('residual' as const), dqx: res, dqy: res, dh, parity, dux: v, duy: v }));
}

function bodyMotion(keyframe: boolean): fc.Arbitrary<BodyMotion> {
  const abs = fc.record({ mode: fc.constant('absolute' as const), qx: pos, qy: pos, h, parity, speed: fc.nat({ max: 16383 }) });
  if (keyframe) return abs;
  const d = fc.integer({ min: -16383, max: 16383 });
  return fc.oneof(abs, fc.record({ mode: fc.constant('residual' as const), dqx: res, dqy: res, dh, parity, dspeed: d }));
}

function withIds<T>(max: number, item: fc.Arbitrary<T>): fc.Arbitrary<(T & { id: number })[]> {
  return sortedIds(max).chain((ids) =>
    fc.array(item, { minLength: ids.length, maxLength: ids.length }).map((items) => items.map((x, i) => ({ ...x, id: ids[i] ?? 0 }))),
  );
}

const snapshot: fc.Arbitrary<Snapshot> = fc.boolean().chain((keyframe) => {
  const ships = withIds(
    16,
    fc
      .tuple(fc.record({ slot, flags: fc.nat({ max: 1 }), buttons: fc.nat({ max: 15 }), age }), shipMotion(keyframe))
      .map(([a, b]) => ({ ...a, ...b })),
  ) as fc.Arbitrary<ShipRecord[]>;
  const rocks = withIds(
    30,
    fc
      .tuple(fc.record({ size: fc.constantFrom(...ROCK_SIZES), age }), bodyMotion(keyframe))
      .map(([a, b]) => ({ ...a, ...b })),
  ) as fc.Arbitrary<RockRecord[]>;
  const bullets = withIds(
    30,
    fc.tuple(fc.record({ owner: slot, age }), bodyMotion(keyframe)).map(([a, b]) => ({ ...a, ...b })),
  ) as fc.Arbitrary<BulletRecord[]>;
  const players: fc.Arbitrary<PlayerRecord[]> = fc.uniqueArray(slot, { maxLength: 16 }).chain((slots) => {
    const sorted = [...slots].sort((a, b) => a - b);
    return fc
      .array(fc.record({ lives: fc.nat({ max: 7 }), alive: fc.boolean(), score: fc.oneof(fc.nat({ max: 5000 }), u32) }), {
        minLength: sorted.length,
        maxLength: sorted.length,
      })
      .map((r) => r.map((x, i) => ({ ...x, slot: sorted[i] ?? 0 })));
  });
  return fc
    .record({
      tick: u32,
      baseline: keyframe ? fc.constant(0xffff_ffff) : fc.nat({ max: 0xffff_fffe }),
      moreParts: fc.boolean(),
      part: fc.nat({ max: 255 }),
      hash: fc.option(fc.bigInt({ min: 0n, max: (1n << 64n) - 1n }), { nil: null }),
      tableCrc: u32,
      inputAck: u32,
      ships,
      rocks,
      bullets,
      removed: keyframe ? fc.constant<number[]>([]) : sortedIds(20),
      players,
    })
    .map((s) => ({ type: 'Snapshot' as const, ...s, part: s.hash === null ? s.part : 0 }));
});

const event: fc.Arbitrary<GameEvent> = fc.oneof(
  fc.record({ kind: fc.constant('spawn' as const), id: u32, entityKind: fc.constantFrom(...ENTITY_KINDS) }),
  fc.record({ kind: fc.constant('destroy' as const), id: u32 }),
  fc.record({ kind: fc.constant('split' as const), parent: u32, a: u32, b: u32 }),
  fc.record({ kind: fc.constant('death' as const), slot, by: fc.oneof(slot, fc.constant(0xff)) }),
  fc.record({ kind: fc.constant('score' as const), slot, score: u32 }),
  fc.record({ kind: fc.constant('wave' as const), number: u16 }),
  fc.record({ kind: fc.constant('roundStarted' as const), round: u16 }),
  fc.record({
    kind: fc.constant('roundEnded' as const),
    round: u16,
    reason: fc.constantFrom(...ROUND_END_REASONS),
    winner: fc.oneof(slot, fc.constant(0xff)),
    nextInTicks: u16,
  }),
  fc.record({
    kind: fc.constant('standing' as const),
    round: u16,
    rank: fc.integer({ min: 1, max: 16 }),
    slot,
    stats: fc.record({
      score: u32,
      rocks: fc.tuple(u32, u32, u32),
      kills: u32,
      deaths: u32,
      shots: u32,
      hits: u32,
      ticksAlive: u32,
      crossings: u32,
      mirroredCrossings: u32,
    }),
  }),
);

const text = fc.string({ unit: 'binary', maxLength: 40 }).filter((s) => new TextEncoderLike().length(s) <= 255);

/** UTF-8 length without TextEncoder (no DOM/Node types in this package). */
class TextEncoderLike {
  length(s: string): number {
    let n = 0;
    for (const ch of s) {
      const cp = ch.codePointAt(0) ?? 0;
      n += cp < 0x80 ? 1 : cp < 0x800 ? 2 : cp < 0x10000 ? 3 : 4;
    }
    return n;
  }
}

const serverMsg: fc.Arbitrary<ServerMsg> = fc.oneof(
  fc
    .record({
      role,
      slot,
      token,
      tick: u32,
      surface: fc.constantFrom(...SURFACES),
      tickRate: u16,
      snapshotRate: u16,
      maxPlayers: fc.integer({ min: 1, max: 16 }),
      options: fc.nat({ max: 3 }),
      constants: fc.array(fc.double({ noNaN: true, noDefaultInfinity: true }), { maxLength: 20 }),
      shapes: fc.array(fc.array(fc.tuple(fc.integer({ min: -128, max: 127 }), fc.integer({ min: -128, max: 127 })), { maxLength: 12 }), {
        maxLength: 6,
      }),
    })
    .map((w) => ({
      type: 'Welcome' as const,
      version: PROTOCOL_VERSION,
      ...w,
      slot: w.role === 'spectator' ? 0xff : w.slot,
      token: w.role === 'spectator' ? new Uint8Array(16) : w.token,
    })),
  snapshot,
  fc.record({ type: fc.constant('Events' as const), tick: u32, events: fc.array(event, { maxLength: 24 }) }), // 24 standings (45 bytes) still fit
  fc.record({ type: fc.constant('Pong' as const), nonce: u32, tick: u32 }),
  fc.record({ type: fc.constant('Error' as const), code: u16, text }),
  fc.record({ type: fc.constant('Kick' as const), code: u16, text }),
  fc.record({
    type: fc.constant('Roster' as const),
    spectators: fc.nat({ max: MAX_SPECTATORS_PER_MATCH }),
    players: fc
      .uniqueArray(slot, { maxLength: 16 })
      .chain((slots) =>
        fc
          .array(fc.record({ connected: fc.boolean(), name }), { minLength: slots.length, maxLength: slots.length })
          .map((e) => [...slots].sort((a, b) => a - b).map((s, i) => ({ slot: s, connected: e[i]?.connected ?? false, name: e[i]?.name ?? 'x' }))),
      ),
  }),
);

/** Decode both ways; only DecodeError may escape, and whatever decodes re-encodes identically. */
function decodeChecked(bytes: Uint8Array): void {
  for (const direction of ['client', 'server'] as const) {
    try {
      const m = direction === 'client' ? decodeClientMsg(bytes) : decodeServerMsg(bytes);
      const again = direction === 'client' ? clientMsgBytes(m as ClientMsg) : serverMsgBytes(m as ServerMsg);
      expect(Array.from(again)).toEqual(Array.from(bytes));
    } catch (e: unknown) {
      if (!(e instanceof DecodeError)) throw e;
    }
  }
}

const vectorBytes = (vectors as { cases: readonly { hex: string }[] }).cases.map((c) => fromHex(c.hex));

describe('properties', () => {
  it('client messages round trip', () => {
    fc.assert(
      fc.property(clientMsg, (m) => {
        const bytes = clientMsgBytes(m);
        expect(messageToJson(decodeClientMsg(bytes))).toEqual(messageToJson(m));
      }),
      { numRuns: 500 },
    );
  });

  it('server messages round trip (or are too large to send)', () => {
    fc.assert(
      fc.property(serverMsg, (m) => {
        const buf = new Uint8Array(MAX_SERVER_MESSAGE_BYTES);
        let n: number;
        try {
          n = encodeServerMsg(m, buf);
        } catch (e: unknown) {
          if (e instanceof EncodeError && e.kind === 'TOO_LARGE' && m.type !== 'Pong') return;
          throw e;
        }
        const d = decodeServerMsg(buf.subarray(0, n));
        expect(messageToJson(d)).toEqual(messageToJson(m));
        expect(Array.from(serverMsgBytes(d))).toEqual(Array.from(buf.subarray(0, n)));
      }),
      { numRuns: 500 },
    );
  });

  it('arbitrary bytes throw only DecodeError', () => {
    fc.assert(fc.property(fc.uint8Array({ maxLength: 1300 }), (b) => decodeChecked(b)), { numRuns: 2000 });
    fc.assert(
      fc.property(fc.oneof(fc.integer({ min: 1, max: 4 }), fc.integer({ min: 0x81, max: 0x87 })), fc.uint8Array({ maxLength: 300 }), (t, body) => {
        const b = new Uint8Array(body.length + 1);
        b[0] = t;
        b.set(body, 1);
        decodeChecked(b);
      }),
      { numRuns: 3000 },
    );
  });

  it('mutated vectors throw only DecodeError', () => {
    fc.assert(
      fc.property(
        fc.nat({ max: vectorBytes.length - 1 }),
        fc.array(fc.tuple(fc.nat(), fc.nat({ max: 255 }), fc.nat({ max: 3 })), { minLength: 1, maxLength: 6 }),
        (pick, edits) => {
          const bytes = Array.from(vectorBytes[pick] ?? []);
          for (const [at, value, op] of edits) {
            if (bytes.length === 0) {
              bytes.push(value);
              continue;
            }
            const i = at % bytes.length;
            if (op === 0) bytes[i] = value;
            else if (op === 1) bytes[i] = (bytes[i] ?? 0) ^ (1 << (value % 8));
            else if (op === 2) bytes.splice(i, 0, value);
            else bytes.length = i;
          }
          decodeChecked(Uint8Array.from(bytes));
        },
      ),
      { numRuns: 3000 },
    );
  });
});
