/**
 * The server's HTTP API (server/kappa-server/src/lib.rs, options.rs, quickplay.rs, replays/api.rs):
 * host, list, look up matches, quick play, recent replays.
 */

import type { SurfaceName } from '../geom/surface';

export interface MatchSummary {
  readonly id: string;
  readonly code: string;
  readonly surface: SurfaceName;
  readonly players: number;
  readonly max_players: number;
  readonly spectators: number;
  readonly age_seconds: number;
  readonly pvp: boolean;
  readonly friendly_fire: boolean;
  /** Unlisted (only ever seen when looked up by id or code). */
  readonly private?: boolean;
  /** PvP round time limit, s (0: none). */
  readonly round_seconds?: number;
  /** PvP round score limit, points (0: none). */
  readonly score_limit?: number;
  /** The round's best scores, best first (at most 3, scores above 0 only). */
  readonly leaders?: readonly Leader[];
  /** The round's best score (0 while nobody has scored). */
  readonly top_score?: number;
  /**
   * Spectators watch this many seconds late (0: live). The leaders and top score of a delayed
   * match are the spectators' (that many seconds ago), never the live ones.
   */
  readonly spectator_delay_seconds?: number;
  /** Seconds until a delayed match starts for its spectators (0 once it has). */
  readonly spectator_starts_in_seconds?: number;
}

/** One line of a match's leaderboard in the lobby. */
export interface Leader {
  readonly name: string;
  readonly score: number;
}

export interface MatchOptions {
  readonly pvp: boolean;
  readonly friendly_fire: boolean;
  readonly lives: number;
  readonly rocks: boolean;
  /** Unlisted: joined by code or link only. */
  readonly private?: boolean;
  /** PvP round time limit, s, 0..=3600 (0: none); absent: the server's default. */
  readonly round_seconds?: number;
  /** PvP round score limit, points (0: none); absent: the server's default. */
  readonly score_limit?: number;
  /** Spectators watch this many seconds late, 0..=120; absent: 0 (live). */
  readonly spectator_delay_seconds?: number;
}

export interface HostOptions {
  readonly surface: SurfaceName;
  readonly max_players: number;
  readonly options: MatchOptions;
}

export interface Created {
  readonly id: string;
  readonly code: string;
  readonly join_url: string;
  readonly spectate_url: string;
  readonly ws_url: string;
  readonly surface?: SurfaceName;
  readonly private?: boolean;
}

/** What `POST /api/quickplay` answered: the match, and whether it was hosted for this request. */
export interface QuickPlayed {
  readonly match: Created;
  readonly hosted: boolean;
}

async function json<T>(r: Response): Promise<T> {
  if (!r.ok) {
    let text = `${r.status} ${r.statusText}`;
    try {
      const body = (await r.json()) as { error?: string };
      if (typeof body.error === 'string') {
        text = body.error;
      }
    } catch {
      // not JSON: keep the status line
    }
    throw new Error(text);
  }
  return (await r.json()) as T;
}

export async function listMatches(signal?: AbortSignal): Promise<MatchSummary[]> {
  return json<MatchSummary[]>(await fetch('/api/matches', signal !== undefined ? { signal } : {}));
}

export async function getMatch(idOrCode: string): Promise<MatchSummary> {
  return json<MatchSummary>(await fetch(`/api/matches/${encodeURIComponent(idOrCode)}`));
}

export async function hostMatch(opts: HostOptions): Promise<Created> {
  return json<Created>(
    await fetch('/api/matches', { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(opts) }),
  );
}

/**
 * Quick play: join the fullest open public match (on `surface`, if given) or host one. 201 means
 * the server hosted it, 200 that it found one.
 */
export async function quickPlay(surface: SurfaceName | null): Promise<QuickPlayed> {
  const r = await fetch('/api/quickplay', {
    method: 'POST',
    headers: { 'content-type': 'application/json' },
    body: JSON.stringify(surface === null ? {} : { surface }),
  });
  const match = await json<Created>(r);
  return { match, hosted: r.status === 201 };
}

/** One player of a replay's entry; an interrupted file has no names or scores. */
export interface ReplayPlayer {
  readonly name: string;
  readonly score: number | null;
}

/** One replay as `GET /api/replays` lists it. */
export interface ReplayEntry {
  readonly id: string;
  readonly surface: SurfaceName;
  readonly pvp: boolean;
  /** `interrupted`: the server stopped (crashed) before the match ended; playable up to there. */
  readonly status: 'complete' | 'interrupted';
  readonly players: readonly ReplayPlayer[];
  readonly ticks: number;
  readonly duration_s: number;
  readonly rounds: number | null;
  /** The final (or last recorded) state hash, 16 hex digits. */
  readonly hash: string;
  readonly size: number;
  readonly ended_at: number;
  /** RFC 3339 UTC. */
  readonly date: string;
}

export interface ReplayPage {
  readonly replays: readonly ReplayEntry[];
  readonly page: number;
  readonly limit: number;
  readonly total: number;
}

/** The newest replays, `limit` per page (1..100). */
export async function listReplays(limit: number, page = 0, signal?: AbortSignal): Promise<ReplayPage> {
  const q = new URLSearchParams({ limit: String(limit), page: String(page) });
  return json<ReplayPage>(await fetch(`/api/replays?${q.toString()}`, signal !== undefined ? { signal } : {}));
}

/** Where a replay's file downloads from. */
export function replayFileUrl(id: string): string {
  return `/api/replays/${encodeURIComponent(id)}`;
}

/** The WebSocket URL of a match on this page's server. */
export function wsUrl(id: string): string {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.host}/ws/${encodeURIComponent(id)}`;
}
