import { describe, expect, it } from 'vitest';
import type { ReplayEntry } from './api';
import { dateText, durationText, playersText, watchHref } from './replay-list';

const entry: ReplayEntry = {
  id: '0123456789abcdef',
  surface: 'genus2',
  pvp: true,
  status: 'complete',
  players: [
    { name: 'sue', score: 800 },
    { name: 'pat', score: 1200 },
  ],
  ticks: 3660,
  duration_s: 61,
  rounds: 2,
  hash: '00000000deadbeef',
  size: 9000,
  ended_at: 1_797_555_723,
  date: '2026-12-18T01:02:03Z',
};

describe('the recent replays rows', () => {
  it('lists players by score, highest first, or by name when the scores are unknown', () => {
    expect(playersText(entry)).toBe('pat 1200 · sue 800');
    const cut: ReplayEntry = { ...entry, status: 'interrupted', players: [{ name: 'player 1', score: null }, { name: 'player 3', score: null }] };
    expect(playersText(cut)).toBe('player 1 · player 3');
    expect(playersText({ ...entry, players: [] })).toBe('no players');
  });

  it('formats durations and dates', () => {
    expect(durationText(61)).toBe('1:01');
    expect(durationText(0.5)).toBe('0:00');
    expect(durationText(3725)).toBe('1:02:05');
    expect(dateText(entry.date)).toBe('2026-12-18 01:02 UTC');
    expect(dateText('garbage')).toBe('garbage');
  });

  it('links the viewer with the id in the query', () => {
    expect(watchHref(entry.id)).toBe('/?replay=0123456789abcdef');
    expect(watchHref('a&b')).toBe('/?replay=a%26b');
  });
});
