/**
 * A round's end and the next round, end to end: the real server (`target/release/kappa-server`)
 * and the built client in Debian's Chromium. A co-op torus match with rocks and one life, hosted
 * from the lobby; the one player thrusts, turns and fires until a rock gets her. Asserts that she
 * is then out of lives (HUD "out — watching", the respawn line says so), that the round's
 * results table appears with her row and "next round in N s", that her score pop-ups were drawn
 * where the points were won (placed on the canvas, not in the top column), and that the next
 * round starts by itself: the table goes, the HUD shows her life again, her ship is back and
 * flies under her keys.
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && cd client && node --import tsx --test ../tests/e2e/rounds.spec.mts
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser, Page } from 'playwright-core';
import { artifact, hook, hostFromLobby, newPage, type Server, serverAndBrowser, waitForHook } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

interface Feedback {
  respawn: string;
  results: string[][];
  nextRound: string;
  popups: { text: string; x: number; y: number }[];
}

interface Hook {
  live: boolean;
  inMatch: boolean;
  mySlot: number | null;
  feedback(): Feedback;
}

/** The HUD's line of this viewer's player ('▶ name — N pts · ♥… status'). */
async function myLine(page: Page): Promise<string> {
  return (await page.textContent('.hud-players .player.me')) ?? '';
}

/** This viewer's ship in the last frame (sim chart position), or null. */
async function myShip(page: Page): Promise<{ x: number; y: number } | null> {
  const h = await hook(page);
  const s = h.entities.find((e) => e.kind === 'ship' && e.slot === h.mySlot);
  return s === undefined ? null : { x: s.x, y: s.y };
}

test('out of lives: the results with "next round in N s", then the next round with lives restored', async () => {
  const ann = await newPage(browser, errors, 'ann');
  await hostFromLobby(ann, server.base, 'ann', { surface: 'torus', rocks: true, lives: 1 });
  await waitForHook(ann);
  await ann.waitForFunction(() => {
    const k = (window as unknown as { __kappa: Hook }).__kappa;
    return k.inMatch && k.live && k.mySlot !== null;
  }, undefined, { timeout: 20000 });
  await ann.waitForFunction(() => (document.querySelector('.hud-players .player.me')?.textContent ?? '').includes('♥'), undefined, { timeout: 10000 });
  const before = await myLine(ann);
  assert.match(before, /^▶ ann — 0 pts · ♥$/, `one life at the start (${before})`);

  // fly into the rocks: thrust and fire all along, turning now and then to sweep the torus;
  // every score pop-up seen on the way is recorded where it is drawn
  await ann.bringToFront();
  await ann.keyboard.down('ArrowUp');
  await ann.keyboard.down('Space');
  const popups: Feedback['popups'] = [];
  let out = '';
  for (let i = 0; i < 900 && out === ''; i++) {
    const turn = i % 10 < 3;
    if (turn) await ann.keyboard.down('ArrowLeft');
    await ann.waitForTimeout(200);
    if (turn) await ann.keyboard.up('ArrowLeft');
    const f = await ann.evaluate(() => (window as unknown as { __kappa: Hook }).__kappa.feedback());
    popups.push(...f.popups);
    if (f.results.length > 0 || /out of lives/i.test(f.respawn)) out = f.respawn === '' ? 'results' : f.respawn;
  }
  await ann.keyboard.up('ArrowUp');
  await ann.keyboard.up('Space');
  assert.notEqual(out, '', 'a rock got the ship within 3 minutes');

  // the round is over: she is out (co-op, one player), the results table names her with the countdown
  const shown = await ann.waitForFunction(
    () => {
      const f = (window as unknown as { __kappa: Hook }).__kappa.feedback();
      return f.results.length > 0 && f.nextRound !== '' ? { results: f.results, nextRound: f.nextRound } : null;
    },
    undefined,
    { timeout: 10000, polling: 50 },
  );
  const results = (await shown.jsonValue()) as { results: string[][]; nextRound: string };
  await ann.screenshot({ path: artifact('e2e-rounds-results.png') });
  assert.match(results.nextRound, /^next round in [1-5] s$/, results.nextRound);
  assert.equal(results.results.length, 1, `one row: ${JSON.stringify(results.results)}`);
  assert.ok((results.results[0] ?? []).some((c) => c.includes('ann')), `her row: ${JSON.stringify(results.results)}`);
  assert.match(await myLine(ann), /out — watching$/, 'the HUD says she is out');
  assert.equal(await myShip(ann), null, 'no ship while out');
  // her points popped up on the canvas where they were won (sampled every 200 ms; each lives 1.2 s)
  const scored = Number(/— (\d+) pts/.exec(await myLine(ann))?.[1] ?? '0');
  if (scored > 0) assert.ok(popups.length > 0, `she scored ${scored} and no pop-up was placed`);
  for (const p of popups) {
    assert.match(p.text, /^\+\d+$/, `her own pop-up (${p.text})`);
    assert.ok(p.x >= 0 && p.x <= 1280 && p.y >= 0 && p.y <= 720, `placed on screen (${p.x}, ${p.y})`);
  }

  // the next round starts by itself within the results phase: table gone, a life again, a ship
  const next = await ann.waitForFunction(
    () => {
      const f = (window as unknown as { __kappa: Hook }).__kappa.feedback();
      const line = document.querySelector('.hud-players .player.me')?.textContent ?? '';
      return f.results.length === 0 && /♥$/.test(line) ? line : null;
    },
    undefined,
    { timeout: 10000, polling: 50 },
  );
  assert.match((await next.jsonValue()) as string, /^▶ ann — 0 pts · ♥$/, 'lives restored, score reset');
  await ann.waitForFunction(
    () => {
      const k = (window as unknown as { __kappa: { entities(): { kind: string; slot: number }[]; mySlot: number | null } }).__kappa;
      return k.entities().some((e) => e.kind === 'ship' && e.slot === k.mySlot);
    },
    undefined,
    { timeout: 5000 },
  );
  // and she flies: thrust moves the ship
  const start = await myShip(ann);
  assert.ok(start !== null, 'her ship is back');
  await ann.keyboard.down('ArrowUp');
  await ann.waitForTimeout(700);
  await ann.keyboard.up('ArrowUp');
  const moved = await myShip(ann);
  assert.ok(moved !== null, 'her ship is still there');
  assert.ok(Math.hypot(moved.x - start.x, moved.y - start.y) > 0.02, `the ship moved (${JSON.stringify([start, moved])})`);
  await ann.screenshot({ path: artifact('e2e-rounds-next.png') });
  assert.match(await myLine(ann), /♥$/, 'still alive in the new round');
  assert.deepEqual(errors, [], 'no console errors');
});
