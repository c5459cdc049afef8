/**
 * WebTransport in the browser, end to end: the real server with `--wt-listen` (a self-signed
 * certificate, pinned by the page through `serverCertificateHashes`), Debian's Chromium. A player
 * and a spectator play over WebTransport (the HUD says WT, snapshots arrive); `?transport=ws`
 * forces the WebSocket; with WebTransport blocked (its UDP port unreachable) or missing (no
 * `WebTransport` global) the page falls back to the WebSocket and plays.
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && (cd client && node --import tsx --test ../tests/e2e/webtransport.spec.mts).
 */

import assert from 'node:assert/strict';
import { createSocket } from 'node:dgram';
import { test } from 'node:test';
import type { Browser, Page } from 'playwright-core';
import { hook, newPage, type Server, serverAndBrowser, waitForHook } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser(
  (s, b) => {
    server = s;
    browser = b;
  },
  ['--wt-listen', '127.0.0.1:0'],
);

async function createMatch(): Promise<string> {
  const r = await fetch(`${server.base}/api/matches`, {
    method: 'POST',
    headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ surface: 'torus', max_players: 4, options: { bots: 1 } }),
  });
  assert.equal(r.status, 201);
  return ((await r.json()) as { id: string }).id;
}

/** Open the match page and wait until it is live with entities drawn; returns the HUD's transport. */
async function play(page: Page, query: string, player: boolean): Promise<string> {
  await page.goto(`${server.base}/?${query}`);
  await waitForHook(page);
  await page.waitForFunction(
    (wantSlot) => {
      const k = (window as unknown as { __kappa: { live: boolean; inMatch: boolean; mySlot: number | null; entities(): unknown[] } }).__kappa;
      return k.inMatch && k.live && (!wantSlot || k.mySlot !== null) && k.entities().length > 0;
    },
    player,
    { timeout: 20000 },
  );
  const h = await hook(page);
  assert.ok(h.entities.length > 0, 'entities from the snapshots');
  // The HUD names the transport once it has drawn a frame of the live match.
  await page.waitForSelector('.hud-net:not([data-transport=""])', { state: 'attached', timeout: 10000 });
  return page.$eval('.hud-net', (e) => (e as HTMLElement).dataset['transport'] ?? '');
}

/** Ticks of the newest snapshots a page applied, over `ms`: they must advance. */
async function advancing(page: Page, ms: number): Promise<void> {
  const ids = async (): Promise<string> => JSON.stringify((await hook(page)).entities.map((e) => [e.id, e.x.toFixed(4), e.y.toFixed(4)]));
  const before = await ids();
  await page.waitForTimeout(ms);
  assert.notEqual(await ids(), before, 'the world moves: snapshots keep arriving');
}

test('a player and a spectator play over WebTransport', async () => {
  const id = await createMatch();
  const info = (await (await fetch(`${server.base}/api/transport`)).json()) as { webtransport: { certificateHashes: string[] } | null };
  assert.equal(info.webtransport?.certificateHashes.length, 1, 'a self-signed certificate to pin');
  const player = await newPage(browser, errors, 'wt-player');
  assert.equal(await play(player, `match=${id}&role=player&name=wtp`, true), 'wt', 'the player is on WebTransport');
  const watcher = await newPage(browser, errors, 'wt-spectator');
  assert.equal(await play(watcher, `match=${id}&role=spectator&name=wts`, false), 'wt', 'the spectator is on WebTransport');
  assert.match(await player.$eval('.hud-net', (e) => e.textContent ?? ''), / WT /, 'the HUD shows WT');
  await advancing(player, 1000);
  await advancing(watcher, 1000);
  await player.context().close();
  await watcher.context().close();
});

test('?transport=ws forces the WebSocket', async () => {
  const id = await createMatch();
  const page = await newPage(browser, errors, 'ws-forced');
  assert.equal(await play(page, `match=${id}&role=player&name=wsf&transport=ws`, true), 'ws');
  assert.match(await page.$eval('.hud-net', (e) => e.textContent ?? ''), / WS /);
  await page.context().close();
});

test('blocked or missing WebTransport falls back to the WebSocket', async () => {
  const id = await createMatch();
  // Blocked UDP: the page is sent to a UDP socket that swallows every packet (its CSP, which
  // names only the real port, is not enforced, so that it tries).
  const hole = createSocket('udp4');
  await new Promise<void>((r) => hole.bind(0, '127.0.0.1', () => r()));
  const port = hole.address().port;
  const blocked = await newPage(browser, errors, 'wt-blocked', { bypassCSP: true });
  await blocked.route('**/api/transport', async (route) => {
    const real = (await (await route.fetch()).json()) as { webtransport: { certificateHashes: string[] } };
    await route.fulfill({
      contentType: 'application/json',
      body: JSON.stringify({ webtransport: { ...real.webtransport, port } }),
    });
  });
  const started = Date.now();
  assert.equal(await play(blocked, `match=${id}&role=player&name=blk`, true), 'ws', 'fell back to the WebSocket');
  assert.ok(Date.now() - started < 15000, 'within the fallback time');
  await advancing(blocked, 1000);
  await blocked.context().close();
  hole.close();
  // An old browser: no WebTransport global.
  const old = await newPage(browser, errors, 'no-wt');
  await old.addInitScript(() => {
    delete (window as unknown as { WebTransport?: unknown }).WebTransport;
  });
  assert.equal(await play(old, `match=${id}&role=spectator&name=old`, false), 'ws');
  await old.context().close();
  assert.deepEqual(
    errors.filter((e) => !/WebTransport|ERR_QUIC|ERR_CONNECTION_REFUSED|net::/.test(e)),
    [],
    'no page errors besides the refused WebTransport attempt',
  );
});
