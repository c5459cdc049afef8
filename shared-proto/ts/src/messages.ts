// The messages of SPEC §3–4 as discriminated unions (mirror of shared-proto/rust/src/msg.rs with
// fields.rs, welcome.rs, events.rs, snapshot.rs and motion.rs). Field names follow the JSON form
// of SPEC §9; only `token` (bytes) and `hash` (a u64) have richer types here than in JSON.
//
// The byte fields with named values (role, surface, rock size, entity kind, round end) take their codes from
// the generated constants (consts.rs); here each code gets its name, the JSON form's string
// (SPEC §9, as in shared-proto/rust/src/json.rs), and `byCode` turns that into the wire-order
// list the codec indexes. The client checks the surface names against its generated kernel data.

import {
  ENTITY_BULLET,
  ENTITY_ROCK,
  ENTITY_SHIP,
  ROCK_LARGE,
  ROCK_MEDIUM,
  ROCK_SMALL,
  ROLE_PLAYER,
  ROLE_SPECTATOR,
  ROUND_END_ALL_OUT,
  ROUND_END_LAST_ALIVE,
  ROUND_END_SCORE_LIMIT,
  ROUND_END_TIME_LIMIT,
  SURFACE_ELLIPTIC,
  SURFACE_GENUS2,
  SURFACE_TORUS,
} from './consts.generated';

/**
 * The names of `codes` indexed by their code: `byCode({ a: 1, b: 0 })` is `['b', 'a']`. The codes
 * must be 0..n−1 (SPEC §3–4 numbers every such field from 0), else it throws.
 */
export function byCode<N extends string>(codes: { readonly [K in N]: number }): readonly N[] {
  const names = Object.keys(codes) as N[];
  const list: N[] = [];
  for (const name of names) list[codes[name]] = name;
  if (list.length !== names.length || names.some((n) => list[codes[n]] !== n)) {
    throw new Error(`codes are not 0..${names.length - 1}: ${JSON.stringify(codes)}`);
  }
  return list;
}

/** `role` codes by name. */
export const ROLE_CODES = { player: ROLE_PLAYER, spectator: ROLE_SPECTATOR } as const;
export type Role = keyof typeof ROLE_CODES;
/** The roles in wire order (index = code). */
export const ROLES: readonly Role[] = byCode(ROLE_CODES);

/** `surface` codes by name (the names of kappa-geom's surfaces). */
export const SURFACE_CODES = { torus: SURFACE_TORUS, elliptic: SURFACE_ELLIPTIC, genus2: SURFACE_GENUS2 } as const;
export type SurfaceName = keyof typeof SURFACE_CODES;
/** The surfaces in wire order (index = code). */
export const SURFACES: readonly SurfaceName[] = byCode(SURFACE_CODES);

/** Rock `size` codes by name. */
export const ROCK_SIZE_CODES = { small: ROCK_SMALL, medium: ROCK_MEDIUM, large: ROCK_LARGE } as const;
export type RockSize = keyof typeof ROCK_SIZE_CODES;
/** The rock sizes in wire order (index = code). */
export const ROCK_SIZES: readonly RockSize[] = byCode(ROCK_SIZE_CODES);

/** `entity_kind` codes by name. */
export const ENTITY_KIND_CODES = { ship: ENTITY_SHIP, rock: ENTITY_ROCK, bullet: ENTITY_BULLET } as const;
export type EntityKind = keyof typeof ENTITY_KIND_CODES;
/** The entity kinds in wire order (index = code). */
export const ENTITY_KINDS: readonly EntityKind[] = byCode(ENTITY_KIND_CODES);

/** `RoundEnded.reason` codes by name. */
export const ROUND_END_CODES = {
  allOut: ROUND_END_ALL_OUT,
  lastAlive: ROUND_END_LAST_ALIVE,
  scoreLimit: ROUND_END_SCORE_LIMIT,
  timeLimit: ROUND_END_TIME_LIMIT,
} as const;
export type RoundEndReason = keyof typeof ROUND_END_CODES;
/** The round end reasons in wire order (index = code). */
export const ROUND_END_REASONS: readonly RoundEndReason[] = byCode(ROUND_END_CODES);

