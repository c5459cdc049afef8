/**
 * The replay viewer, end to end: the native `kappa-sim` records a bot match and prints its final
 * state hash (`kappa-sim replay FILE`); Debian's Chromium opens the file from the lobby, draws
 * the match through the live pipeline, seeks to the end and shows the same final hash computed
 * by the WebAssembly simulation, with the hash check's line; the names recorded in the file (the
 * bots' `bot N`) tag the ships and label the follow menu and the kill markers, though the file
 * came from disk, not the server; κ changes during playback; a `t=`
 * link (`?replay_url=…&t=…&view=split`) opens at that tick in that view; a match the server
 * played and recorded (house bots, ended by nobody joining) is opened from the lobby's "Watch"
 * link and verified against the server's recorded hashes, ending on the hash `kappa-sim replay`
 * prints of the downloaded file.
 *
 * Run with (repository root): make wasm && npm run build -w client && cargo build --release -p
 * kappa-server -p kappa-sim && (cd client && node --import tsx --test ../tests/e2e/replay.spec.mts).
 */

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { test } from 'node:test';
import type { Browser, Page } from 'playwright-core';
import { ROOT, artifact, newPage, type Server, serverAndBrowser, waitForHook } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

const SIM = path.join(process.env['CARGO_TARGET_DIR'] ?? path.join(ROOT, 'target'), 'release/kappa-sim');
const TICKS = 1800;

/** A 30-second bot match on genus 2 and the final hash the native re-run prints. */
function record(): { file: string; hash: string } {
  const dir = mkdtempSync(path.join(tmpdir(), 'kappa-replay-e2e-'));
  const file = path.join(dir, 'match.kreplay');
  execFileSync(SIM, ['run', '--surface', 'genus2', '--seed', '5', '--ticks', String(TICKS), '--bots', '3', '--record', file]);
  const out = execFileSync(SIM, ['replay', file], { encoding: 'utf8' });
  const m = /hash ([0-9a-f]{16})/.exec(out);
  assert.ok(m?.[1] !== undefined, `kappa-sim replay printed a hash: ${out}`);
  return { file, hash: m[1] };
}

interface Shown {
  tick: number;
  hashTick: number;
  hash: string;
  verify: string;
  verifyText: string;
  ships: number;
  kappa: number;
  split: boolean;
  displayTick: number;
}

async function shown(page: Page): Promise<Shown> {
  // no named inner functions: tsx would wrap them in a helper the page lacks
  return page.evaluate(() => {
    const k = (window as unknown as { __kappa: { entities(): { kind: string }[]; view: { kappa: number; split: boolean } } }).__kappa;
    const time = document.getElementById('replay-time') as HTMLElement;
    const hash = document.getElementById('replay-hash') as HTMLElement;
    const verify = document.getElementById('replay-verify') as HTMLElement;
    return {
      tick: Number(time.dataset['tick']),
      hashTick: Number(hash.dataset['tick']),
      hash: hash.dataset['hash'] ?? '',
      verify: verify.dataset['state'] ?? '',
      verifyText: verify.textContent ?? '',
      ships: k.entities().filter((e) => e.kind === 'ship').length,
      kappa: k.view.kappa,
      split: k.view.split,
      displayTick: Number(time.dataset['tick']),
    };
  });
}

async function seek(page: Page, tick: number): Promise<void> {
  await page.$eval(
    '#replay-seek',
    (e, t) => {
      const input = e as HTMLInputElement;
      input.value = String(t);
      input.dispatchEvent(new Event('input'));
    },
    tick,
  );
}

