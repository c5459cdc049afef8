// kappa-proto: the Kappa Arcade wire protocol (version: PROTOCOL_VERSION) (shared-proto/SPEC.md) for the browser client.
//
// Layout (mirror of the Rust crate shared-proto/rust):
// - consts.generated.ts: every protocol constant (generated from consts.rs; do not edit).
// - bits.ts: BitReader/BitWriter (SPEC §7) and every byte field.
// - messages.ts: the named byte fields (names by generated code: ROLES, SURFACES, …) and the
//   ClientMsg / ServerMsg discriminated unions (SPEC §3–4).
// - codec.ts: decode (throws DecodeError only) and encode into a caller's Uint8Array, per direction;
//   its parts: fields.ts (names, slots, tokens), welcome.ts, events.ts, snapshot.ts (SPEC §4.3),
//   matchlog.ts (the spectators' MatchLog, SPEC §4.6).
// - quant.ts: quantization of poses and velocities (SPEC §6).
// - crc.ts: the table CRC (SPEC §6.4).
// - json.ts: the JSON form used by the golden vectors (SPEC §9).

export * from './consts.generated';
export * from './bits';
export * from './errors';
export * from './messages';
export * from './codec';
export { isForbiddenNameCodePoint, nameDefect } from './fields';
export { isKeyframe, writeCanonicalTable } from './snapshot';
export * from './quant';
export * from './crc';
export * from './json';
