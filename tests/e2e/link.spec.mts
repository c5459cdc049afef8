/**
 * A match over a bad network, end to end: `kappa-link` joins two fresh network namespaces with a
 * 100 ms round trip and 2 % loss each way; the real server runs in side A (10.77.0.1) serving the
 * built client and listening for WebTransport beside it, Debian's Chromium runs in side B
 * (started through `ip netns exec`, so every byte crosses the emulated link). A page joins a
 * match with `?transport=ws` and then one with `?transport=wt`, plays for 12 s each, and must
 * stay live on the transport asked, with frames drawn and the debug hook's held-frame count
 * (frames whose remote entities had no snapshot to interpolate to) under a bound: over
 * WebSocket one that says the stream is not frozen (TCP's head-of-line blocking holds frames
 * after each loss), over WebTransport issue #14's goal, ≤ 1 %. Both figures and the snapshot
 * gaps are printed.
 *
 * The page is served over plain HTTP from 10.77.0.1, which (unlike 127.0.0.1) is not a secure
 * context, where `WebTransport` does not exist: Chromium is told to treat that origin as secure
 * (`--unsafely-treat-insecure-origin-as-secure`), as a deployment's HTTPS would make it.
 *
 * Needs root and /dev/net/tun (the link emulator's); without them the test fails saying so.
 *
 * Run with (repository root): cargo build --release -p kappa-server -p kappa-link && npm run
 * build -w client && (cd client && node --import tsx --test ../tests/e2e/link.spec.mts).
 */

import assert from 'node:assert/strict';
import { spawn, type ChildProcess } from 'node:child_process';
import { chmodSync, existsSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { chromium, type Browser } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS, type NetHook, ROOT, SERVER_BIN, STATIC_DIR, newPage, waitForHook } from './config.mts';

const LINK_BIN = path.join(process.env['CARGO_TARGET_DIR'] ?? path.join(ROOT, 'target'), 'release/kappa-link');
/**
 * Not frozen: some frames still have a snapshot to interpolate to. Over WebSocket TCP's
 * head-of-line blocking holds frames after each loss, and the figure swings from run to run
 * (17, 41, 62 % in three 12 s runs here; the bots measure 18–40 % at 100 ms / 0–2 %), so this
 * bound only says the stream is alive.
 */
const PLAYABLE_HELD = 0.9;
/** Issue #14's goal over WebTransport at 100 ms / 2 %: held frames ≤ 1 %. */
const WT_HELD_GOAL = 0.01;
const PLAY_MS = 12000;

