/**
 * Frames per second and draw calls of a standard-size scene (8 ships, 48 rocks, 128 bullets: the
 * demo view at the sim's standard counts) in headless Chromium on SwiftShader at 1280×720.
 *
 * Run with (from the repository root, after `npm run build -w client`):
 *
 *     npm run bench:fps -w client          # = node --import tsx tests/e2e/bench-fps.mts
 *     BENCH_RUNS=3 npm run bench:fps -w client
 *     BENCH_VIEWS=explosions npm run bench:fps -w client   # only the views whose label has it
 *
 * Prints one line per view (domain view of each surface, the split view, the follow cameras, a
 * κ morph, and explosions under way: the debug hook's `explode` bursts debris at 8 rocks every
 * 250 ms, which keeps the particle pool full) with fps (mean over BENCH_SECONDS, default 5), draw
 * calls (the most in any frame), instances (tiles, bodies and their copies, free segments) and
 * pieces (quads and triangles) per frame, and for the explosion views the debris drawn (the
 * fewest and most in the frames sampled). With BENCH_RUNS > 1
 * the views are measured that many times, interleaved, and the table gives each view's median
 * and range. The machine's load average is printed before and after: SwiftShader renders on the
 * CPU, so other processes show in the figures. Figures, never assertions.
 */

import { loadavg } from 'node:os';
import { launch, newPage, serveStatic, waitForHook } from './config.mts';

const SECONDS = Number(process.env['BENCH_SECONDS'] ?? 5);
const RUNS = Math.max(1, Number(process.env['BENCH_RUNS'] ?? 1));
const SCENE = 'ships=8&rocks=48&bullets=128';
/** Only the views whose label contains this (all when unset). */
const FILTER = process.env['BENCH_VIEWS'] ?? '';
/** Views with explosions under way: debris bursts at 8 rocks every this many ms. */
const EXPLODE_EVERY_MS = 250;
const ALL_VIEWS: [string, string][] = [
  ['genus2 domain', `demo=genus2&${SCENE}`],
  ['torus domain', `demo=torus&${SCENE}`],
  ['elliptic domain', `demo=elliptic&${SCENE}`],
  ['genus2 sim, split view', `demo=genus2&view=split&${SCENE}`],
  ['genus2 follow ({8,8} tiling)', `demo=genus2&cam=follow&${SCENE}`],
  ['torus sim shown in κ=−1', `demo=torus&view=genus2&${SCENE}`],
  ['torus follow (3×3 tiles)', `demo=torus&cam=follow&${SCENE}`],
  ['torus sim at κ=−0.5 (cross-fade)', `demo=torus&kappa=-0.5&${SCENE}`],
  ['genus2 domain, explosions', `demo=genus2&${SCENE}`],
  ['genus2 split view, explosions', `demo=genus2&view=split&${SCENE}`],
  ['torus follow, explosions', `demo=torus&cam=follow&${SCENE}`],
  ['elliptic domain, explosions', `demo=elliptic&${SCENE}`],
];
const VIEWS = ALL_VIEWS.filter(([label]) => label.includes(FILTER));

interface Sample {
  fps: number;
  debrisMin: number;
  debrisMax: number;
  maxCalls: number;
  instances: number;
  pieces: number;
  entities: number;
}

const load = (): string => loadavg().map((x) => x.toFixed(2)).join(' ');
const server = await serveStatic();
const browser = await launch();
const errors: string[] = [];
const samples = new Map<string, Sample[]>();
try {
  const page = await newPage(browser, errors, 'bench');
  console.log(`bench-fps: 1280x720, headless Chromium (SwiftShader), ${SECONDS}s per view, ${RUNS} run(s), scene 8 ships + 48 rocks + 128 bullets`);
  console.log(`load average (1, 5, 15 min) before: ${load()}`);
  for (let run = 0; run < RUNS; run++) {
    for (const [label, query] of VIEWS) {
      const explode = label.endsWith('explosions');
      await page.goto(`${server.base}/?${query}`);
      await waitForHook(page);
      // explosions start in the warm-up, so the pool is full when the measurement starts
      if (explode) await page.evaluate(`window.__kappaBench = setInterval(() => window.__kappa.explode(8), ${EXPLODE_EVERY_MS})`);
      await page.waitForTimeout(1000); // warm-up
      // a string, not a function: tsx would wrap inner functions in a helper the page lacks
      const r = (await page.evaluate(`(async () => {
        const k = window.__kappa;
        let frames = 0, maxCalls = 0, instances = 0, pieces = 0, debrisMin = Infinity, debrisMax = 0, lastSample = 0;
        const t0 = performance.now();
        await new Promise((resolve) => {
          const tick = () => {
            frames++;
            maxCalls = Math.max(maxCalls, k.drawCalls);
            instances = k.instances;
            pieces = k.pieces;
            const now = performance.now();
            if (${explode} && now - lastSample > 200) {
              lastSample = now;
              const d = k.feedback().debris;
              debrisMin = Math.min(debrisMin, d);
              debrisMax = Math.max(debrisMax, d);
            }
            if (now - t0 < ${SECONDS * 1000}) requestAnimationFrame(tick); else resolve();
          };
          requestAnimationFrame(tick);
        });
        return { fps: (frames * 1000) / (performance.now() - t0), maxCalls, instances, pieces, entities: k.entities().length, debrisMin, debrisMax };
      })()`)) as Sample;
      if (explode) await page.evaluate('clearInterval(window.__kappaBench)');
      const list = samples.get(label) ?? [];
      list.push(r);
      samples.set(label, list);
      if (RUNS > 1) {
        console.log(`  run ${run + 1}: ${label.padEnd(34)} ${r.fps.toFixed(1).padStart(6)} fps`);
      }
    }
  }
  console.log(`load average (1, 5, 15 min) after:  ${load()}`);
  for (const [label] of VIEWS) {
    const list = samples.get(label) ?? [];
    const fps = list.map((s) => s.fps).sort((a, b) => a - b);
    const median = fps[Math.floor((fps.length - 1) / 2)] ?? NaN;
    const last = list[list.length - 1];
    const range = fps.length > 1 ? ` (${(fps[0] ?? NaN).toFixed(1)}–${(fps[fps.length - 1] ?? NaN).toFixed(1)})` : '';
    console.log(
      `${label.padEnd(34)} ${median.toFixed(1).padStart(6)} fps${range}   ${last?.maxCalls} draw calls   ${last?.instances} instances   ${last?.pieces} pieces   ${last?.entities} entities${
        last !== undefined && last.debrisMax > 0 ? `   debris ${last.debrisMin}–${last.debrisMax}` : ''
      }`,
    );
  }
  if (errors.length > 0) {
    console.log(`console errors:\n${errors.join('\n')}`);
  }
} finally {
  await browser.close();
  await server.close();
}
