// The spectators' input log, MatchLog (SPEC §4.6; mirror of shared-proto/rust/src/matchlog.rs):
// the body's codec, used by codec.ts after the type byte (the types are in messages.ts). Each
// section's ticks are non-decreasing (BAD_ORDER), then checked against the chunk's range
// (BAD_VALUE): records and keys from ≤ tick < to, hashes from < tick ≤ to.

import type { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError, invalid } from './errors';
import type { LogConfig, LogHash, LogKey, LogRecord, MatchLog } from './messages';
import { LOG_KEY_KINDS, SURFACES, SURFACE_CODES } from './messages';

const MIN_RECORD_BYTES = 5;
const KEY_ITEM_BYTES = 9 + C.LOG_KEY_BYTES;
const HASH_ITEM_BYTES = 12;

function inRange(tick: number, from: number, to: number, hash: boolean): boolean {
  return hash ? tick > from && tick <= to : tick >= from && tick < to;
}

/** Order, then range, of one section's ticks (the decoder's rule; `fail` makes the error). */
function checkTicks(ticks: readonly number[], from: number, to: number, hash: boolean, fail: (k: 'BAD_ORDER' | 'BAD_VALUE') => Error): void {
  let prev = -1;
  for (const t of ticks) {
    if (t < prev) throw fail('BAD_ORDER');
    prev = t;
  }
  if (ticks.some((t) => !inRange(t, from, to, hash))) throw fail('BAD_VALUE');
}

function readConfig(r: BitReader): LogConfig {
  const surface = SURFACES[r.readU8()];
  if (surface === undefined) throw new DecodeError('BAD_VALUE');
  const flags = r.readU8();
  if ((flags & ~C.LOG_CONFIG_FLAGS_MASK) !== 0) throw new DecodeError('RESERVED_BITS');
  const lives = r.readU8();
  const integrator = r.readU8();
  const roundTicks = r.readU32();
  return { surface, flags, lives, integrator, roundTicks, scoreLimit: r.readU32() };
}

/** Decode a MatchLog body (after the type byte); throws DecodeError only. */
export function readMatchLog(r: BitReader): MatchLog {
  const from = r.readU32();
  const to = r.readU32();
  if (to < from) throw new DecodeError('BAD_VALUE');
  const flags = r.readU8();
  if ((flags & ~C.LOG_FLAGS_MASK) !== 0) throw new DecodeError('RESERVED_BITS');
  const config = (flags & C.LOG_FLAG_CONFIG) !== 0 ? readConfig(r) : null;

  let count = r.readU16();
  if (count * MIN_RECORD_BYTES > r.remainingBytes()) throw new DecodeError('TRUNCATED');
  const records: LogRecord[] = [];
  let prev = -1;
  for (let i = 0; i < count; i++) {
    const tick = r.readU32();
    if (tick < prev) throw new DecodeError('BAD_ORDER');
    prev = tick;
    const op = r.readU8();
    if ((op & 0x30) !== 0) throw new DecodeError('RESERVED_BITS');
    const slot = op & 0x0f;
    switch (op >> 6) {
      case C.LOG_OP_JOIN:
        records.push({ tick, slot, op: 'join' });
        break;
      case C.LOG_OP_LEAVE:
        records.push({ tick, slot, op: 'leave' });
        break;
      case C.LOG_OP_BUTTONS: {
        const buttons = r.readU8();
        if ((buttons & ~C.BUTTONS_MASK) !== 0) throw new DecodeError('RESERVED_BITS');
        records.push({ tick, slot, op: 'buttons', buttons });
        break;
      }
      default:
        throw new DecodeError('BAD_VALUE');
    }
  }
  if (records.some((x) => !inRange(x.tick, from, to, false))) throw new DecodeError('BAD_VALUE');

  count = r.readU8();
  if (count * KEY_ITEM_BYTES > r.remainingBytes()) throw new DecodeError('TRUNCATED');
  const keys: LogKey[] = [];
  prev = -1;
  for (let i = 0; i < count; i++) {
    const tick = r.readU32();
    if (tick < prev) throw new DecodeError('BAD_ORDER');
    prev = tick;
    const kind = LOG_KEY_KINDS[r.readU8() - 1];
    if (kind === undefined) throw new DecodeError('BAD_VALUE');
    const n = r.readU32();
    keys.push({ tick, kind, n, key: r.readBytes(C.LOG_KEY_BYTES).slice() });
  }
  if (keys.some((x) => !inRange(x.tick, from, to, false))) throw new DecodeError('BAD_VALUE');

  count = r.readU8();
  if (count * HASH_ITEM_BYTES > r.remainingBytes()) throw new DecodeError('TRUNCATED');
  const hashes: LogHash[] = [];
  prev = -1;
  for (let i = 0; i < count; i++) {
    const tick = r.readU32();
    if (tick < prev) throw new DecodeError('BAD_ORDER');
    prev = tick;
    hashes.push({ tick, hash: r.readU64() });
  }
  if (hashes.some((x) => !inRange(x.tick, from, to, true))) throw new DecodeError('BAD_VALUE');
  return { type: 'MatchLog', from, to, config, records, keys, hashes };
}

