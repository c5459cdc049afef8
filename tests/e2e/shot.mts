// Ad-hoc screenshots: node --import tsx tests/e2e/shot.mts BASE_URL NAME=QUERY … (one PNG each, in
// tests/artifacts or E2E_ARTIFACTS). FREEZE=1 stops the page's clock (performance.now) so that
// the demo stays at its seeded start: the same picture from two builds, for before/after
// comparisons.
import { artifact, launch, newPage, waitForHook } from './config.mts';
const [base, ...shots] = process.argv.slice(2);
const browser = await launch();
const errors: string[] = [];
const page = await newPage(browser, errors, 'shot');
if (process.env['FREEZE'] === '1') {
  await page.addInitScript(() => {
    performance.now = () => 1000;
  });
}
for (const s of shots) {
  const i = s.indexOf('=');
  const name = s.slice(0, i);
  await page.goto(`${base}${s.slice(i + 1)}`);
  await waitForHook(page);
  await page.waitForTimeout(1200);
  const info = await page.evaluate(() => {
    type Hook = { pixels(): unknown; drawCalls: number; instances: number; fps: number; cpuMs: number; entities(): unknown[] };
    const k = (window as unknown as { __kappa: Hook }).__kappa;
    return { px: k.pixels(), dc: k.drawCalls, inst: k.instances, fps: Math.round(k.fps), cpu: k.cpuMs, n: k.entities().length };
  });
  console.log(name, JSON.stringify(info));
  await page.screenshot({ path: artifact(`${name}.png`) });
}
console.log(errors.join('\n'));
await browser.close();
