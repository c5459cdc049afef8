/**
 * The screen: one canvas and renderer for the whole page, a `MatchView` to draw (the demo in the
 * lobby, the live match after joining), the HUD and the view controls, the help overlay, the
 * sound engine and the settings store (view, sound and key choices persist; help.ts, settings.ts).
 * Every frame: buttons → connection and the own ship's sounds, scene build → four draw calls,
 * HUD text at 4 Hz.
 */

import { SURFACE_KAPPA, surfaceOfKappa } from '../content.generated';
import { surface as surfaceOf, type SurfaceName } from '../geom/surface';
import type { MatchView, ViewEntity } from '../net/view';
import type { CameraMode } from '../render/camera';
import { Renderer } from '../render/renderer';
import { type PanelView, SceneBuilder } from '../render/scene';
import { nextWatched } from '../render/follow';
import { domainShape, gaussBonnet } from '../render/shapes';
import { surfaceForKappa } from '../render/viewmap';
import { ShaderError } from '../render/gl';
import { SoundEngine } from '../audio/engine';
import { HelpOverlay, typing } from './help';
import { EventSounds } from './event-sounds';
import { playerStatus } from './feed';
import { delayBadge, spectatorWaitText } from './host-form';
import { Hud } from './hud';
import { InputState, WATCH_KEY } from './input';
import type { Connection } from './net';
import { type Settings, SettingsStore, browserStorage } from './settings';
import { LocalShipSounds } from './ship-sounds';
import { type UrlState, formatUrl, geometryLabel } from './url';

/** How the match is shown. */
export interface ViewSettings {
  split: boolean;
  /** Single view: the κ shown (continuous). */
  kappa: number;
  /** Projection parameter u. */
  projection: number;
  camera: CameraMode;
  overlays: boolean;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, cls?: string, text?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  if (cls !== undefined) {
    e.className = cls;
  }
  if (text !== undefined) {
    e.textContent = text;
  }
  return e;
}

const SPLIT_KAPPAS = [-1, 0, 1] as const;

export class App {
  readonly canvas: HTMLCanvasElement;
  readonly renderer: Renderer;
  readonly scene = new SceneBuilder();
  readonly input: InputState;
  /** The settings remembered across visits. */
  readonly store: SettingsStore;
  readonly sound: SoundEngine;
  readonly help: HelpOverlay;
  private readonly shipSounds: LocalShipSounds;
  /** The bindings the input uses (JSON), to tell a rebinding from other settings changes. */
  private appliedKeys: string;
  /** Feedback: explosions, kill feed, pop-ups, wave banner, respawn countdown, name tags (hud.ts). */
  readonly feedback: Hud;
  view: MatchView;
  connection: Connection | null = null;
  settings: ViewSettings;
  /** The URL's match and role (null match: the lobby's demo). */
  url: UrlState;
  fps = 0;
  /** Smoothed CPU time of the scene build and of issuing the draw calls, ms. */
  buildMs = 0;
  renderMs = 0;
  private lastFrame = 0;
  private lastHud = 0;
  private lastButtons = -1;
  private wasLive = false;
  private readonly hud: HTMLElement;
  private readonly hudGeo: HTMLElement;
  private readonly hudPlayers: HTMLElement;
  private readonly hudNet: HTMLElement;
  /** A delayed match's spectator badge (`#hud-delay`, "delayed 30 s"). */
  private readonly hudDelay: HTMLElement;
  /** The spectator delay, s, and when (performance.now()) the match starts for spectators. */
  private spectatorDelay: { readonly seconds: number; readonly startsAtMs: number } | null = null;
  private readonly chirality: HTMLElement;
  private readonly status: HTMLElement;
  private readonly teach: HTMLElement;
  private readonly labels: HTMLElement;
  readonly controls: HTMLElement;
  private readonly touch: HTMLElement;
  private panels: PanelView[] = [];
  /** Set while a match screen (not the lobby) is shown. */
  inMatch = false;
  /** Buttons for the demo's own ship (offline play). */
  private demoSteer: ((bits: number) => void) | null = null;

  private readonly root: HTMLElement;

