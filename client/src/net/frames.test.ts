// The WebTransport control stream's frames (SPEC §1.1), as the Rust `framing` tests check them:
// any split of the stream gives the same messages; bad length prefixes are refused.

import { describe, expect, it } from 'vitest';
import { FrameReader, frame } from './frames';

describe('control stream frames', () => {
  it('are the length then the bytes, reassembled from any split', () => {
    const msgs = [new Uint8Array([1, 2, 3]), new Uint8Array(300).fill(7), new Uint8Array([9])];
    const wire = new Uint8Array(msgs.reduce((n, m) => n + m.length + 2, 0));
    let at = 0;
    for (const m of msgs) {
      wire.set(frame(m), at);
      at += m.length + 2;
    }
    expect(Array.from(frame(new Uint8Array([7, 8])))).toEqual([2, 0, 7, 8]);
    for (const step of [1, 2, 5, 64, wire.length]) {
      const r = new FrameReader(1200);
      const got: Uint8Array[] = [];
      for (let i = 0; i < wire.length; i += step) got.push(...r.push(wire.slice(i, i + step)));
      expect(got).toEqual(msgs);
      expect(r.buffered).toBe(0);
    }
  });

  it('refuse an empty frame and one above the maximum', () => {
    expect(() => new FrameReader(1200).push(new Uint8Array([0, 0]))).toThrow(RangeError);
    const r = new FrameReader(1200);
    expect(() => r.push(new Uint8Array([0xb1, 0x04]))).toThrow(RangeError);
    expect(() => r.push(new Uint8Array([1, 0, 5]))).toThrow(RangeError);
    expect(() => frame(new Uint8Array(0))).toThrow(RangeError);
  });
});
