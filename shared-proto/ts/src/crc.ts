// The table CRC (SPEC §6.4): CRC-32/ISO-HDLC of the canonical table encoding.

import { BitWriter } from './bits';
import { writeCanonicalTable } from './snapshot';
import { EncodeError } from './errors';
import type { BulletRecord, RockRecord, ShipRecord } from './messages';

const TABLE = new Uint32Array(256);
for (let i = 0; i < 256; i++) {
  let c = i;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  TABLE[i] = c >>> 0;
}

/** CRC-32/ISO-HDLC (crc32("123456789") = 0xCBF43926). */
export function crc32(bytes: Uint8Array, length = bytes.length): number {
  let c = 0xffffffff;
  for (let i = 0; i < length; i++) c = (TABLE[(c ^ (bytes[i] ?? 0)) & 0xff] ?? 0) ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

/** Reused across calls, grown on demand: the CRC allocates nothing once warm. */
let scratch = new Uint8Array(4096);

/**
 * `table_crc` of a reference table: ships, rocks and bullets absolute, ids ascending, ages counted
 * from the snapshot tick T. Throws EncodeError for a record a keyframe may not carry.
 */
export function tableCrc(
  ships: readonly ShipRecord[],
  rocks: readonly RockRecord[],
  bullets: readonly BulletRecord[],
): number {
  for (;;) {
    const w = new BitWriter(scratch);
    try {
      writeCanonicalTable(w, ships, rocks, bullets);
      return crc32(scratch, w.byteLength());
    } catch (e: unknown) {
      if (!(e instanceof EncodeError) || e.kind !== 'BUFFER_TOO_SMALL') throw e;
      scratch = new Uint8Array(scratch.length * 2);
    }
  }
}
