// temporary: fps of arbitrary queries against a base URL
import { launch, newPage, waitForHook } from './config.mts';
const [base, ...qs] = process.argv.slice(2);
const SECONDS = Number(process.env['BENCH_SECONDS'] ?? 3);
const browser = await launch();
const errors: string[] = [];
const page = await newPage(browser, errors, 'bench');
for (const q of qs) {
  await page.goto(`${base}/?${q}`);
  await waitForHook(page);
  if (process.env['PRE']) await page.evaluate(process.env['PRE']);
  await page.waitForTimeout(800);
  const r = (await page.evaluate(`(async () => {
      const k = window.__kappa;
      let frames = 0, maxCalls = 0, instances = 0;
      const t0 = performance.now();
      await new Promise((resolve) => {
        const tick = () => { frames++; maxCalls = Math.max(maxCalls, k.drawCalls); instances = k.instances;
          if (performance.now() - t0 < ${SECONDS * 1000}) requestAnimationFrame(tick); else resolve(); };
        requestAnimationFrame(tick);
      });
      return { fps: (frames * 1000) / (performance.now() - t0), maxCalls, instances };
    })()`)) as { fps: number; maxCalls: number; instances: number };
  console.log(`${r.fps.toFixed(1).padStart(6)} fps ${r.maxCalls} dc ${String(r.instances).padStart(5)} inst  ${q}`);
}
if (errors.length) console.log(errors.join('\n'));
await browser.close();