/** Wait until `proc`'s output matches `re`; its first group. */
function waitFor(proc: ChildProcess, re: RegExp, what: string): Promise<string> {
  return new Promise((resolve, reject) => {
    let buf = '';
    const timer = setTimeout(() => reject(new Error(`${what} did not start: ${buf}`)), 20000);
    const onData = (d: Buffer): void => {
      // eslint-disable-next-line no-control-regex -- an ANSI colour code starts with ESC (\x1b)
      buf += d.toString().replace(/\x1b\[[0-9;]*m/g, '');
      const m = re.exec(buf);
      if (m !== null) {
        clearTimeout(timer);
        resolve(m[1] ?? '');
      }
    };
    proc.stdout?.on('data', onData);
    proc.stderr?.on('data', onData);
    proc.on('exit', (code) => reject(new Error(`${what} exited (${code}): ${buf}`)));
  });
}

async function stop(proc: ChildProcess | undefined): Promise<void> {
  if (proc === undefined || proc.exitCode !== null) return;
  const done = new Promise<void>((r) => proc.once('exit', () => r()));
  proc.kill('SIGTERM');
  await Promise.race([done, new Promise((r) => setTimeout(r, 8000))]);
  if (proc.exitCode === null) proc.kill('SIGKILL');
}

let link: ChildProcess | undefined;
let server: ChildProcess | undefined;
let browser: Browser | undefined;
let base = '';

before(async () => {
  assert.ok(process.getuid?.() === 0, 'the link emulator needs root (network namespaces, /dev/net/tun)');
  assert.ok(existsSync('/dev/net/tun'), 'the link emulator needs /dev/net/tun');
  assert.ok(existsSync(LINK_BIN), `no ${LINK_BIN}: cargo build --release -p kappa-link`);
  assert.ok(existsSync(SERVER_BIN), `no server binary at ${SERVER_BIN}: cargo build --release -p kappa-server`);
  assert.ok(existsSync(`${STATIC_DIR}/index.html`), 'no client/dist: npm run build -w client');
  link = spawn(LINK_BIN, ['--rtt', '100ms', '--loss', '0.02', '--seed', '14', '--max-time', '120s'], { stdio: ['ignore', 'pipe', 'pipe'] });
  const out = await new Promise<string>((resolve, reject) => {
    let buf = '';
    const timer = setTimeout(() => reject(new Error(`kappa-link did not start: ${buf}`)), 20000);
    const onData = (d: Buffer): void => {
      buf += d.toString();
      if (/^B \S+/m.test(buf)) {
        clearTimeout(timer);
        resolve(buf);
      }
    };
    link?.stdout?.on('data', onData);
    link?.stderr?.on('data', onData);
    link?.once('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`kappa-link exited (${code}): ${buf}`));
    });
  });
  const nsA = /^A (\S+)/m.exec(out)?.[1];
  const nsB = /^B (\S+)/m.exec(out)?.[1];
  assert.ok(nsA !== undefined && nsB !== undefined, `kappa-link printed its namespaces: ${out}`);
  const dataDir = mkdtempSync(path.join(tmpdir(), 'kappa-e2e-link-'));
  server = spawn(
    'ip',
    ['netns', 'exec', nsA, SERVER_BIN, '--bind', '10.77.0.1:8080', '--wt-listen', '10.77.0.1:0', '--allowed-origin', 'http://10.77.0.1:8080', '--static', STATIC_DIR, '--data-dir', dataDir, '--empty-match-timeout', '20'],
    { cwd: ROOT, env: { ...process.env, RUST_LOG: 'info', NO_COLOR: '1' }, stdio: ['ignore', 'pipe', 'pipe'] },
  );
  // `--allowed-origin`: the page's WebTransport session goes to the UDP port, another origin
  // than the page's (http://10.77.0.1:8080), which by default the server accepts only from
  // localhost pages (on 127.0.0.1 the other specs need no flag).
  base = `http://${await waitFor(server, /http:\/\/(10\.77\.0\.1:\d+)\//, 'kappa-server')}`;
  // Chromium in side B: `ip netns exec` execs it with playwright's pipes intact.
  const wrapper = path.join(dataDir, 'chromium-in-b.sh');
  writeFileSync(wrapper, `#!/bin/sh\nexec ip netns exec ${nsB} ${CHROMIUM} "$@"\n`);
  chmodSync(wrapper, 0o755);
  browser = await chromium.launch({ executablePath: wrapper, args: [...CHROMIUM_ARGS, `--unsafely-treat-insecure-origin-as-secure=${base}`], headless: true });
});

after(async () => {
  await browser?.close();
  await stop(server);
  // kappa-link removes its namespaces on SIGTERM.
  await stop(link);
});

