// Snapshots (SPEC §4.3, mirror of shared-proto/rust/src/snapshot.rs): the header,
// the five sections (ships, rocks, bullets, removed ids, players) as one bit stream, motion in
// absolute or residual mode, and the canonical table encoding the table CRC runs over (§6.4).

import { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError, invalid } from './errors';
import { requireSlot } from './fields';
import type {
  BodyMotion,
  BulletRecord,
  PlayerRecord,
  RockRecord,
  ShipRecord,
  Snapshot,
  SnapshotHeader,
} from './messages';
import { ROCK_SIZES } from './messages';

const U32_MAX = 0xffff_ffff;
const Q2 = 2 * C.Q;

/** The previous id (or slot) of a section, −1 at its start. */
interface Prev {
  v: number;
}

function readId(r: BitReader, prev: Prev): number {
  const id = prev.v + 1 + r.readUe();
  if (id > U32_MAX) throw new DecodeError('BAD_VALUE');
  prev.v = id;
  return id;
}

function writeId(w: BitWriter, id: number, prev: Prev): void {
  if (!Number.isInteger(id) || id < 0 || id > U32_MAX) throw invalid('BAD_VALUE');
  if (id <= prev.v) throw invalid('BAD_ORDER');
  w.writeUe(id - prev.v - 1);
  prev.v = id;
}

function readU32Ue(r: BitReader): number {
  const v = r.readUe();
  if (v > U32_MAX) throw new DecodeError('BAD_VALUE');
  return v;
}

function writeU32Ue(w: BitWriter, v: number): void {
  if (!Number.isInteger(v) || v < 0 || v > U32_MAX) throw invalid('BAD_VALUE');
  w.writeUe(v);
}

function readQ(r: BitReader): number {
  const v = r.readSigned(C.POSITION_BITS);
  if (v < -C.Q) throw new DecodeError('BAD_VALUE');
  return v;
}

function writeQ(w: BitWriter, v: number): void {
  if (!Number.isInteger(v) || Math.abs(v) > C.Q) throw invalid('BAD_VALUE');
  w.writeSigned(v, C.POSITION_BITS);
}

function readBoundedSe(r: BitReader, lo: number, hi: number): number {
  const v = r.readSe();
  if (v < lo || v > hi) throw new DecodeError('BAD_VALUE');
  return v;
}

function writeBoundedSe(w: BitWriter, v: number, lo: number, hi: number): void {
  if (!Number.isInteger(v) || v < lo || v > hi) throw invalid('BAD_VALUE');
  w.writeSe(v);
}

function readMode(r: BitReader, keyframe: boolean): boolean {
  const residual = r.readBit();
  if (residual && keyframe) throw new DecodeError('BAD_VALUE');
  return residual;
}

function readPoseAbs(r: BitReader): { qx: number; qy: number; h: number; parity: number } {
  const qx = readQ(r);
  const qy = readQ(r);
  const h = r.readBits(C.HEADING_BITS);
  const parity = r.readBits(C.PARITY_BITS);
  return { qx, qy, h, parity };
}

function readPoseRes(r: BitReader): { dqx: number; dqy: number; dh: number; parity: number } {
  const dqx = readBoundedSe(r, -Q2, Q2);
  const dqy = readBoundedSe(r, -Q2, Q2);
  const dh = readBoundedSe(r, C.MIN_HEADING_RESIDUAL, C.MAX_HEADING_RESIDUAL);
  const parity = r.readBits(C.PARITY_BITS);
  return { dqx, dqy, dh, parity };
}

function writePose(w: BitWriter, m: ShipRecord | BodyMotion): void {
  if (m.parity !== 0 && m.parity !== 1) throw invalid('BAD_VALUE');
  if (m.mode === 'absolute') {
    if (!Number.isInteger(m.h) || m.h < 0 || m.h >= C.HEADING_STEPS) throw invalid('BAD_VALUE');
    writeQ(w, m.qx);
    writeQ(w, m.qy);
    w.writeBits(m.h, C.HEADING_BITS);
  } else {
    writeBoundedSe(w, m.dqx, -Q2, Q2);
    writeBoundedSe(w, m.dqy, -Q2, Q2);
    writeBoundedSe(w, m.dh, C.MIN_HEADING_RESIDUAL, C.MAX_HEADING_RESIDUAL);
  }
  w.writeBits(m.parity, C.PARITY_BITS);
}

function readBody(r: BitReader, residual: boolean): BodyMotion {
  if (residual) {
    const p = readPoseRes(r);
    const dspeed = readBoundedSe(r, -C.MAX_SPEED_RESIDUAL, C.MAX_SPEED_RESIDUAL);
    return { mode: 'residual', ...p, dspeed };
  }
  const p = readPoseAbs(r);
  return { mode: 'absolute', ...p, speed: r.readBits(C.SPEED_BITS) };
}

