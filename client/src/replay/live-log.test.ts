import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { decodeServerMsg, serverMsgBytes } from 'kappa-proto';
import type { LogConfig, MatchLog } from 'kappa-proto';
import { LIVE_LOG_MAGIC, LiveLog } from './live-log';

const CONFIG: LogConfig = { surface: 'genus2', flags: 4, lives: 3, integrator: 0, roundTicks: 0, scoreLimit: 0 };

function chunk(from: number, to: number, config: LogConfig | null, extra: Partial<MatchLog> = {}): MatchLog {
  // Through the wire codec, as the session hands them over.
  const m: MatchLog = { type: 'MatchLog', from, to, config, records: [], keys: [], hashes: [], ...extra };
  const d = decodeServerMsg(serverMsgBytes(m));
  if (d.type !== 'MatchLog') throw new Error('not a MatchLog');
  return d;
}

/** The log of shared-proto/vectors/livelog.bin, as two chunks (kappa-sim's livelog_tests.rs parses the file). */
function vectorLog(): LiveLog {
  const log = new LiveLog();
  const config: LogConfig = { surface: 'genus2', flags: 5, lives: 3, integrator: 0, roundTicks: 7200, scoreLimit: 50 };
  log.add(
    chunk(0, 60, config, {
      records: [
        { tick: 0, slot: 0, op: 'join' },
        { tick: 5, slot: 0, op: 'buttons', buttons: 0b1011 },
      ],
      keys: [{ tick: 0, kind: 'spawn', n: 0, key: new Uint8Array(32).map((_, i) => i) }],
      hashes: [
        { tick: 30, hash: 0x0123456789abcdefn },
        { tick: 60, hash: 0xfedcba9876543210n },
      ],
    }),
  );
  log.add(
    chunk(60, 130, null, {
      records: [
        { tick: 70, slot: 3, op: 'join' },
        { tick: 129, slot: 0, op: 'leave' },
      ],
      keys: [{ tick: 70, kind: 'wave', n: 1, key: new Uint8Array(32).fill(0xab) }],
      hashes: [{ tick: 120, hash: 1n }],
    }),
  );
  return log;
}

describe('LiveLog', () => {
  it('writes the shared vector that the Rust parser reads', () => {
    const file = readFileSync(new URL('../../../shared-proto/vectors/livelog.bin', import.meta.url));
    expect([...vectorLog().toBytes()]).toEqual([...file]);
  });

  it('joins chunks up and refuses gaps and a first chunk without the config', () => {
    const log = new LiveLog();
    expect(log.add(chunk(0, 30, null))).toEqual({ kind: 'gap', expected: 0, from: 0 });
    expect(log.add(chunk(0, 30, CONFIG, { records: [{ tick: 0, slot: 2, op: 'join' }] }))).toEqual({ kind: 'added', to: 30 });
    expect(log.add(chunk(40, 60, null))).toEqual({ kind: 'gap', expected: 30, from: 40 });
    expect(log.add(chunk(0, 30, CONFIG))).toEqual({ kind: 'old' });
    const key = new Uint8Array(32).fill(7);
    expect(
      log.add(
        chunk(30, 60, null, {
          records: [{ tick: 31, slot: 2, op: 'buttons', buttons: 9 }],
          keys: [{ tick: 45, kind: 'wave', n: 1, key }],
          hashes: [{ tick: 60, hash: 0xfedcba9876543210n }],
        }),
      ),
    ).toEqual({ kind: 'added', to: 60 });
    expect(log.to).toBe(60);
    expect(log.config).toEqual(CONFIG);
    expect(log.records.map((r) => r.op)).toEqual(['join', 'buttons']);
    expect(log.keys[0]?.key).toEqual(key);
    expect(log.hashAt(60)).toBe(0xfedcba9876543210n);
    expect(log.hashAt(30)).toBeUndefined();
  });

  it('takes from a chunk that overlaps its end (a rejoin resends from 0) only the items past the end', () => {
    const log = new LiveLog();
    const key = new Uint8Array(32).fill(3);
    log.add(chunk(0, 30, CONFIG, { records: [{ tick: 0, slot: 1, op: 'join' }], hashes: [{ tick: 30, hash: 3n }] }));
    const resent = chunk(0, 45, CONFIG, {
      records: [
        { tick: 0, slot: 1, op: 'join' },
        { tick: 30, slot: 1, op: 'buttons', buttons: 4 },
      ],
      keys: [{ tick: 40, kind: 'spawn', n: 1, key }],
      hashes: [
        { tick: 30, hash: 3n },
        { tick: 45, hash: 4n },
      ],
    });
    expect(log.add(resent)).toEqual({ kind: 'added', to: 45 });
    expect(log.records.map((r) => [r.tick, r.op])).toEqual([
      [0, 'join'],
      [30, 'buttons'],
    ]);
    expect(log.keys.map((k) => k.tick)).toEqual([40]);
    expect(log.hashes.map((h) => h.tick)).toEqual([30, 45]);
    expect(log.add(chunk(45, 60, null))).toEqual({ kind: 'added', to: 60 });
  });

  it('serialises to the documented bytes', () => {
    const log = new LiveLog();
    expect(() => log.toBytes()).toThrow();
    const key = new Uint8Array(32).map((_, i) => i);
    log.add(
      chunk(0, 30, CONFIG, {
        records: [
          { tick: 0, slot: 1, op: 'join' },
          { tick: 5, slot: 1, op: 'buttons', buttons: 12 },
          { tick: 9, slot: 1, op: 'leave' },
        ],
        keys: [{ tick: 0, kind: 'spawn', n: 0, key }],
        hashes: [{ tick: 30, hash: 0x0102030405060708n }],
      }),
    );
    const b = log.toBytes();
    const v = new DataView(b.buffer);
    expect(String.fromCharCode(...b.subarray(0, 8))).toBe(LIVE_LOG_MAGIC);
    expect(v.getUint16(8, true)).toBe(1);
    expect([...b.subarray(10, 14)]).toEqual([2, 4, 3, 0]);
    expect(v.getUint32(22, true)).toBe(30);
    expect(v.getUint32(26, true)).toBe(3);
    // Records: join (5 bytes), buttons (6), leave (5).
    expect([...b.subarray(30, 35)]).toEqual([0, 0, 0, 0, 0x01]);
    expect([...b.subarray(35, 41)]).toEqual([5, 0, 0, 0, 0x81, 12]);
    expect([...b.subarray(41, 46)]).toEqual([9, 0, 0, 0, 0x41]);
    expect(v.getUint32(46, true)).toBe(1);
    expect(b[54]).toBe(2);
    expect([...b.subarray(59, 91)]).toEqual([...key]);
    expect(v.getUint32(91, true)).toBe(1);
    expect(v.getUint32(95, true)).toBe(30);
    expect(v.getBigUint64(99, true)).toBe(0x0102030405060708n);
    expect(b.length).toBe(107);
  });
});
