/**
 * The lobby's forms as pure functions: the host form's values → a `POST /api/matches` body
 * (clamped to what the server accepts), the quick-play surface choice, the share text of a
 * private match, and the words of the host's spectator delay (the lobby row's, the spectator's
 * HUD badge and its wait before a delayed match starts). No DOM here (lobby.ts reads the inputs
 * and calls these).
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
/** The longest spectator delay the server accepts, s (server `MAX_SPECTATOR_DELAY_SECONDS`). */
export const MAX_SPECTATOR_DELAY_SECONDS = 120;
/** The host form's spectator delay choices, s (0: none). */
export const SPECTATOR_DELAY_CHOICES: readonly number[] = [0, 10, 30, 60, 120];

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
  /** Spectators watch this many seconds late (0: live); absent: 0. */
  readonly spectatorDelaySeconds?: number;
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
  const delay = clampInt(form.spectatorDelaySeconds ?? 0, 0, MAX_SPECTATOR_DELAY_SECONDS, 0);
  const withDelay = delay > 0 ? { ...base, spectator_delay_seconds: delay } : base;
  const options = form.pvp
    ? {
        ...withDelay,
        round_seconds: clampInt(form.roundMinutes * 60, 0, MAX_ROUND_SECONDS, DEFAULT_ROUND_MINUTES * 60),
        score_limit: clampInt(form.scoreLimit, 0, MAX_SCORE_LIMIT, DEFAULT_SCORE_LIMIT),
      }
    : withDelay;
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

/** The host form's label of a spectator delay choice. */
export function delayChoiceText(seconds: number): string {
  return seconds === 0 ? 'spectators watch live' : `spectators ${seconds} s behind`;
}

/** The lobby row's note on a match's spectator delay (`''` when live or the server did not say). */
export function spectatorDelayText(m: { readonly spectator_delay_seconds?: number }): string {
  const d = m.spectator_delay_seconds ?? 0;
  return d > 0 ? ` · spectators ${d} s behind` : '';
}

/** The spectator HUD's badge of a delayed match (`''` when live). */
export function delayBadge(seconds: number): string {
  return seconds > 0 ? `delayed ${seconds} s` : '';
}

/** The status line of a delayed match's spectator before the match has reached it. */
export function spectatorWaitText(delaySeconds: number, startsInSeconds: number): string {
  const n = Math.max(0, Math.ceil(startsInSeconds));
  return n > 0 ? `Spectators watch ${delaySeconds} s behind: the match starts in ${n} s…` : `Spectators watch ${delaySeconds} s behind: starting…`;
}
