/**
 * The debug hook for tests: `window.__kappa`. Nothing here changes the game; the methods read the
 * current frame (and `pixels()` draws one more to read it back); `explode(n)` adds debris bursts
 * to what is drawn (the fps bench's live explosions; no game state changes). Two test hooks touch the
 * renderer only: `loseContext()` and `injectShaderModule()` exercise the recovery and the
 * compile-error paths in a real browser. The sound: the engine's state, and any sound rendered
 * offline through the game's own synth graph (its loudness), for the audio browser test. The
 * network: held frames, snapshot gaps, transport and RTT (browser tests, the link bench).
 */

import { type Loudness, type OfflineOptions, renderOffline } from '../audio/offline';
import { SOUND_NAMES, type SoundName } from '../audio/sounds';
import { SURFACE_KAPPA } from '../content.generated';
import type { App } from './app';
import type { GapSummary } from '../net/gaps';
import { ShaderError } from '../render/gl';
import type { DebugEntity } from '../render/scene';
import type { ExplosionInfo } from './hud';
import { FILL_PROGRAM, OUTLINE_PROGRAM, SEGMENT_PROGRAM, SHADER_MODULES } from '../render/shaders';
import { parseModule } from '../render/shaderlib';

export interface KappaDebug {
  /** The entities of the last frame, in the simulated surface's chart. */
  entities(): DebugEntity[];
  readonly drawCalls: number;
  readonly instances: number;
  /** Quads and triangles drawn in the last frame. */
  readonly pieces: number;
  readonly fps: number;
  /** Smoothed CPU milliseconds per frame: scene build, GL submission. */
  readonly cpuMs: { build: number; render: number };
  /** What is shown: settings, sim surface, panels. */
  readonly view: { split: boolean; kappa: number; projection: number; camera: string; overlays: boolean; sim: string; simKappa: number };
  readonly mySlot: number | null;
  readonly live: boolean;
  /** The tick the view draws (a live match: the server's, behind by the view's delay; the instant replay: the replayed one). */
  readonly displayTick: number;
  readonly inMatch: boolean;
  /**
   * Feedback: live debris particles and the debris instances drawn in the last frame, explosions
   * so far and the last one (sim chart position; `screen`: where it is drawn in panel 0, CSS
   * pixels from the page's top left, null if not placed), the kill feed's lines, the wave banner
   * and respawn line shown ('' when hidden), the results table's rows (cells; empty when hidden)
   * and countdown line, the slot the watcher camera prefers (−1: the first ship), and the score
   * pop-ups placed on the canvas now (text, centre in CSS pixels from the page's top left).
   */
  feedback(): {
    particles: number;
    debris: number;
    explosions: number;
    lastExplosion: (ExplosionInfo & { screen: { x: number; y: number } | null }) | null;
    feed: string[];
    banner: string;
    respawn: string;
    tags: string[];
    results: string[][];
    nextRound: string;
    watch: number;
    popups: { text: string; x: number; y: number }[];
  };
  /**
   * Draw a frame now with the debris and again without it, and count the pixels of the box of
   * half-size `r` around CSS point (x, y) that differ: > 0 where debris is drawn there.
   */
  debrisPixels(x: number, y: number, r: number): number;
  /**
   * Debris bursts at the first `n` rocks of the last frame (each as a destroyed rock of its size
   * would explode), drawn from the next frame on; how many were started.
   */
  explode(n: number): number;
  /** Bodies drawn per panel (ghosts and tiled copies included). */
  shown(): number[];
  /** Draw a frame now and read its pixels back: non-blank and glued-edge-coloured counts. */
  pixels(): { width: number; height: number; nonBlank: number; boundary: number };
  readonly webgl2: boolean;
  readonly contextRestores: number;
  /** Lose and restore the GL context (tests the recovery path). */
  loseContext(): boolean;
  /** The source of a shader module (`kappa`, `panel`, `tables`, `line`). */
  shaderModule(name: string): string | null;
  /**
   * Compile every program with `source` (a module with its `// @module NAME` header) in place of
   * the module of that name, in this page's WebGL2 context: the first error's message and its
   * numbered listing, or null if all compile. Nothing drawn changes.
   */
  compileWithModule(source: string): { message: string; listing: string } | null;
  /**
   * Rebuild the renderer with `source` in place of its module (null: the repository's modules
   * again). A failure goes the way a real one does: the numbered listing to the console, the
   * message to the status line.
   */
  injectShaderModule(source: string | null): void;
  /** The sound engine: context running, volume, mute, the master gain, voices and shots played. */
  readonly audio: { running: boolean; volume: number; muted: boolean; gain: number; voices: number; maxVoices: number; played: number; dropped: number; thrusting: boolean };
  /**
   * Play a one-shot on the live engine, as the match's events will (bearing and distance from
   * the own ship); whether it started. Nothing in the game changes.
   */
  playSound(name: string, bearing?: number, distance?: number): boolean;
  /** Render a sound offline (an `OfflineAudioContext`, the game's graph) and measure it. */
  renderSound(name: string, opts?: OfflineOptions): Promise<Loudness>;
  /** Whether the help overlay is open. */
  readonly helpOpen: boolean;
  /**
   * Frames drawn in the match and those at which the remote entities had no snapshot to
   * interpolate to (net/held.ts); null for a view without snapshots (the demo).
   */
  readonly heldFrames: { frames: number; held: number } | null;
  /** The transport the view's session uses (`ws`, `wt`; `''`: none, e.g. the demo) and its smoothed RTT, ms (NaN before a sample). */
  readonly net: { transport: string; rttMs: number };
  /**
   * The gaps between complete snapshot tables arriving (net/gaps.ts) after the first `from`
   * (a `count` read earlier; default 0): count, p50, p99, max ms; null without a connection.
   */
  snapshotGaps(from?: number): GapSummary | null;
}

