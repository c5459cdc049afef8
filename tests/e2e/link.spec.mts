/**
 * A match over a bad network, end to end: `kappa-link` joins two fresh network namespaces with a
 * 100 ms round trip and 2 % loss each way; the real server runs in side A (10.77.0.1) serving the
 * built client, Debian's Chromium runs in side B (started through `ip netns exec`, so every byte
 * crosses the emulated link). A page presses "Play now", plays for 12 s, and must stay live, with
 * frames drawn and the debug hook's held-frame count (frames whose remote entities had no
 * snapshot to interpolate to) below a bound that says the stream is not frozen. The figure is
 * printed; over WebSocket it is the baseline the WebTransport goal (≤ 1 %) is measured against.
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
import { CHROMIUM, CHROMIUM_ARGS, ROOT, SERVER_BIN, STATIC_DIR, newPage, waitForHook } from './config.mts';

const LINK_BIN = path.join(process.env['CARGO_TARGET_DIR'] ?? path.join(ROOT, 'target'), 'release/kappa-link');
/**
 * Not frozen: some frames still have a snapshot to interpolate to. Over WebSocket TCP's
 * head-of-line blocking holds frames after each loss, and the figure swings from run to run
 * (17, 41, 62 % in three 12 s runs here; the bots measure 18–40 % at 100 ms / 0–2 %), so this
 * bound only says the stream is alive. The ≤ 1 % goal of issue #14 is WebTransport's, whose
 * spec should assert it.
 */
const PLAYABLE_HELD = 0.9;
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
    ['netns', 'exec', nsA, SERVER_BIN, '--bind', '10.77.0.1:8080', '--static', STATIC_DIR, '--data-dir', dataDir, '--empty-match-timeout', '20'],
    { cwd: ROOT, env: { ...process.env, RUST_LOG: 'info', NO_COLOR: '1' }, stdio: ['ignore', 'pipe', 'pipe'] },
  );
  base = `http://${await waitFor(server, /http:\/\/(10\.77\.0\.1:\d+)\//, 'kappa-server')}`;
  // Chromium in side B: `ip netns exec` execs it with playwright's pipes intact.
  const wrapper = path.join(dataDir, 'chromium-in-b.sh');
  writeFileSync(wrapper, `#!/bin/sh\nexec ip netns exec ${nsB} ${CHROMIUM} "$@"\n`);
  chmodSync(wrapper, 0o755);
  browser = await chromium.launch({ executablePath: wrapper, args: CHROMIUM_ARGS, headless: true });
});

after(async () => {
  await browser?.close();
  await stop(server);
  // kappa-link removes its namespaces on SIGTERM.
  await stop(link);
});

test('a player over 100 ms RTT and 2 % loss stays live with few held frames', async () => {
  assert.ok(browser !== undefined);
  const errors: string[] = [];
  const page = await newPage(browser, errors, 'lossy');
  await page.goto(`${base}/`);
  await page.waitForSelector('#play-now');
  await page.fill('#name', 'lossy');
  await page.click('#play-now');
  await page.waitForURL(/match=/, { timeout: 15000 });
  await waitForHook(page);
  await page.waitForFunction(
    () => {
      const k = (window as unknown as { __kappa: { live: boolean; inMatch: boolean; mySlot: number | null } }).__kappa;
      return k.inMatch && k.live && k.mySlot !== null;
    },
    undefined,
    { timeout: 30000 },
  );
  type Held = { frames: number; held: number } | null;
  const read = (): Promise<Held> => page.evaluate(() => (window as unknown as { __kappa: { heldFrames: Held } }).__kappa.heldFrames);
  const start = await read();
  // Steer a little so that the own ship's prediction and corrections are exercised too.
  await page.keyboard.down('ArrowUp');
  await page.waitForTimeout(PLAY_MS / 2);
  await page.keyboard.up('ArrowUp');
  await page.waitForTimeout(PLAY_MS / 2);
  const end = await read();
  const live = await page.evaluate(() => (window as unknown as { __kappa: { live: boolean } }).__kappa.live);
  assert.ok(start !== null && end !== null, 'a match view counts held frames');
  const frames = end.frames - start.frames;
  const held = end.held - start.held;
  const fraction = frames > 0 ? held / frames : 1;
  console.log(`link 100 ms / 2 %: ${frames} frames in ${PLAY_MS / 1000} s, ${held} held (${(fraction * 100).toFixed(2)} %)`);
  assert.ok(live, 'still live after playing over the lossy link');
  assert.ok(frames > PLAY_MS / 1000, `frames were drawn (${frames})`);
  assert.ok(fraction <= PLAYABLE_HELD, `held frames ${(fraction * 100).toFixed(1)} % ≤ ${PLAYABLE_HELD * 100} %`);
  // Served over plain HTTP from 10.77.0.1, which (unlike 127.0.0.1) is not a trustworthy origin:
  // Chromium says it ignores the server's Cross-Origin-Opener-Policy header. That is the address,
  // not the app; every other console error fails the test.
  const untrustworthyOrigin = /Cross-Origin-Opener-Policy header has been ignored, because the URL's origin was untrustworthy/;
  assert.deepEqual(
    errors.filter((e) => !untrustworthyOrigin.test(e)),
    [],
  );
});
