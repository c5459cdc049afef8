// The fields several messages share: player names and their rules (SPEC §3), slots, rejoin
// tokens, roles, and the size limit every encoder runs under. Readers throw DecodeError, writers
// EncodeError INVALID; codec.ts, welcome.ts, events.ts and snapshot.ts use them.

import { BitReader, BitWriter } from './bits';
import * as C from './consts.generated';
import { DecodeError, EncodeError, invalid } from './errors';
import { ROLES } from './messages';
import { encodeUtf8, decodeUtf8 } from './utf8';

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

/** Read a length-prefixed name and check it against the name rules. */
export function readName(r: BitReader): string {
  const len = r.readU8();
  if (len === 0 || len > C.MAX_NAME_BYTES) throw new DecodeError('BAD_NAME');
  const name = decodeUtf8(r.readBytes(len));
  if (name === null) throw new DecodeError('BAD_UTF8');
  if (nameDefect(name) !== null) throw new DecodeError('BAD_NAME');
  return name;
}

/** Write a length-prefixed name; INVALID if it breaks the name rules. */
export function writeName(w: BitWriter, name: string): void {
  const d = nameDefect(name);
  if (d !== null) throw invalid(d);
  w.writeStr(name);
}

// ---- Slots, tokens, roles, the size limit

/** Whether `v` is a player slot (0..MAX_PLAYERS_PER_MATCH−1). */
export function isSlot(v: number): boolean {
  return Number.isInteger(v) && v >= 0 && v < C.MAX_PLAYERS_PER_MATCH;
}

/** `v` if it is a slot, else DecodeError BAD_VALUE. */
export function checkSlot(v: number): number {
  if (!isSlot(v)) throw new DecodeError('BAD_VALUE');
  return v;
}

/** EncodeError INVALID BAD_VALUE unless `v` is a slot. */
export function requireSlot(v: number): void {
  if (!isSlot(v)) throw invalid('BAD_VALUE');
}

/**
 * Run `write` into `out`, bounded by `max` bytes; returns the length written. Running out of a
 * buffer of at least `max` bytes is TOO_LARGE (the message is too big), of a smaller one
 * BUFFER_TOO_SMALL.
 */
export function encodeLimited(out: Uint8Array, max: number, write: (w: BitWriter) => void): number {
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

/** Read a rejoin token (a copy, not a view of the input). */
export function readToken(r: BitReader): Uint8Array {
  return r.readBytes(C.TOKEN_BYTES).slice();
}

/** Write a rejoin token; INVALID unless it is TOKEN_BYTES long. */
export function writeToken(w: BitWriter, token: Uint8Array): void {
  if (token.length !== C.TOKEN_BYTES) throw invalid('BAD_VALUE');
  w.writeBytes(token);
}

/** Whether every byte is 0 (the token of a new player or a spectator). */
export function isZero(bytes: Uint8Array): boolean {
  return bytes.every((b) => b === 0);
}

/** The role of a `role` byte, else DecodeError BAD_VALUE. */
export function roleOf(v: number): (typeof ROLES)[number] {
  const role = ROLES[v];
  if (role === undefined) throw new DecodeError('BAD_VALUE');
  return role;
}
