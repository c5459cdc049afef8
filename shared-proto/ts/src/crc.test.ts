import { describe, expect, it } from 'vitest';
import vectors from '../../vectors/proto.json';
import { decodeServerMsg } from './codec';
import { crc32, tableCrc } from './crc';
import { fromHex } from './json';
import type { BulletRecord, RockRecord, ShipRecord } from './messages';

/** The same number the Rust test `standard_keyframe_table_crc` asserts. */
const STANDARD_KEYFRAME_TABLE_CRC = 0x85399b8c;

describe('table CRC (SPEC §6.4)', () => {
  it('is CRC-32/ISO-HDLC', () => {
    expect(crc32(Uint8Array.from('123456789', (c) => c.charCodeAt(0)))).toBe(0xcbf43926);
    expect(crc32(new Uint8Array())).toBe(0);
    expect(tableCrc([], [], [])).toBe(crc32(Uint8Array.from([0b1_1111])));
  });

  it('matches Rust on the standard keyframe reassembled from its two golden parts', () => {
    const ships: ShipRecord[] = [];
    const rocks: RockRecord[] = [];
    const bullets: BulletRecord[] = [];
    const parts = (vectors as { cases: readonly { name: string; hex: string }[] }).cases.filter((c) =>
      c.name.startsWith('snapshot_standard_keyframe_part'),
    );
    expect(parts.length).toBe(2);
    for (const p of parts) {
      const m = decodeServerMsg(fromHex(p.hex));
      if (m.type !== 'Snapshot') throw new Error('not a snapshot');
      ships.push(...m.ships);
      rocks.push(...m.rocks);
      bullets.push(...m.bullets);
    }
    expect([ships.length, rocks.length, bullets.length]).toEqual([8, 48, 128]);
    expect(tableCrc(ships, rocks, bullets)).toBe(STANDARD_KEYFRAME_TABLE_CRC);
  });
});
