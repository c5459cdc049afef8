// Game events (SPEC §4.5), the round events with their statistics among them: one tagged record each, read and written after the Events header
// (codec.ts), with the smallest size the header's count is checked against.

import { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError, invalid } from './errors';
import { checkSlot, requireSlot } from './fields';
import type { GameEvent, RoundStats } from './messages';
import { ENTITY_KINDS, ROUND_END_REASONS } from './messages';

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
    case C.EVENT_ROUND_STARTED:
      return { kind: 'roundStarted', round: r.readU16() };
    case C.EVENT_ROUND_ENDED: {
      const round = r.readU16();
      const reason = ROUND_END_REASONS[r.readU8()];
      if (reason === undefined) throw new DecodeError('BAD_VALUE');
      const winner = r.readU8();
      if (winner !== C.ROUND_NO_WINNER) checkSlot(winner);
      return { kind: 'roundEnded', round, reason, winner, nextInTicks: r.readU16() };
    }
    case C.EVENT_STANDING: {
      const round = r.readU16();
      const rank = r.readU8();
      if (rank === 0) throw new DecodeError('BAD_VALUE');
      const slot = checkSlot(r.readU8());
      return { kind: 'standing', round, rank, slot, stats: readStats(r) };
    }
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
    case 'roundStarted':
      w.writeU8(C.EVENT_ROUND_STARTED);
      w.writeU16(e.round);
      return;
    case 'roundEnded': {
      const reason = ROUND_END_REASONS.indexOf(e.reason);
      if (reason < 0) throw invalid('BAD_VALUE');
      if (e.winner !== C.ROUND_NO_WINNER) requireSlot(e.winner);
      w.writeU8(C.EVENT_ROUND_ENDED);
      w.writeU16(e.round);
      w.writeU8(reason);
      w.writeU8(e.winner);
      w.writeU16(e.nextInTicks);
      return;
    }
    case 'standing':
      requireSlot(e.slot);
      if (e.rank === 0) throw invalid('BAD_VALUE');
      w.writeU8(C.EVENT_STANDING);
      w.writeU16(e.round);
      w.writeU8(e.rank);
      w.writeU8(e.slot);
      writeStats(w, e.stats);
      return;
  }
}

function readStats(r: BitReader): RoundStats {
  const v: number[] = [];
  for (let i = 0; i < 11; i++) v.push(r.readU32());
  const [score, large, medium, small, kills, deaths, shots, hits, ticksAlive, crossings, mirrored] = v as [
    number, number, number, number, number, number, number, number, number, number, number,
  ];
  return {
    score,
    rocks: [large, medium, small],
    kills,
    deaths,
    shots,
    hits,
    ticksAlive,
    crossings,
    mirroredCrossings: mirrored,
  };
}

function writeStats(w: BitWriter, s: RoundStats): void {
  if (!Array.isArray(s.rocks) || s.rocks.length !== 3) throw invalid('BAD_VALUE');
  for (const x of [s.score, ...s.rocks, s.kills, s.deaths, s.shots, s.hits, s.ticksAlive, s.crossings, s.mirroredCrossings]) {
    w.writeU32(x);
  }
}

/** The smallest event (Death, Wave): kind + 2 bytes. */
export const MIN_EVENT_BYTES = 3;
