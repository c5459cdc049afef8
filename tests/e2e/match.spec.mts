/**
 * End to end, as a person would: the real server (`target/release/kappa-server`) serving the
 * built client, Debian's Chromium driven by playwright-core. One match hosted from the lobby;
 * two players join and fly (keyboard); a spectator watches in another κ, then in the split view.
 *
 * Run with (repository root): cargo build --release -p kappa-server && npm run build -w client
 * && npm run e2e -w client. Screenshots go to tests/artifacts/ (git-ignored).
 */

import assert from 'node:assert/strict';
import { test } from 'node:test';
import type { Browser } from 'playwright-core';
import { artifact, hook, hostFromLobby, newPage, pixels, type Server, serverAndBrowser, waitForHook, waitLive } from './config.mts';

let server: Server;
let browser: Browser;
const errors: string[] = [];
serverAndBrowser((s, b) => {
  server = s;
  browser = b;
});

function ships(s: Awaited<ReturnType<typeof hook>>): Awaited<ReturnType<typeof hook>>['entities'] {
  return s.entities.filter((e) => e.kind === 'ship');
}

/** Chart distance on the torus (the sim surface here): nearest of the 9 images. */
function torusGap(ax: number, ay: number, bx: number, by: number): number {
  const side = 2 * 2 ** -0.75;
  let best = Infinity;
  for (const m of [-1, 0, 1]) {
    for (const n of [-1, 0, 1]) {
      best = Math.min(best, Math.hypot(ax - bx - m * side, ay - by - n * side));
    }
  }
  return best;
}

