/**
 * Recent replays in the lobby, end to end: the real server serving the built client, Debian's
 * Chromium. A match with house bots that nobody joins ends (`--unjoined-match-timeout`); the
 * lobby then lists its replay under "Recent replays" with its surface, players and duration, a
 * "Watch" link to the viewer (`/?replay=<id>`) and a "Download" link that serves the file as an
 * attachment.
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && (cd client && node --import tsx --test ../tests/e2e/replays.spec.mts).
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser } from 'playwright-core';
import { newPage, type Server, serverAndBrowser } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

test('a finished match is listed under "Recent replays" with Watch and Download links', async () => {
  const r = await fetch(`${server.base}/api/matches`, {
    method: 'POST',
    headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ surface: 'elliptic', options: { bots: 2 } }),
  });
  assert.equal(r.status, 201);
  const { id } = (await r.json()) as { id: string };
  const page = await newPage(browser, errors, 'lobby');
  await page.goto(`${server.base}/`);
  await page.waitForSelector('#recent-replays');
  // While it runs it is not listed (the lobby polls replays every 15 s: reload to re-read).
  const row = `#replay-list [data-id="${id}"]`;
  assert.equal(await page.locator(row).count(), 0, 'a match still being recorded is not listed');
  // Nobody joins: it ends after the server's unjoined-match timeout (15 s).
  const deadline = Date.now() + 40_000;
  let listed = false;
  while (!listed && Date.now() < deadline) {
    await new Promise((res) => setTimeout(res, 2000));
    const list = (await (await fetch(`${server.base}/api/replays`)).json()) as { replays: { id: string }[] };
    listed = list.replays.some((e) => e.id === id);
  }
  assert.ok(listed, 'the replay is listed once the match ended');
  await page.reload();
  await page.waitForSelector(row, { timeout: 10000 });
  const text = (await page.locator(row).textContent()) ?? '';
  assert.match(text, /elliptic/);
  assert.match(text, /\d+:\d\d/, 'a duration');
  assert.match(text, /UTC/, 'a date');
  assert.equal(await page.locator(`${row} .badge`).count(), 0, 'complete: no interrupted badge');
  assert.equal(await page.locator(`${row} .players`).textContent().then((t) => (t ?? '').split(' · ').length), 2, 'two house bots');
  const watch = await page.locator(`${row} a.watch-replay`).getAttribute('href');
  assert.equal(watch, `/?replay=${id}`);
  const download = await page.locator(`${row} a.download-replay`).getAttribute('href');
  assert.equal(download, `/api/replays/${id}`);
  const file = await fetch(`${server.base}${download}`);
  assert.equal(file.status, 200);
  assert.equal(file.headers.get('content-type'), 'application/octet-stream');
  assert.match(file.headers.get('content-disposition') ?? '', new RegExp(`^attachment; filename="kappa-elliptic-\\d{4}-\\d{2}-\\d{2}-${id}\\.kreplay"$`));
  const bytes = new Uint8Array(await file.arrayBuffer());
  assert.equal(new TextDecoder().decode(bytes.slice(0, 8)), 'KSREPLAY');
  assert.deepEqual(errors, []);
});
