// The bounded voice pool (audio/voices.ts): finished voices forgotten, the oldest dropped.

import { describe, expect, it } from 'vitest';
import { VoicePool } from './voices';

class FakeVoice {
  stopped = false;
  constructor(
    readonly name: string,
    public end: number,
  ) {}
  stop(): void {
    this.stopped = true;
  }
}

describe('VoicePool', () => {
  it('holds at most max voices, dropping and stopping the oldest', () => {
    const pool = new VoicePool<FakeVoice>(3);
    const v = ['a', 'b', 'c', 'd', 'e'].map((n, i) => new FakeVoice(n, 10 + i));
    expect(pool.admit(v[0]!, 0)).toBe(0);
    expect(pool.admit(v[1]!, 0.1)).toBe(0);
    expect(pool.admit(v[2]!, 0.2)).toBe(0);
    expect(pool.size).toBe(3);
    expect(pool.admit(v[3]!, 0.3)).toBe(1);
    expect(v.map((x) => x.stopped)).toEqual([true, false, false, false, false]);
    expect(pool.admit(v[4]!, 0.4)).toBe(1);
    expect(v.map((x) => x.stopped)).toEqual([true, true, false, false, false]);
    expect(pool.size).toBe(3);
  });

  it('forgets finished voices before dropping a sounding one', () => {
    const pool = new VoicePool<FakeVoice>(2);
    const short = new FakeVoice('short', 0.5);
    const long = new FakeVoice('long', 5);
    pool.admit(long, 0);
    pool.admit(short, 0);
    const next = new FakeVoice('next', 3);
    expect(pool.admit(next, 1)).toBe(0); // `short` ended at 0.5: room without dropping
    expect(long.stopped).toBe(false);
    expect(short.stopped).toBe(false);
    expect(pool.size).toBe(2);
    pool.prune(4);
    expect(pool.size).toBe(1);
  });

  it('stops everything on clear and refuses an empty pool', () => {
    const pool = new VoicePool<FakeVoice>(4);
    const a = new FakeVoice('a', 9);
    const b = new FakeVoice('b', 9);
    pool.admit(a, 0);
    pool.admit(b, 0);
    pool.clear();
    expect(a.stopped && b.stopped).toBe(true);
    expect(pool.size).toBe(0);
    expect(() => new VoicePool<FakeVoice>(0)).toThrow(RangeError);
  });
});
