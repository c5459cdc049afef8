// Replays shared-proto/vectors/proto.json byte for byte (the Rust suite replays the same file).

import { describe, expect, it } from 'vitest';
import vectors from '../../vectors/proto.json';
import { clientMsgBytes, decodeClientMsg, decodeServerMsg, serverMsgBytes } from './codec';
import { DECODE_ERROR_KINDS, DecodeError, isDecodeErrorKind } from './errors';
import { clientMsgFromJson, fromHex, messageToJson, serverMsgFromJson, toHex } from './json';
import type { Json } from './json';

interface Case {
  readonly name: string;
  readonly direction: 'client' | 'server';
  readonly hex: string;
  readonly message?: Json;
  readonly error?: string;
}

const cases: readonly Case[] = (vectors as { cases: readonly unknown[] }).cases.map((c) => c as Case);

function decode(direction: Case['direction'], bytes: Uint8Array): Json {
  return messageToJson(direction === 'client' ? decodeClientMsg(bytes) : decodeServerMsg(bytes));
}

/** The kind of the DecodeError that decoding throws, or 'OK'; anything else thrown fails. */
function decodeOutcome(direction: Case['direction'], bytes: Uint8Array): string {
  try {
    decode(direction, bytes);
    return 'OK';
  } catch (e: unknown) {
    if (e instanceof DecodeError) return e.kind;
    throw e;
  }
}

describe('golden vectors', () => {
  it('has every message type and every error', () => {
    expect(cases.length).toBeGreaterThan(100);
    const types = new Set(cases.flatMap((c) => (c.message === undefined ? [] : [String((c.message as { type: string }).type)])));
    expect(types.size).toBe(12);
    for (const kind of DECODE_ERROR_KINDS) {
      expect(cases.some((c) => c.error === kind), kind).toBe(true);
    }
  });

  for (const c of cases) {
    it(c.name, () => {
      const bytes = fromHex(c.hex);
      if (c.error !== undefined) {
        expect(isDecodeErrorKind(c.error)).toBe(true);
        expect(decodeOutcome(c.direction, bytes)).toBe(c.error);
        return;
      }
      expect(decode(c.direction, bytes)).toEqual(c.message);
      const encoded =
        c.direction === 'client' ? clientMsgBytes(clientMsgFromJson(c.message)) : serverMsgBytes(serverMsgFromJson(c.message));
      expect(toHex(encoded)).toBe(c.hex);
      // Every strict prefix is truncated; any extra byte is trailing.
      for (let n = 0; n < bytes.length; n++) {
        expect(decodeOutcome(c.direction, bytes.subarray(0, n)), `${c.name}[..${n}]`).toBe('TRUNCATED');
      }
      for (const extra of [0, 1, 0xff]) {
        const longer = new Uint8Array(bytes.length + 1);
        longer.set(bytes);
        longer[bytes.length] = extra;
        expect(decodeOutcome(c.direction, longer)).toBe('TRAILING_BYTES');
      }
    });
  }
});