  constructor(root: HTMLElement, view: MatchView, url: UrlState) {
    this.root = root;
    this.view = view;
    this.url = url;
    this.store = new SettingsStore(browserStorage());
    const saved = this.store.value;
    this.input = new InputState(window, saved.bindings);
    this.appliedKeys = JSON.stringify(saved.bindings);
    this.sound = new SoundEngine({ volume: saved.volume, muted: saved.muted });
    this.shipSounds = new LocalShipSounds(this.sound);
    this.canvas = el('canvas', 'stage');
    this.canvas.id = 'stage';
    root.append(this.canvas);
    this.renderer = new Renderer(this.canvas, (e) => this.fatal(e));
    this.settings = { split: false, kappa: SURFACE_KAPPA[view.surface], projection: 0.5, camera: 'domain', overlays: false };
    this.hud = el('div', 'hud hidden');
    this.hud.id = 'hud';
    this.hudGeo = el('div', 'hud-geo');
    this.hudGeo.id = 'hud-geo';
    this.hudPlayers = el('div', 'hud-players');
    this.hudNet = el('div', 'hud-net');
    this.hudDelay = el('div', 'hud-delay hidden');
    this.hudDelay.id = 'hud-delay';
    this.chirality = el('div', 'chirality hidden', '⟲ mirrored: your ship crossed the rim and came back reflected');
    this.chirality.id = 'chirality';
    this.hud.append(this.hudGeo, this.hudNet, this.hudDelay, this.hudPlayers, this.chirality);
    this.status = el('div', 'status hidden');
    this.status.id = 'status';
    this.teach = el('div', 'teach hidden');
    this.teach.id = 'teach';
    this.labels = el('div', 'labels');
    this.controls = el('div', 'controls hidden');
    this.controls.id = 'controls';
    this.touch = el('div', 'touch hidden');
    root.append(this.labels, this.hud, this.status, this.teach, this.controls, this.touch);
    this.feedback = new Hud(root);
    // every shown event sounds from where it happened, heard from the own ship (event-sounds.ts)
    const eventSounds = new EventSounds(this.sound);
    this.feedback.listen((e) => eventSounds.play(e, surfaceOf(this.view.surface), this.ownShipPose()));
    this.buildControls();
    this.buildTouch();
    // browsers let audio start only from a user gesture: the first key or pointer press unlocks
    // it (listening before the help overlay, which stops the keys it takes)
    const unlock = (): void => this.sound.unlock();
    window.addEventListener('keydown', unlock, { capture: true });
    window.addEventListener('pointerdown', unlock, { capture: true });
    window.addEventListener('keydown', (e) => this.onWatchKey(e));
    this.help = new HelpOverlay(root, this.store, () => (this.inMatch ? this.view.surface : null), (open) => this.input.setEnabled(!open));
    this.store.subscribe((s) => this.applySettings(s));
    document.addEventListener('visibilitychange', () => this.sound.setPaused(document.hidden));
    window.addEventListener('resize', () => this.renderer.resize());
    this.renderer.resize();
    requestAnimationFrame((t) => this.frame(t));
  }

  /**
   * The connection line: nothing while live; after a drop "Connection lost (why) — rejoining in
   * N s, attempt k" with the network layer's reason and retry timer ("rejoining now" while the
   * rejoin is on the wire), and why the session ended when it gave up. `#status[data-state]`
   * carries the state for tests.
   */
  private connectionStatus(v: MatchView): void {
    const c = v.connection?.(performance.now());
    const state = c?.state ?? (v.live ? 'live' : 'connecting');
    this.status.dataset['state'] = state;
    if (v.live && state === 'live') {
      this.wasLive = true;
      this.showStatus(null);
      return;
    }
    const d = this.spectatorDelay;
    if (d !== null && !this.wasLive && state === 'live') {
      // welcomed, and the delayed match has not reached its spectators yet
      this.showStatus(spectatorWaitText(d.seconds, (d.startsAtMs - performance.now()) / 1000));
      return;
    }
    const why = c !== undefined && c.problem !== null ? ` (${c.problem.text || c.problem.name})` : '';
    const attempt = c !== undefined && c.attempt > 0 ? `, attempt ${c.attempt}` : '';
    if (state === 'closed') {
      this.showStatus(`Disconnected${why}. Reload the page to rejoin.`);
    } else if (state === 'reconnecting') {
      // A rejoin is under way, even if no frame sampled the live state before the drop (a busy
      // machine): the dialling that follows keeps the reason and the attempt on the line.
      this.wasLive = true;
      const secs = c !== undefined && c.retryInMs !== null ? Math.ceil(c.retryInMs / 1000) : 0;
      this.showStatus(`Connection lost${why} — rejoining ${secs > 0 ? `in ${secs} s` : 'now'}${attempt}…`);
    } else if (this.wasLive && state === 'live') {
      this.showStatus('Rejoined — waiting for the next snapshot…');
    } else if (this.wasLive) {
      // dialling, or the rejoin on the wire: the reason and the attempt stay on the line
      this.showStatus(`Connection lost${why} — rejoining now${attempt}…`);
    } else {
      this.showStatus('Connecting…');
    }
  }

