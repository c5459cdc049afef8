import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { BitReader, BitWriter, MAX_SE_ABS, MAX_UE, ueLen, unzigzag, zigzag } from './bits';
import { DecodeError, EncodeError } from './errors';
import { decodeUtf8, encodeUtf8 } from './utf8';

function written(f: (w: BitWriter) => void): number[] {
  const buf = new Uint8Array(64).fill(0xaa);
  const w = new BitWriter(buf);
  f(w);
  return Array.from(buf.subarray(0, w.byteLength()));
}

function kindOf(f: () => unknown): string {
  try {
    f();
    return 'OK';
  } catch (e: unknown) {
    if (e instanceof DecodeError) return e.kind;
    if (e instanceof EncodeError) return e.invalid ?? e.kind;
    throw e;
  }
}

describe('bit streams (SPEC §7)', () => {
  it('writes LSB first, little-endian bytes', () => {
    expect(
      written((w) => {
        w.writeBits(0b101, 3);
        w.writeBits(0b11000, 5);
      }),
    ).toEqual([0b1100_0101]);
    expect(written((w) => w.writeU16(0x1234))).toEqual([0x34, 0x12]);
    expect(
      written((w) => {
        w.writeBit(true);
        w.writeU32(0x8000_0001);
      }),
    ).toEqual([0x03, 0, 0, 0, 0x01]);
  });

  it('codes Exp-Golomb exactly as the Rust codec', () => {
    expect(written((w) => w.writeUe(0))).toEqual([0b1]);
    expect(written((w) => w.writeUe(1))).toEqual([0b010]);
    expect(written((w) => w.writeUe(2))).toEqual([0b110]);
    expect(written((w) => w.writeUe(6))).toEqual([0b1_1100]);
    expect([ueLen(0), ueLen(6), ueLen(MAX_UE)]).toEqual([1, 5, 65]);
    expect([zigzag(0), zigzag(1), zigzag(-1), zigzag(MAX_SE_ABS), zigzag(-MAX_SE_ABS)]).toEqual([
      0,
      2,
      1,
      MAX_UE,
      MAX_UE - 1,
    ]);
    expect(unzigzag(MAX_UE)).toBe(MAX_SE_ABS);
  });

  it('round trips edge values', () => {
    const neg = (v: number): number => (v === 0 ? 0 : -Math.min(v, MAX_SE_ABS));
    const values = [0, 1, 2, 3, 1000, 2 ** 32 - 2, 2 ** 32 - 1, MAX_UE];
    const buf = new Uint8Array(128);
    const w = new BitWriter(buf);
    for (const v of values) {
      w.writeUe(v);
      w.writeSe(neg(v));
      w.writeSigned(-3, 3);
    }
    const r = new BitReader(buf.subarray(0, w.byteLength()));
    for (const v of values) {
      expect(r.readUe()).toBe(v);
      expect(r.readSe()).toBe(neg(v));
      expect(r.readSigned(3)).toBe(-3);
    }
    r.finishBits();
  });

  it('rejects what the other side would', () => {
    const w = new BitWriter(new Uint8Array(16));
    expect(kindOf(() => w.writeUe(MAX_UE + 1))).toBe('GOLOMB_TOO_LONG');
    expect(kindOf(() => w.writeSe(MAX_SE_ABS + 1))).toBe('GOLOMB_TOO_LONG');
    expect(kindOf(() => w.writeSigned(4, 3))).toBe('BAD_VALUE');
    expect(kindOf(() => w.writeU8(256))).toBe('BAD_VALUE');
    expect(kindOf(() => w.writeU8(1.5))).toBe('BAD_VALUE');
    const small = new BitWriter(new Uint8Array(1));
    small.writeBits(0, 7);
    expect(kindOf(() => small.writeBits(0, 2))).toBe('BUFFER_TOO_SMALL');
    expect(kindOf(() => new BitReader(new Uint8Array(5)).readUe())).toBe('GOLOMB_TOO_LONG');
    const l32 = new Uint8Array(9);
    l32[4] = 1;
    expect(new BitReader(l32).readUe()).toBe(2 ** 32 - 1);
    expect(kindOf(() => new BitReader(new Uint8Array(2)).readUe())).toBe('TRUNCATED');
    expect(kindOf(() => new BitReader(new Uint8Array([2])).readBool())).toBe('BAD_BOOL');
    expect(kindOf(() => new BitReader(new Uint8Array([1, 0xff])).readStr())).toBe('BAD_UTF8');
    const pad = new BitReader(new Uint8Array([0b1000_0001]));
    pad.readBit();
    expect(kindOf(() => pad.finishBits())).toBe('NONZERO_PADDING');
    expect(new BitReader(new Uint8Array([0x80])).readSigned(8)).toBe(-128);
  });

  it('reads u64 and f64 little-endian', () => {
    const r = new BitReader(new Uint8Array([0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11]));
    expect(r.readU64()).toBe(0x1122334455667788n);
    const w = new BitWriter(new Uint8Array(8));
    w.writeF64(-2.5);
    expect(written((x) => x.writeF64(-2.5))).toEqual([0, 0, 0, 0, 0, 0, 4, 0xc0]);
  });
});