function isSoundName(name: string): name is SoundName {
  return (SOUND_NAMES as readonly string[]).includes(name);
}

export function installDebugHook(app: App): void {
  const hook: KappaDebug = {
    entities: () => app.scene.debugEntities(),
    get drawCalls() {
      return app.renderer.stats.drawCalls;
    },
    get instances() {
      return app.renderer.stats.instances;
    },
    get pieces() {
      return app.renderer.stats.pieces;
    },
    get fps() {
      return app.fps;
    },
    get cpuMs() {
      return { build: app.buildMs, render: app.renderMs };
    },
    get view() {
      const s = app.settings;
      const sim = app.view.surface;
      return { ...s, sim, simKappa: SURFACE_KAPPA[sim] };
    },
    get mySlot() {
      return app.view.mySlot;
    },
    get displayTick() {
      return app.view.displayTick;
    },
    get live() {
      return app.view.live;
    },
    get inMatch() {
      return app.inMatch;
    },
    feedback: () => {
      const hud = app.feedback;
      const last = hud.lastExplosion;
      const text = (id: string): string => {
        const e = document.getElementById(id);
        return e === null || e.classList.contains('hidden') ? '' : (e.textContent ?? '');
      };
      const tags = [...document.querySelectorAll<HTMLElement>('#tags .tag')].filter((t) => !t.hidden).map((t) => t.textContent ?? '');
      return {
        particles: hud.particles.update(performance.now()),
        debris: app.scene.debrisCount,
        explosions: hud.explosions,
        lastExplosion: last === null ? null : { ...last, screen: hud.screenOfPoint(app.view, app.scene, app.renderer.panelRects(app.settings.split), app.canvas, last.x, last.y) },
        feed: [...hud.feed],
        banner: text('wave-banner'),
        respawn: text('respawn'),
        tags,
        results: hud.results.visible
          ? [...document.querySelectorAll<HTMLTableRowElement>('#results tbody tr')].map((tr) => [...tr.cells].map((c) => c.textContent ?? ''))
          : [],
        nextRound: hud.results.visible ? (document.querySelector('#results .results-next')?.textContent ?? '') : '',
        watch: app.scene.watch,
        popups: [...document.querySelectorAll<HTMLElement>('#popups-placed .popup')]
          .filter((p) => !p.hidden)
          .map((p) => {
            const b = p.getBoundingClientRect();
            return { text: p.textContent ?? '', x: b.x + b.width / 2, y: b.y + b.height / 2 };
          }),
      };
    },
    explode: (n) => {
      let k = 0;
      const now = performance.now();
      const scene = app.scene;
      for (let i = 0; i < scene.entityCount && k < n; i++) {
        const e = scene.entities[i];
        if (e === undefined || e.kind !== 'rock') continue;
        app.feedback.explode(e.pose, 'rock', e.size, -1, app.view.displayTick, now);
        k++;
      }
      return k;
    },
    debrisPixels: (x, y, r) => {
      const dpr = app.canvas.width / Math.max(1, app.canvas.clientWidth);
      const box = (): Uint8Array => app.renderer.readBox((x - r) * dpr, app.canvas.height - (y + r) * dpr, 2 * r * dpr, 2 * r * dpr);
      const now = performance.now();
      const pool = app.feedback.particles;
      app.drawNow(now);
      const withDebris = box();
      pool.visible = false;
      try {
        app.drawNow(now);
      } finally {
        pool.visible = true;
      }
      const without = box();
      let differ = 0;
      for (let i = 0; i < withDebris.length; i += 4) {
        const d = Math.abs((withDebris[i] as number) - (without[i] as number)) + Math.abs((withDebris[i + 1] as number) - (without[i + 1] as number)) + Math.abs((withDebris[i + 2] as number) - (without[i + 2] as number));
        if (d > 24) differ++;
      }
      return differ;
    },
    shown: () => [0, 1, 2].slice(0, app.settings.split ? 3 : 1).map((p) => app.shownCount(p)),
    pixels: () => {
      app.drawNow(performance.now());
      return app.renderer.pixelStats();
    },
    get webgl2() {
      return app.renderer.gl instanceof WebGL2RenderingContext;
    },
    get contextRestores() {
      return app.renderer.restores;
    },
    loseContext: () => app.renderer.simulateContextLoss(),
    shaderModule: (name) => SHADER_MODULES.get(name)?.source ?? null,
    compileWithModule: (source) => {
      const m = parseModule(source);
      for (const prog of [OUTLINE_PROGRAM, FILL_PROGRAM, SEGMENT_PROGRAM]) {
        try {
          app.renderer.compileProgram(prog, [m]);
        } catch (e) {
          if (e instanceof ShaderError) {
            return { message: e.message, listing: e.listing };
          }
          return { message: e instanceof Error ? e.message : String(e), listing: '' };
        }
      }
      return null;
    },
    injectShaderModule: (source) => app.renderer.setShaderModules(source === null ? null : [parseModule(source)]),
    get audio() {
      const e = app.sound;
      return { running: e.running, volume: e.volume, muted: e.muted, gain: e.gain, voices: e.voices, maxVoices: e.maxVoices, played: e.played, dropped: e.dropped, thrusting: e.thrusting };
    },
    playSound: (name, bearing = 0, distance = 0) => isSoundName(name) && app.sound.play(name, { bearing, distance }),
    renderSound: (name, opts) => (isSoundName(name) ? renderOffline(name, opts) : Promise.reject(new Error(`no sound named ${name}`))),
    get helpOpen() {
      return app.help.isOpen;
    },
    get heldFrames() {
      return app.view.heldFrames?.() ?? null;
    },
    get net() {
      return { transport: app.view.transport ?? '', rttMs: app.view.rttMs };
    },
    snapshotGaps: (from) => app.connection?.gaps?.summary(from) ?? null,
  };
  Object.defineProperty(window, '__kappa', { value: Object.freeze(hook), configurable: true });
}
