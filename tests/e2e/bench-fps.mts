/**
 * Frames per second and draw calls of a standard-size scene (8 ships, 48 rocks, 128 bullets: the
 * demo view at the sim's standard counts) in headless Chromium on SwiftShader at 1280×720.
 *
 * Run with (from the repository root, after `npm run build -w client`):
 *
 *     npm run bench:fps -w client          # = node --import tsx tests/e2e/bench-fps.mts
 *     BENCH_RUNS=3 npm run bench:fps -w client
 *
 * Prints one line per view (domain view of each surface, the split view, the follow cameras, a
 * κ morph) with fps (mean over BENCH_SECONDS, default 5), draw calls, instances (tiles, bodies and
 * their copies, free segments) and pieces (quads and triangles) per frame. With BENCH_RUNS > 1
 * the views are measured that many times, interleaved, and the table gives each view's median
 * and range. The machine's load average is printed before and after: SwiftShader renders on the
 * CPU, so other processes show in the figures. Figures, never assertions.
 */

import { loadavg } from 'node:os';
import { launch, newPage, serveStatic, waitForHook } from './config.mts';

const SECONDS = Number(process.env['BENCH_SECONDS'] ?? 5);
const RUNS = Math.max(1, Number(process.env['BENCH_RUNS'] ?? 1));
const SCENE = 'ships=8&rocks=48&bullets=128';
const VIEWS: [string, string][] = [
  ['genus2 domain', `demo=genus2&${SCENE}`],
  ['torus domain', `demo=torus&${SCENE}`],
  ['elliptic domain', `demo=elliptic&${SCENE}`],
  ['genus2 sim, split view', `demo=genus2&view=split&${SCENE}`],
  ['genus2 follow ({8,8} tiling)', `demo=genus2&cam=follow&${SCENE}`],
  ['torus sim shown in κ=−1', `demo=torus&view=genus2&${SCENE}`],
  ['torus follow (3×3 tiles)', `demo=torus&cam=follow&${SCENE}`],
  ['torus sim at κ=−0.5 (cross-fade)', `demo=torus&kappa=-0.5&${SCENE}`],
];

interface Sample {
  fps: number;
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
      await page.goto(`${server.base}/?${query}`);
      await waitForHook(page);
      await page.waitForTimeout(1000); // warm-up
      // a string, not a function: tsx would wrap inner functions in a helper the page lacks
      const r = (await page.evaluate(`(async () => {
        const k = window.__kappa;
        let frames = 0, maxCalls = 0, instances = 0, pieces = 0;
        const t0 = performance.now();
        await new Promise((resolve) => {
          const tick = () => {
            frames++;
            maxCalls = Math.max(maxCalls, k.drawCalls);
            instances = k.instances;
            pieces = k.pieces;
            if (performance.now() - t0 < ${SECONDS * 1000}) requestAnimationFrame(tick); else resolve();
          };
          requestAnimationFrame(tick);
        });
        return { fps: (frames * 1000) / (performance.now() - t0), maxCalls, instances, pieces, entities: k.entities().length };
      })()`)) as Sample;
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
      `${label.padEnd(34)} ${median.toFixed(1).padStart(6)} fps${range}   ${last?.maxCalls} draw calls   ${last?.instances} instances   ${last?.pieces} pieces   ${last?.entities} entities`,
    );
  }
  if (errors.length > 0) {
    console.log(`console errors:\n${errors.join('\n')}`);
  }
} finally {
  await browser.close();
  await server.close();
}
