// The named byte fields: `byCode` puts each name at its generated code and refuses codes that are
// not 0..n−1, and the wire-order lists are those of SPEC §3–4 (the golden vectors hold the same
// order byte for byte).

import { describe, expect, it } from 'vitest';
import { ENTITY_BULLET, ROCK_LARGE, ROLE_SPECTATOR, SURFACE_ELLIPTIC, SURFACE_GENUS2, SURFACE_TORUS } from './consts.generated';
import { ENTITY_KINDS, ROCK_SIZES, ROLES, SURFACES, SURFACE_CODES, byCode } from './messages';

describe('byCode', () => {
  it('lists the names by code, whatever the key order', () => {
    expect(byCode({ b: 1, c: 2, a: 0 })).toEqual(['a', 'b', 'c']);
    expect(byCode({})).toEqual([]);
  });

  it('refuses a gap, a repeated code or a negative code', () => {
    expect(() => byCode({ a: 0, b: 2 })).toThrow(/not 0\.\.1/);
    expect(() => byCode({ a: 0, b: 0 })).toThrow(/not 0\.\.1/);
    expect(() => byCode({ a: -1 })).toThrow(/not 0\.\.0/);
  });
});

describe('the wire-order lists', () => {
  it('put every surface at its SPEC §4.1 code', () => {
    expect(SURFACES).toEqual(['torus', 'elliptic', 'genus2']);
    expect([SURFACE_TORUS, SURFACE_ELLIPTIC, SURFACE_GENUS2]).toEqual([0, 1, 2]);
    for (const [i, name] of SURFACES.entries()) expect(SURFACE_CODES[name]).toBe(i);
  });

  it('put roles, rock sizes and entity kinds at their codes', () => {
    expect(ROLES).toEqual(['player', 'spectator']);
    expect(ROLES[ROLE_SPECTATOR]).toBe('spectator');
    expect(ROCK_SIZES).toEqual(['small', 'medium', 'large']);
    expect(ROCK_SIZES[ROCK_LARGE]).toBe('large');
    expect(ENTITY_KINDS).toEqual(['ship', 'rock', 'bullet']);
    expect(ENTITY_KINDS[ENTITY_BULLET]).toBe('bullet');
  });
});
