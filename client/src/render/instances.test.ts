import { describe, expect, it } from 'vitest';
import { INSTANCE_FLOATS, InstanceBuffer, SegmentBuffer, SEGMENT_INSTANCE_FLOATS, packRgba } from './instances';

describe('instance packing', () => {
  it('packs rgba as little-endian normalised bytes', () => {
    const v = packRgba(1, 0.5, 0, 1);
    const bytes = new Uint8Array(new Uint32Array([v]).buffer);
    expect([...bytes]).toEqual([255, 128, 0, 255]);
    expect(packRgba(2, -1, 0, 0)).toBe(255);
  });

  it('writes pose, parity, scale, panel, width, shapes and colour at their offsets', () => {
    const b = new InstanceBuffer(2);
    const pose = new Float64Array([0.6, 0.8, 0.1, -0.2, 1]);
    expect(b.push(pose, 0, 0.06, 2, 1.5, { first: 10, count: 12 }, { first: 3, count: 4 }, packRgba(0, 0, 1, 1))).toBe(true);
    const f = b.floats.subarray(0, INSTANCE_FLOATS);
    expect([...f.subarray(0, 12)].map((x) => Math.round(x * 1e6) / 1e6)).toEqual([0.6, 0.8, 0.1, -0.2, 1, 0.06, 2, 1.5, 10, 12, 3, 4]);
    expect([...new Uint8Array(b.floats.buffer, 48, 4)]).toEqual([0, 0, 255, 255]);
    expect(b.maxSegments).toBe(12);
    expect(b.maxTriangles).toBe(4);
    b.push(pose, 0, 1, 0, 1, { first: 0, count: 3 }, { first: 0, count: 0 }, 0);
    expect(b.push(pose, 0, 1, 0, 1, { first: 0, count: 3 }, { first: 0, count: 0 }, 0)).toBe(false);
    expect(b.count).toBe(2);
    b.clear();
    expect([b.count, b.maxSegments]).toEqual([0, 0]);
  });

  it('segments: ends, panel, width, colour', () => {
    const s = new SegmentBuffer(1);
    s.push(1, 2, 3, 4, 1, 2, packRgba(1, 1, 1, 1));
    expect([...s.floats.subarray(0, 6)]).toEqual([1, 2, 3, 4, 1, 2]);
    expect(new Uint32Array(s.floats.buffer, 8 * 4, 1)[0]).toBe(0xffffffff);
    expect(s.floats.length).toBe(SEGMENT_INSTANCE_FLOATS);
  });
});
