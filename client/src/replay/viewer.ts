/**
 * The replay viewer's page: loads the engine and the replay (`?replay=ID` from
 * `GET /api/replays/{id}`, `?replay_url=URL`, or a `.kreplay` file opened or dropped on the
 * lobby), hands the `ReplaySource`'s view to the `App` (so every live view works: any κ, the
 * slider, split view, cameras, overlays) and puts up the playback bar: play/pause, speed
 * 0.25–8×, one tick, ±10 s, a timeline with kill/wave/round markers, follow a player, the
 * hash check ("verified: identical to the server (N checks)" or the first tick that differs)
 * and the state hash. The players' recorded names (names.ts) label the follow menu and the markers
 * (the player list has them from the engine's roster). The URL carries `t=` (updated on pause and
 * seek) with the view.
 * `PlaybackBar` is also the instant replay's bar (rewind.ts): `refresh()` after its live log grew,
 * `close()` when it returns to live, without the URL's `t=`.
 *
 * Element ids for tests: `#replay-bar`, `#replay-play`, `#replay-time`, `#replay-seek`,
 * `#replay-verify` (`data-state` verified | differs | unchecked), `#replay-hash`, `#replay-follow`,
 * `#replay-marks` (one `.replay-mark` each, its text in `title`).
 */

import type { App } from '../ui/app';
import { formatUrl } from '../ui/url';
import { DEATH_BY_ROCK } from 'kappa-proto';
import { type Marker, type ReplayInfo, fetchEngine } from './engine';
import { type NameRecord, nameAt } from './names';
import { SPEEDS, ReplaySource } from './source';

const TICKS_PER_SECOND = 60;
const SKIP_TICKS = 10 * TICKS_PER_SECOND;

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** `m:ss.t` of a tick. */
export function clock(tick: number): string {
  const s = tick / TICKS_PER_SECOND;
  const m = Math.floor(s / 60);
  const rest = s - m * 60;
  return `${m}:${rest < 10 ? '0' : ''}${rest.toFixed(1)}`;
}

/** The hash check's line. */
export function verifyText(info: ReplayInfo): { state: 'verified' | 'differs' | 'unchecked'; text: string } {
  if (info.firstMismatch !== null) {
    return { state: 'differs', text: `differs from the server first at tick ${info.firstMismatch} (${clock(info.firstMismatch)})` };
  }
  if (info.checks === 0) {
    return { state: 'unchecked', text: 'not verifiable: this replay carries no recorded state hashes' };
  }
  return { state: 'verified', text: `verified: identical to the server (${info.checks} checks)` };
}

/** The follow menu's entry for `slot`. */
export function followLabel(names: readonly NameRecord[], slot: number): string {
  return `follow ${nameAt(names, slot)}`;
}

/** A timeline marker's text, with the players' names (a shooter or winner DEATH_BY_ROCK: none). */
export function markerText(m: Marker, names: readonly NameRecord[], at: string): string {
  switch (m.kind) {
    case 'kill': {
      const victim = nameAt(names, m.a, m.tick);
      const by = m.b === DEATH_BY_ROCK ? '' : m.b === m.a ? ' (own shot)' : ` by ${nameAt(names, m.b, m.tick)}`;
      return `kill of ${victim}${by} at ${at}`;
    }
    case 'wave':
      return `wave ${m.a} at ${at}`;
    case 'round-start':
      return `round ${m.a} starts at ${at}`;
    case 'round-end': {
      const winner = m.b === DEATH_BY_ROCK ? '' : `, won by ${nameAt(names, m.b, m.tick)}`;
      return `round ${m.a} ends${winner} at ${at}`;
    }
  }
}

/** Fetch the replay's bytes named by the URL. */
export async function fetchReplay(id: string | null, url: string | null): Promise<Uint8Array> {
  const where = id !== null ? `/api/replays/${encodeURIComponent(id)}` : (url ?? '');
  const r = await fetch(where);
  if (!r.ok) throw new Error(`could not load the replay (${where}: HTTP ${r.status})`);
  return new Uint8Array(await r.arrayBuffer());
}

