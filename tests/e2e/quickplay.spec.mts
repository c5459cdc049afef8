/**
 * Getting in, end to end: the real server serving the built client, Debian's Chromium. Two fresh
 * pages press "Play now" and land in the same match (same id, both players in it); a private
 * match hosted from the lobby is absent from the lobby list and `GET /api/matches`, and a third
 * page joins it by its code.
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && (cd client && node --import tsx --test ../tests/e2e/quickplay.spec.mts).
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser, Page } from 'playwright-core';
import { hook, newPage, type Server, serverAndBrowser, waitForHook } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

async function waitPlaying(page: Page): Promise<void> {
  await waitForHook(page);
  await page.waitForFunction(
    () => {
      const k = (window as unknown as { __kappa: { live: boolean; inMatch: boolean; mySlot: number | null } }).__kappa;
      return k.inMatch && k.live && k.mySlot !== null;
    },
    undefined,
    { timeout: 20000 },
  );
}

async function matchInfo(id: string): Promise<{ id: string; players: number; private?: boolean; code: string }> {
  const r = await fetch(`${server.base}/api/matches/${id}`);
  assert.equal(r.status, 200);
  return (await r.json()) as { id: string; players: number; private?: boolean; code: string };
}

async function playNow(label: string): Promise<{ page: Page; id: string }> {
  const page = await newPage(browser, errors, label);
  await page.goto(`${server.base}/`);
  await page.waitForSelector('#play-now');
  await page.fill('#name', label);
  await page.selectOption('#play-surface', 'genus2');
  await page.click('#play-now');
  await page.waitForURL(/match=/, { timeout: 10000 });
  const id = new URL(page.url()).searchParams.get('match');
  assert.ok(id !== null && id !== '', `${label}: the lobby navigated to a match`);
  return { page, id };
}

test('two fresh pages press "Play now" and land in one match', async () => {
  const ann = await playNow('ann');
  const ben = await playNow('ben');
  assert.equal(ben.id, ann.id, 'the second quick play found the first one’s match');
  await waitPlaying(ann.page);
  await waitPlaying(ben.page);
  const a = await hook(ann.page);
  const b = await hook(ben.page);
  assert.notEqual(a.mySlot, b.mySlot, 'two player slots');
  assert.equal(a.view.sim, 'genus2', 'the surface asked for');
  // Both in the roster: the server counts two players, and each page sees both ships.
  const deadline = Date.now() + 10000;
  let players = 0;
  while (Date.now() < deadline) {
    players = (await matchInfo(ann.id)).players;
    if (players === 2) {
      break;
    }
    await new Promise((r) => setTimeout(r, 200));
  }
  assert.equal(players, 2);
  await ann.page.waitForFunction(
    (slots) => {
      const k = (window as unknown as { __kappa: { entities(): { kind: string; slot: number }[] } }).__kappa;
      const seen = new Set(k.entities().filter((e) => e.kind === 'ship').map((e) => e.slot));
      return slots.every((s) => seen.has(s));
    },
    [a.mySlot, b.mySlot],
    { timeout: 10000 },
  );
  await ann.page.context().close();
  await ben.page.context().close();
});

test('a private match is not listed and is joined by its code', async () => {
  const host = await newPage(browser, errors, 'cat');
  await host.goto(`${server.base}/`);
  await host.waitForSelector('#lobby');
  await host.fill('#name', 'cat');
  await host.selectOption('#host-surface', 'elliptic');
  await host.check('#host-private');
  await host.check('#host-pvp');
  await host.fill('#host-round-minutes', '2');
  await host.click('#host');
  await host.waitForSelector('#share-code', { timeout: 10000 });
  const code = (await host.textContent('#share-code')) ?? '';
  assert.match(code, /^[0-9A-Z]{6}$/);
  const link = await host.inputValue('#share-link');
  assert.match(link, /\?match=[0-9a-f]+&role=player$/);
  await host.click('#share-enter');
  await host.waitForURL(/match=/, { timeout: 10000 });
  const id = new URL(host.url()).searchParams.get('match') ?? '';
  await waitPlaying(host);
  const info = await matchInfo(code);
  assert.equal(info.id, id);
  assert.equal(info.private, true);

  const listed = (await (await fetch(`${server.base}/api/matches`)).json()) as { id: string }[];
  assert.ok(!listed.some((m) => m.id === id), 'GET /api/matches leaves it out');
  const dan = await newPage(browser, errors, 'dan');
  await dan.goto(`${server.base}/`);
  await dan.waitForSelector('#match-list');
  // The list has been polled at least once: its placeholder text is gone.
  await dan.waitForFunction(() => document.querySelector('#match-list')?.textContent !== 'Loading matches…', undefined, { timeout: 10000 });
  assert.equal(await dan.locator(`#match-list [data-id="${id}"]`).count(), 0, 'the lobby list leaves it out');
  await dan.fill('#join-code', code.toLowerCase());
  await dan.click('#join');
  await dan.waitForURL(/match=/, { timeout: 10000 });
  assert.equal(new URL(dan.url()).searchParams.get('match'), id, 'the code led to the private match');
  await waitPlaying(dan);
  const d = await hook(dan);
  assert.equal(d.view.sim, 'elliptic');
  assert.deepEqual(errors, [], 'no console or page errors');
});
