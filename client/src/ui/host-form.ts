/**
 * The lobby's forms as pure functions: the host form's values → a `POST /api/matches` body
 * (clamped to what the server accepts), the quick-play surface choice, and the share text of a
 * private match. No DOM here (lobby.ts reads the inputs and calls these).
 */

import { isSurfaceName, type SurfaceName } from '../geom/surface';
import type { Created, HostOptions } from './api';

/** The longest PvP round the server accepts, s (server `MAX_ROUND_SECONDS`). */
export const MAX_ROUND_SECONDS = 3600;
/** The highest PvP score limit the server accepts (server `MAX_SCORE_LIMIT`). */
export const MAX_SCORE_LIMIT = 1_000_000;
/** The form's initial round limits: the simulation's defaults (3 min, ten kills). */
export const DEFAULT_ROUND_MINUTES = 3;
export const DEFAULT_SCORE_LIMIT = 5000;

/** What the host form holds, as the inputs give it (numbers may be NaN). */
export interface HostForm {
  readonly surface: SurfaceName;
  readonly maxPlayers: number;
  readonly lives: number;
  readonly pvp: boolean;
  readonly friendlyFire: boolean;
  readonly rocks: boolean;
  readonly private: boolean;
  /** PvP round time limit, minutes (0: none). */
  readonly roundMinutes: number;
  /** PvP round score limit (0: none). */
  readonly scoreLimit: number;
}

function clampInt(x: number, lo: number, hi: number, fallback: number): number {
  if (!Number.isFinite(x)) {
    return fallback;
  }
  return Math.max(lo, Math.min(hi, Math.round(x)));
}

/** The request body for `form`; round limits are sent only for PvP (co-op rounds end when all are out). */
export function hostRequest(form: HostForm): HostOptions {
  const base = {
    pvp: form.pvp,
    friendly_fire: form.friendlyFire,
    lives: clampInt(form.lives, 1, 9, 3),
    rocks: form.rocks,
    private: form.private,
  };
  const options = form.pvp
    ? {
        ...base,
        round_seconds: clampInt(form.roundMinutes * 60, 0, MAX_ROUND_SECONDS, DEFAULT_ROUND_MINUTES * 60),
        score_limit: clampInt(form.scoreLimit, 0, MAX_SCORE_LIMIT, DEFAULT_SCORE_LIMIT),
      }
    : base;
  return { surface: form.surface, max_players: clampInt(form.maxPlayers, 1, 16, 8), options };
}

/** The quick-play select's value → the surface asked for (`''` or anything else: any). */
export function quickPlaySurface(value: string): SurfaceName | null {
  return isSurfaceName(value) ? value : null;
}

/** The link to share for a hosted match, on the page's `origin`. */
export function shareLink(origin: string, created: Created): string {
  return `${origin}${created.join_url}`;
}

/** The text shown after hosting a private match. */
export function privateShareText(created: Created): string {
  return `Private match ${created.code} hosted: it is not listed — share the code or the link.`;
}

/** The lobby list's note on a PvP match's round limits (`''` when the server did not say). */
export function roundLimitsText(m: { readonly round_seconds?: number; readonly score_limit?: number }): string {
  if (m.round_seconds === undefined || m.score_limit === undefined) {
    return '';
  }
  const time = m.round_seconds === 0 ? 'no time limit' : m.round_seconds % 60 === 0 ? `${m.round_seconds / 60} min` : `${m.round_seconds} s`;
  const score = m.score_limit === 0 ? 'no score limit' : `to ${m.score_limit}`;
  return ` (${time}, ${score})`;
}
