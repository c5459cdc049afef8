// The follow camera's choice: own ship first, then the watched one, then the first ship; the
// watch key cycles over the flying ships in slot order.

import { describe, expect, it } from 'vitest';
import { followedIndex, nextWatched } from './follow';

const ships = [
  { kind: 'rock', slot: -1 },
  { kind: 'ship', slot: 3 },
  { kind: 'bullet', slot: 0 },
  { kind: 'ship', slot: 0 },
  { kind: 'ship', slot: 5 },
];

describe('follow camera', () => {
  it('follows the own ship, else the watched one, else the first ship', () => {
    expect(followedIndex(ships, ships.length, 5, 0)).toBe(4);
    expect(followedIndex(ships, ships.length, 1, 0)).toBe(3);
    expect(followedIndex(ships, ships.length, 1, 7)).toBe(1);
    expect(followedIndex(ships, ships.length, null, 5)).toBe(4);
    expect(followedIndex(ships, 3, null, 5)).toBe(1);
    expect(followedIndex(ships.slice(0, 1), 1, null, 0)).toBe(-1);
  });

  it('cycles the watched slot over the flying ships, wrapping', () => {
    expect(nextWatched(-1, [5, 0, 3])).toBe(0);
    expect(nextWatched(0, [5, 0, 3])).toBe(3);
    expect(nextWatched(3, [5, 0, 3])).toBe(5);
    expect(nextWatched(5, [5, 0, 3])).toBe(0);
    expect(nextWatched(4, [5, 0, 3])).toBe(5);
    expect(nextWatched(2, [])).toBe(-1);
  });
});
