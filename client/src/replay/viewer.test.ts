/** The playback bar's text: the clock and the hash check's line. */

import { describe, expect, it } from 'vitest';
import type { ReplayInfo } from './engine';
import { clock, verifyText } from './viewer';

const info = (checks: number, firstMismatch: number | null): ReplayInfo => ({
  surface: 'torus',
  seed: '0000000000000007',
  ticks: 3600,
  pvp: false,
  friendlyFire: false,
  lives: 3,
  waves: true,
  roundTicks: 10800,
  scoreLimit: 5000,
  players: [0, 1],
  checkpointTicks: 300,
  checkpoints: 13,
  checks,
  live: false,
  firstMismatch,
  markers: [],
});

describe('the playback bar', () => {
  it('shows match time as m:ss.t', () => {
    expect(clock(0)).toBe('0:00.0');
    expect(clock(90)).toBe('0:01.5');
    expect(clock(36000)).toBe('10:00.0');
    expect(clock(3630)).toBe('1:00.5');
  });

  it('says verified only when hashes were compared and all agreed', () => {
    expect(verifyText(info(61, null))).toEqual({ state: 'verified', text: 'verified: identical to the server (61 checks)' });
    expect(verifyText(info(61, 1200))).toEqual({ state: 'differs', text: 'differs from the server first at tick 1200 (0:20.0)' });
    expect(verifyText(info(0, null)).state).toBe('unchecked');
  });
});