function writeBody(w: BitWriter, m: BodyMotion): void {
  writePose(w, m);
  if (m.mode === 'absolute') {
    w.writeUint(m.speed, C.SPEED_BITS);
  } else {
    writeBoundedSe(w, m.dspeed, -C.MAX_SPEED_RESIDUAL, C.MAX_SPEED_RESIDUAL);
  }
}

function readShip(r: BitReader, prev: Prev, keyframe: boolean): ShipRecord {
  const id = readId(r, prev);
  const residual = readMode(r, keyframe);
  const slot = r.readBits(C.SLOT_BITS);
  const flags = r.readBits(C.SHIP_FLAGS_BITS);
  if ((flags & ~C.SHIP_FLAGS_MASK) !== 0) throw new DecodeError('RESERVED_BITS');
  const buttons = r.readBits(C.BUTTONS_BITS);
  const age = readU32Ue(r);
  const head = { id, slot, flags, buttons, age };
  if (residual) {
    const p = readPoseRes(r);
    const v = C.MAX_SHIP_VELOCITY_RESIDUAL;
    const dux = readBoundedSe(r, -v, v);
    const duy = readBoundedSe(r, -v, v);
    return { ...head, mode: 'residual', ...p, dux, duy };
  }
  const p = readPoseAbs(r);
  const ux = r.readSigned(C.SHIP_VELOCITY_BITS);
  const uy = r.readSigned(C.SHIP_VELOCITY_BITS);
  return { ...head, mode: 'absolute', ...p, ux, uy };
}

function writeShip(w: BitWriter, s: ShipRecord, prev: Prev, keyframe: boolean): void {
  requireSlot(s.slot);
  if (!Number.isInteger(s.buttons) || s.buttons < 0 || s.buttons > 15) throw invalid('BAD_VALUE');
  if (!Number.isInteger(s.flags) || s.flags < 0 || (s.flags & ~C.SHIP_FLAGS_MASK) !== 0) {
    throw invalid('RESERVED_BITS');
  }
  writeId(w, s.id, prev);
  if (s.mode === 'residual' && keyframe) throw invalid('BAD_VALUE');
  w.writeBit(s.mode === 'residual');
  w.writeBits(s.slot, C.SLOT_BITS);
  w.writeBits(s.flags, C.SHIP_FLAGS_BITS);
  w.writeBits(s.buttons, C.BUTTONS_BITS);
  writeU32Ue(w, s.age);
  writePose(w, s);
  if (s.mode === 'absolute') {
    w.writeSigned(s.ux, C.SHIP_VELOCITY_BITS);
    w.writeSigned(s.uy, C.SHIP_VELOCITY_BITS);
  } else {
    const v = C.MAX_SHIP_VELOCITY_RESIDUAL;
    writeBoundedSe(w, s.dux, -v, v);
    writeBoundedSe(w, s.duy, -v, v);
  }
}

function readRock(r: BitReader, prev: Prev, keyframe: boolean): RockRecord {
  const id = readId(r, prev);
  const residual = readMode(r, keyframe);
  const size = ROCK_SIZES[r.readBits(C.SIZE_BITS)];
  if (size === undefined) throw new DecodeError('BAD_VALUE');
  const age = readU32Ue(r);
  return { id, size, age, ...readBody(r, residual) };
}

function writeRock(w: BitWriter, s: RockRecord, prev: Prev, keyframe: boolean): void {
  const size = ROCK_SIZES.indexOf(s.size);
  if (size < 0) throw invalid('BAD_VALUE');
  writeId(w, s.id, prev);
  if (s.mode === 'residual' && keyframe) throw invalid('BAD_VALUE');
  w.writeBit(s.mode === 'residual');
  w.writeBits(size, C.SIZE_BITS);
  writeU32Ue(w, s.age);
  writeBody(w, s);
}

function readBullet(r: BitReader, prev: Prev, keyframe: boolean): BulletRecord {
  const id = readId(r, prev);
  const residual = readMode(r, keyframe);
  const owner = r.readBits(C.OWNER_BITS);
  const age = readU32Ue(r);
  return { id, owner, age, ...readBody(r, residual) };
}

function writeBullet(w: BitWriter, s: BulletRecord, prev: Prev, keyframe: boolean): void {
  requireSlot(s.owner);
  writeId(w, s.id, prev);
  if (s.mode === 'residual' && keyframe) throw invalid('BAD_VALUE');
  w.writeBit(s.mode === 'residual');
  w.writeBits(s.owner, C.OWNER_BITS);
  writeU32Ue(w, s.age);
  writeBody(w, s);
}

function readPlayer(r: BitReader, prev: Prev): PlayerRecord {
  const slot = r.readBits(C.SLOT_BITS);
  if (slot <= prev.v) throw new DecodeError('BAD_ORDER');
  prev.v = slot;
  const lives = r.readBits(C.LIVES_BITS);
  const alive = r.readBit();
  const score = readU32Ue(r);
  return { slot, lives, alive, score };
}

