import { describe, expect, it } from 'vitest';
import { MAX_GAPS, SnapshotGaps, quantile } from './gaps';

describe('quantile', () => {
  it('takes the nearest rank, as the bots do', () => {
    expect(quantile([], 0.5)).toBeNull();
    expect(quantile([7], 0.99)).toBe(7);
    const v = Array.from({ length: 101 }, (_, i) => i);
    expect(quantile(v, 0.5)).toBe(50);
    expect(quantile(v, 0.99)).toBe(99);
    expect(quantile([1, 2, 3, 4], 0.5)).toBe(3); // rank round(1.5) = 2
    expect(quantile([1, 2], 2)).toBe(2); // q clamped
  });
});

describe('SnapshotGaps', () => {
  it('measures the time between tables, the first only starting the clock', () => {
    const g = new SnapshotGaps();
    expect(g.summary()).toEqual({ count: 0, p50: null, p99: null, max: null });
    g.arrived(1000);
    expect(g.count).toBe(0);
    for (const t of [1050, 1100, 1150, 1400, 1450]) g.arrived(t);
    expect(g.summary()).toEqual({ count: 5, p50: 50, p99: 250, max: 250 });
  });

  it('summarises a window: only the gaps after `from`', () => {
    const g = new SnapshotGaps();
    for (const t of [0, 500, 550, 600]) g.arrived(t);
    const from = 1; // skip the 500 ms join gap
    expect(g.summary(from)).toEqual({ count: 2, p50: 50, p99: 50, max: 50 });
    expect(g.summary(10).count).toBe(0);
  });

  it('ignores non-finite times and clamps a clock step back to 0', () => {
    const g = new SnapshotGaps();
    g.arrived(Number.NaN);
    g.arrived(100);
    g.arrived(Number.POSITIVE_INFINITY);
    g.arrived(90);
    expect(g.summary()).toEqual({ count: 1, p50: 0, p99: 0, max: 0 });
  });

  it('keeps at most MAX_GAPS and counts the rest as dropped', () => {
    const g = new SnapshotGaps();
    for (let i = 0; i <= MAX_GAPS + 2; i++) g.arrived(i * 50);
    expect(g.count).toBe(MAX_GAPS);
    expect(g.dropped).toBe(2);
  });
});
