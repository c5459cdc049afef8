// Game events (SPEC §4.5): one tagged record each, read and written after the Events header
// (codec.ts), with the smallest size the header's count is checked against.

import { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError } from './errors';
import { checkSlot, requireSlot } from './fields';
import type { GameEvent } from './messages';
import { ENTITY_KINDS } from './messages';

/** Read one event (its kind byte first). */
export function readEvent(r: BitReader): GameEvent {
  switch (r.readU8()) {
    case C.EVENT_SPAWN: {
      const id = r.readU32();
      const entityKind = ENTITY_KINDS[r.readU8()];
      if (entityKind === undefined) throw new DecodeError('BAD_VALUE');
      return { kind: 'spawn', id, entityKind };
    }
    case C.EVENT_DESTROY:
      return { kind: 'destroy', id: r.readU32() };
    case C.EVENT_SPLIT: {
      const parent = r.readU32();
      const a = r.readU32();
      const b = r.readU32();
      return { kind: 'split', parent, a, b };
    }
    case C.EVENT_DEATH: {
      const slot = checkSlot(r.readU8());
      const by = r.readU8();
      if (by !== C.DEATH_BY_ROCK) checkSlot(by);
      return { kind: 'death', slot, by };
    }
    case C.EVENT_SCORE: {
      const slot = checkSlot(r.readU8());
      return { kind: 'score', slot, score: r.readU32() };
    }
    case C.EVENT_WAVE:
      return { kind: 'wave', number: r.readU16() };
    default:
      throw new DecodeError('BAD_VALUE');
  }
}

/** Write one event (its kind byte first). */
export function writeEvent(w: BitWriter, e: GameEvent): void {
  switch (e.kind) {
    case 'spawn':
      w.writeU8(C.EVENT_SPAWN);
      w.writeU32(e.id);
      w.writeU8(ENTITY_KINDS.indexOf(e.entityKind));
      return;
    case 'destroy':
      w.writeU8(C.EVENT_DESTROY);
      w.writeU32(e.id);
      return;
    case 'split':
      w.writeU8(C.EVENT_SPLIT);
      w.writeU32(e.parent);
      w.writeU32(e.a);
      w.writeU32(e.b);
      return;
    case 'death':
      requireSlot(e.slot);
      if (e.by !== C.DEATH_BY_ROCK) requireSlot(e.by);
      w.writeU8(C.EVENT_DEATH);
      w.writeU8(e.slot);
      w.writeU8(e.by);
      return;
    case 'score':
      requireSlot(e.slot);
      w.writeU8(C.EVENT_SCORE);
      w.writeU8(e.slot);
      w.writeU32(e.score);
      return;
    case 'wave':
      w.writeU8(C.EVENT_WAVE);
      w.writeU16(e.number);
      return;
  }
}

/** The smallest event (Death, Wave): kind + 2 bytes. */
export const MIN_EVENT_BYTES = 3;
