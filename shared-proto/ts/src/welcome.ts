// The Welcome (SPEC §4.1): session parameters, the match's constants and outlines. Read after
// the type byte, written after it; the dispatch is codec.ts's.

import { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError, invalid } from './errors';
import { checkSlot, isZero, readToken, requireSlot, roleOf, writeToken } from './fields';
import type { Vertex, Welcome } from './messages';
import { ROLES, SURFACES } from './messages';

/** Read a Welcome after its type byte. */
export function readWelcome(r: BitReader): Welcome {
  const version = r.readU16();
  if (version !== C.PROTOCOL_VERSION) throw new DecodeError('VERSION_MISMATCH');
  const role = roleOf(r.readU8());
  const slot = r.readU8();
  if (role === 'player') checkSlot(slot);
  else if (slot !== C.SPECTATOR_SLOT) throw new DecodeError('BAD_VALUE');
  const token = readToken(r);
  if (role === 'spectator' && !isZero(token)) throw new DecodeError('BAD_VALUE');
  const tick = r.readU32();
  const surface = SURFACES[r.readU8()];
  if (surface === undefined) throw new DecodeError('BAD_VALUE');
  const tickRate = r.readU16();
  const snapshotRate = r.readU16();
  const maxPlayers = r.readU8();
  if (maxPlayers === 0 || maxPlayers > C.MAX_PLAYERS_PER_MATCH) throw new DecodeError('BAD_VALUE');
  const options = r.readU8();
  if ((options & ~C.OPTIONS_MASK) !== 0) throw new DecodeError('RESERVED_BITS');
  const nc = r.readU8();
  if (nc * 8 > r.remainingBytes()) throw new DecodeError('TRUNCATED');
  const constants: number[] = [];
  for (let i = 0; i < nc; i++) {
    const v = r.readF64();
    if (!Number.isFinite(v)) throw new DecodeError('BAD_VALUE');
    constants.push(v);
  }
  const ns = r.readU8();
  if (ns > r.remainingBytes()) throw new DecodeError('TRUNCATED');
  const shapes: Vertex[][] = [];
  for (let i = 0; i < ns; i++) {
    const nv = r.readU8();
    if (nv * 2 > r.remainingBytes()) throw new DecodeError('TRUNCATED');
    const shape: Vertex[] = [];
    for (let k = 0; k < nv; k++) {
      const x = r.readU8();
      const y = r.readU8();
      shape.push([x >= 128 ? x - 256 : x, y >= 128 ? y - 256 : y]);
    }
    shapes.push(shape);
  }
  return {
    type: 'Welcome',
    version,
    role,
    slot,
    token,
    tick,
    surface,
    tickRate,
    snapshotRate,
    maxPlayers,
    options,
    constants,
    shapes,
  };
}

/** Write a Welcome after its type byte; INVALID for what `readWelcome` would refuse. */
export function writeWelcome(w: BitWriter, m: Welcome): void {
  if (m.role === 'player') requireSlot(m.slot);
  else if (m.slot !== C.SPECTATOR_SLOT || !isZero(m.token)) throw invalid('BAD_VALUE');
  if (!Number.isInteger(m.maxPlayers) || m.maxPlayers < 1 || m.maxPlayers > C.MAX_PLAYERS_PER_MATCH) {
    throw invalid('BAD_VALUE');
  }
  if (!Number.isInteger(m.options) || (m.options & ~C.OPTIONS_MASK) !== 0 || m.options < 0) {
    throw invalid('RESERVED_BITS');
  }
  if (m.constants.length > 255 || m.shapes.length > 255) throw invalid('BAD_COUNT');
  w.writeU16(m.version);
  w.writeU8(ROLES.indexOf(m.role));
  w.writeU8(m.slot);
  writeToken(w, m.token);
  w.writeU32(m.tick);
  w.writeU8(SURFACES.indexOf(m.surface));
  w.writeU16(m.tickRate);
  w.writeU16(m.snapshotRate);
  w.writeU8(m.maxPlayers);
  w.writeU8(m.options);
  w.writeU8(m.constants.length);
  for (const c of m.constants) {
    if (!Number.isFinite(c)) throw invalid('BAD_VALUE');
    w.writeF64(c);
  }
  w.writeU8(m.shapes.length);
  for (const shape of m.shapes) {
    if (shape.length > 255) throw invalid('BAD_COUNT');
    w.writeU8(shape.length);
    for (const [x, y] of shape) {
      w.writeSigned(x, 8);
      w.writeSigned(y, 8);
    }
  }
}