function writePlayer(w: BitWriter, p: PlayerRecord, prev: Prev): void {
  requireSlot(p.slot);
  if (!Number.isInteger(p.lives) || p.lives < 0 || p.lives > 7) throw invalid('BAD_VALUE');
  if (p.slot <= prev.v) throw invalid('BAD_ORDER');
  prev.v = p.slot;
  w.writeBits(p.slot, C.SLOT_BITS);
  w.writeBits(p.lives, C.LIVES_BITS);
  w.writeBit(p.alive);
  writeU32Ue(w, p.score);
}

function readSection<T>(r: BitReader, limit: number | null, read: (r: BitReader, prev: Prev) => T): T[] {
  const count = r.readUe();
  if (limit !== null && count > limit) throw new DecodeError('BAD_COUNT');
  if (count > r.remainingBits()) throw new DecodeError('TRUNCATED');
  const prev: Prev = { v: -1 };
  const out: T[] = [];
  for (let i = 0; i < count; i++) out.push(read(r, prev));
  return out;
}

function writeSection<T>(
  w: BitWriter,
  items: readonly T[],
  limit: number | null,
  write: (w: BitWriter, item: T, prev: Prev) => void,
): void {
  if (limit !== null && items.length > limit) throw invalid('BAD_COUNT');
  w.writeUe(items.length);
  const prev: Prev = { v: -1 };
  for (const item of items) write(w, item, prev);
}

/** Read a Snapshot after its type byte, up to and including the bit padding. */
export function readSnapshot(r: BitReader): Snapshot {
  const tick = r.readU32();
  const baseline = r.readU32();
  const flags = r.readU8();
  if ((flags & ~C.SNAPSHOT_FLAGS_MASK) !== 0) throw new DecodeError('RESERVED_BITS');
  const part = r.readU8();
  let hash: bigint | null = null;
  if ((flags & C.SNAPSHOT_FLAG_HASH) !== 0) {
    if (part !== 0) throw new DecodeError('BAD_VALUE');
    hash = r.readU64();
  }
  const tableCrc = r.readU32();
  const inputAck = r.readU32();
  const kf = baseline === C.KEYFRAME_BASELINE;
  const max = C.MAX_PLAYERS_PER_MATCH;
  const ships = readSection(r, max, (r, p) => readShip(r, p, kf));
  const rocks = readSection(r, null, (r, p) => readRock(r, p, kf));
  const bullets = readSection(r, null, (r, p) => readBullet(r, p, kf));
  const removed = readSection(r, kf ? 0 : null, readId);
  const players = readSection(r, max, readPlayer);
  r.finishBits();
  return {
    type: 'Snapshot',
    tick,
    baseline,
    moreParts: (flags & C.SNAPSHOT_FLAG_MORE_PARTS) !== 0,
    part,
    hash,
    tableCrc,
    inputAck,
    ships,
    rocks,
    bullets,
    removed,
    players,
  };
}

/** Whether a snapshot header is a keyframe's. */
export function isKeyframe(h: SnapshotHeader): boolean {
  return h.baseline === C.KEYFRAME_BASELINE;
}

/** Write a Snapshot after its type byte; INVALID for what `readSnapshot` would refuse. */
export function writeSnapshot(w: BitWriter, s: Snapshot): void {
  if (s.hash !== null && s.part !== 0) throw invalid('BAD_VALUE');
  const kf = isKeyframe(s);
  const flags = (s.hash !== null ? C.SNAPSHOT_FLAG_HASH : 0) | (s.moreParts ? C.SNAPSHOT_FLAG_MORE_PARTS : 0);
  w.writeU32(s.tick);
  w.writeU32(s.baseline);
  w.writeU8(flags);
  w.writeU8(s.part);
  if (s.hash !== null) w.writeU64(s.hash);
  w.writeU32(s.tableCrc);
  w.writeU32(s.inputAck);
  const max = C.MAX_PLAYERS_PER_MATCH;
  writeSection(w, s.ships, max, (w, x, p) => writeShip(w, x, p, kf));
  writeSection(w, s.rocks, null, (w, x, p) => writeRock(w, x, p, kf));
  writeSection(w, s.bullets, null, (w, x, p) => writeBullet(w, x, p, kf));
  writeSection(w, s.removed, kf ? 0 : null, writeId);
  writeSection(w, s.players, max, writePlayer);
}

/** The canonical table encoding of SPEC §6.4 (sections 1–3 absolute, 4–5 empty) into `w`. */
export function writeCanonicalTable(
  w: BitWriter,
  ships: readonly ShipRecord[],
  rocks: readonly RockRecord[],
  bullets: readonly BulletRecord[],
): void {
  writeSection(w, ships, C.MAX_PLAYERS_PER_MATCH, (w, x, p) => writeShip(w, x, p, true));
  writeSection(w, rocks, null, (w, x, p) => writeRock(w, x, p, true));
  writeSection(w, bullets, null, (w, x, p) => writeBullet(w, x, p, true));
  w.writeUe(0);
  w.writeUe(0);
}
