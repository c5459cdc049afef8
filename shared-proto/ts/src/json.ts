// The JSON form of messages (SPEC §9) used by the golden vectors. Messages already use the JSON
// field names; only `token` and a MatchLog's `key`s (bytes ↔ hex) and `hash`es (bigint ↔ 16 hex digits) change.

import type { ClientMsg, ServerMsg } from './messages';

export type Json = null | boolean | number | string | Json[] | { [key: string]: Json };

export function toHex(bytes: Uint8Array): string {
  let s = '';
  for (const b of bytes) s += b.toString(16).padStart(2, '0');
  return s;
}

export function fromHex(hex: string): Uint8Array {
  if (hex.length % 2 !== 0 || !/^[0-9a-fA-F]*$/.test(hex)) throw new Error(`bad hex: ${hex}`);
  const out = new Uint8Array(hex.length / 2);
  for (let i = 0; i < out.length; i++) out[i] = parseInt(hex.slice(2 * i, 2 * i + 2), 16);
  return out;
}

/** A message as plain JSON data (a deep copy). */
export function messageToJson(m: ClientMsg | ServerMsg): Json {
  const copy = JSON.parse(
    JSON.stringify(m, (_key, value: unknown) => {
      if (value instanceof Uint8Array) return toHex(value);
      if (typeof value === 'bigint') return value.toString(16).padStart(16, '0');
      return value;
    }),
  ) as Json;
  return copy;
}

function isObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

function revive(v: unknown): Record<string, unknown> {
  if (!isObject(v) || typeof v['type'] !== 'string') throw new Error('not a message object');
  const out: Record<string, unknown> = { ...v };
  if (typeof out['token'] === 'string') out['token'] = fromHex(out['token']);
  if (out['type'] === 'MatchLog') {
    const keys = out['keys'];
    const hashes = out['hashes'];
    if (Array.isArray(keys)) {
      out['keys'] = keys.map((k: unknown) => (isObject(k) && typeof k['key'] === 'string' ? { ...k, key: fromHex(k['key']) } : k));
    }
    if (Array.isArray(hashes)) {
      out['hashes'] = hashes.map((h: unknown) => (isObject(h) && typeof h['hash'] === 'string' ? { ...h, hash: BigInt(`0x${h['hash']}`) } : h));
    }
  }
  if (out['type'] === 'Snapshot') {
    const h = out['hash'];
    out['hash'] = typeof h === 'string' ? BigInt(`0x${h}`) : null;
  }
  return out;
}

const CLIENT_TYPES = ['Join', 'Input', 'Ack', 'Ping'];
const SERVER_TYPES = ['Welcome', 'Snapshot', 'Events', 'Pong', 'Error', 'Kick', 'Roster', 'MatchLog'];

/**
 * The client message of a JSON form. Only the shape of the envelope is checked here: the
 * encoder validates every field (a missing or mistyped one is an EncodeError INVALID).
 */
export function clientMsgFromJson(v: unknown): ClientMsg {
  const m = revive(v);
  if (!CLIENT_TYPES.includes(String(m['type']))) throw new Error(`not a client message: ${String(m['type'])}`);
  return m as unknown as ClientMsg;
}

/** The server message of a JSON form (see clientMsgFromJson). */
export function serverMsgFromJson(v: unknown): ServerMsg {
  const m = revive(v);
  if (!SERVER_TYPES.includes(String(m['type']))) throw new Error(`not a server message: ${String(m['type'])}`);
  return m as unknown as ServerMsg;
}
