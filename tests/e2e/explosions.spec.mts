/**
 * Feedback end to end: the real server (`target/release/kappa-server`) and the built client in
 * Debian's Chromium. A PvP torus match with rocks hosted from the lobby; alice spins and fires,
 * bob waits. Asserts that an explosion appears where a rock or ship was destroyed (the debug
 * hook's last explosion, and pixels there that change when the debris is hidden), within ≤ 8 draw
 * calls while the debris is live (also in the follow camera and the split view); that the kill feed shows a line naming both players, mirrored
 * in the aria-live log; that the victim's page counts down the respawn; and that both ships carry
 * name tags.
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && node --import tsx --test tests/e2e/feedback.spec.mts
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser } from 'playwright-core';
import { artifact, hostFromLobby, newPage, type Server, serverAndBrowser, waitLive } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

interface Feedback {
  particles: number;
  debris: number;
  explosions: number;
  lastExplosion: { tick: number; kind: string; size: number; x: number; y: number; screen: { x: number; y: number } | null } | null;
  feed: string[];
  banner: string;
  respawn: string;
  tags: string[];
}

interface Hook {
  live: boolean;
  inMatch: boolean;
  mySlot: number | null;
  drawCalls: number;
  feedback(): Feedback;
  debrisPixels(x: number, y: number, r: number): number;
}

test('explosions where things were destroyed, a kill feed naming both players, name tags', async () => {
  const alice = await newPage(browser, errors, 'alice');
  // lives to spare: both ships stay in play for the name tags
  const matchId = await hostFromLobby(alice, server.base, 'alice', { surface: 'torus', rocks: true, pvp: true, lives: 9 });
  await waitLive(alice, true);
  const bob = await newPage(browser, errors, 'bob');
  await bob.goto(`${server.base}/?match=${matchId}&role=player&name=bob`);
  await waitLive(bob, true);

  // alice spins and fires: her spray meets rocks (and bob) on the torus
  await alice.bringToFront();
  await alice.keyboard.down('Space');
  await alice.keyboard.down('ArrowLeft');

  // the first explosion: measured in the page the moment it appears (the debris lives ~1 s)
  const seen = await alice.waitForFunction(
    () => {
      const k = (window as unknown as { __kappa: Hook }).__kappa;
      const f = k.feedback();
      const last = f.lastExplosion;
      if (last === null || last.screen === null || f.particles === 0) return null;
      return { ...f, drawCalls: k.drawCalls, pixels: k.debrisPixels(last.screen.x, last.screen.y, 110) };
    },
    undefined,
    { timeout: 60000, polling: 100 },
  );
  const boom = (await seen.jsonValue()) as Feedback & { drawCalls: number; pixels: number };
  await alice.screenshot({ path: artifact('e2e-feedback-explosion.png') });
  assert.ok(boom.explosions >= 1);
  const last = boom.lastExplosion;
  assert.ok(last !== null && last.screen !== null);
  assert.ok(last.kind === 'rock' || last.kind === 'ship', `exploded: ${last.kind}`);
  assert.ok(Number.isFinite(last.x) && Number.isFinite(last.y), 'the explosion has a sim position');
  assert.ok(last.screen.x >= 0 && last.screen.x <= 1280 && last.screen.y >= 0 && last.screen.y <= 720, `on screen at ${last.screen.x},${last.screen.y}`);
  assert.ok(boom.particles > 0, 'debris particles alive');
  assert.ok(boom.debris > 0, 'debris drawn in the last frame');
  assert.ok(boom.pixels >= 8, `pixels near the explosion change with the debris (${boom.pixels})`);
  assert.ok(boom.drawCalls <= 8, `≤ 8 draw calls with debris (${boom.drawCalls})`);

  // bob's page counts down his respawn while his ship is down (watched from now on)
  const countdown = bob.waitForFunction(
    () => {
      const r = (window as unknown as { __kappa: Hook }).__kappa.feedback().respawn;
      return /^Respawning in \d+\.\d s$/.test(r) ? r : null;
    },
    undefined,
    { timeout: 120000, polling: 100 },
  );
  countdown.catch(() => undefined); // awaited below; a failure before then is not unhandled
  // a kill: alice shoots bob (or a rock hits someone); the feed names both players of a shot
  const feed = await alice.waitForFunction(
    () => {
      const f = (window as unknown as { __kappa: Hook }).__kappa.feedback();
      return f.feed.find((l) => / shot /.test(l)) ?? null;
    },
    undefined,
    { timeout: 90000, polling: 200 },
  );
  const line = (await feed.jsonValue()) as string;

  // debris in the follow camera and in the split view, still within the draw-call budget
  for (const [label, button] of [
    ['follow', '#camera-toggle'],
    ['split', '#view-split'],
  ] as const) {
    await alice.click(button);
    const fx = await alice.waitForFunction(
      () => {
        const k = (window as unknown as { __kappa: Hook }).__kappa;
        const f = k.feedback();
        return f.particles > 0 && f.debris > 0 ? { particles: f.particles, debris: f.debris, drawCalls: k.drawCalls } : null;
      },
      undefined,
      { timeout: 60000, polling: 100 },
    );
    const v = (await fx.jsonValue()) as { particles: number; debris: number; drawCalls: number };
    await alice.screenshot({ path: artifact(`e2e-feedback-${label}.png`) });
    assert.ok(v.drawCalls <= 8, `${label}: ≤ 8 draw calls with debris (${v.drawCalls})`);
  }
  await alice.keyboard.up('Space');
  await alice.keyboard.up('ArrowLeft');
  assert.match(line, /^you shot bob( — across a glued edge)?$/);
  const shown = await alice.textContent('#killfeed');
  assert.ok((shown ?? '').includes(line), `the kill feed shows "${line}" (${shown})`);
  const live = alice.locator('#killfeed-live');
  assert.equal(await live.getAttribute('aria-live'), 'polite');
  assert.ok(((await live.textContent()) ?? '').includes(line), 'the line is in the aria-live log');
  // bob's page names the shooter, and counts down bob's respawn
  const bobLine = await bob.waitForFunction(
    () => (window as unknown as { __kappa: Hook }).__kappa.feedback().feed.find((l) => /^alice shot you/.test(l)) ?? null,
    undefined,
    { timeout: 10000 },
  );
  assert.ok(((await bobLine.jsonValue()) as string).startsWith('alice shot you'));
  assert.match((await (await countdown).jsonValue()) as string, /^Respawning in/);

  // name tags: both ships carry their player's name on alice's screen (bob's once he is back)
  let tags: string[] = [];
  for (let i = 0; i < 60 && !(tags.includes('alice') && tags.includes('bob')); i++) {
    await alice.waitForTimeout(250);
    tags = await alice.evaluate(() => (window as unknown as { __kappa: Hook }).__kappa.feedback().tags);
  }
  assert.ok(tags.includes('alice') && tags.includes('bob'), `name tags of both ships (${JSON.stringify(tags)})`);
  assert.deepEqual(errors, [], 'no console errors');
});
