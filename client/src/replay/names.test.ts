/** A replay's name records: parsed from the engine's JSON, a slot's name at a tick. */

import { describe, expect, it } from 'vitest';
import { nameAt, parseNames } from './names';

const names = parseNames('[[0,0,"Ann"],[0,1,"Bob \\"B\\""],[700,0,"Ann (2)"],[900,2,"Cy"]]');

describe('replay names', () => {
  it('parses the engine\'s records and refuses anything else', () => {
    expect(names[1]).toEqual({ tick: 0, slot: 1, name: 'Bob "B"' });
    expect(parseNames('[]')).toEqual([]);
    expect(() => parseNames('{"a":1}')).toThrow(/not an array/);
    expect(() => parseNames('[[0,"x",1]]')).toThrow(/record/);
  });

  it('gives a slot its name at a tick, `player N` without one', () => {
    expect(nameAt(names, 0, 0)).toBe('Ann');
    expect(nameAt(names, 0, 699)).toBe('Ann');
    expect(nameAt(names, 0, 700)).toBe('Ann (2)');
    expect(nameAt(names, 0)).toBe('Ann (2)');
    expect(nameAt(names, 2, 100)).toBe('player 3');
    expect(nameAt(names, 2)).toBe('Cy');
    expect(nameAt([], 4)).toBe('player 5');
  });
});