/** Open `bytes` in the viewer on `app` at tick `t`. */
export async function startViewer(app: App, bytes: Uint8Array, t: number | null): Promise<ReplaySource> {
  const engine = await fetchEngine();
  const source = new ReplaySource(engine.open(bytes));
  source.seek(t ?? 0);
  app.setView(source.view, null, {}, true);
  new PlaybackBar(app, source, document.body);
  return source;
}

/** The playback bar. */
export class PlaybackBar {
  private readonly app: App;
  private readonly src: ReplaySource;
  private readonly playButton = el('button', { id: 'replay-play', type: 'button' }, '▶ play');
  private readonly time = el('span', { id: 'replay-time', class: 'replay-time' });
  private readonly seek = el('input', { id: 'replay-seek', type: 'range', min: '0', step: '1' });
  private readonly speed = el('select', { id: 'replay-speed', 'aria-label': 'speed' });
  private readonly follow = el('select', { id: 'replay-follow', 'aria-label': 'follow a player' });
  private readonly verify = el('span', { id: 'replay-verify', class: 'replay-verify' });
  private readonly hashLine = el('span', { id: 'replay-hash', class: 'replay-hash' });
  private readonly bar = el('div', { id: 'replay-bar', class: 'replay-bar' });
  private readonly marks = el('div', { class: 'replay-marks', id: 'replay-marks' });
  private readonly syncUrl: boolean;
  private lastShown = -1;
  private shownMarkers = -1;
  private shownTicks = -1;
  private frameId = 0;
  private readonly onKey = (e: KeyboardEvent): void => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.code === 'Space') {
      e.preventDefault();
      if (this.src.playing) this.src.pause();
      else this.src.play();
    }
  };

  /** `syncUrl`: keep `t=` in the page's URL (the replay page; not the instant replay of a live match). */
  constructor(app: App, src: ReplaySource, parent: HTMLElement, syncUrl = true) {
    this.app = app;
    this.src = src;
    this.syncUrl = syncUrl;
    const info = src.replay.info;
    const bar = this.bar;
    const button = (id: string, text: string, label: string, f: () => void): HTMLButtonElement => {
      const b = el('button', { id, type: 'button', 'aria-label': label }, text);
      b.addEventListener('click', f);
      return b;
    };
    this.playButton.addEventListener('click', () => (src.playing ? src.pause() : src.play()));
    for (const s of SPEEDS) {
      const o = el('option', { value: String(s) }, `${s}×`);
      if (s === 1) o.selected = true;
      this.speed.append(o);
    }
    this.speed.addEventListener('change', () => src.setSpeed(Number(this.speed.value)));
    this.follow.append(el('option', { value: '-1' }, 'camera: as set'));
    for (const slot of info.players) this.follow.append(el('option', { value: String(slot) }, followLabel(src.replay.names, slot)));
    this.follow.addEventListener('change', () => {
      const slot = Number(this.follow.value);
      app.scene.watch = slot;
      if (slot >= 0 && app.settings.camera !== 'follow') {
        // through the App's own camera control: its label, the URL and the saved settings follow
        document.getElementById('camera-toggle')?.click();
      }
    });
    this.seek.addEventListener('input', () => src.seek(Number(this.seek.value)));
    const timeline = el('div', { class: 'replay-timeline' });
    timeline.append(this.seek, this.marks);
    this.refresh();
    bar.append(
      this.playButton,
      button('replay-step', '⏭ tick', 'one tick forward', () => src.stepTick()),
      button('replay-back', '−10 s', 'back 10 seconds', () => src.seek(src.tick - SKIP_TICKS)),
      button('replay-forward', '+10 s', 'forward 10 seconds', () => src.seek(src.tick + SKIP_TICKS)),
      this.speed,
      timeline,
      this.time,
      this.follow,
      this.verify,
      this.hashLine,
    );
    parent.append(bar);
    src.onChange = () => this.updateUrl();
    window.addEventListener('keydown', this.onKey);
    const frame = (ms: number): void => {
      src.update(ms);
      this.show();
      this.frameId = requestAnimationFrame(frame);
    };
    this.frameId = requestAnimationFrame(frame);
    this.show();
    this.updateUrl();
  }

  /** Follow the replay's facts: its length, markers and hash check (a live log's grow). */
  refresh(): void {
    const info = this.src.replay.info;
    this.seek.max = String(info.ticks);
    const v = verifyText(info);
    this.verify.dataset['state'] = v.state;
    this.verify.textContent = v.text;
    if (info.markers.length === this.shownMarkers && info.ticks === this.shownTicks) return;
    this.shownMarkers = info.markers.length;
    this.shownTicks = info.ticks;
    this.marks.replaceChildren();
    for (const m of info.markers) {
      const d = el('span', { class: `replay-mark ${m.kind}`, title: markerText(m, this.src.replay.names, clock(m.tick)) });
      d.style.left = `${(100 * m.tick) / Math.max(1, info.ticks)}%`;
      d.addEventListener('click', () => this.src.seek(Math.max(0, m.tick - TICKS_PER_SECOND)));
      this.marks.append(d);
    }
  }

  /** Take the bar down (its frame loop and key handler too). */
  close(): void {
    cancelAnimationFrame(this.frameId);
    window.removeEventListener('keydown', this.onKey);
    this.src.onChange = null;
    this.bar.remove();
  }

  private show(): void {
    const s = this.src;
    const tick = Math.floor(s.tick);
    this.playButton.textContent = s.playing ? '❚❚ pause' : '▶ play';
    if (tick === this.lastShown) return;
    this.lastShown = tick;
    this.seek.value = String(tick);
    this.time.textContent = `${clock(tick)} / ${clock(s.ticks)} · tick ${tick}`;
    this.time.dataset['tick'] = String(tick);
    this.hashLine.textContent = `state hash at tick ${s.engineTick}: ${s.hash()}`;
    this.hashLine.dataset['tick'] = String(s.engineTick);
    this.hashLine.dataset['hash'] = s.hash();
  }

  /** `t=` (and the view, through the App's URL state) on pause and seek. */
  private updateUrl(): void {
    if (!this.syncUrl) return;
    const t = Math.floor(this.src.tick);
    this.app.url = { ...this.app.url, t };
    const q = new URLSearchParams(location.search);
    q.set('t', String(t));
    history.replaceState(null, '', `${location.pathname}?${q.toString()}`);
  }
}

/** The lobby's "open a replay file" control and drop target: opens the viewer on the file. */
export function installReplayOpener(app: App, parent: HTMLElement): void {
  const input = el('input', { id: 'replay-file', type: 'file', accept: '.kreplay,application/octet-stream' });
  const box = el('div', { class: 'replay-open', id: 'replay-open' });
  const label = el('label', { for: 'replay-file' }, 'Watch a replay file (.kreplay): ');
  box.append(label, input, el('span', { class: 'replay-hint' }, ' or drop one on the page'));
  parent.append(box);
  let opened = false;
  const open = (f: File): void => {
    if (opened) return;
    opened = true;
    void f.arrayBuffer().then(async (b) => {
      for (const e of parent.querySelectorAll('.lobby, #replay-open')) e.remove();
      history.replaceState(null, '', formatUrl({}));
      try {
        await startViewer(app, new Uint8Array(b), 0);
      } catch (e) {
        app.showStatus(`Could not open the replay: ${e instanceof Error ? e.message : String(e)}`);
      }
    });
  };
  input.addEventListener('change', () => {
    const f = input.files?.[0];
    if (f !== undefined) open(f);
  });
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    const f = e.dataTransfer?.files[0];
    if (f !== undefined) open(f);
  });
}
