import { describe, expect, it } from 'vitest';
import { HeldFrames } from './held';

describe('HeldFrames', () => {
  it('counts a frame as held when the display tick is past the newest table', () => {
    const h = new HeldFrames();
    h.frame(0, 100, 102);
    h.frame(16, 101, 102);
    h.frame(33, 102.5, 102);
    h.frame(50, 103.5, 102);
    expect({ frames: h.frames, held: h.held }).toEqual({ frames: 4, held: 2 });
  });

  it('ignores calls before a table or the clock exists, and repeated calls within one frame', () => {
    const h = new HeldFrames();
    h.frame(0, Number.NaN, 10);
    h.frame(1, 10, Number.NaN);
    h.frame(2, 11, 10);
    h.frame(3, 11, 10);
    expect({ frames: h.frames, held: h.held }).toEqual({ frames: 1, held: 1 });
  });
});