test('lobby → two players → spectator in another κ and in the split view', async () => {
  // --- host from the lobby
  const alice = await newPage(browser, errors, 'alice');
  // a calm field (no rocks): nobody dies while the test measures
  const matchId = await hostFromLobby(alice, server.base, 'alice', { surface: 'torus', rocks: false });
  await waitLive(alice, true);
  let a = await hook(alice);
  assert.equal(a.webgl2, true, 'a WebGL2 context');
  assert.equal(a.view.sim, 'torus');
  const px = await pixels(alice);
  assert.ok(px.nonBlank > 0.05 * px.width * px.height, `non-blank canvas (${px.nonBlank} px)`);
  assert.ok(px.boundary > 500, `the glued domain boundary is drawn (${px.boundary} px of edge colours)`);
  await alice.screenshot({ path: artifact('e2e-player-torus.png') });

  // --- the second player, by the shareable link
  const bob = await newPage(browser, errors, 'bob');
  await bob.goto(`${server.base}/?match=${matchId}&role=player&name=bob`);
  await waitLive(bob, true);

  // --- a spectator in another κ (the torus match shown on the genus-2 surface)
  const eve = await newPage(browser, errors, 'eve');
  await eve.goto(`${server.base}/?match=${matchId}&role=spectator&view=genus2&name=eve`);
  await waitLive(eve, false);
  await eve.waitForFunction(() => (window as unknown as { __kappa: { entities(): { kind: string }[] } }).__kappa.entities().filter((e) => e.kind === 'ship').length === 2, undefined, { timeout: 15000 });
  let e = await hook(eve);
  assert.equal(e.view.kappa, -1, 'the spectator is shown κ = −1');
  assert.equal(e.view.simKappa, 0, 'of a match simulated in κ = 0');
  assert.ok(e.drawCalls <= 8, `≤ 8 draw calls (${e.drawCalls})`);
  assert.ok((e.shown[0] ?? 0) >= 2, 'both ships drawn');
  await eve.waitForFunction(() => /Simulated: Euclidean/.test(document.querySelector('#hud-geo')?.textContent ?? ''), undefined, { timeout: 5000 });
  const geo = await eve.textContent('#hud-geo');
  assert.match(geo ?? '', /Simulated: Euclidean κ = 0/);
  assert.match(geo ?? '', /Shown: hyperbolic κ = −1/);

  // the server's count of players and spectators
  const summary = (await (await fetch(`${server.base}/api/matches/${matchId}`)).json()) as { players: number; spectators: number };
  assert.equal(summary.players, 2);
  assert.equal(summary.spectators, 1);

  // --- both ships where their players have them
  a = await hook(alice);
  const b = await hook(bob);
  e = await hook(eve);
  for (const p of [a, b]) {
    const own = ships(p).find((s) => s.slot === p.mySlot);
    const seen = ships(e).find((s) => s.slot === p.mySlot);
    assert.ok(own !== undefined && seen !== undefined, `slot ${p.mySlot} is seen by the spectator`);
    const gap = torusGap(own.x, own.y, seen.x, seen.y);
    assert.ok(gap < 0.05, `slot ${p.mySlot}: spectator ${seen.x.toFixed(3)},${seen.y.toFixed(3)} vs player ${own.x.toFixed(3)},${own.y.toFixed(3)} (gap ${gap.toFixed(4)})`);
  }
  await eve.screenshot({ path: artifact('e2e-spectator-genus2.png') });

  // --- alice thrusts; the spectator sees her ship move
  const slotA = a.mySlot as number;
  const before = ships(e).find((s) => s.slot === slotA);
  assert.ok(before !== undefined);
  await alice.bringToFront();
  await alice.keyboard.down('ArrowUp');
  await alice.waitForTimeout(900);
  await alice.keyboard.up('ArrowUp');
  await bob.bringToFront();
  await bob.keyboard.down('ArrowLeft');
  await bob.waitForTimeout(500);
  await bob.keyboard.up('ArrowLeft');
  await eve.waitForTimeout(600);
  e = await hook(eve);
  const afterA = ships(e).find((s) => s.slot === slotA);
  assert.ok(afterA !== undefined);
  const moved = torusGap(before.x, before.y, afterA.x, afterA.y);
  assert.ok(moved > 0.1, `alice's thrust moved her ship on the spectator's screen by ${moved.toFixed(3)}`);
  const bNow = ships(e).find((s) => s.slot === b.mySlot);
  const bThen = ships(await Promise.resolve(b)).find((s) => s.slot === b.mySlot);
  assert.ok(bNow !== undefined && bThen !== undefined);
  const turned = Math.abs(Math.atan2(Math.sin(bNow.theta - bThen.theta), Math.cos(bNow.theta - bThen.theta)));
  assert.ok(turned > 0.5, `bob's turn is seen (${turned.toFixed(2)} rad)`);

  // --- every geometry and the split view, from the spectator
  for (const [button, name] of [
    ['#view-torus', 'e2e-spectator-torus.png'],
    ['#view-elliptic', 'e2e-spectator-elliptic.png'],
    ['#view-genus2', 'e2e-spectator-genus2-again.png'],
  ] as const) {
    await eve.click(button);
    await eve.waitForTimeout(400);
    const p2 = await pixels(eve);
    assert.ok(p2.boundary > 300, `${button}: boundary drawn`);
    await eve.screenshot({ path: artifact(name) });
  }
  await eve.click('#view-split');
  await eve.waitForTimeout(500);
  e = await hook(eve);
  assert.equal(e.view.split, true);
  assert.equal(e.shown.length, 3);
  assert.ok(e.shown.every((n) => n >= 2), `both ships in each of the three panels (${e.shown.join(', ')})`);
  assert.ok(e.drawCalls <= 8, `split view: ≤ 8 draw calls (${e.drawCalls})`);
  assert.match(eve.url(), /view=split/, 'the URL follows the view');
  await eve.screenshot({ path: artifact('e2e-spectator-split.png') });

  // --- the follow camera of a player, with the teaching overlays
  await alice.bringToFront();
  await alice.click('#camera-toggle');
  await alice.click('#overlay-toggle');
  await alice.waitForTimeout(500);
  a = await hook(alice);
  assert.equal(a.view.camera, 'follow');
  assert.ok((await alice.textContent('#teach'))?.includes('Gauss–Bonnet'));
  await alice.screenshot({ path: artifact('e2e-player-follow.png') });

  // --- context loss restores itself
  const lost = await eve.evaluate(() => (window as unknown as { __kappa: { loseContext(): boolean } }).__kappa.loseContext());
  if (lost) {
    await eve.waitForFunction(() => (window as unknown as { __kappa: { contextRestores: number } }).__kappa.contextRestores > 0, undefined, { timeout: 10000 });
    await eve.waitForTimeout(300);
    const p3 = await pixels(eve);
    assert.ok(p3.nonBlank > 0.05 * p3.width * p3.height, 'drawing again after the context came back');
  }

  assert.deepEqual(errors, [], 'no console errors');
});

