/**
 * The instant replay of a live match, for spectators (players get no MatchLog, so never this):
 * a small bar with "❚❚ Pause" (stop at the moment shown) and "⏪ Rewind" (10 s back and play).
 * Either opens the replay engine (engine.ts) on the spectator's live log so far (live-log.ts's
 * bytes, re-run from the revealed keys and checked against the logged hashes), puts the replay
 * viewer's own playback bar up (viewer.ts: timeline with markers, ±10 s, speed, follow, the
 * hash check) and shows its view in the App in place of the live one — every view setting stays.
 * While replaying, the engine is handed the grown log once a second (`Replay.extend`: it scans
 * on from where it stopped), so the timeline reaches nearer to live. "● Live" takes the bar
 * down and shows the live view again; the connection was never touched, so it is live at once.
 * The engine is kept open between rewinds and extended at the next one, so only the first
 * rewind re-runs the match from its start.
 *
 * Element ids for tests: `#rewind-bar` (`data-mode` live | replay | loading), `#rewind-pause`,
 * `#rewind-back`, `#rewind-live`, `#rewind-status`; while replaying, the viewer's `#replay-bar`.
 */

import type { App } from '../ui/app';
import type { MatchView } from '../net/view';
import type { LiveLog } from './live-log';
import { type Replay, type ReplayModule, fetchEngine } from './engine';
import { ReplaySource } from './source';
import { PlaybackBar } from './viewer';

/** "⏪ Rewind" goes this far back, ticks (10 s). */
export const REWIND_TICKS = 600;
/** How often a replaying engine takes the grown log, ms. */
const EXTEND_MS = 1000;

export type RewindMode = 'live' | 'loading' | 'replay';

/** The tick a rewind opens at: `back` ticks before the one shown live, within what the log covers. */
export function rewindTarget(liveTick: number, logTo: number, back: number): number {
  return Math.max(0, Math.min(liveTick, logTo) - Math.max(0, back));
}

function button(id: string, text: string, label: string, f: () => void): HTMLButtonElement {
  const b = document.createElement('button');
  b.id = id;
  b.type = 'button';
  b.textContent = text;
  b.setAttribute('aria-label', label);
  b.addEventListener('click', f);
  return b;
}

export class Rewind {
  private readonly app: App;
  private readonly live: MatchView;
  private readonly log: LiveLog;
  private readonly parent: HTMLElement;
  private readonly load: () => Promise<ReplayModule>;
  private readonly box = document.createElement('div');
  private readonly status = document.createElement('span');
  private readonly pauseButton = button('rewind-pause', '❚❚ Pause', 'pause the live match', () => void this.enter(0, true));
  private readonly backButton = button('rewind-back', '⏪ Rewind', 'replay the last 10 seconds', () => void this.enter(REWIND_TICKS, false));
  private readonly liveButton = button('rewind-live', '● Live', 'back to the live match', () => this.toLive());
  private modeValue: RewindMode = 'live';
  private module: ReplayModule | null = null;
  private replay: Replay | null = null;
  private source: ReplaySource | null = null;
  private bar: PlaybackBar | null = null;
  private timer: ReturnType<typeof setInterval> | null = null;

  /** `live`: the connection's view; `log`: the connection's live log; `load`: the engine (tests may pass their own). */
  constructor(app: App, live: MatchView, log: LiveLog, parent: HTMLElement, load: () => Promise<ReplayModule> = () => fetchEngine()) {
    this.app = app;
    this.live = live;
    this.log = log;
    this.parent = parent;
    this.load = load;
    this.box.id = 'rewind-bar';
    this.box.className = 'rewind-bar';
    this.status.id = 'rewind-status';
    this.status.className = 'rewind-status';
    this.box.append(this.pauseButton, this.backButton, this.liveButton, this.status);
    parent.append(this.box);
    this.setMode('live');
  }

  get mode(): RewindMode {
    return this.modeValue;
  }

  /** The playback while replaying (null while live). */
  get playback(): ReplaySource | null {
    return this.source;
  }

  private setMode(m: RewindMode): void {
    this.modeValue = m;
    this.box.dataset['mode'] = m;
    this.pauseButton.hidden = m !== 'live';
    this.backButton.hidden = m !== 'live';
    this.liveButton.hidden = m !== 'replay';
  }

  /** Open the instant replay `back` ticks before the live moment, paused or playing. */
  async enter(back: number, paused: boolean): Promise<void> {
    if (this.modeValue !== 'live') return;
    if (this.log.config === null) {
      this.status.textContent = 'the match log has not arrived yet';
      return;
    }
    const liveTick = this.live.displayTick;
    this.setMode('loading');
    this.status.textContent = '';
    try {
      this.module ??= await this.load();
      const replay = this.openOrExtend(this.module);
      const source = new ReplaySource(replay);
      source.seek(rewindTarget(liveTick, replay.ticks, back));
      if (!paused) source.play();
      this.source = source;
      this.app.swapView(source.view);
      this.bar = new PlaybackBar(this.app, source, this.parent, false);
      this.timer = setInterval(() => this.extend(), EXTEND_MS);
      this.setMode('replay');
    } catch (e) {
      this.status.textContent = `instant replay failed: ${e instanceof Error ? e.message : String(e)}`;
      this.setMode('live');
    }
  }

  /** The engine on the log so far: opened at the first rewind, extended at the next ones. */
  private openOrExtend(m: ReplayModule): Replay {
    const bytes = this.log.toBytes();
    if (this.replay === null) {
      this.replay = m.openLive(bytes);
    } else if (this.log.to > this.replay.ticks) {
      this.replay.extend(bytes);
    }
    return this.replay;
  }

  /** Hand a replaying engine the log's new ticks. */
  private extend(): void {
    const r = this.replay;
    if (r === null || this.modeValue !== 'replay' || this.log.to <= r.ticks) return;
    try {
      r.extend(this.log.toBytes());
      this.bar?.refresh();
    } catch (e) {
      this.status.textContent = `the live log stopped growing: ${e instanceof Error ? e.message : String(e)}`;
    }
  }

  /** Back to the live stream. */
  toLive(): void {
    if (this.modeValue !== 'replay') return;
    if (this.timer !== null) clearInterval(this.timer);
    this.timer = null;
    this.bar?.close();
    this.bar = null;
    this.source = null;
    this.app.swapView(this.live);
    this.setMode('live');
  }
}
