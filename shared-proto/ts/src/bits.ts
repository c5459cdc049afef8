// Bit streams (SPEC §7) and, through them, every byte field: the one home of the wire's bit order
// and endianness (mirror of shared-proto/rust/src/bits.rs).
//
// Bits go least significant first into consecutive bytes, from bit 0 of each byte; an n-bit field
// holds the low n bits of its value LSB first, so a byte-aligned 16/32-bit field is little-endian.
// Values are plain numbers (all exact: ue carries at most 2^33 − 2) except the u64 hash (bigint).
// Arithmetic, not bitwise operators, handles anything wider than 31 bits.

import { MAX_GOLOMB_PREFIX } from './consts.generated';
import { DecodeError, EncodeError, invalid } from './errors';
import { decodeUtf8, encodeUtf8 } from './utf8';

/** The largest value `ue` can carry with L ≤ 32: 2^33 − 2. */
export const MAX_UE = 2 ** (MAX_GOLOMB_PREFIX + 1) - 2;
/** The largest |s| that `se` can carry: 2^32 − 1. */
export const MAX_SE_ABS = 2 ** MAX_GOLOMB_PREFIX - 1;

/** Zigzag: s ≥ 0 → 2s, s < 0 → −2s − 1. */
export function zigzag(s: number): number {
  return s >= 0 ? 2 * s : -2 * s - 1;
}

/** The inverse of zigzag. */
export function unzigzag(u: number): number {
  return u % 2 === 0 ? u / 2 : -(u + 1) / 2;
}

/** ⌊log₂ v⌋ for an integer v ≥ 1 (exact, without Math.log). */
function floorLog2(v: number): number {
  let l = 0;
  while (2 ** (l + 1) <= v) l++;
  return l;
}

/** Length in bits of ue(u). */
export function ueLen(u: number): number {
  return 2 * floorLog2(u + 1) + 1;
}

/** Reads fields from a byte array; every read checks the length first. */
export class BitReader {
  private readonly data: Uint8Array;
  /** Position in bits. */
  private pos = 0;

  constructor(data: Uint8Array, bitPosition = 0) {
    this.data = data;
    this.pos = bitPosition;
  }

  get bitPosition(): number {
    return this.pos;
  }

  remainingBits(): number {
    return this.data.length * 8 - this.pos;
  }

  /** Whole bytes left (the current partly read byte not counted). */
  remainingBytes(): number {
    return Math.floor(this.remainingBits() / 8);
  }

  /** A copy at the same position. */
  clone(): BitReader {
    return new BitReader(this.data, this.pos);
  }

  /** n ≤ 32 bits as an unsigned number. */
  readBits(n: number): number {
    if (n > this.remainingBits()) throw new DecodeError('TRUNCATED');
    let value = 0;
    let got = 0;
    while (got < n) {
      const byte = this.data[this.pos >>> 3] ?? 0;
      const offset = this.pos & 7;
      const take = Math.min(8 - offset, n - got);
      const bits = (byte >>> offset) & ((1 << take) - 1);
      value += bits * 2 ** got;
      got += take;
      this.pos += take;
    }
    return value;
  }

  readBit(): boolean {
    return this.readBits(1) === 1;
  }

  /** An n-bit two's complement field (1 ≤ n ≤ 32), sign-extended. */
  readSigned(n: number): number {
    const v = this.readBits(n);
    return v >= 2 ** (n - 1) ? v - 2 ** n : v;
  }

  readUe(): number {
    let l = 0;
    while (!this.readBit()) {
      l += 1;
      if (l > MAX_GOLOMB_PREFIX) throw new DecodeError('GOLOMB_TOO_LONG');
    }
    return 2 ** l - 1 + this.readBits(l);
  }

  readSe(): number {
    return unzigzag(this.readUe());
  }

  readU8(): number {
    return this.readBits(8);
  }

  readU16(): number {
    return this.readBits(16);
  }

  readU32(): number {
    return this.readBits(32);
  }

  readU64(): bigint {
    const lo = this.readBits(32);
    const hi = this.readBits(32);
    return (BigInt(hi) << 32n) | BigInt(lo);
  }

  readF64(): number {
    const b = this.readBytes(8);
    return new DataView(b.buffer, b.byteOffset, 8).getFloat64(0, true);
  }

  readBool(): boolean {
    const v = this.readU8();
    if (v > 1) throw new DecodeError('BAD_BOOL');
    return v === 1;
  }

  /** The next n bytes (at a byte boundary). */
  readBytes(n: number): Uint8Array {
    if ((this.pos & 7) !== 0) throw new DecodeError('BAD_VALUE');
    const start = this.pos >>> 3;
    if (start + n > this.data.length) throw new DecodeError('TRUNCATED');
    this.pos += n * 8;
    return this.data.subarray(start, start + n);
  }

  /** A `str`: u8 length, then UTF-8. */
  readStr(): string {
    const len = this.readU8();
    const s = decodeUtf8(this.readBytes(len));
    if (s === null) throw new DecodeError('BAD_UTF8');
    return s;
  }

