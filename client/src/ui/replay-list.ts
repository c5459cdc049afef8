/**
 * The lobby's "Recent replays" section: the newest finished (and interrupted) matches from
 * `GET /api/replays`, polled slowly (a lobby read each; the live list polls the matches), each
 * with its surface, players and scores, duration, date, an "interrupted" badge, a "Watch" link
 * to the replay viewer (`/?replay=<id>`) and a "Download" link to the `.kreplay` file. The row
 * texts are pure functions (tested in replay-list.test.ts).
 */

import { type ReplayEntry, listReplays, replayFileUrl } from './api';
import { el as h } from './dom';

/** Rows shown. */
const SHOWN = 8;
/** Between polls (a lobby read each). */
const POLL_MS = 15_000;

/** `m:ss` (or `h:mm:ss`) of a duration in seconds. */
export function durationText(seconds: number): string {
  const s = Math.max(0, Math.floor(seconds));
  const hh = Math.floor(s / 3600);
  const mm = Math.floor((s % 3600) / 60);
  const ss = String(s % 60).padStart(2, '0');
  return hh > 0 ? `${hh}:${String(mm).padStart(2, '0')}:${ss}` : `${mm}:${ss}`;
}

/** `pat 1200 · sue 800`, highest score first; names alone when the scores are unknown. */
export function playersText(entry: ReplayEntry): string {
  if (entry.players.length === 0) {
    return 'no players';
  }
  const sorted = [...entry.players].sort((a, b) => (b.score ?? -1) - (a.score ?? -1));
  return sorted.map((p) => (p.score === null ? p.name : `${p.name} ${p.score}`)).join(' · ');
}

/** `2026-12-18 15:30 UTC` of an RFC 3339 date. */
export function dateText(rfc3339: string): string {
  const m = /^(\d{4}-\d{2}-\d{2})T(\d{2}:\d{2})/.exec(rfc3339);
  return m === null ? rfc3339 : `${m[1]} ${m[2]} UTC`;
}

/** The viewer's link for a replay. */
export function watchHref(id: string): string {
  return `/?${new URLSearchParams({ replay: id }).toString()}`;
}

export class ReplayList {
  readonly root: HTMLElement;
  private timer: number | undefined;

  constructor() {
    this.root = h('div', { id: 'replay-list', class: 'match-list replay-list' }, 'Loading replays…');
    void this.poll();
  }

  private async poll(): Promise<void> {
    try {
      this.render((await listReplays(SHOWN)).replays);
    } catch (e) {
      this.root.textContent = `Replays unavailable (${e instanceof Error ? e.message : String(e)}).`;
    }
    this.timer = window.setTimeout(() => void this.poll(), POLL_MS);
  }

  private render(replays: readonly ReplayEntry[]): void {
    if (replays.length === 0) {
      this.root.textContent = 'No finished match yet.';
      return;
    }
    this.root.replaceChildren(
      ...replays.map((r) =>
        h(
          'div',
          { class: 'match replay', 'data-id': r.id, 'data-status': r.status },
          h('span', { class: 'surface' }, r.surface),
          ...(r.status === 'interrupted' ? [h('span', { class: 'badge', title: 'the server stopped before the match ended; playable up to there' }, 'interrupted')] : []),
          h('span', { class: 'players' }, playersText(r)),
          h('span', {}, `${durationText(r.duration_s)}${r.pvp ? ' · PvP' : ''} · ${dateText(r.date)}`),
          h('a', { class: 'watch-replay', href: watchHref(r.id) }, 'Watch'),
          h('a', { class: 'download-replay', href: replayFileUrl(r.id), download: '' }, 'Download'),
        ),
      ),
    );
  }

  dispose(): void {
    window.clearTimeout(this.timer);
    this.root.remove();
  }
}
