/**
 * Frames per second and draw calls of a standard-size scene (8 ships, 48 rocks, 128 bullets: the
 * demo view at the sim's standard counts) in headless Chromium on SwiftShader at 1280×720.
 *
 * Run with (from the repository root, after `npm run build -w client`):
 *
 *     npm run bench:fps -w client          # = node --import tsx tests/e2e/bench-fps.mts
 *
 * Prints one line per view (domain view of each surface, the split view, the follow camera)
 * with fps (mean over BENCH_SECONDS, default 5), draw calls and instances per frame. Figures,
 * never assertions.
 */

import { launch, newPage, serveStatic, waitForHook } from './config.mts';

const SECONDS = Number(process.env['BENCH_SECONDS'] ?? 5);
const SCENE = 'ships=8&rocks=48&bullets=128';
const VIEWS: [string, string][] = [
  ['genus2 domain', `demo=genus2&${SCENE}`],
  ['torus domain', `demo=torus&${SCENE}`],
  ['elliptic domain', `demo=elliptic&${SCENE}`],
  ['genus2 sim, split view', `demo=genus2&view=split&${SCENE}`],
  ['genus2 follow ({8,8} tiling)', `demo=genus2&cam=follow&${SCENE}`],
  ['torus sim shown in κ=−1', `demo=torus&view=genus2&${SCENE}`],
];

const server = await serveStatic();
const browser = await launch();
const errors: string[] = [];
try {
  const page = await newPage(browser, errors, 'bench');
  console.log(`bench-fps: 1280x720, headless Chromium (SwiftShader), ${SECONDS}s per view, scene 8 ships + 48 rocks + 128 bullets`);
  for (const [label, query] of VIEWS) {
    await page.goto(`${server.base}/?${query}`);
    await waitForHook(page);
    await page.waitForTimeout(1000); // warm-up
    // a string, not a function: tsx would wrap inner functions in a helper the page lacks
    const r = (await page.evaluate(`(async () => {
      const k = window.__kappa;
      let frames = 0, maxCalls = 0, instances = 0;
      const t0 = performance.now();
      await new Promise((resolve) => {
        const tick = () => {
          frames++;
          maxCalls = Math.max(maxCalls, k.drawCalls);
          instances = k.instances;
          if (performance.now() - t0 < ${SECONDS * 1000}) requestAnimationFrame(tick); else resolve();
        };
        requestAnimationFrame(tick);
      });
      return { fps: (frames * 1000) / (performance.now() - t0), maxCalls, instances, entities: k.entities().length };
    })()`)) as { fps: number; maxCalls: number; instances: number; entities: number };
    console.log(`${label.padEnd(32)} ${r.fps.toFixed(1).padStart(6)} fps   ${r.maxCalls} draw calls   ${r.instances} instances   ${r.entities} entities`);
  }
  if (errors.length > 0) {
    console.log(`console errors:\n${errors.join('\n')}`);
  }
} finally {
  await browser.close();
  await server.close();
}