  /** Set while the status line shows a rendering failure (cleared once the renderer is back). */
  private renderFailed = false;

  private fatal(e: unknown): void {
    const msg = e instanceof ShaderError ? e.listing : e instanceof Error ? e.message : String(e);
    console.error(msg);
    this.renderFailed = true;
    this.status.dataset['state'] = 'render-error';
    this.showStatus(`Rendering failed: ${e instanceof Error ? e.message : String(e)}`);
  }

  showStatus(text: string | null): void {
    this.status.textContent = text ?? '';
    this.status.classList.toggle('hidden', text === null);
  }

  /**
   * This spectator watches a match `seconds` late, which starts for it in `startsInSeconds`
   * (the lobby's figures): the HUD badge, and the wait on the status line until then.
   */
  setSpectatorDelay(seconds: number, startsInSeconds: number): void {
    this.spectatorDelay = seconds > 0 ? { seconds, startsAtMs: performance.now() + startsInSeconds * 1000 } : null;
    this.hudDelay.textContent = delayBadge(seconds);
    this.hudDelay.classList.toggle('hidden', seconds <= 0);
  }

  /** Show a match (live or demo). */
  setView(view: MatchView, connection: Connection | null, settings: Partial<ViewSettings>, inMatch: boolean, steer?: (bits: number) => void): void {
    this.connection?.close();
    this.view = view;
    this.connection = connection;
    this.demoSteer = steer ?? null;
    this.inMatch = inMatch;
    this.wasLive = false;
    this.lastButtons = -1;
    this.settings = { ...this.settings, ...settings };
    this.root.classList.toggle('split', this.settings.split);
    this.hud.classList.toggle('hidden', !inMatch);
    this.controls.classList.toggle('hidden', !inMatch);
    this.touch.classList.toggle('hidden', !inMatch || view.mySlot === null);
    this.syncControls();
    this.feedback.reset(inMatch);
    this.scene.watch = -1;
    this.lastHud = 0; // the HUD follows at the next frame
    this.help.sync();
    if (inMatch && !this.store.value.helpSeen) {
      this.help.open(); // the first visit: the controls and the surface, once
    }
  }

  /** Show another view of the same match, keeping the connection and the settings (the instant replay, replay/rewind.ts). */
  swapView(view: MatchView): void {
    this.view = view;
    this.wasLive = false;
    this.lastHud = 0;
  }

  /** A settings change (from the help overlay or the controls): keys, sound, the mute button. */
  private applySettings(s: Settings): void {
    const keys = JSON.stringify(s.bindings);
    if (keys !== this.appliedKeys) {
      this.appliedKeys = keys; // only a real change releases the keys held
      this.input.setBindings(s.bindings);
    }
    this.sound.setVolume(s.volume);
    this.sound.setMuted(s.muted);
    this.syncControls();
  }

  /** Entities read for the own ship's pose (reused). */
  private readonly ownScratch: ViewEntity[] = [];

  /** The own ship's pose as drawn now, or null (a spectator, a ship that is down). */
  private ownShipPose(): ViewEntity['pose'] | null {
    const slot = this.view.mySlot;
    if (!this.inMatch || slot === null) return null;
    const n = this.view.entities(performance.now(), this.ownScratch);
    for (let i = 0; i < n; i++) {
      const e = this.ownScratch[i] as ViewEntity;
      if (e.kind === 'ship' && e.slot === slot) return e.pose;
    }
    return null;
  }

  /** Whether the own ship is there to fire and thrust (a player in a match, alive). */
  private canAct(): boolean {
    const slot = this.view.mySlot;
    if (!this.inMatch || slot === null || this.help.isOpen) {
      return false;
    }
    return this.view.players().some((p) => p.slot === slot && p.alive);
  }

  /** The panels of the current settings. */
  private panelViews(): PanelView[] {
    const s = this.settings;
    const rects = this.renderer.panelRects(s.split);
    const kappas = s.split ? SPLIT_KAPPAS : [s.kappa];
    return kappas.map((kappa, i) => ({
      kappa,
      projection: s.projection,
      camera: s.camera,
      widthPx: rects[i]?.w ?? this.canvas.width,
      heightPx: rects[i]?.h ?? this.canvas.height,
    }));
  }