describe('strict UTF-8', () => {
  it('accepts exactly what Rust accepts', () => {
    const ok = ['', 'abc', 'Zoë ✈', '名前', '\u{10FFFF}', '\u{1F680}'];
    for (const s of ok) {
      const b = encodeUtf8(s);
      expect(b).not.toBeNull();
      if (b !== null) expect(decodeUtf8(b)).toBe(s);
    }
    const bad = [
      [0xc0, 0x80], // overlong NUL
      [0xe0, 0x80, 0x80], // overlong
      [0xed, 0xa0, 0x80], // surrogate
      [0xf4, 0x90, 0x80, 0x80], // > U+10FFFF
      [0xc3], // truncated
      [0x80], // continuation first
      [0xff],
      [0x41, 0xc3, 0x28],
    ];
    for (const b of bad) expect(decodeUtf8(Uint8Array.from(b)), b.join(',')).toBeNull();
    expect(encodeUtf8('a\ud800b')).toBeNull();
    expect(encodeUtf8('\udc00')).toBeNull(); // lone low half
    expect(encodeUtf8('\ude80\ud83d')).toBeNull(); // halves in the wrong order
  });

  it('keeps a byte-order mark as U+FEFF, as Rust does', () => {
    expect(decodeUtf8(Uint8Array.from([0xef, 0xbb, 0xbf, 0x41]))).toBe('\ufeffA');
    expect(decodeUtf8(Uint8Array.from([0xef, 0xbb, 0xbf]))).toBe('\ufeff');
    expect(Array.from(encodeUtf8('\ufeffA') ?? [])).toEqual([0xef, 0xbb, 0xbf, 0x41]);
  });

  it('a failed decode leaves the next one unaffected', () => {
    expect(decodeUtf8(Uint8Array.from([0xe2, 0x9c]))).toBeNull();
    expect(decodeUtf8(Uint8Array.from([0x88, 0x41]))).toBeNull();
    expect(decodeUtf8(Uint8Array.from([0xe2, 0x9c, 0x88]))).toBe('✈');
  });

  it('decodes a view at its own offset', () => {
    const all = Uint8Array.from([0xff, 0xc3, 0xab, 0xff]);
    expect(decodeUtf8(all.subarray(1, 3))).toBe('ë');
  });

  it('whatever it accepts re-encodes to the same bytes (no replacement, no stripped BOM)', () => {
    // Biased towards lead and continuation bytes so that most arrays reach the multi-byte rules.
    const byte = fc.oneof(
      fc.integer({ min: 0, max: 0xff }),
      fc.integer({ min: 0x80, max: 0xbf }),
      fc.constantFrom(0xc2, 0xdf, 0xe0, 0xed, 0xef, 0xf0, 0xf4, 0xbb, 0xbf),
    );
    let accepted = 0;
    fc.assert(
      fc.property(fc.boolean(), fc.array(byte, { maxLength: 12 }), (bom, tail) => {
        const arr = bom ? [0xef, 0xbb, 0xbf, ...tail] : tail;
        const bytes = Uint8Array.from(arr);
        const s = decodeUtf8(bytes);
        if (s === null) return;
        accepted += 1;
        expect(Array.from(encodeUtf8(s) ?? [-1])).toEqual(arr);
      }),
      { numRuns: 5000, seed: 11 },
    );
    expect(accepted).toBeGreaterThan(100);
  });

  it('every well-formed string round trips', () => {
    fc.assert(
      fc.property(fc.string({ unit: 'grapheme', maxLength: 16 }), (s) => {
        const b = encodeUtf8(s);
        expect(b).not.toBeNull();
        if (b !== null) expect(decodeUtf8(b)).toBe(s);
      }),
      { numRuns: 2000, seed: 11 },
    );
  });
});
