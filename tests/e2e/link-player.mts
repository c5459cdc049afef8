/**
 * The link bench's browser player (kappa-bot `linkbench/browser.rs` spawns it inside the
 * clients' network namespace, so Chromium's every byte crosses the emulated link): Debian's
 * Chromium on SwiftShader opens a match page with `?transport=ws|wt`, joins as a player, flies
 * with scripted keys for `--seconds`, and prints one JSON line (`BrowserReport`) of what the
 * page's debug hook measured over that window: frames and held frames, snapshot gaps
 * p50/p99/max, the transport the page actually used, its RTT, frames per second. On any failure
 * (Chromium does not start, the page never goes live) it prints `{"ok":false,"error":…}` and
 * exits 1: the bench's cell says so.
 *
 * Usage (repository root): node --import tsx tests/e2e/link-player.mts --base http://HOST:PORT
 * --match ID --transport ws|wt --seconds 8 [--name NAME]
 *
 * The page is served over plain HTTP from the namespace's address, which is not a secure
 * context (WebTransport would be missing): Chromium is told to treat that origin as secure.
 */

import { parseArgs } from 'node:util';
import { chromium, type Browser } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS, type NetHook, newPage } from './config.mts';

/** What the bench reads (field names are kappa-bot's `BrowserReport`). */
export interface BrowserReport {
  ok: true;
  asked: string;
  transport: string;
  seconds: number;
  /** From the page load to live with a slot, ms (Chromium's start not included). */
  joinMs: number;
  frames: number;
  held: number;
  heldFraction: number | null;
  fps: number;
  gaps: { count: number; p50: number | null; p99: number | null; max: number | null };
  rttMs: number | null;
  errors: string[];
}

/** The scripted flight: key, held for ms (thrust, turns, shots; repeated until the window ends). */
const FLIGHT: readonly [string, number][] = [
  ['ArrowUp', 700],
  ['ArrowLeft', 400],
  ['Space', 120],
  ['ArrowUp', 500],
  ['ArrowRight', 500],
  ['Space', 120],
  ['', 400],
];

async function main(): Promise<BrowserReport> {
  const { values } = parseArgs({
    options: {
      base: { type: 'string' },
      match: { type: 'string' },
      transport: { type: 'string', default: 'ws' },
      seconds: { type: 'string', default: '8' },
      name: { type: 'string', default: 'browser' },
    },
  });
  const base = values.base;
  const match = values.match;
  const asked = values.transport;
  const seconds = Number(values.seconds);
  if (base === undefined || match === undefined || (asked !== 'ws' && asked !== 'wt') || !(seconds > 0)) {
    throw new Error('usage: --base URL --match ID --transport ws|wt --seconds N');
  }
  const origin = new URL(base).origin;
  let browser: Browser | undefined;
  try {
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: [...CHROMIUM_ARGS, `--unsafely-treat-insecure-origin-as-secure=${origin}`],
      headless: true,
      timeout: 60000,
    });
    const errors: string[] = [];
    const page = await newPage(browser, errors, 'bench');
    const loadStart = Date.now();
    await page.goto(`${origin}/?match=${encodeURIComponent(match)}&role=player&name=${encodeURIComponent(values.name)}&transport=${asked}`, { timeout: 30000 });
    await page.waitForFunction(
      () => {
        const k = (window as unknown as { __kappa?: NetHook }).__kappa;
        return k !== undefined && k.inMatch && k.live && k.mySlot !== null && k.net.transport !== '';
      },
      undefined,
      { timeout: 40000 },
    );
    const joinMs = Date.now() - loadStart;
    const read = (): Promise<{ held: { frames: number; held: number } | null; gapCount: number }> =>
      page.evaluate(() => {
        const k = (window as unknown as { __kappa: NetHook }).__kappa;
        return { held: k.heldFrames, gapCount: k.snapshotGaps()?.count ?? 0 };
      });
    const start = await read();
    const t0 = Date.now();
    const end = t0 + seconds * 1000;
    for (let i = 0; Date.now() < end; i++) {
      const [key, ms] = FLIGHT[i % FLIGHT.length] ?? ['', 100];
      const hold = Math.max(0, Math.min(ms, end - Date.now()));
      if (key !== '') await page.keyboard.down(key);
      await page.waitForTimeout(hold);
      if (key !== '') await page.keyboard.up(key);
    }
    const elapsed = (Date.now() - t0) / 1000;
    const fin = await page.evaluate((from) => {
      const k = (window as unknown as { __kappa: NetHook }).__kappa;
      return { held: k.heldFrames, gaps: k.snapshotGaps(from), net: k.net, live: k.live };
    }, start.gapCount);
    if (start.held === null || fin.held === null) throw new Error('the match view counts no held frames');
    if (!fin.live) throw new Error('the page was not live at the end of the window');
    const frames = fin.held.frames - start.held.frames;
    const held = fin.held.held - start.held.held;
    return {
      ok: true,
      asked,
      transport: fin.net.transport,
      seconds: elapsed,
      joinMs,
      frames,
      held,
      heldFraction: frames > 0 ? held / frames : null,
      fps: frames / elapsed,
      gaps: fin.gaps ?? { count: 0, p50: null, p99: null, max: null },
      rttMs: Number.isFinite(fin.net.rttMs) ? fin.net.rttMs : null,
      // Plain HTTP from a namespace address: Chromium ignores the COOP header there (not the app).
      errors: errors.filter((e) => !/Cross-Origin-Opener-Policy header has been ignored/.test(e)),
    };
  } finally {
    await browser?.close();
  }
}

main().then(
  (r) => {
    console.log(JSON.stringify(r));
  },
  (e: unknown) => {
    console.log(JSON.stringify({ ok: false, error: e instanceof Error ? e.message.split('\n')[0] : String(e) }));
    process.exitCode = 1;
  },
);