  private frame(t: number): void {
    requestAnimationFrame((tt) => this.frame(tt));
    if (this.lastFrame > 0) {
      const dt = t - this.lastFrame;
      if (dt > 0) {
        this.fps = this.fps === 0 ? 1000 / dt : this.fps * 0.9 + (1000 / dt) * 0.1;
      }
    }
    this.lastFrame = t;
    const buttons = this.inMatch ? this.input.buttons() : 0;
    if (buttons !== this.lastButtons) {
      this.connection?.setButtons(buttons);
      this.demoSteer?.(buttons);
      this.lastButtons = buttons;
    }
    this.shipSounds.update(t, buttons, buttons !== 0 && this.canAct());
    this.drawNow(performance.now());
    if (this.renderFailed && this.renderer.ready) {
      this.renderFailed = false;
      delete this.status.dataset['state'];
      this.showStatus(null);
    }
    if (t - this.lastHud > 250) {
      this.lastHud = t;
      this.updateHud();
    }
  }

  /** Build and draw one frame now (also used by the debug hook's pixel check). */
  drawNow(nowMs: number): void {
    this.panels = this.panelViews();
    const r = this.renderer;
    r.setBodyShapes(this.view.shapes as never);
    this.panels.forEach((p, i) => r.setPanelDomain(i, p.kappa));
    const t0 = performance.now();
    this.feedback.beforeFrame(this.view, nowMs);
    this.scene.build(this.view, this.panels, r.shapes, this.settings.overlays, nowMs, this.feedback.particles);
    if (this.inMatch) this.feedback.afterFrame(this.view, this.scene, r.panelRects(this.settings.split), this.canvas);
    const t1 = performance.now();
    r.render(this.scene, this.panels);
    const t2 = performance.now();
    this.buildMs = this.buildMs * 0.9 + (t1 - t0) * 0.1;
    this.renderMs = this.renderMs * 0.9 + (t2 - t1) * 0.1;
  }

  /**
   * The watch key (C): a viewer without a ship of its own (out of lives, respawning, spectating)
   * has the follow camera move to the next flying ship (render/follow.ts).
   */
  private onWatchKey(e: KeyboardEvent): void {
    if (e.code !== WATCH_KEY || e.repeat || e.ctrlKey || e.metaKey || e.altKey || !this.inMatch || typing(e.target)) return;
    const players = this.view.players();
    const me = players.find((p) => p.slot === this.view.mySlot);
    if (me?.alive === true) return;
    this.scene.watch = nextWatched(
      this.scene.watch,
      players.filter((p) => p.alive).map((p) => p.slot),
    );
  }

