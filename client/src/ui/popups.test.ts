// Score pop-ups: the pure placement (anchor → page, rise, fade, reduced motion, panels), and the
// anchor taken through the scene's own projection in follow and split views of every κ.

import { describe, expect, it } from 'vitest';
import { panelRects } from '../render/camera';
import { DemoMatchView, STANDARD_SHAPES } from '../render/demo';
import { type PanelView, SceneBuilder } from '../render/scene';
import { ShapeTables } from '../render/shapetables';
import { surface as surfaceOf } from '../geom/surface';
import { POPUP_MS, POPUP_RISE_PX, type Place, panelToCss, popupPlace } from './popups';

const place = (): Place => ({ x: 0, y: 0, opacity: 0 });
const full = { x: 0, y: 0, w: 1280, h: 720 };

describe('pop-up placement', () => {
  it('starts on its anchor, rises and fades over its life, and ends', () => {
    const at = [100, 50];
    const p = place();
    expect(popupPlace(full, at, 720, 1, 0, false, p)).toBe(true);
    // 100 px right of and 50 px above the centre, in CSS px from the top left
    expect([p.x, p.y, p.opacity]).toEqual([740, 310, 1]);
    const ys: number[] = [];
    const alphas: number[] = [];
    for (let t = 0; t < POPUP_MS; t += 100) {
      expect(popupPlace(full, at, 720, 1, t, false, p)).toBe(true);
      expect(p.x).toBe(740);
      ys.push(p.y);
      alphas.push(p.opacity);
    }
    for (let i = 1; i < ys.length; i++) {
      expect(ys[i]).toBeLessThan(ys[i - 1] as number);
      expect(alphas[i]).toBeLessThanOrEqual(alphas[i - 1] as number);
    }
    expect(310 - (ys.at(-1) as number)).toBeLessThanOrEqual(POPUP_RISE_PX);
    expect(310 - (ys.at(-1) as number)).toBeGreaterThan(0.9 * POPUP_RISE_PX);
    expect(alphas.at(-1)).toBeLessThan(0.15);
    expect(popupPlace(full, at, 720, 1, POPUP_MS, false, p)).toBe(false);
    expect(popupPlace(full, at, 720, 1, -1, false, p)).toBe(false);
  });

  it('with reduced motion it stays on its anchor and only fades', () => {
    const p = place();
    for (let t = 0; t < POPUP_MS; t += 150) {
      expect(popupPlace(full, [-20, -30], 720, 1, t, true, p)).toBe(true);
      expect([p.x, p.y]).toEqual([620, 390]);
    }
    expect(p.opacity).toBeLessThan(1);
  });

  it('is hidden when its anchor is outside the panel, and scales framebuffer px to CSS px', () => {
    const p = place();
    expect(popupPlace(full, [641, 0], 720, 1, 0, false, p)).toBe(false);
    expect(popupPlace(full, [0, -361], 720, 1, 0, false, p)).toBe(false);
    // the right third of a split 1920×1080 canvas at dpr 2
    const r = { x: 1280, y: 0, w: 640, h: 1080 };
    panelToCss(r, [10, 20], 1080, 2, p);
    expect([p.x, p.y]).toEqual([(1280 + 320 + 10) / 2, (1080 - 540 - 20) / 2]);
  });
});

describe('pop-ups anchored through the scene projection', () => {
  for (const [name, kappa] of [
    ['torus', 0],
    ['elliptic', 1],
    ['genus2', -1],
    ['genus2', 0.7],
  ] as const) {
    it(`${name} shown at κ = ${kappa}: a pop-up at the followed ship is at each panel's centre, at a rock where the rock is`, () => {
      const view = new DemoMatchView({ surface: name, ships: 4, rocks: 24, bullets: 0, seed: 3, mySlot: 0 });
      const rects = panelRects(1920, 1080, true);
      const panels: PanelView[] = rects.map((r, i) => ({ kappa, projection: i === 1 ? 0 : 0.5, camera: i === 2 ? 'domain' : 'follow', widthPx: r.w, heightPx: r.h }));
      const t = new ShapeTables();
      t.setBodyShapes(STANDARD_SHAPES);
      panels.forEach((p, i) => t.setPanelDomain(i, p.kappa));
      const scene = new SceneBuilder();
      scene.build(view, panels, t.shapes, false, 1000);
      const sim = surfaceOf(name);
      const own = scene.entities.slice(0, scene.entityCount).find((e) => e.kind === 'ship' && e.slot === 0);
      if (own === undefined) throw new Error('no own ship');
      const at = new Float64Array(2);
      const p = place();
      for (const k of [0, 1]) {
        const r = rects[k] as (typeof rects)[number];
        expect(scene.screenOf(k, sim, own.pose, at)).toBe(true);
        expect(popupPlace(r, at, 1080, 1, 0, true, p)).toBe(true);
        expect(p.x).toBeCloseTo(r.x + r.w / 2, 6);
        expect(p.y).toBeCloseTo(540, 6);
      }
      // a rock's pop-up in every panel that shows it starts exactly where the scene projects it
      const rock = scene.entities.slice(0, scene.entityCount).find((e) => e.kind === 'rock');
      if (rock === undefined) throw new Error('no rock');
      let shown = 0;
      for (let k = 0; k < rects.length; k++) {
        const r = rects[k] as (typeof rects)[number];
        if (!scene.screenOf(k, sim, rock.pose, at) || !popupPlace(r, at, 1080, 1, 0, true, p)) continue;
        shown++;
        const c = panelToCss(r, at, 1080, 1, place());
        expect([p.x, p.y]).toEqual([c.x, c.y]);
        expect(p.x).toBeGreaterThanOrEqual(r.x);
        expect(p.x).toBeLessThanOrEqual(r.x + r.w);
      }
      expect(shown).toBeGreaterThan(0);
    });
  }
});