// ---- Client → server (SPEC §3)

export interface Join {
  readonly type: 'Join';
  /** Always PROTOCOL_VERSION when decoded; the encoder writes any value (for tests). */
  readonly version: number;
  readonly role: Role;
  /** 16 bytes; all zero asks for a new slot. */
  readonly token: Uint8Array;
  /** 1..=24 bytes, name rules of SPEC §3. */
  readonly name: string;
}

export interface Input {
  readonly type: 'Input';
  readonly seq: number;
  /** The tick of the newest input; buttons[i] is for tick `tick − buttons.length + 1 + i`. */
  readonly tick: number;
  /** 1..=32 button bytes, bits 4–7 zero. */
  readonly buttons: readonly number[];
}

export interface Ack {
  readonly type: 'Ack';
  readonly tick: number;
}

export interface Ping {
  readonly type: 'Ping';
  readonly nonce: number;
}

export type ClientMsg = Join | Input | Ack | Ping;

// ---- Server → client (SPEC §4)

export type Vertex = readonly [x: number, y: number];

export interface Welcome {
  readonly type: 'Welcome';
  readonly version: number;
  readonly role: Role;
  /** 0..15, or 0xFF for a spectator. */
  readonly slot: number;
  readonly token: Uint8Array;
  readonly tick: number;
  readonly surface: SurfaceName;
  readonly tickRate: number;
  readonly snapshotRate: number;
  readonly maxPlayers: number;
  readonly options: number;
  /** Simulation constants in the order of `kappa_net::wire_constants()` (SPEC §4.1). */
  readonly constants: readonly number[];
  /** Outlines (ship, rock small/medium/large, bullet): vertices ×127 of the body radius. */
  readonly shapes: readonly (readonly Vertex[])[];
}

export interface PoseAbsolute {
  readonly mode: 'absolute';
  readonly qx: number;
  readonly qy: number;
  readonly h: number;
  readonly parity: number;
}

export interface PoseResidual {
  readonly mode: 'residual';
  readonly dqx: number;
  readonly dqy: number;
  readonly dh: number;
  readonly parity: number;
}

export type ShipMotion =
  | (PoseAbsolute & { readonly ux: number; readonly uy: number })
  | (PoseResidual & { readonly dux: number; readonly duy: number });

export type BodyMotion =
  | (PoseAbsolute & { readonly speed: number })
  | (PoseResidual & { readonly dspeed: number });

export type ShipRecord = {
  readonly id: number;
  readonly slot: number;
  readonly flags: number;
  readonly buttons: number;
  readonly age: number;
} & ShipMotion;

export type RockRecord = {
  readonly id: number;
  readonly size: RockSize;
  readonly age: number;
} & BodyMotion;

export type BulletRecord = {
  readonly id: number;
  readonly owner: number;
  readonly age: number;
} & BodyMotion;

export interface PlayerRecord {
  readonly slot: number;
  readonly lives: number;
  readonly alive: boolean;
  readonly score: number;
}

export interface SnapshotHeader {
  readonly tick: number;
  /** 0xFFFF_FFFF for a keyframe. */
  readonly baseline: number;
  readonly moreParts: boolean;
  readonly part: number;
  /** The sim state hash (part 0 only), or null. */
  readonly hash: bigint | null;
  readonly tableCrc: number;
  readonly inputAck: number;
}

export interface Snapshot extends SnapshotHeader {
  readonly type: 'Snapshot';
  readonly ships: readonly ShipRecord[];
  readonly rocks: readonly RockRecord[];
  readonly bullets: readonly BulletRecord[];
  readonly removed: readonly number[];
  readonly players: readonly PlayerRecord[];
}

