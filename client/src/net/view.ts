/**
 * The boundary between the network layer (`src/net`) and the renderer/UI (`src/render`,
 * `src/ui`): what a frame needs to draw a match, nothing about sockets or bytes.
 *
 * The network layer implements {@link MatchView}; the renderer only reads it (no game rules in
 * the view, STYLE.md 17). Poses are isometries of the *simulated* surface's chart; mapping them
 * into another geometry (GEOMETRY.md §8) is the renderer's job.
 */

import type { Isometry } from '../geom/isometry';
import type { SurfaceName } from '../geom/surface';
import type { FeedbackEvent } from './feedback';
import type { HeldCount } from './held';

/** What an entity is. */
export type EntityKindName = 'ship' | 'rock' | 'bullet';

/** One entity as drawn at a given time (filled in place: the renderer reuses these objects). */
export interface ViewEntity {
  /** Stable entity id. */
  id: number;
  kind: EntityKindName;
  /** The pose at the requested time: `pose(0)` the centre, heading `2 arg α`, mirrored iff parity 1. */
  pose: Isometry;
  /** Metric radius. */
  radius: number;
  /** Ships: the owner's slot; bullets: the shooter's slot; rocks: -1. */
  slot: number;
  /** Rocks: 0 small, 1 medium, 2 large; others 0. */
  size: number;
  /** Ships: invulnerable (after a spawn): drawn blinking. */
  invulnerable: boolean;
  /** Ships: the thrust button is held (draw the flame). */
  thrusting: boolean;
}

/** One player as the HUD shows it. */
export interface ViewPlayer {
  slot: number;
  name: string;
  score: number;
  lives: number;
  alive: boolean;
  connected: boolean;
}

/** The connection's state (the network layer's `Session`). */
export type ConnectionStateName = 'connecting' | 'joining' | 'live' | 'reconnecting' | 'closed';

/** The connection as the UI shows it. */
export interface ViewConnection {
  readonly state: ConnectionStateName;
  /**
   * Why the last connection dropped (while reconnecting) or why the session ended (closed);
   * null while all is well. `name` is the SPEC §5 name of a server Error/Kick (`MATCH_FULL`,
   * `BAD_TOKEN`, `REPLACED`, `MATCH_ENDED`, `SHUTTING_DOWN`, `TIMEOUT`, …) or a local one
   * (`DROPPED`, `SILENT`, `UNREACHABLE`).
   */
  readonly problem: {
    readonly source: 'error' | 'kick' | 'local';
    readonly code: number;
    readonly name: string;
    readonly text: string;
  } | null;
  /** Reconnect attempts since the last Welcome (0 while connected). */
  readonly attempt: number;
  /** Ms until the next reconnect attempt (reconnecting), else null. */
  readonly retryInMs: number | null;
}

/** The match as the renderer and HUD see it. */
export interface MatchView {
  /** The surface the match is simulated on. */
  readonly surface: SurfaceName;
  /** This viewer's slot, or null for a spectator. */
  readonly mySlot: number | null;
  /** Whether snapshots are flowing (false before the first keyframe and after a drop). */
  readonly live: boolean;
  /** Round-trip time, ms (NaN before the first pong). */
  readonly rttMs: number;
  /** The transport, `ws` or `wt` (absent or `''`: none, e.g. the offline demo). */
  readonly transport?: string;
  /** The server tick shown (fractional: the render time in ticks). */
  readonly displayTick: number;
  /** Spectators connected. */
  readonly spectators: number;
  /** Outlines, in the Welcome's order: ship, rock small/medium/large, bullet; vertices (x, y) as fractions of the radius. */
  readonly shapes: readonly (readonly (readonly [number, number])[])[];
  /**
   * Fill `out` with every entity at wall-clock time `nowMs` (performance.now()): remote ones
   * interpolated at the render delay, the own ship predicted. Reuses `out`'s objects; returns the count.
   */
  entities(nowMs: number, out: ViewEntity[]): number;
  /** The players, slots ascending. */
  players(): readonly ViewPlayer[];
  /** Whether this viewer's own ship has an odd parity now (the chirality marker after an RP² crossing). */
  mirrored(): boolean;
  /** The connection state at `nowMs` (optional: a local demo view has no connection). */
  connection?(nowMs: number): ViewConnection;
  /**
   * Move the game's feedback events (explosions, deaths, scores, waves: feedback.ts) that the
   * display has reached into `out`, reusing its records; returns the count (optional: a view
   * without events has none).
   */
  drainFeedback?(out: FeedbackEvent[]): number;
  /** Frames drawn and the held ones, with nothing to interpolate to (optional: a local view has no snapshots). */
  heldFrames?(): HeldCount;
}
