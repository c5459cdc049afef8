// temporary A/B: alternate base URLs per query, ROUNDS rounds, report median fps
import { launch, newPage, waitForHook } from './config.mts';
const bases = (process.env['BASES'] ?? '').split(',');
const qs = process.argv.slice(2);
const SECONDS = Number(process.env['BENCH_SECONDS'] ?? 2);
const ROUNDS = Number(process.env['ROUNDS'] ?? 3);
const browser = await launch();
const page = await newPage(browser, [], 'ab');
const res: Record<string, number[]> = {};
const variants = (process.env['VARIANTS'] ?? '').split('|');
for (let r = 0; r < ROUNDS; r++) for (const q of qs) for (const b of bases) for (const pre of variants) {
  await page.goto(`${b}/?${q}`);
  await waitForHook(page);
  if (pre !== '') await page.evaluate(pre);
  await page.waitForTimeout(600);
  const fps = (await page.evaluate(`(async () => { let f = 0; const t0 = performance.now();
    await new Promise((res) => { const tick = () => { f++; if (performance.now() - t0 < ${SECONDS * 1000}) requestAnimationFrame(tick); else res(); }; requestAnimationFrame(tick); });
    return f * 1000 / (performance.now() - t0); })()`)) as number;
  (res[`${q} @ ${b} ${pre.slice(0, 20)}`] ??= []).push(fps);
}
for (const [k, v] of Object.entries(res)) { const s = [...v].sort((a, b) => a - b); console.log(s[Math.floor(s.length / 2)]!.toFixed(1).padStart(6), v.map((x) => x.toFixed(1)).join(' '), k); }
await browser.close();
