// The generated game content (content.generated.ts, from kappa-net's codegen) read by the client's
// own decoders: the named constants are what `constantsFromWire` finds in the wire array, the κ
// map agrees with the kernel's generated surface data, the codec's surface names (kappa-proto's
// `SURFACES`, by wire code) are the kernel's, and the outlines fit the Welcome's codec.

import { describe, expect, it } from 'vitest';
import { PROTOCOL_VERSION, SURFACES as WIRE_SURFACES, decodeServerMsg, serverMsgBytes } from 'kappa-proto';
import type { SurfaceName as WireSurfaceName, Welcome } from 'kappa-proto';
import {
  BULLET_RADIUS,
  BULLET_RANGE,
  BULLET_SPEED,
  MAX_PLAYERS,
  ROCK_RADII,
  SHAPES,
  SHIP_MAX_SPEED,
  SHIP_RADIUS,
  SHIP_THRUST,
  SHIP_TURN_RATE,
  SURFACE_KAPPA,
  TICK,
  TICKS_PER_SECOND,
  WIRE_CONSTANTS,
  surfaceOfKappa,
} from './content.generated';
import { SURFACES } from './geom/surfaces.generated';
import { SURFACE_NAMES, type SurfaceName } from './geom/surface';
import { constantsFromWire } from './net/predict';

describe('the generated game content', () => {
  it('names the wire constants in the order the predictor reads them', () => {
    expect(constantsFromWire(WIRE_CONSTANTS)).toEqual({
      shipRadius: SHIP_RADIUS,
      rockRadius: ROCK_RADII,
      bulletRadius: BULLET_RADIUS,
      turnRate: SHIP_TURN_RATE,
      thrust: SHIP_THRUST,
      speedCap: SHIP_MAX_SPEED,
      muzzleSpeed: BULLET_SPEED,
      bulletRange: BULLET_RANGE,
      tick: TICK,
    });
    expect(TICK * TICKS_PER_SECOND).toBe(1);
    expect(ROCK_RADII[0]).toBeLessThan(ROCK_RADII[1]);
    expect(ROCK_RADII[1]).toBeLessThan(ROCK_RADII[2]);
  });

  it('maps every surface to its κ and back, as the kernel data says', () => {
    expect(Object.keys(SURFACE_KAPPA).sort()).toEqual([...SURFACE_NAMES].sort());
    for (const name of SURFACE_NAMES) {
      expect(SURFACE_KAPPA[name]).toBe(SURFACES[name].kappa);
      expect(surfaceOfKappa(SURFACE_KAPPA[name])).toBe(name);
    }
    for (const k of [0.5, -0.5, 0.999, 2, Number.NaN]) {
      expect(surfaceOfKappa(k)).toBeNull();
    }
  });

  it('names the same surfaces in the codec as in the kernel', () => {
    // Both conversions type-check only if the two name types are the same union.
    const toKernel = (n: WireSurfaceName): SurfaceName => n;
    const toWire = (n: SurfaceName): WireSurfaceName => n;
    expect(WIRE_SURFACES.map(toKernel).sort()).toEqual(SURFACE_NAMES.map(toWire).sort());
  });

  it('holds outlines the Welcome codec carries unchanged', () => {
    expect(SHAPES).toHaveLength(5);
    const welcome: Welcome = {
      type: 'Welcome',
      version: PROTOCOL_VERSION,
      role: 'player',
      slot: 0,
      token: new Uint8Array(16),
      tick: 0,
      surface: 'genus2',
      tickRate: TICKS_PER_SECOND,
      snapshotRate: 30,
      maxPlayers: MAX_PLAYERS,
      options: 0,
      constants: WIRE_CONSTANTS,
      shapes: SHAPES,
    };
    const back = decodeServerMsg(serverMsgBytes(welcome));
    expect(back.type).toBe('Welcome');
    if (back.type === 'Welcome') {
      expect(back.shapes).toEqual(SHAPES);
      expect(back.constants).toEqual(WIRE_CONSTANTS);
    }
  });
});
