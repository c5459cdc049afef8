// Encode and decode (mirror of shared-proto/rust/src/msg.rs, welcome.rs, events.rs, snapshot.rs and
// motion.rs). Decoders check fields in wire order and throw a DecodeError for the first defect
// (SPEC §9), exactly as the Rust codec does; encoders reject every value the decoder would reject
// (EncodeError INVALID naming it).

import { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError, EncodeError, invalid } from './errors';
import type {
  BodyMotion,
  BulletRecord,
  ClientMsg,
  GameEvent,
  PlayerRecord,
  RockRecord,
  RosterEntry,
  ServerMsg,
  ShipRecord,
  Snapshot,
  SnapshotHeader,
  Vertex,
  Welcome,
} from './messages';
import { ENTITY_KINDS, ROCK_SIZES, ROLES, SURFACES } from './messages';
import { encodeUtf8, decodeUtf8 } from './utf8';

// ---------------------------------------------------------------------------------------------
// Names (SPEC §3)

/** Whether a code point may not appear in a name. */
export function isForbiddenNameCodePoint(cp: number): boolean {
  return (
    cp <= 0x1f ||
    (cp >= 0x7f && cp <= 0x9f) ||
    cp === 0xad ||
    (cp >= 0x200b && cp <= 0x200f) ||
    (cp >= 0x2028 && cp <= 0x202e) ||
    (cp >= 0x2060 && cp <= 0x206f) ||
    cp === 0xfeff ||
    (cp >= 0xfff9 && cp <= 0xfffb)
  );
}

/** The name rules: null when `name` is valid, else the error. */
export function nameDefect(name: string): 'BAD_NAME' | 'BAD_UTF8' | null {
  const bytes = encodeUtf8(name);
  if (bytes === null) return 'BAD_UTF8';
  if (bytes.length === 0 || bytes.length > C.MAX_NAME_BYTES) return 'BAD_NAME';
  if (name.startsWith(' ') || name.endsWith(' ')) return 'BAD_NAME';
  for (const ch of name) {
    if (isForbiddenNameCodePoint(ch.codePointAt(0) ?? 0)) return 'BAD_NAME';
  }
  return null;
}

function readName(r: BitReader): string {
  const len = r.readU8();
  if (len === 0 || len > C.MAX_NAME_BYTES) throw new DecodeError('BAD_NAME');
  const name = decodeUtf8(r.readBytes(len));
  if (name === null) throw new DecodeError('BAD_UTF8');
  if (nameDefect(name) !== null) throw new DecodeError('BAD_NAME');
  return name;
}

function writeName(w: BitWriter, name: string): void {
  const d = nameDefect(name);
  if (d !== null) throw invalid(d);
  w.writeStr(name);
}

// ---------------------------------------------------------------------------------------------
// Helpers

function isSlot(v: number): boolean {
  return Number.isInteger(v) && v >= 0 && v < C.MAX_PLAYERS_PER_MATCH;
}

function checkSlot(v: number): number {
  if (!isSlot(v)) throw new DecodeError('BAD_VALUE');
  return v;
}

function requireSlot(v: number): void {
  if (!isSlot(v)) throw invalid('BAD_VALUE');
}

function encodeLimited(out: Uint8Array, max: number, write: (w: BitWriter) => void): number {
  const big = out.length >= max;
  const w = new BitWriter(out, max);
  try {
    write(w);
  } catch (e: unknown) {
    if (e instanceof EncodeError && e.kind === 'BUFFER_TOO_SMALL' && big) {
      throw new EncodeError('TOO_LARGE');
    }
    throw e;
  }
  return w.byteLength();
}

function readToken(r: BitReader): Uint8Array {
  return r.readBytes(C.TOKEN_BYTES).slice();
}

function writeToken(w: BitWriter, token: Uint8Array): void {
  if (token.length !== C.TOKEN_BYTES) throw invalid('BAD_VALUE');
  w.writeBytes(token);
}

function isZero(bytes: Uint8Array): boolean {
  return bytes.every((b) => b === 0);
}

function roleOf(v: number): (typeof ROLES)[number] {
  const role = ROLES[v];
  if (role === undefined) throw new DecodeError('BAD_VALUE');
  return role;
}

// ---------------------------------------------------------------------------------------------
// Client messages

