/**
 * Kappa Arcade's entry point: parse the URL, put up the canvas, and show either the lobby (over
 * a local demo match), an offline demo match (`?demo=SURFACE`), or a live match
 * (`?match=ID&role=…&view=…`; a spectator gets the instant replay, src/replay/rewind.ts), or a
 * replay (`?replay=ID&t=…` or `?replay_url=…`; src/replay/).
 *
 * Demo extras for the bench and tests: `ships=`, `rocks=`, `bullets=` (counts), `seed=`.
 */

import { DemoMatchView } from './render/demo';
import { App } from './ui/app';
import { getMatch, wsUrl } from './ui/api';
import { installDebugHook } from './ui/debug';
import { Lobby, savedName } from './ui/lobby';
import { netAvailable, openConnection } from './ui/net';
import { initialView } from './ui/settings';
import { parseUrl } from './ui/url';
import { fetchReplay, installReplayOpener, startViewer } from './replay/viewer';
import { Rewind } from './replay/rewind';
import './ui/style.css';

function count(q: URLSearchParams, key: string, fallback: number, max: number): number {
  const v = Number(q.get(key));
  return q.has(key) && Number.isInteger(v) && v >= 0 ? Math.min(v, max) : fallback;
}

async function start(): Promise<void> {
  const root = document.querySelector<HTMLDivElement>('#app');
  if (root === null) {
    return;
  }
  const url = parseUrl(location.search);
  const q = new URLSearchParams(location.search);
  const background = new DemoMatchView({ surface: 'genus2', ships: 4, rocks: 14, bullets: 6, seed: 3 });
  let app: App;
  try {
    app = new App(root, background, url);
  } catch (e) {
    root.textContent = `Kappa Arcade needs WebGL2: ${e instanceof Error ? e.message : String(e)}`;
    console.error(e);
    return;
  }
  installDebugHook(app);
  if (url.demo !== null) {
    const demo = new DemoMatchView({
      surface: url.demo,
      ships: count(q, 'ships', 3, 16),
      rocks: count(q, 'rocks', 10, 256),
      bullets: count(q, 'bullets', 4, 1024),
      seed: count(q, 'seed', 11, 1 << 30),
      mySlot: 0,
    });
    app.setView(demo, null, initialView(url, app.store.value, url.demo), true, (bits) => demo.setButtons(bits));
    return;
  }
  const replayId = url.replay ?? null;
  const replayUrl = url.replayUrl ?? null;
  if (replayId !== null || replayUrl !== null) {
    app.setView(background, null, {}, true);
    app.showStatus('Loading the replay…');
    try {
      const bytes = await fetchReplay(replayId, replayUrl);
      const source = await startViewer(app, bytes, url.t ?? null);
      app.setView(source.view, null, initialView(url, app.store.value, source.view.surface), true);
      app.showStatus(null);
    } catch (e) {
      app.showStatus(`Could not open the replay: ${e instanceof Error ? e.message : String(e)}`);
    }
    return;
  }
  if (url.match === null) {
    app.setView(background, null, { camera: 'domain', kappa: -1 }, false);
    new Lobby(root, (to) => {
      location.href = to;
    });
    installReplayOpener(app, root);
    return;
  }
  // a live match
  app.setView(background, null, {}, true);
  app.showStatus('Connecting…');
  try {
    const summary = await getMatch(url.match);
    if (!netAvailable()) {
      app.showStatus('This build has no network layer yet (src/net/ws.ts): showing a local demo instead.');
      return;
    }
    const name = (url.name ?? savedName()) || 'player';
    const tokenKey = `kappa.token.${summary.id}`;
    const saved = url.role === 'player' ? sessionStorage.getItem(tokenKey) : null;
    const conn = await openConnection(wsUrl(summary.id), url.role, name, saved ?? undefined);
    if (conn === null) {
      app.showStatus('No network layer in this build.');
      return;
    }
    const token = conn.token();
    if (url.role === 'player' && token !== null) {
      // a reload of this tab rejoins the same slot
      sessionStorage.setItem(tokenKey, token);
    }
    app.setView(conn.view, conn, initialView(url, app.store.value, summary.surface), true);
    if (url.role === 'spectator') {
      // a delayed match: the badge, and the wait until the match reaches its spectators
      app.setSpectatorDelay(summary.spectator_delay_seconds ?? 0, summary.spectator_starts_in_seconds ?? 0);
    }
    if (conn.liveLog !== null) {
      // a spectator: the instant replay (players get no log)
      new Rewind(app, conn.view, conn.liveLog, document.body);
    }
  } catch (e) {
    app.showStatus(`Could not join: ${e instanceof Error ? e.message : String(e)}`);
  }
}

void start();
