/**
 * The instant replay of a live match, end to end: a real server runs a bot match; a spectator in
 * Debian's Chromium pauses it ("❚❚ Pause": the replay viewer's bar opens on the spectator's live
 * log at the moment shown, re-simulated by the WebAssembly engine from the revealed keys, its
 * hash checks verified), skips back 10 s (the display tick goes back by 600), sees the ships
 * (debug hook), plays, and returns to live ("● Live": the display tick is the live one again);
 * "⏪ Rewind" opens 10 s back playing. A player of the same match has no rewind control.
 *
 * Run with (repository root): make wasm && npm run build -w client && cargo build --release -p
 * kappa-server && (cd client && node --import tsx --test ../tests/e2e/rewind.spec.mts).
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser, Page } from 'playwright-core';
import { artifact, newPage, type Server, serverAndBrowser, waitForHook } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

async function hostBotMatch(): Promise<string> {
  const res = await fetch(`${server.base}/api/matches`, {
    method: 'POST',
    headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ surface: 'genus2', max_players: 6, options: { bots: 3 } }),
  });
  assert.ok(res.status < 300, `hosted a match (${res.status})`);
  return ((await res.json()) as { id: string }).id;
}

interface Seen {
  displayTick: number;
  ships: number;
  mode: string;
  verify: string;
  verifyText: string;
  replayTick: number;
}

async function seen(page: Page): Promise<Seen> {
  // no named inner functions: tsx would wrap them in a helper the page lacks
  return page.evaluate(() => {
    const k = (window as unknown as { __kappa: { displayTick: number; entities(): { kind: string }[] } }).__kappa;
    const verify = document.getElementById('replay-verify');
    const time = document.getElementById('replay-time');
    return {
      displayTick: k.displayTick,
      ships: k.entities().filter((e) => e.kind === 'ship').length,
      mode: document.getElementById('rewind-bar')?.dataset['mode'] ?? '',
      verify: verify?.dataset['state'] ?? '',
      verifyText: verify?.textContent ?? '',
      replayTick: Number(time?.dataset['tick'] ?? -1),
    };
  });
}

async function frames(page: Page, n: number): Promise<void> {
  for (let i = 0; i < n; i++) {
    await page.evaluate(() => new Promise<void>((resolve) => requestAnimationFrame(() => resolve())));
  }
}

async function liveTickAbove(page: Page, t: number): Promise<void> {
  await page.waitForFunction(
    (min) => {
      const k = (window as unknown as { __kappa: { live: boolean; inMatch: boolean; displayTick: number } }).__kappa;
      return k.inMatch && k.live && k.displayTick > min;
    },
    t,
    { timeout: 30000 },
  );
}

async function mode(page: Page, m: string): Promise<void> {
  await page.waitForFunction((want) => document.getElementById('rewind-bar')?.dataset['mode'] === want, m, { timeout: 20000 });
}

test('a spectator pauses a live bot match, rewinds 10 s, sees it verified, and returns to live', async () => {
  const id = await hostBotMatch();
  const eve = await newPage(browser, errors, 'spectator');
  await eve.goto(`${server.base}/?match=${id}&role=spectator&name=eve`);
  await waitForHook(eve);
  await eve.waitForSelector('#rewind-bar');
  // 13 s of match, so that 10 s back is well inside it
  await liveTickAbove(eve, 13 * 60);

  // --- pause: the instant replay opens at the moment shown, paused
  const before = (await seen(eve)).displayTick;
  const beforeMs = Date.now();
  await eve.click('#rewind-pause');
  await mode(eve, 'replay');
  await eve.waitForSelector('#replay-bar');
  await frames(eve, 3);
  const paused = await seen(eve);
  assert.ok(Math.abs(paused.displayTick - before) <= 60, `paused at the moment shown: ${paused.displayTick} vs live ${before}`);
  assert.equal(paused.verify, 'verified', paused.verifyText);
  assert.match(paused.verifyText, /^verified: identical to the server \(\d+ checks\)$/);
  const checks = Number(/\((\d+) checks\)/.exec(paused.verifyText)?.[1]);
  assert.ok(checks >= 12, `a logged hash a second was checked (${checks})`);
  await eve.waitForTimeout(500);
  await frames(eve, 2);
  assert.equal((await seen(eve)).displayTick, paused.displayTick, 'paused: the tick stands still');

  // --- back 10 s: the display tick goes back by 600 and the ships are drawn
  await eve.click('#replay-back');
  await frames(eve, 3);
  const back = await seen(eve);
  assert.ok(Math.abs(paused.displayTick - back.displayTick - 600) <= 4, `10 s back: ${paused.displayTick} → ${back.displayTick}`);
  assert.equal(back.replayTick, Math.max(0, paused.replayTick - 600), 'the bar shows the new tick');
  assert.ok(back.ships >= 1, `the bots' ships are drawn 10 s back (${back.ships})`);
  await eve.screenshot({ path: artifact('e2e-rewind-10s-back.png') });

  // --- play the replay: it moves on
  await eve.click('#replay-play');
  await eve.waitForFunction((t) => (window as unknown as { __kappa: { displayTick: number } }).__kappa.displayTick > t + 30, back.displayTick, { timeout: 10000 });

  // --- ● Live: the live view again, at the live tick (the match ran on meanwhile)
  await eve.click('#rewind-live');
  await mode(eve, 'live');
  await frames(eve, 3);
  const live = await seen(eve);
  const expected = before + ((Date.now() - beforeMs) * 60) / 1000;
  assert.equal(await eve.$('#replay-bar'), null, 'the playback bar is gone');
  assert.ok(Math.abs(live.displayTick - expected) <= 120, `live again near the live tick: ${live.displayTick}, expected ≈ ${expected.toFixed(0)}`);

  // --- ⏪ Rewind: 10 s back from live, playing
  const liveNow = (await seen(eve)).displayTick;
  await eve.click('#rewind-back');
  await mode(eve, 'replay');
  await frames(eve, 2);
  const rewound = await seen(eve);
  assert.ok(Math.abs(liveNow - rewound.displayTick - 600) <= 90, `⏪ opens 10 s back: ${liveNow} → ${rewound.displayTick}`);
  await eve.waitForFunction((t) => (window as unknown as { __kappa: { displayTick: number } }).__kappa.displayTick > t + 30, rewound.displayTick, { timeout: 10000 });
  await eve.click('#rewind-live');
  await mode(eve, 'live');
  await frames(eve, 2);
  assert.ok((await seen(eve)).displayTick >= liveNow, 'live again after the second rewind');

  // --- a player of the same match gets no rewind control (and no log)
  const bob = await newPage(browser, errors, 'player');
  await bob.goto(`${server.base}/?match=${id}&role=player&name=bob`);
  await waitForHook(bob);
  await bob.waitForFunction(() => (window as unknown as { __kappa: { live: boolean; mySlot: number | null } }).__kappa.live, undefined, { timeout: 20000 });
  assert.equal(await bob.$('#rewind-bar'), null, 'no rewind for a player');

  assert.deepEqual(errors, [], 'no page errors');
});