/** Encode a MatchLog body; rejects what the decoder would (EncodeError INVALID). */
export function writeMatchLog(w: BitWriter, m: MatchLog): void {
  if (m.to < m.from) throw invalid('BAD_VALUE');
  const fail = (k: 'BAD_ORDER' | 'BAD_VALUE'): Error => invalid(k);
  w.writeU32(m.from);
  w.writeU32(m.to);
  w.writeU8(m.config === null ? 0 : C.LOG_FLAG_CONFIG);
  if (m.config !== null) {
    const c = m.config;
    if ((c.flags & ~C.LOG_CONFIG_FLAGS_MASK) !== 0) throw invalid('RESERVED_BITS');
    w.writeU8(SURFACE_CODES[c.surface]);
    w.writeU8(c.flags);
    w.writeU8(c.lives);
    w.writeU8(c.integrator);
    w.writeU32(c.roundTicks);
    w.writeU32(c.scoreLimit);
  }
  if (m.records.length > 0xffff || m.keys.length > 0xff || m.hashes.length > 0xff) throw invalid('BAD_COUNT');
  w.writeU16(m.records.length);
  for (const x of m.records) {
    if (!Number.isInteger(x.slot) || x.slot < 0 || x.slot >= C.MAX_PLAYERS_PER_MATCH) throw invalid('BAD_VALUE');
    w.writeU32(x.tick);
    if (x.op === 'buttons') {
      if ((x.buttons & ~C.BUTTONS_MASK) !== 0) throw invalid('RESERVED_BITS');
      w.writeU8((C.LOG_OP_BUTTONS << 6) | x.slot);
      w.writeU8(x.buttons);
    } else {
      w.writeU8(((x.op === 'join' ? C.LOG_OP_JOIN : C.LOG_OP_LEAVE) << 6) | x.slot);
    }
  }
  checkTicks(m.records.map((x) => x.tick), m.from, m.to, false, fail);
  w.writeU8(m.keys.length);
  for (const k of m.keys) {
    const code = LOG_KEY_KINDS.indexOf(k.kind);
    if (code < 0 || k.key.length !== C.LOG_KEY_BYTES) throw invalid('BAD_VALUE');
    w.writeU32(k.tick);
    w.writeU8(code + 1);
    w.writeU32(k.n);
    w.writeBytes(k.key);
  }
  checkTicks(m.keys.map((x) => x.tick), m.from, m.to, false, fail);
  w.writeU8(m.hashes.length);
  for (const h of m.hashes) {
    w.writeU32(h.tick);
    w.writeU64(h.hash);
  }
  checkTicks(m.hashes.map((x) => x.tick), m.from, m.to, true, fail);
}