  /** End of a byte message: nothing may be left. */
  finishBytes(): void {
    if (this.remainingBits() !== 0) throw new DecodeError('TRAILING_BYTES');
  }

  /** End of a bit stream ending the message: zero padding, then no whole byte. */
  finishBits(): void {
    const pad = (8 - (this.pos & 7)) & 7;
    if (pad > 0 && this.readBits(pad) !== 0) throw new DecodeError('NONZERO_PADDING');
    if (this.remainingBits() > 0) throw new DecodeError('TRAILING_BYTES');
  }
}

/** Writes fields into a caller-owned buffer, zeroing each byte as it is first touched. */
export class BitWriter {
  private readonly buf: Uint8Array;
  private readonly capBits: number;
  private pos = 0;

  /** Writes into `buf`, using at most `limit` bytes of it. */
  constructor(buf: Uint8Array, limit = buf.length) {
    this.buf = buf;
    this.capBits = Math.min(limit, buf.length) * 8;
  }

  get bitPosition(): number {
    return this.pos;
  }

  /** Bytes written, the last one padded. */
  byteLength(): number {
    return Math.ceil(this.pos / 8);
  }

  /** The low n ≤ 32 bits of a non-negative integer `value`. */
  writeBits(value: number, n: number): void {
    if (this.pos + n > this.capBits) throw new EncodeError('BUFFER_TOO_SMALL');
    let done = 0;
    while (done < n) {
      const offset = this.pos & 7;
      const take = Math.min(8 - offset, n - done);
      const bits = Math.floor(value / 2 ** done) % 2 ** take;
      const i = this.pos >>> 3;
      const old = offset === 0 ? 0 : (this.buf[i] ?? 0);
      this.buf[i] = old | (bits << offset);
      done += take;
      this.pos += take;
    }
  }

  writeBit(bit: boolean): void {
    this.writeBits(bit ? 1 : 0, 1);
  }

  /** An n-bit two's complement field; throws INVALID(BAD_VALUE) if it does not fit. */
  writeSigned(value: number, n: number): void {
    const half = 2 ** (n - 1);
    if (!Number.isInteger(value) || value < -half || value >= half) throw invalid('BAD_VALUE');
    this.writeBits(value < 0 ? value + 2 ** n : value, n);
  }

  writeUe(u: number): void {
    if (!Number.isInteger(u) || u < 0) throw invalid('BAD_VALUE');
    if (u > MAX_UE) throw invalid('GOLOMB_TOO_LONG');
    const v = u + 1;
    const l = floorLog2(v);
    if (this.pos + 2 * l + 1 > this.capBits) throw new EncodeError('BUFFER_TOO_SMALL');
    this.writeBits(0, l);
    this.writeBit(true);
    this.writeBits(v - 2 ** l, l);
  }

  writeSe(s: number): void {
    if (!Number.isInteger(s)) throw invalid('BAD_VALUE');
    if (Math.abs(s) > MAX_SE_ABS) throw invalid('GOLOMB_TOO_LONG');
    this.writeUe(zigzag(s));
  }

  /** An unsigned byte-field value of `bits` bits; rejects a value out of range. */
  writeUint(value: number, bits: number): void {
    if (!Number.isInteger(value) || value < 0 || value >= 2 ** bits) throw invalid('BAD_VALUE');
    this.writeBits(value, bits);
  }

  writeU8(v: number): void {
    this.writeUint(v, 8);
  }

  writeU16(v: number): void {
    this.writeUint(v, 16);
  }

  writeU32(v: number): void {
    this.writeUint(v, 32);
  }

  writeU64(v: bigint): void {
    if (v < 0n || v >= 1n << 64n) throw invalid('BAD_VALUE');
    this.writeBits(Number(v & 0xffff_ffffn), 32);
    this.writeBits(Number(v >> 32n), 32);
  }

  writeF64(v: number): void {
    const b = new Uint8Array(8);
    new DataView(b.buffer).setFloat64(0, v, true);
    this.writeBytes(b);
  }

  writeBool(v: boolean): void {
    this.writeU8(v ? 1 : 0);
  }

  writeBytes(bytes: Uint8Array): void {
    if ((this.pos & 7) !== 0) throw invalid('BAD_VALUE');
    if (this.pos + bytes.length * 8 > this.capBits) throw new EncodeError('BUFFER_TOO_SMALL');
    this.buf.set(bytes, this.pos >>> 3);
    this.pos += bytes.length * 8;
  }

  /** A `str` (u8 length, then UTF-8); INVALID(BAD_VALUE) past 255 bytes. */
  writeStr(s: string): void {
    const b = encodeUtf8(s);
    if (b === null) throw invalid('BAD_UTF8');
    if (b.length > 255) throw invalid('BAD_VALUE');
    this.writeU8(b.length);
    this.writeBytes(b);
  }
}