  private updateHud(): void {
    const v = this.view;
    const sim = SURFACE_KAPPA[v.surface];
    const shown = this.settings.split ? 'all three, side by side (split view)' : geometryLabel(this.settings.kappa);
    this.hudGeo.replaceChildren(el('div', 'sim', `Simulated: ${geometryLabel(sim)}`), el('div', 'shown', `Shown: ${shown}`));
    this.hudGeo.dataset['sim'] = String(sim);
    this.hudGeo.dataset['shown'] = this.settings.split ? 'split' : String(this.settings.kappa);
    const ping = Number.isFinite(v.rttMs) ? `${Math.round(v.rttMs)} ms` : '—';
    const via = v.transport === undefined || v.transport === '' ? '' : ` · ${v.transport.toUpperCase()}`;
    this.hudNet.dataset['transport'] = v.transport ?? '';
    this.hudNet.textContent = `ping ${ping}${via} · ${v.spectators} watching · ${this.fps.toFixed(0)} fps · ${this.renderer.stats.drawCalls} draw calls`;
    this.hudPlayers.replaceChildren(
      ...v.players().map((p) => {
        const row = el('div', `player${p.slot === v.mySlot ? ' me' : ''}${p.connected ? '' : ' gone'}`);
        row.textContent = `${p.slot === v.mySlot ? '▶ ' : ''}${p.name} — ${p.score} pts · ${'♥'.repeat(Math.max(0, Math.min(9, p.lives)))}${playerStatus(p.alive, p.lives)}`;
        return row;
      }),
    );
    this.chirality.classList.toggle('hidden', !(v.mySlot !== null && v.mirrored()));
    if (this.inMatch && this.connection !== null && !this.renderFailed) {
      this.connectionStatus(v);
    }
    // panel labels (split view)
    const rects = this.renderer.panelRects(this.settings.split);
    const dpr = this.canvas.width / Math.max(1, this.canvas.clientWidth);
    this.labels.replaceChildren(
      ...this.panels.map((p, i) => {
        const r = rects[i];
        const l = el('div', 'panel-label', this.settings.split ? geometryLabel(p.kappa) : '');
        if (r !== undefined) {
          l.style.left = `${r.x / dpr + 8}px`;
          l.style.width = `${r.w / dpr - 16}px`;
        }
        return l;
      }),
    );
    if (this.settings.overlays) {
      this.teach.classList.remove('hidden');
      const k = this.settings.split ? 0 : this.settings.kappa;
      const lines = (this.settings.split ? SPLIT_KAPPAS : [k]).map((kk) => {
        const s = surfaceForKappa(kk);
        const gb = gaussBonnet(s, domainShape(s), kk);
        const f = (x: number): string => x.toFixed(3);
        const boundary =
          gb.corners > 0
            ? `Σ angles − (n−2)π = ${f(gb.angleSum)} − ${gb.corners - 2}π = ${f(gb.boundaryTerm)}`
            : `2π − ∮k_g = ${f(gb.boundaryTerm)}`;
        return `κ = ${kk.toFixed(2)}: area A = ${f(gb.area)}, κ·A = ${f(gb.curvatureIntegral)}; ${boundary}; glued (${s.name}, χ = ${s.chi}): 2πχ = ${f(gb.twoPiChi)}`;
      });
      this.teach.replaceChildren(
        el('div', 'teach-title', 'Gauss–Bonnet · white: heading geodesic · green: geodesic circle r = 0.5'),
        ...lines.map((line) => el('div', 'teach-line', line)),
      );
    } else {
      this.teach.classList.add('hidden');
    }
  }

  // ---- controls ----
  private kappaSlider!: HTMLInputElement;
  private kappaValue!: HTMLElement;
  private projSlider!: HTMLInputElement;
  private camButton!: HTMLButtonElement;
  private overlayButton!: HTMLButtonElement;
  private muteButton!: HTMLButtonElement;
  private viewButtons: HTMLButtonElement[] = [];

  private buildControls(): void {
    const c = this.controls;
    const row = (label: string): HTMLElement => {
      const r = el('div', 'row');
      r.append(el('span', 'label', label));
      c.append(r);
      return r;
    };
    const views = row('Show in');
    // One button per surface, by increasing κ ("κ −1", "κ 0", "κ +1"), then the split view.
    const kappaText = (k: number): string => `κ ${k < 0 ? '−' : k > 0 ? '+' : ''}${Math.abs(k)}`;
    const byKappa = (Object.keys(SURFACE_KAPPA) as SurfaceName[]).sort((a, b) => SURFACE_KAPPA[a] - SURFACE_KAPPA[b]);
    const choices: { id: string; text: string; kappa: number | null }[] = [
      ...byKappa.map((n) => ({ id: `view-${n}`, text: kappaText(SURFACE_KAPPA[n]), kappa: SURFACE_KAPPA[n] })),
      { id: 'view-split', text: 'split', kappa: null },
    ];
    for (const ch of choices) {
      const b = el('button', 'view-btn', ch.text);
      b.id = ch.id;
      b.addEventListener('click', () => {
        if (ch.kappa === null) {
          this.settings.split = true;
        } else {
          this.settings.split = false;
          this.settings.kappa = ch.kappa;
        }
        this.changed({ split: this.settings.split, ...(ch.kappa === null ? {} : { kappa: ch.kappa }) });
      });
      this.viewButtons.push(b);
      views.append(b);
    }
    const kr = row('κ shown');
    this.kappaSlider = el('input');
    this.kappaSlider.id = 'kappa-slider';
    Object.assign(this.kappaSlider, { type: 'range', min: '-1', max: '1', step: '0.01' });
    this.kappaSlider.addEventListener('input', () => {
      this.settings.split = false;
      this.settings.kappa = Number(this.kappaSlider.value);
      this.changed({ split: false, kappa: this.settings.kappa });
    });
    this.kappaValue = el('span', 'value');
    kr.append(this.kappaSlider, this.kappaValue);
    const pr = row('Projection');
    this.projSlider = el('input');
    this.projSlider.id = 'proj-slider';
    Object.assign(this.projSlider, { type: 'range', min: '0', max: '1', step: '0.01' });
    this.projSlider.addEventListener('input', () => {
      this.settings.projection = Number(this.projSlider.value);
      this.changed({ projection: this.settings.projection });
    });
    pr.append(el('span', 'tick', 'Klein'), this.projSlider, el('span', 'tick', 'Gans'));
    const tr = row('');
    this.camButton = el('button', 'toggle');
    this.camButton.id = 'camera-toggle';
    this.camButton.addEventListener('click', () => {
      this.settings.camera = this.settings.camera === 'domain' ? 'follow' : 'domain';
      this.changed({ camera: this.settings.camera });
    });
    this.overlayButton = el('button', 'toggle');
    this.overlayButton.id = 'overlay-toggle';
    this.overlayButton.addEventListener('click', () => {
      this.settings.overlays = !this.settings.overlays;
      this.changed({ overlays: this.settings.overlays });
    });
    const share = el('button', 'toggle', 'copy link');
    share.id = 'share';
    share.addEventListener('click', () => {
      void navigator.clipboard?.writeText(location.href).catch(() => undefined);
      share.textContent = 'link copied';
      setTimeout(() => (share.textContent = 'copy link'), 1500);
    });
    const lobby = el('a', 'toggle', 'lobby');
    lobby.setAttribute('href', '/');
    tr.append(this.camButton, this.overlayButton, share, lobby);
    const sr = row('');
    this.muteButton = el('button', 'toggle');
    this.muteButton.id = 'mute-toggle';
    this.muteButton.setAttribute('aria-label', 'Mute');
    this.muteButton.addEventListener('click', () => this.store.update({ muted: !this.store.value.muted }));
    const help = el('button', 'toggle', '? help');
    help.id = 'help-button';
    help.addEventListener('click', () => this.help.open());
    sr.append(this.muteButton, help);
    this.syncControls();
  }