/** Join a fresh match (one server bot, rocks) over `transport`, play `PLAY_MS`; what the hook measured. */
async function playOver(transport: 'ws' | 'wt', errors: string[]): Promise<{ frames: number; held: number; fraction: number; used: string; live: boolean; gaps: string }> {
  assert.ok(browser !== undefined);
  const page = await newPage(browser, errors, `lossy-${transport}`);
  await page.goto(`${base}/`);
  await page.waitForSelector('#play-now');
  // The match is made from the page: the test's own process is outside both namespaces.
  const id = await page.evaluate(async () => {
    const r = await fetch('/api/matches', {
      method: 'POST',
      headers: { 'content-type': 'application/json' },
      body: JSON.stringify({ surface: 'torus', max_players: 4, options: { bots: 1 } }),
    });
    return ((await r.json()) as { id: string }).id;
  });
  await page.goto(`${base}/?match=${id}&role=player&name=lossy&transport=${transport}`);
  await waitForHook(page);
  await page.waitForFunction(
    () => {
      const k = (window as unknown as { __kappa: NetHook }).__kappa;
      return k.inMatch && k.live && k.mySlot !== null && k.net.transport !== '';
    },
    undefined,
    { timeout: 30000 },
  );
  const read = (): Promise<{ held: NetHook['heldFrames']; gapCount: number }> =>
    page.evaluate(() => {
      const k = (window as unknown as { __kappa: NetHook }).__kappa;
      return { held: k.heldFrames, gapCount: k.snapshotGaps()?.count ?? 0 };
    });
  const start = await read();
  // Steer a little so that the own ship's prediction and corrections are exercised too.
  await page.keyboard.down('ArrowUp');
  await page.waitForTimeout(PLAY_MS / 2);
  await page.keyboard.up('ArrowUp');
  await page.waitForTimeout(PLAY_MS / 2);
  const end = await page.evaluate((from) => {
    const k = (window as unknown as { __kappa: NetHook }).__kappa;
    return { held: k.heldFrames, live: k.live, used: k.net.transport, gaps: k.snapshotGaps(from) };
  }, start.gapCount);
  await page.context().close();
  assert.ok(start.held !== null && end.held !== null, 'a match view counts held frames');
  const frames = end.held.frames - start.held.frames;
  const held = end.held.held - start.held.held;
  const fraction = frames > 0 ? held / frames : 1;
  const g = end.gaps;
  const gaps = g === null ? 'no gaps' : `gaps p50/p99/max ${g.p50?.toFixed(0)}/${g.p99?.toFixed(0)}/${g.max?.toFixed(0)} ms over ${g.count}`;
  console.log(`link 100 ms / 2 % over ${end.used}: ${frames} frames in ${PLAY_MS / 1000} s, ${held} held (${(fraction * 100).toFixed(2)} %), ${gaps}`);
  return { frames, held, fraction, used: end.used, live: end.live, gaps };
}

/**
 * Served over plain HTTP from 10.77.0.1: Chromium may say it ignores the server's
 * Cross-Origin-Opener-Policy header there. That is the address, not the app; every other console
 * error fails the test.
 */
function appErrors(errors: string[]): string[] {
  const untrustworthyOrigin = /Cross-Origin-Opener-Policy header has been ignored, because the URL's origin was untrustworthy/;
  return errors.filter((e) => !untrustworthyOrigin.test(e));
}

test('a player over 100 ms RTT and 2 % loss on the WebSocket stays live', async () => {
  const errors: string[] = [];
  const r = await playOver('ws', errors);
  assert.equal(r.used, 'ws', 'on the WebSocket asked for');
  assert.ok(r.live, 'still live after playing over the lossy link');
  assert.ok(r.frames > PLAY_MS / 1000, `frames were drawn (${r.frames})`);
  assert.ok(r.fraction <= PLAYABLE_HELD, `held frames ${(r.fraction * 100).toFixed(1)} % ≤ ${PLAYABLE_HELD * 100} %`);
  assert.deepEqual(appErrors(errors), []);
});

test('a player over 100 ms RTT and 2 % loss on WebTransport has held frames under the 1 % goal', async () => {
  const errors: string[] = [];
  const r = await playOver('wt', errors);
  assert.equal(r.used, 'wt', 'on WebTransport (the origin is treated as secure, the certificate pinned)');
  assert.ok(r.live, 'still live after playing over the lossy link');
  assert.ok(r.frames > PLAY_MS / 1000, `frames were drawn (${r.frames})`);
  assert.ok(r.fraction <= WT_HELD_GOAL, `held frames ${(r.fraction * 100).toFixed(2)} % ≤ ${WT_HELD_GOAL * 100} % (${r.held} of ${r.frames}; ${r.gaps})`);
  assert.deepEqual(appErrors(errors), []);
});
