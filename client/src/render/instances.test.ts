import { describe, expect, it } from 'vitest';
import { isometry } from '../geom/isometry';
import { INSTANCE_FLOATS, InstanceBuffer, ItemBuffer, MAX_PIECES, SegmentBuffer, SEGMENT_INSTANCE_FLOATS, packRgba } from './instances';

describe('the per-frame tables', () => {
  it('packs rgba as little-endian normalised bytes', () => {
    const v = packRgba(1, 0.5, 0, 1);
    const bytes = new Uint8Array(new Uint32Array([v]).buffer);
    expect([...bytes]).toEqual([255, 128, 0, 255]);
    expect(packRgba(2, -1, 0, 0)).toBe(255);
  });

  it('instances: pose, parity, scale, panel, width | rgba (alpha × opacity) | fill shade, weight', () => {
    const b = new InstanceBuffer(2);
    const pose = isometry(0.6, 0.8, 0.1, -0.2, 1);
    expect(b.push(pose, 0.06, 2, 1.5, packRgba(0, 0, 1, 1), 0.5, 0.67, 0.25)).toBe(0);
    const f = [...b.floats.subarray(0, INSTANCE_FLOATS)].map((x) => Math.round(x * 1e6) / 1e6);
    expect(f).toEqual([0.6, 0.8, 0.1, -0.2, 1, 0.06, 2, 1.5, 0, 0, 1, 0.5, 0.67, 0.25, 0, 0]);
    expect(b.push(pose, 1, 0, 1, 0)).toBe(1);
    expect(b.push(pose, 1, 0, 1, 0)).toBe(-1);
    expect(b.count).toBe(2);
    b.clear();
    expect(b.count).toBe(0);
  });

  it('items: instance << 12 | piece, all or nothing', () => {
    const it = new ItemBuffer(4);
    expect(it.push(3, 100, 3)).toBe(true);
    expect([...it.items.subarray(0, 3)]).toEqual([(3 << 12) | 100, (3 << 12) | 101, (3 << 12) | 102]);
    expect(it.push(1, 0, 2)).toBe(false); // does not fit: nothing added
    expect(it.count).toBe(3);
    expect(it.push(1, MAX_PIECES - 1, 1)).toBe(true);
    expect(it.push(1, MAX_PIECES, 1)).toBe(false);
    // the largest instance still decodes
    const big = new ItemBuffer(1);
    big.push((1 << 20) - 1, 7, 1);
    expect(big.items[0]! >>> 12).toBe((1 << 20) - 1);
    expect(big.items[0]! & 4095).toBe(7);
  });

  it('free segments: ends, panel, width, joins, colour', () => {
    const s = new SegmentBuffer(3);
    s.push(1, 2, 3, 4, 1, 2, packRgba(1, 1, 1, 1));
    expect([...s.floats.subarray(0, SEGMENT_INSTANCE_FLOATS)]).toEqual([1, 2, 3, 4, 1, 2, 0, 0, 1, 1, 1, 1]);
    s.push(3, 4, 5, 6, 1, 2, 0, true);
    // joined: the first's next and the second's previous neighbour
    expect(s.floats[7]).toBe(1);
    expect(s.floats[SEGMENT_INSTANCE_FLOATS + 6]).toBe(-1);
    s.push(5, 6, 1, 2, 1, 2, 0, true);
    s.closeLoop(0);
    expect(s.floats[2 * SEGMENT_INSTANCE_FLOATS + 7]).toBe(-2);
    expect(s.floats[6]).toBe(2);
    expect(s.push(0, 0, 0, 0, 0, 1, 0)).toBe(false);
  });
});
