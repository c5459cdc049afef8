/**
 * The round's results table (`#results`): shown when a round ends (`roundEnded`, then one
 * `standing` per player, best first: net/feedback.ts), with "next round in N s" counting down
 * the results phase, hidden when the next round starts (`roundStarted`) or the view changes.
 *
 * - The words (pure, tested): {@link resultsTitle}, {@link resultsCells} (rank, name, score,
 *   kills, deaths, accuracy, rocks, time alive, glued-edge crossings with the mirrored ones —
 *   RP²'s rim — in a column apart), {@link nextRoundLine}.
 * - {@link ResultsOverlay}: the DOM, fed by `hud.ts` with every feedback event and each frame's
 *   display tick.
 */

import type { RoundEndReason, RoundStats } from 'kappa-proto';
import type { FeedbackEvent } from '../net/feedback';

/** The table's column headings, in order. */
export const RESULTS_COLUMNS = ['#', 'player', 'score', 'kills', 'deaths', 'accuracy', 'rocks', 'time alive', 'crossings', 'mirrored'] as const;

const REASONS: { readonly [R in RoundEndReason]: string } = {
  allOut: 'everyone is out',
  lastAlive: 'last one flying',
  scoreLimit: 'score limit',
  timeLimit: 'time is up',
};

/** "Round 3 over — ann wins (last one flying)"; "you win" for this viewer; no winner: the reason only. */
export function resultsTitle(round: number, reason: RoundEndReason | null, winnerSlot: number, winnerName: string, mySlot: number | null): string {
  const why = reason === null ? '' : REASONS[reason];
  if (winnerSlot < 0) return `Round ${round} over${why === '' ? '' : ` — ${why}`}`;
  const who = mySlot !== null && winnerSlot === mySlot ? 'you win' : `${winnerName === '' ? `player ${winnerSlot + 1}` : winnerName} wins`;
  return `Round ${round} over — ${who}${why === '' ? '' : ` (${why})`}`;
}

/** m:ss of `ticks` at `ticksPerSecond` (whole seconds, rounded down). */
function clock(ticks: number, ticksPerSecond: number): string {
  const s = Math.floor(ticks / ticksPerSecond);
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, '0')}`;
}

/** One row of the table, a string per {@link RESULTS_COLUMNS} entry. */
export function resultsCells(rank: number, name: string, slot: number, stats: RoundStats, ticksPerSecond: number): string[] {
  const [large, medium, small] = stats.rocks;
  const rocks = large + medium + small;
  const accuracy = stats.shots > 0 ? `${Math.round((100 * stats.hits) / stats.shots)} %` : '—';
  return [
    String(rank),
    name === '' ? `player ${slot + 1}` : name,
    String(stats.score),
    String(stats.kills),
    String(stats.deaths),
    accuracy,
    rocks === 0 ? '0' : `${rocks} (${large} L · ${medium} M · ${small} S)`,
    clock(stats.ticksAlive, ticksPerSecond),
    String(stats.crossings),
    String(stats.mirroredCrossings),
  ];
}

/** "next round in 4 s" (whole seconds, rounded up) from the round's end tick and the phase length. */
export function nextRoundLine(endTick: number, nextInTicks: number, displayTick: number, ticksPerSecond: number): string {
  const left = Number.isFinite(displayTick) ? endTick + nextInTicks - displayTick : nextInTicks;
  const s = Math.max(0, Math.ceil(left / ticksPerSecond));
  return s > 0 ? `next round in ${s} s` : 'next round starting…';
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, cls: string, text = ''): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  e.className = cls;
  e.textContent = text;
  return e;
}

/** The results overlay (see the module doc). */
export class ResultsOverlay {
  readonly root = el('div', 'results hidden');
  private readonly title = el('div', 'results-title');
  private readonly body = el('tbody', '');
  private readonly countdown = el('div', 'results-next');
  private round = 0;
  private endTick = 0;
  private nextInTicks = 0;
  private shown = false;
  private countdownText = '';

  constructor(private readonly ticksPerSecond: number) {
    this.root.id = 'results';
    this.root.setAttribute('role', 'dialog');
    this.root.setAttribute('aria-label', 'round results');
    const table = el('table', 'results-table');
    const head = el('tr', '');
    for (const c of RESULTS_COLUMNS) head.append(el('th', '', c));
    const thead = el('thead', '');
    thead.append(head);
    table.append(thead, this.body);
    this.root.append(this.title, table, this.countdown);
  }

  /** Whether the table is up. */
  get visible(): boolean {
    return this.shown;
  }

  /** Take one feedback event (others are ignored). */
  onEvent(e: FeedbackEvent, mySlot: number | null): void {
    switch (e.kind) {
      case 'roundEnded':
        this.round = e.round;
        this.endTick = e.tick;
        this.nextInTicks = e.nextInTicks;
        this.title.textContent = resultsTitle(e.round, e.reason, e.slot, e.name, mySlot);
        this.body.replaceChildren();
        this.show(true);
        return;
      case 'standing': {
        if (e.round !== this.round || e.stats === null) return;
        const row = el('tr', e.mine ? 'me' : '');
        for (const c of resultsCells(e.rank, e.name, e.slot, e.stats, this.ticksPerSecond)) row.append(el('td', '', c));
        this.body.append(row);
        return;
      }
      case 'roundStarted':
        this.show(false);
        return;
      default:
        return;
    }
  }

  /** Each frame: the countdown at the shown tick. */
  frame(displayTick: number): void {
    if (!this.shown) return;
    const text = nextRoundLine(this.endTick, this.nextInTicks, displayTick, this.ticksPerSecond);
    if (text !== this.countdownText) {
      this.countdownText = text;
      this.countdown.textContent = text;
    }
  }

  /** Hide it (another view). */
  reset(): void {
    this.round = 0;
    this.show(false);
  }

  private show(on: boolean): void {
    this.shown = on;
    this.root.classList.toggle('hidden', !on);
    if (!on) this.countdownText = '';
  }
}
