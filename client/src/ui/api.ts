/** The server's HTTP API (server/kappa-server/src/lib.rs): host, list, look up matches. */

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
}

export interface HostOptions {
  readonly surface: SurfaceName;
  readonly max_players: number;
  readonly options: { readonly pvp: boolean; readonly friendly_fire: boolean; readonly lives: number; readonly rocks: boolean };
}

export interface Created {
  readonly id: string;
  readonly code: string;
  readonly join_url: string;
  readonly spectate_url: string;
  readonly ws_url: string;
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

/** The WebSocket URL of a match on this page's server. */
export function wsUrl(id: string): string {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.host}/ws/${encodeURIComponent(id)}`;
}
