// A spectator's live input log (SPEC §4.6): LiveLog accumulates the decoded MatchLog chunks the
// server sends spectators into one in-memory log (config, input records, draw keys revealed at
// their ticks, state hashes), and serialises it for the replay engine (toBytes, format below).
// Pure: no DOM, no clock. The engine (replay/engine.ts) and the rewind button are not here.
//
// Re-simulation from the log (what the engine does, as the Rust test in kappa-server's
// game/livelog_tests.rs does): for each tick t in 0..to, reveal every key with tick ≤ t, apply the
// records of tick t in order (join: the player enters holding nothing; leave: the player is gone;
// buttons: the player holds them from t on), step with one input per present player, and compare
// the state hash with a logged hash of tick t + 1. A world that meets a draw whose key it lacks
// stops (kappa-sim's NeedsKey); with a complete log it never does.
//
// The bytes of toBytes (all integers little endian):
//   magic "KLIVELOG" (8 bytes), version u16 = 1,
//   config: surface u8, flags u8 (bit 0 PvP, 1 friendly fire, 2 waves), lives u8, integrator u8,
//           roundTicks u32, scoreLimit u32,
//   to u32 (ticks covered: records and keys have tick < to, hashes tick ≤ to),
//   records: u32 count, each tick u32, op u8 (bits 6–7: 0 join, 1 leave, 2 buttons; bits 0–3
//            slot), then for buttons a u8 (bits 0–3),
//   keys: u32 count, each tick u32, kind u8 (1 wave, 2 spawn), n u32, key 32 bytes,
//   hashes: u32 count, each tick u32, hash u64.

import { LOG_KEY_KINDS, LOG_OP_BUTTONS, LOG_OP_JOIN, LOG_OP_LEAVE, SURFACE_CODES } from 'kappa-proto';
import type { LogConfig, LogHash, LogKey, LogRecord, MatchLog } from 'kappa-proto';

/** What adding a chunk did. */
export type AddResult =
  | { readonly kind: 'added'; readonly to: number }
  /** A chunk the log already covers (a resend): ignored. */
  | { readonly kind: 'old' }
  /** The chunk does not start where the log ends, or a first chunk lacks the config. */
  | { readonly kind: 'gap'; readonly expected: number; readonly from: number };

export const LIVE_LOG_MAGIC = 'KLIVELOG';
export const LIVE_LOG_VERSION = 1;

export class LiveLog {
  private configValue: LogConfig | null = null;
  private toValue = 0;
  private readonly recordList: LogRecord[] = [];
  private readonly keyList: LogKey[] = [];
  private readonly hashList: LogHash[] = [];

  /** The match config (null before the first chunk). */
  get config(): LogConfig | null {
    return this.configValue;
  }

  /** Ticks covered: a re-simulation can step ticks 0..to−1. */
  get to(): number {
    return this.toValue;
  }

  get records(): readonly LogRecord[] {
    return this.recordList;
  }

  get keys(): readonly LogKey[] {
    return this.keyList;
  }

  get hashes(): readonly LogHash[] {
    return this.hashList;
  }

  /** The logged hash after `tick` steps, if any. */
  hashAt(tick: number): bigint | undefined {
    return this.hashList.find((h) => h.tick === tick)?.hash;
  }

  /**
   * Append a chunk; chunks must join up (the server sends them in order, without gaps). A chunk
   * that overlaps the log's end (a rejoined spectator is sent the log from tick 0 again, in chunks
   * that need not end where the old ones did) adds only its items past the end: a chunk holds
   * every item of its range, so those are exactly the missing ones.
   */
  add(m: MatchLog): AddResult {
    if (this.configValue !== null && m.to <= this.toValue) return { kind: 'old' };
    const first = this.configValue === null;
    const overlaps = !first && m.from < this.toValue;
    if ((m.from !== this.toValue && !overlaps) || (first && m.config === null)) {
      return { kind: 'gap', expected: this.toValue, from: m.from };
    }
    if (first) this.configValue = m.config;
    const end = this.toValue;
    this.recordList.push(...(overlaps ? m.records.filter((r) => r.tick >= end) : m.records));
    this.keyList.push(...(overlaps ? m.keys.filter((k) => k.tick >= end) : m.keys));
    this.hashList.push(...(overlaps ? m.hashes.filter((h) => h.tick > end) : m.hashes));
    this.toValue = m.to;
    return { kind: 'added', to: m.to };
  }

  /** The log in the bytes above (throws before the first chunk: there is no config yet). */
  toBytes(): Uint8Array {
    const c = this.configValue;
    if (c === null) throw new Error('live log: no chunk yet');
    let size = 8 + 2 + 12 + 4 + 4 + 4 + 4;
    for (const r of this.recordList) size += r.op === 'buttons' ? 6 : 5;
    size += this.keyList.length * 41 + this.hashList.length * 12;
    const out = new Uint8Array(size);
    const v = new DataView(out.buffer);
    let o = 0;
    for (let i = 0; i < 8; i++) out[o++] = LIVE_LOG_MAGIC.charCodeAt(i);
    v.setUint16(o, LIVE_LOG_VERSION, true);
    o += 2;
    out[o++] = SURFACE_CODES[c.surface];
    out[o++] = c.flags;
    out[o++] = c.lives;
    out[o++] = c.integrator;
    v.setUint32(o, c.roundTicks, true);
    v.setUint32(o + 4, c.scoreLimit, true);
    v.setUint32(o + 8, this.toValue, true);
    v.setUint32(o + 12, this.recordList.length, true);
    o += 16;
    for (const r of this.recordList) {
      v.setUint32(o, r.tick, true);
      o += 4;
      const kind = r.op === 'join' ? LOG_OP_JOIN : r.op === 'leave' ? LOG_OP_LEAVE : LOG_OP_BUTTONS;
      out[o++] = (kind << 6) | r.slot;
      if (r.op === 'buttons') out[o++] = r.buttons;
    }
    v.setUint32(o, this.keyList.length, true);
    o += 4;
    for (const k of this.keyList) {
      v.setUint32(o, k.tick, true);
      out[o + 4] = LOG_KEY_KINDS.indexOf(k.kind) + 1;
      v.setUint32(o + 5, k.n, true);
      out.set(k.key, o + 9);
      o += 41;
    }
    v.setUint32(o, this.hashList.length, true);
    o += 4;
    for (const h of this.hashList) {
      v.setUint32(o, h.tick, true);
      v.setBigUint64(o + 4, h.hash, true);
      o += 12;
    }
    return out;
  }
}