test('a replay opened from the lobby plays, seeks to the end with the native hash, and changes κ', async () => {
  const { file, hash } = record();
  const page = await newPage(browser, errors, 'viewer');
  await page.goto(`${server.base}/`);
  await page.waitForSelector('#replay-file');
  await page.setInputFiles('#replay-file', file);
  await page.waitForSelector('#replay-bar', { timeout: 20000 });
  await waitForHook(page);
  await page.waitForSelector('#replay-time[data-tick]');
  await page.waitForFunction(() => (window as unknown as { __kappa: { inMatch: boolean } }).__kappa.inMatch, undefined, { timeout: 10000 });
  // two frames drawn from the replay's view (the lobby's demo had four ships)
  await page.evaluate(() => new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => r()))));
  const start = await shown(page);
  assert.equal(start.tick, 0);
  assert.equal(start.ships, 0, 'tick 0 is before the bots’ ships spawn (their joins apply at the first step)');
  // the file's recorded hashes (one a second and the end frame), checked by the WASM scan
  assert.equal(start.verify, 'verified', start.verifyText);
  assert.equal(start.verifyText, `verified: identical to the server (${TICKS / 60 + 1} checks)`);

  // play, then change κ while it plays
  await page.click('#replay-play');
  await page.waitForFunction(() => Number((document.getElementById('replay-time') as HTMLElement).dataset['tick']) > 60, undefined, { timeout: 10000 });
  await page.click('#view-torus');
  const mid1 = await shown(page);
  assert.equal(mid1.kappa, 0, 'the view shows κ = 0 while the replay plays');
  assert.ok(mid1.ships >= 1 && mid1.ships <= 3, `the bots’ ships are drawn (${mid1.ships})`);
  await page.waitForFunction((t) => Number((document.getElementById('replay-time') as HTMLElement).dataset['tick']) > t + 30, mid1.tick, { timeout: 10000 });
  const mid2 = await shown(page);
  assert.ok(mid2.ships >= 1, 'ships still drawn after the κ change');
  // the names the file recorded: the ships' name tags (the engine's roster), the follow menu, the kill markers
  await page.waitForFunction(
    () => [...document.querySelectorAll<HTMLElement>('#tags .tag')].some((t) => !t.hidden && /^bot [1-3]$/.test(t.textContent ?? '')),
    undefined,
    { timeout: 10000 },
  );
  const follow = await page.$$eval('#replay-follow option', (os) => os.map((o) => o.textContent ?? ''));
  assert.deepEqual(follow, ['camera: as set', 'follow bot 1', 'follow bot 2', 'follow bot 3']);
  const kills = await page.$$eval('#replay-marks .replay-mark.kill', (ms) => ms.map((m) => m.getAttribute('title') ?? ''));
  for (const k of kills) assert.match(k, /^kill of bot [1-3]( by bot [1-3]| \(own shot\))? at \d+:\d\d\.\d$/);
  // follow player 2: the follow camera on its ship
  await page.selectOption('#replay-follow', '1');
  const cam = await page.evaluate(() => {
    const k = (window as unknown as { __kappa: { view: { camera: string }; feedback(): { watch: number } } }).__kappa;
    return { camera: k.view.camera, watch: k.feedback().watch };
  });
  assert.deepEqual(cam, { camera: 'follow', watch: 1 });
  await page.screenshot({ path: artifact('e2e-replay-torus-view.png') });

  // seek to the end: the engine stands at the last tick with the native final hash
  await page.click('#replay-play'); // pause
  await seek(page, TICKS);
  await page.waitForFunction((n) => Number((document.getElementById('replay-hash') as HTMLElement).dataset['tick']) === n, TICKS, { timeout: 10000 });
  const end = await shown(page);
  assert.equal(end.tick, TICKS);
  assert.equal(end.hash, hash, 'the browser’s WASM re-run ends on kappa-sim replay’s hash');
  assert.match(new URL(page.url()).search, new RegExp(`t=${TICKS}`), 'the URL carries t= after the seek');
  await page.close();
  assert.deepEqual(errors, []);
});

test('a t= link opens the replay at that tick in the linked view', async () => {
  const { file } = record();
  const bytes = readFileSync(file);
  const page = await newPage(browser, errors, 'link');
  await page.route('**/e2e-replay.kreplay', (r) => r.fulfill({ status: 200, contentType: 'application/octet-stream', body: bytes }));
  await page.goto(`${server.base}/?replay_url=/e2e-replay.kreplay&t=15s&view=split`);
  await page.waitForSelector('#replay-bar', { timeout: 20000 });
  await waitForHook(page);
  await page.waitForFunction(() => (window as unknown as { __kappa: { entities(): unknown[] } }).__kappa.entities().length > 0, undefined, { timeout: 10000 });
  const s = await shown(page);
  assert.equal(s.tick, 900, 't=15s is tick 900');
  assert.equal(s.split, true, 'view=split is kept');
  await page.screenshot({ path: artifact('e2e-replay-split-at-15s.png') });
  await page.close();
  assert.deepEqual(errors, []);
});

test('a match the server recorded opens from the lobby and is verified to its final hash', async () => {
  const r = await fetch(`${server.base}/api/matches`, {
    method: 'POST',
    headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ surface: 'torus', options: { bots: 2 } }),
  });
  assert.equal(r.status, 201);
  const { id } = (await r.json()) as { id: string };
  const deadline = Date.now() + 60_000;
  let listed = false;
  while (!listed && Date.now() < deadline) {
    await new Promise((res) => setTimeout(res, 2000));
    const list = (await (await fetch(`${server.base}/api/replays`)).json()) as { replays: { id: string }[] };
    listed = list.replays.some((e) => e.id === id);
  }
  assert.ok(listed, 'the match ended and its replay is listed');
  const file = path.join(mkdtempSync(path.join(tmpdir(), 'kappa-replay-e2e-')), `${id}.kreplay`);
  writeFileSync(file, new Uint8Array(await (await fetch(`${server.base}/api/replays/${id}`)).arrayBuffer()));
  const out = execFileSync(SIM, ['replay', file], { encoding: 'utf8' });
  const native = /hash ([0-9a-f]{16})/.exec(out)?.[1];
  assert.ok(native !== undefined, out);

  const page = await newPage(browser, errors, 'lobby-watch');
  await page.goto(`${server.base}/`);
  const watch = `#replay-list [data-id="${id}"] a.watch-replay`;
  await page.waitForSelector(watch, { timeout: 15000 });
  await page.click(watch);
  await page.waitForURL(/replay=/);
  await page.waitForSelector('#replay-bar', { timeout: 20000 });
  const start = await shown(page);
  assert.equal(start.verify, 'verified', start.verifyText);
  const follow = await page.$$eval('#replay-follow option', (os) => os.map((o) => o.textContent ?? ''));
  assert.deepEqual(follow, ['camera: as set', 'follow bot 1', 'follow bot 2'], 'the house bots’ names, from the file');
  const ticks = Number(await page.$eval('#replay-seek', (e) => (e as HTMLInputElement).max));
  assert.ok(ticks > 0);
  await seek(page, ticks);
  await page.waitForFunction((n) => Number((document.getElementById('replay-hash') as HTMLElement).dataset['tick']) === n, ticks, { timeout: 10000 });
  const end = await shown(page);
  assert.equal(end.hash, native, 'the viewer ends on the hash kappa-sim replay prints');
  await page.close();
  assert.deepEqual(errors, []);
});