  private buildTouch(): void {
    const pads: [string, number, string][] = [
      ['◀', 1, 'Turn left'],
      ['▶', 2, 'Turn right'],
      ['▲', 4, 'Thrust'],
      ['●', 8, 'Fire'],
    ];
    for (const [text, bit, label] of pads) {
      const b = el('button', 'pad', text);
      b.setAttribute('aria-label', label);
      this.input.bindTouch(b, bit);
      this.touch.append(b);
    }
  }

  /** A view control changed `remember` (what the user chose, saved for the next visit). */
  private changed(remember: Partial<Settings>): void {
    this.root.classList.toggle('split', this.settings.split);
    this.syncControls();
    this.lastHud = 0;
    if (this.inMatch) {
      this.store.update(remember);
      const s = this.settings;
      const named = surfaceOfKappa(s.kappa);
      const url = formatUrl({
        ...this.url,
        view: s.split ? 'split' : named,
        kappa: s.split || named !== null ? null : s.kappa,
        camera: s.camera,
        projection: s.projection === 0.5 ? null : s.projection,
        overlays: s.overlays,
      });
      history.replaceState(null, '', url);
    }
  }

  private syncControls(): void {
    const s = this.settings;
    this.kappaSlider.value = String(s.kappa);
    this.kappaValue.textContent = s.split ? 'split' : s.kappa.toFixed(2);
    this.projSlider.value = String(s.projection);
    this.camButton.textContent = s.camera === 'domain' ? 'camera: whole domain' : 'camera: follow ship';
    this.overlayButton.textContent = s.overlays ? 'teaching overlays: on' : 'teaching overlays: off';
    const muted = this.store.value.muted;
    this.muteButton.textContent = muted ? 'sound: off' : 'sound: on';
    this.muteButton.setAttribute('aria-pressed', String(muted));
    const named = surfaceOfKappa(s.kappa);
    const active = s.split ? 'view-split' : named !== null ? `view-${named}` : '';
    for (const b of this.viewButtons) {
      b.classList.toggle('active', b.id === active);
    }
  }

  /** The sim surface of the current view. */
  simSurface(): SurfaceName {
    return this.view.surface;
  }

  /** The shown entities of panel p (after the §8 (i) mapping), for the debug hook. */
  shownCount(p: number): number {
    return this.scene.panelBodies[p] ?? 0;
  }

  /** Surface constants for the debug hook. */
  simChartRadius(): number {
    return surfaceOf(this.view.surface).chartCircumradius;
  }
}
