/**
 * The host's spectator delay, end to end: a host in Debian's Chromium picks "spectators 10 s
 * behind" in the lobby's host form for a PvP match and plays it; the lobby lists the match as
 * "spectators 10 s behind"; a spectator who joins at once is told when the match starts for it,
 * wears the "delayed 10 s" badge, and once it watches, its display tick (debug hook) is about
 * 600 ticks behind the player's.
 *
 * Run with (repository root): npm run build -w client && cargo build --release -p kappa-server &&
 * (cd client && node --import tsx --test ../tests/e2e/delay.spec.mts).
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Page } from 'playwright-core';
import { artifact, hostFromLobby, newPage, suite, waitForHook, waitLive } from './config.mts';

const e2e = suite();

async function displayTick(page: Page): Promise<number> {
  return page.evaluate(() => (window as unknown as { __kappa: { displayTick: number } }).__kappa.displayTick);
}

test('a match hosted with a 10-s spectator delay: the spectator watches it 600 ticks late', async (t) => {
  // --- host from the lobby: PvP, spectators 10 s behind
  const alice = await newPage(e2e.browser, e2e.errors, 'alice');
  const matchId = await hostFromLobby(alice, e2e.server.base, 'alice', { surface: 'torus', pvp: true, delay: 10 });
  await waitLive(alice, true);

  // --- the server and the lobby say so
  const summary = (await (await fetch(`${e2e.server.base}/api/matches/${matchId}`)).json()) as { spectator_delay_seconds: number; pvp: boolean };
  assert.equal(summary.spectator_delay_seconds, 10);
  assert.equal(summary.pvp, true);
  const lou = await newPage(e2e.browser, e2e.errors, 'lobby');
  await lou.goto(`${e2e.server.base}/`);
  await lou.waitForFunction((id) => /spectators 10 s behind/.test(document.querySelector(`.match[data-id="${id}"]`)?.textContent ?? ''), matchId, { timeout: 10000 });
  await lou.close();

  // --- a spectator at once: told when the match starts for it, then it watches 10 s late
  const eve = await newPage(e2e.browser, e2e.errors, 'eve');
  await eve.goto(`${e2e.server.base}/?match=${matchId}&role=spectator&name=eve`);
  await waitForHook(eve);
  await eve.waitForFunction(() => document.getElementById('hud-delay')?.textContent === 'delayed 10 s', undefined, { timeout: 10000 });
  await eve.waitForFunction(() => /Spectators watch 10 s behind: (the match starts in \d+ s|starting)/.test(document.getElementById('status')?.textContent ?? ''), undefined, { timeout: 10000 });
  await eve.screenshot({ path: artifact('e2e-delay-waiting.png') });
  await waitLive(eve, false, 30000);
  // a second of watching, so that both clocks have settled
  await eve.waitForTimeout(1000);
  const [a, e] = await Promise.all([displayTick(alice), displayTick(eve)]);
  const behind = a - e;
  t.diagnostic(`display ticks: player ${a}, spectator ${e}: ${behind} behind`);
  assert.ok(behind >= 570 && behind <= 720, `the spectator is ≈ 600 ticks behind: player ${a}, spectator ${e} (${behind})`);
  assert.equal(await eve.textContent('#hud-delay'), 'delayed 10 s');
  await eve.screenshot({ path: artifact('e2e-delay-watching.png') });
  assert.deepEqual(e2e.errors, [], 'no page errors');
});
