/** The playback bar's text: the clock, the hash check's line, the players' names in the follow menu and markers. */

import { describe, expect, it } from 'vitest';
import type { ReplayInfo } from './engine';
import { parseNames } from './names';
import { clock, followLabel, markerText, verifyText } from './viewer';

const names = parseNames('[[0,0,"Ann"],[0,1,"Bob \\"B\\""],[700,0,"Ann (2)"],[900,2,"Cy"]]');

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

  it('labels the follow menu and the markers with the names', () => {
    expect(followLabel(names, 1)).toBe('follow Bob "B"');
    expect(followLabel([], 1)).toBe('follow player 2');
    expect(markerText({ tick: 600, kind: 'kill', a: 0, b: 1 }, names, '0:10.0')).toBe('kill of Ann by Bob "B" at 0:10.0');
    expect(markerText({ tick: 800, kind: 'kill', a: 1, b: 0 }, names, '0:13.3')).toBe('kill of Bob "B" by Ann (2) at 0:13.3');
    expect(markerText({ tick: 60, kind: 'kill', a: 1, b: 255 }, names, '0:01.0')).toBe('kill of Bob "B" at 0:01.0');
    expect(markerText({ tick: 60, kind: 'kill', a: 1, b: 1 }, names, '0:01.0')).toBe('kill of Bob "B" (own shot) at 0:01.0');
    expect(markerText({ tick: 30, kind: 'wave', a: 2, b: 0 }, names, '0:00.5')).toBe('wave 2 at 0:00.5');
    expect(markerText({ tick: 9000, kind: 'round-end', a: 1, b: 2 }, names, '2:30.0')).toBe('round 1 ends, won by Cy at 2:30.0');
    expect(markerText({ tick: 9000, kind: 'round-end', a: 1, b: 255 }, [], '2:30.0')).toBe('round 1 ends at 2:30.0');
    expect(markerText({ tick: 0, kind: 'round-start', a: 1, b: 0 }, [], '0:00.0')).toBe('round 1 starts at 0:00.0');
  });
});