export type GameEvent =
  | { readonly kind: 'spawn'; readonly id: number; readonly entityKind: EntityKind }
  | { readonly kind: 'destroy'; readonly id: number }
  | { readonly kind: 'split'; readonly parent: number; readonly a: number; readonly b: number }
  | { readonly kind: 'death'; readonly slot: number; readonly by: number }
  | { readonly kind: 'score'; readonly slot: number; readonly score: number }
  | { readonly kind: 'wave'; readonly number: number }
  | { readonly kind: 'roundStarted'; readonly round: number }
  | {
      readonly kind: 'roundEnded';
      readonly round: number;
      readonly reason: RoundEndReason;
      /** The winner's slot, or ROUND_NO_WINNER. */
      readonly winner: number;
      readonly nextInTicks: number;
    }
  | {
      readonly kind: 'standing';
      readonly round: number;
      /** Place, from 1. */
      readonly rank: number;
      readonly slot: number;
      readonly stats: RoundStats;
    };

/** A player's statistics for one round, as a `standing` event carries them (each a u32). */
export interface RoundStats {
  readonly score: number;
  /** Rocks destroyed: large, medium, small. */
  readonly rocks: readonly [number, number, number];
  readonly kills: number;
  readonly deaths: number;
  readonly shots: number;
  readonly hits: number;
  readonly ticksAlive: number;
  /** Crossings of glued edges whose deck map keeps orientation. */
  readonly crossings: number;
  /** Crossings of glued edges whose deck map reverses orientation (RP²'s rim). */
  readonly mirroredCrossings: number;
}

export interface Events {
  readonly type: 'Events';
  readonly tick: number;
  readonly events: readonly GameEvent[];
}

export interface Pong {
  readonly type: 'Pong';
  readonly nonce: number;
  readonly tick: number;
}

export interface ErrorMsg {
  readonly type: 'Error';
  readonly code: number;
  readonly text: string;
}

export interface Kick {
  readonly type: 'Kick';
  readonly code: number;
  readonly text: string;
}

export interface RosterEntry {
  readonly slot: number;
  readonly connected: boolean;
  readonly name: string;
}

export interface Roster {
  readonly type: 'Roster';
  readonly spectators: number;
  readonly players: readonly RosterEntry[];
}

// ---- The spectators' input log (SPEC §4.6)

/** The match options a re-simulation needs (kappa_sim::MatchConfig as integers). */
export interface LogConfig {
  readonly surface: SurfaceName;
  /** Bit 0 PvP, bit 1 friendly fire, bit 2 waves. */
  readonly flags: number;
  readonly lives: number;
  /** The free-body integrator code (REPLAY.md: 0 exact, 1 VI1, 2 VImid, 3 RK4). */
  readonly integrator: number;
  readonly roundTicks: number;
  readonly scoreLimit: number;
}

/** One input record, applied before the step of its tick, in message order. */
export type LogRecord =
  | { readonly tick: number; readonly slot: number; readonly op: 'join' | 'leave' }
  | { readonly tick: number; readonly slot: number; readonly op: 'buttons'; readonly buttons: number };

/** The draw kinds by wire code (1 wave, 2 spawn). */
export const LOG_KEY_KINDS = ['wave', 'spawn'] as const;
export type LogKeyKind = (typeof LOG_KEY_KINDS)[number];

/** One draw key, published at the tick of its draw. */
export interface LogKey {
  readonly tick: number;
  readonly kind: LogKeyKind;
  readonly n: number;
  /** LOG_KEY_BYTES bytes. */
  readonly key: Uint8Array;
}

/** The authoritative state hash after `tick` steps. */
export interface LogHash {
  readonly tick: number;
  readonly hash: bigint;
}

/** MatchLog (0x88): the log of ticks from..to. */
export interface MatchLog {
  readonly type: 'MatchLog';
  readonly from: number;
  readonly to: number;
  readonly config: LogConfig | null;
  readonly records: readonly LogRecord[];
  readonly keys: readonly LogKey[];
  readonly hashes: readonly LogHash[];
}

export type ServerMsg = Welcome | Snapshot | Events | Pong | ErrorMsg | Kick | Roster | MatchLog;