test('the offline demo renders every surface with few draw calls', async () => {
  const page = await newPage(browser, errors, 'demo');
  for (const s of ['torus', 'elliptic', 'genus2']) {
    await page.goto(`${server.base}/?demo=${s}&ships=8&rocks=48&bullets=128`);
    await waitForHook(page);
    await page.waitForTimeout(300);
    const h = await hook(page);
    assert.equal(h.entities.length, 184);
    assert.ok(h.drawCalls <= 8, `${s}: ${h.drawCalls} draw calls`);
    const p = await pixels(page);
    assert.ok(p.boundary > 300, `${s}: boundary drawn`);
    await page.screenshot({ path: artifact(`e2e-demo-${s}.png`) });
  }
  assert.deepEqual(errors, [], 'no console errors');
});

test('a shader compile error is reported against its numbered source line', async () => {
  const own: string[] = [];
  const page = await newPage(browser, own, 'shader');
  await page.goto(`${server.base}/?demo=torus&ships=2&rocks=4&bullets=4`);
  await waitForHook(page);
  // a broken line at kappa.glsl line 7 (a global initialised from an undeclared identifier)
  const source = await page.evaluate(() => (window as unknown as { __kappa: { shaderModule(n: string): string | null } }).__kappa.shaderModule('kappa'));
  assert.ok(source !== null && source.startsWith('// @module kappa'), 'the kappa module is there');
  const lines = source.split('\n');
  lines.splice(6, 0, 'float brokenOnPurpose = undefinedOnPurpose;');
  const broken = lines.join('\n');
  type Hook = { compileWithModule(s: string): { message: string; listing: string } | null; injectShaderModule(s: string | null): void };
  const err = await page.evaluate((s) => (window as unknown as { __kappa: Hook }).__kappa.compileWithModule(s), broken);
  assert.ok(err !== null, 'the broken module does not compile');
  assert.match(err.message, /shader failed to compile at kappa:7:/, `the message names the file and line (${err.message})`);
  assert.match(err.message, /undefinedOnPurpose/);
  const listing = err.listing.split('\n');
  const at = listing.findIndex((l) => /^\s*\d+ \[kappa:7\] float brokenOnPurpose = undefinedOnPurpose;$/.test(l));
  assert.ok(at > 0, 'the listing numbers the failing line and names its module line');
  assert.match(listing[at + 1] ?? '', /^\s+\^\^\^ .*undefinedOnPurpose/, 'the message sits under the failing line');
  // the listing's own numbers are the resolved source's: the lines before kappa's come first
  const resolvedLine = Number(/^\s*(\d+)/.exec(listing[at] ?? '')?.[1]);
  assert.ok(resolvedLine > 7, `module lines are offset in the listing (${resolvedLine})`);
  assert.deepEqual(own, [], 'compiling alone reports nothing to the console');

  // the same failure through the renderer: the numbered listing to the console, the message to the status line
  await page.evaluate((s) => (window as unknown as { __kappa: Hook }).__kappa.injectShaderModule(s), broken);
  await page.waitForFunction(() => /Rendering failed: .*kappa:7/.test(document.querySelector('#status')?.textContent ?? ''), undefined, { timeout: 5000 });
  assert.ok(own.some((e) => /\[kappa:7\] float brokenOnPurpose/.test(e) && /\^\^\^/.test(e)), 'the console has the numbered listing');
  await page.screenshot({ path: artifact('e2e-shader-error.png') });
  // and back: the repository's modules draw again and the message goes away
  await page.evaluate(() => (window as unknown as { __kappa: Hook }).__kappa.injectShaderModule(null));
  await page.waitForFunction(() => document.querySelector('#status')?.classList.contains('hidden') === true, undefined, { timeout: 5000 });
  const p = await pixels(page);
  assert.ok(p.boundary > 300, 'drawing again after the repair');
  await page.close();
});

/**
 * A TCP proxy in front of the server: the page talks to the server through it, and `cut()`
 * drops every connection and refuses new ones until `restore()` (a network outage as the browser
 * sees it, with the real server and the real rejoin).
 */