/** Decode one client → server message; throws DecodeError only. */
export function decodeClientMsg(bytes: Uint8Array): ClientMsg {
  if (bytes.length > C.MAX_CLIENT_MESSAGE_BYTES) throw new DecodeError('OVERSIZE');
  const r = new BitReader(bytes);
  let m: ClientMsg;
  switch (r.readU8()) {
    case C.MSG_JOIN: {
      const version = r.readU16();
      if (version !== C.PROTOCOL_VERSION) throw new DecodeError('VERSION_MISMATCH');
      const role = roleOf(r.readU8());
      const token = readToken(r);
      const name = readName(r);
      m = { type: 'Join', version, role, token, name };
      break;
    }
    case C.MSG_INPUT: {
      const seq = r.readU32();
      const tick = r.readU32();
      const count = r.readU8();
      if (count === 0 || count > C.MAX_INPUTS_PER_MESSAGE) throw new DecodeError('BAD_COUNT');
      if (tick + 1 < count) throw new DecodeError('BAD_VALUE');
      const buttons = Array.from(r.readBytes(count));
      if (buttons.some((b) => (b & ~C.BUTTONS_MASK) !== 0)) throw new DecodeError('RESERVED_BITS');
      m = { type: 'Input', seq, tick, buttons };
      break;
    }
    case C.MSG_ACK:
      m = { type: 'Ack', tick: r.readU32() };
      break;
    case C.MSG_PING:
      m = { type: 'Ping', nonce: r.readU32() };
      break;
    default:
      throw new DecodeError('UNKNOWN_TYPE');
  }
  r.finishBytes();
  return m;
}

/** Encode into `out` (1024 bytes always suffice); returns the length. Throws EncodeError. */
export function encodeClientMsg(m: ClientMsg, out: Uint8Array): number {
  return encodeLimited(out, C.MAX_CLIENT_MESSAGE_BYTES, (w) => {
    switch (m.type) {
      case 'Join':
        w.writeU8(C.MSG_JOIN);
        w.writeU16(m.version);
        w.writeU8(ROLES.indexOf(m.role));
        writeToken(w, m.token);
        writeName(w, m.name);
        return;
      case 'Input': {
        const n = m.buttons.length;
        if (n === 0 || n > C.MAX_INPUTS_PER_MESSAGE) throw invalid('BAD_COUNT');
        if (m.tick + 1 < n) throw invalid('BAD_VALUE');
        for (const b of m.buttons) {
          if (!Number.isInteger(b) || b < 0 || b > 255) throw invalid('BAD_VALUE');
          if ((b & ~C.BUTTONS_MASK) !== 0) throw invalid('RESERVED_BITS');
        }
        w.writeU8(C.MSG_INPUT);
        w.writeU32(m.seq);
        w.writeU32(m.tick);
        w.writeU8(n);
        for (const b of m.buttons) w.writeU8(b);
        return;
      }
      case 'Ack':
        w.writeU8(C.MSG_ACK);
        w.writeU32(m.tick);
        return;
      case 'Ping':
        w.writeU8(C.MSG_PING);
        w.writeU32(m.nonce);
        return;
    }
  });
}

/** encodeClientMsg into a new array of the exact length. */
export function clientMsgBytes(m: ClientMsg): Uint8Array {
  const buf = new Uint8Array(C.MAX_CLIENT_MESSAGE_BYTES);
  return buf.slice(0, encodeClientMsg(m, buf));
}

// ---------------------------------------------------------------------------------------------
// Welcome, events, roster

