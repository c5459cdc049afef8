/**
 * The read-only debug hook for tests: `window.__kappa`. Nothing here changes the game; the
 * methods read the current frame (and `pixels()` draws one more to read it back).
 */

import type { App } from './app';
import type { DebugEntity } from '../render/scene';

export interface KappaDebug {
  /** The entities of the last frame, in the simulated surface's chart. */
  entities(): DebugEntity[];
  readonly drawCalls: number;
  readonly instances: number;
  readonly fps: number;
  /** Smoothed CPU milliseconds per frame: scene build, GL submission. */
  readonly cpuMs: { build: number; render: number };
  /** What is shown: settings, sim surface, panels. */
  readonly view: { split: boolean; kappa: number; projection: number; camera: string; overlays: boolean; sim: string; simKappa: number };
  readonly mySlot: number | null;
  readonly live: boolean;
  readonly inMatch: boolean;
  /** Bodies drawn per panel (ghosts and tiled copies included). */
  shown(): number[];
  /** Draw a frame now and read its pixels back: non-blank and glued-edge-coloured counts. */
  pixels(): { width: number; height: number; nonBlank: number; boundary: number };
  readonly webgl2: boolean;
  readonly contextRestores: number;
  /** Lose and restore the GL context (tests the recovery path). */
  loseContext(): boolean;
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
    get fps() {
      return app.fps;
    },
    get cpuMs() {
      return { build: app.buildMs, render: app.renderMs };
    },
    get view() {
      const s = app.settings;
      const sim = app.view.surface;
      return { ...s, sim, simKappa: sim === 'torus' ? 0 : sim === 'elliptic' ? 1 : -1 };
    },
    get mySlot() {
      return app.view.mySlot;
    },
    get live() {
      return app.view.live;
    },
    get inMatch() {
      return app.inMatch;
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
  };
  Object.defineProperty(window, '__kappa', { value: Object.freeze(hook), configurable: true });
}