async function tcpProxy(target: string): Promise<{ base: string; cut(): void; restore(): void; close(): Promise<void> }> {
  const net = await import('node:net');
  const t = new URL(target);
  const sockets = new Set<import('node:net').Socket>();
  let open = true;
  const server = net.createServer((client) => {
    if (!open) {
      client.destroy();
      return;
    }
    const upstream = net.connect(Number(t.port), t.hostname);
    sockets.add(client);
    sockets.add(upstream);
    const drop = (): void => {
      client.destroy();
      upstream.destroy();
      sockets.delete(client);
      sockets.delete(upstream);
    };
    client.on('error', drop).on('close', drop);
    upstream.on('error', drop).on('close', drop);
    client.pipe(upstream);
    upstream.pipe(client);
  });
  await new Promise<void>((r) => server.listen(0, '127.0.0.1', () => r()));
  const addr = server.address();
  const port = typeof addr === 'object' && addr !== null ? addr.port : 0;
  return {
    base: `http://127.0.0.1:${port}`,
    cut: () => {
      open = false;
      for (const s of sockets) {
        s.destroy();
      }
      sockets.clear();
    },
    restore: () => {
      open = true;
    },
    close: () =>
      new Promise<void>((r) => {
        for (const s of sockets) {
          s.destroy();
        }
        server.close(() => r());
      }),
  };
}

test('a dropped connection shows a message and rejoins with the token', async () => {
  const own: string[] = [];
  const proxy = await tcpProxy(server.base);
  try {
    const res = await fetch(`${server.base}/api/matches`, {
      method: 'POST',
      headers: { 'content-type': 'application/json' },
      body: JSON.stringify({ surface: 'torus', max_players: 4, options: { pvp: false, friendly_fire: false, lives: 3, rocks: false } }),
    });
    assert.equal(res.status < 300, true, `hosted a match (${res.status})`);
    const { id } = (await res.json()) as { id: string };
    const page = await newPage(browser, own, 'carol');
    await page.goto(`${proxy.base}/?match=${id}&role=player&name=carol`);
    await waitLive(page, true);
    const slot = (await hook(page)).mySlot;
    assert.ok(slot !== null);

    // the network goes away: the page says so, with the retry state
    proxy.cut();
    await page.waitForFunction(() => (window as unknown as { __kappa: { live: boolean } }).__kappa.live === false, undefined, { timeout: 10000 });
    await page.waitForFunction(
      () => {
        const s = document.querySelector('#status');
        return s !== null && !s.classList.contains('hidden') && /Connection lost.*rejoining/.test(s.textContent ?? '');
      },
      undefined,
      { timeout: 10000 },
    );
    // text and state read together: the session may be waiting out its backoff or already dialling
    const seen = await page.evaluate(() => {
      const s = document.querySelector('#status');
      return { text: s?.textContent ?? '', state: s?.getAttribute('data-state') ?? '' };
    });
    assert.match(seen.text, /Connection lost \(.+\) — rejoining (in \d+ s|now)(, attempt \d+)?…/, `the message names the reason and the retry (${seen.text})`);
    assert.match(seen.state, /^(reconnecting|connecting|joining)$/, `a rejoin state (${seen.state})`);
    await page.screenshot({ path: artifact('e2e-connection-lost.png') });
    await page.waitForTimeout(1500);

    // it comes back: the session rejoins the same slot with its token, the message goes away
    proxy.restore();
    await page.waitForFunction(
      (s) => {
        const k = (window as unknown as { __kappa: { live: boolean; mySlot: number | null } }).__kappa;
        return k.live && k.mySlot === s;
      },
      slot,
      { timeout: 20000 },
    );
    await page.waitForFunction(() => document.querySelector('#status')?.classList.contains('hidden') === true, undefined, { timeout: 5000 });
    const summary = (await (await fetch(`${server.base}/api/matches/${id}`)).json()) as { players: number };
    assert.equal(summary.players, 1, 'rejoined, not joined a second time');
    await page.close();
  } finally {
    await proxy.close();
  }
  // the browser logs the refused reconnects; nothing else may be reported
  const unexpected = own.filter((e) => !/WebSocket connection to .* failed/.test(e));
  assert.deepEqual(unexpected, [], 'no console errors besides the refused reconnects');
});