function readWelcome(r: BitReader): Welcome {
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

function writeWelcome(w: BitWriter, m: Welcome): void {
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

function readEvent(r: BitReader): GameEvent {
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

function writeEvent(w: BitWriter, e: GameEvent): void {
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
const MIN_EVENT_BYTES = 3;
/** The smallest roster entry: slot, connected, a 1-byte name. */
const MIN_ROSTER_ENTRY_BYTES = 4;

// ---------------------------------------------------------------------------------------------
// Snapshots (SPEC §4.3)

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

function readSnapshot(r: BitReader): Snapshot {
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

function writeSnapshot(w: BitWriter, s: Snapshot): void {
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

// ---------------------------------------------------------------------------------------------
// Server messages

/** Decode one server → client message; throws DecodeError only. */
export function decodeServerMsg(bytes: Uint8Array): ServerMsg {
  if (bytes.length > C.MAX_SERVER_MESSAGE_BYTES) throw new DecodeError('OVERSIZE');
  const r = new BitReader(bytes);
  let m: ServerMsg;
  switch (r.readU8()) {
    case C.MSG_WELCOME:
      m = readWelcome(r);
      break;
    case C.MSG_SNAPSHOT:
      // Ends in a bit stream: readSnapshot applies the padding rule itself.
      return readSnapshot(r);
    case C.MSG_EVENTS: {
      const tick = r.readU32();
      const count = r.readU16();
      if (count * MIN_EVENT_BYTES > r.remainingBytes()) throw new DecodeError('TRUNCATED');
      const events: GameEvent[] = [];
      for (let i = 0; i < count; i++) events.push(readEvent(r));
      m = { type: 'Events', tick, events };
      break;
    }
    case C.MSG_PONG: {
      const nonce = r.readU32();
      m = { type: 'Pong', nonce, tick: r.readU32() };
      break;
    }
    case C.MSG_ERROR: {
      const code = r.readU16();
      m = { type: 'Error', code, text: r.readStr() };
      break;
    }
    case C.MSG_KICK: {
      const code = r.readU16();
      m = { type: 'Kick', code, text: r.readStr() };
      break;
    }
    case C.MSG_ROSTER: {
      const spectators = r.readU16();
      if (spectators > C.MAX_SPECTATORS_PER_MATCH) throw new DecodeError('BAD_COUNT');
      const count = r.readU8();
      if (count > C.MAX_PLAYERS_PER_MATCH) throw new DecodeError('BAD_COUNT');
      if (count * MIN_ROSTER_ENTRY_BYTES > r.remainingBytes()) throw new DecodeError('TRUNCATED');
      const players: RosterEntry[] = [];
      let prev = -1;
      for (let i = 0; i < count; i++) {
        const slot = checkSlot(r.readU8());
        if (slot <= prev) throw new DecodeError('BAD_ORDER');
        prev = slot;
        const connected = r.readBool();
        players.push({ slot, connected, name: readName(r) });
      }
      m = { type: 'Roster', spectators, players };
      break;
    }
    default:
      throw new DecodeError('UNKNOWN_TYPE');
  }
  r.finishBytes();
  return m;
}

/** Encode into `out` (1200 bytes always suffice for a sendable message); returns the length. */
export function encodeServerMsg(m: ServerMsg, out: Uint8Array): number {
  return encodeLimited(out, C.MAX_SERVER_MESSAGE_BYTES, (w) => {
    switch (m.type) {
      case 'Welcome':
        w.writeU8(C.MSG_WELCOME);
        writeWelcome(w, m);
        return;
      case 'Snapshot':
        w.writeU8(C.MSG_SNAPSHOT);
        writeSnapshot(w, m);
        return;
      case 'Events':
        if (m.events.length > 0xffff) throw invalid('BAD_COUNT');
        w.writeU8(C.MSG_EVENTS);
        w.writeU32(m.tick);
        w.writeU16(m.events.length);
        for (const e of m.events) writeEvent(w, e);
        return;
      case 'Pong':
        w.writeU8(C.MSG_PONG);
        w.writeU32(m.nonce);
        w.writeU32(m.tick);
        return;
      case 'Error':
      case 'Kick':
        w.writeU8(m.type === 'Error' ? C.MSG_ERROR : C.MSG_KICK);
        w.writeU16(m.code);
        w.writeStr(m.text);
        return;
      case 'Roster': {
        if (m.spectators > C.MAX_SPECTATORS_PER_MATCH || m.players.length > C.MAX_PLAYERS_PER_MATCH) {
          throw invalid('BAD_COUNT');
        }
        w.writeU8(C.MSG_ROSTER);
        w.writeU16(m.spectators);
        w.writeU8(m.players.length);
        let prev = -1;
        for (const p of m.players) {
          requireSlot(p.slot);
          if (p.slot <= prev) throw invalid('BAD_ORDER');
          prev = p.slot;
          w.writeU8(p.slot);
          w.writeBool(p.connected);
          writeName(w, p.name);
        }
        return;
      }
    }
  });
}

/** encodeServerMsg into a new array of the exact length. */
export function serverMsgBytes(m: ServerMsg): Uint8Array {
  const buf = new Uint8Array(C.MAX_SERVER_MESSAGE_BYTES);
  return buf.slice(0, encodeServerMsg(m, buf));
}
