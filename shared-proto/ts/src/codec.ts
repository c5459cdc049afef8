// Encode and decode (mirror of shared-proto/rust/src/msg.rs, welcome.rs, events.rs, snapshot.rs and
// motion.rs). Decoders check fields in wire order and throw a DecodeError for the first defect
// (SPEC §9), exactly as the Rust codec does; encoders reject every value the decoder would reject
// (EncodeError INVALID naming it).
//
// This file holds the two entry points per direction and the small messages; the others are
// fields.ts (names, slots, tokens), welcome.ts, events.ts, snapshot.ts and matchlog.ts.

import { BitReader } from './bits';
import * as C from './consts.generated';
import { DecodeError, invalid } from './errors';
import {
  checkSlot,
  encodeLimited,
  readName,
  readToken,
  requireSlot,
  roleOf,
  writeName,
  writeToken,
} from './fields';
import { MIN_EVENT_BYTES, readEvent, writeEvent } from './events';
import type { ClientMsg, GameEvent, RosterEntry, ServerMsg } from './messages';
import { ROLES } from './messages';
import { readMatchLog, writeMatchLog } from './matchlog';
import { readSnapshot, writeSnapshot } from './snapshot';
import { readWelcome, writeWelcome } from './welcome';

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

/** The smallest roster entry: slot, connected, a 1-byte name. */
const MIN_ROSTER_ENTRY_BYTES = 4;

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
    case C.MSG_MATCH_LOG:
      m = readMatchLog(r);
      break;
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
      case 'MatchLog':
        w.writeU8(C.MSG_MATCH_LOG);
        writeMatchLog(w, m);
        return;
    }
  });
}

/** encodeServerMsg into a new array of the exact length. */
export function serverMsgBytes(m: ServerMsg): Uint8Array {
  const buf = new Uint8Array(C.MAX_SERVER_MESSAGE_BYTES);
  return buf.slice(0, encodeServerMsg(m, buf));
}
