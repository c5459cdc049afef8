/**
 * The browser tests' own configuration (no Playwright test runner: `playwright-core` drives
 * Debian's Chromium, node's test runner runs the specs). Run from the repository root:
 *
 *     cargo build --release -p kappa-server && npm run build -w client
 *     node --import tsx --test tests/e2e/*.spec.mts        # or: npm run e2e -w client
 *
 * Environment: `CHROMIUM` (default /usr/bin/chromium), `KAPPA_SERVER` (default
 * target/release/kappa-server), `E2E_ARTIFACTS` (default tests/artifacts).
 */

import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync } from 'node:fs';
import assert from 'node:assert/strict';
import { after, before } from 'node:test';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium, type Browser, type Page } from 'playwright-core';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const ARTIFACTS = process.env['E2E_ARTIFACTS'] ?? path.join(ROOT, 'tests/artifacts');
export const CHROMIUM = process.env['CHROMIUM'] ?? '/usr/bin/chromium';
export const SERVER_BIN =
  process.env['KAPPA_SERVER'] ?? path.join(process.env['CARGO_TARGET_DIR'] ?? path.join(ROOT, 'target'), 'release/kappa-server');
export const STATIC_DIR = path.join(ROOT, 'client/dist');

/** Chromium flags for headless WebGL2 on SwiftShader, on a machine with a closed network. */
export const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--enable-unsafe-swiftshader',
  '--use-gl=angle',
  '--use-angle=swiftshader',
  '--ignore-gpu-blocklist',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-background-timer-throttling',
  '--disable-renderer-backgrounding',
  '--disable-backgrounding-occluded-windows',
];

export const VIEWPORT = { width: 1280, height: 720 };

export async function launch(): Promise<Browser> {
  mkdirSync(ARTIFACTS, { recursive: true });
  return chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true });
}

/**
 * A page that records console errors and page errors into `errors`. Its browser profile is fresh,
 * but (unless `firstVisit`) it has seen the help overlay once, as a returning visitor has: the
 * overlay would otherwise open by itself over the match the test drives. Only an absent settings
 * record is seeded, so what the page saves survives its reloads. `bypassCSP`: the page's
 * Content-Security-Policy is not enforced (a test that sends it to another port).
 */
export async function newPage(
  browser: Browser,
  errors: string[],
  label: string,
  opts: { firstVisit?: boolean; bypassCSP?: boolean } = {},
): Promise<Page> {
  const ctx = await browser.newContext({ viewport: VIEWPORT, deviceScaleFactor: 1, bypassCSP: opts.bypassCSP === true });
  if (opts.firstVisit !== true) {
    await ctx.addInitScript(() => {
      try {
        if (localStorage.getItem('kappa.settings') === null) {
          localStorage.setItem('kappa.settings', JSON.stringify({ v: 1, helpSeen: true }));
        }
      } catch {
        // an opaque origin (about:blank) has no storage
      }
    });
  }
  const page = await ctx.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') {
      errors.push(`[${label}] console: ${m.text()}`);
    }
  });
  page.on('pageerror', (e) => errors.push(`[${label}] pageerror: ${e.message}`));
  return page;
}

/**
 * The server on a free loopback port, serving the built client, with `extraArgs` (e.g.
 * `--wt-listen 127.0.0.1:0`). Resolves with its base URL.
 */
export async function startServer(extraArgs: readonly string[] = []): Promise<{ base: string; proc: ChildProcess; stop: () => Promise<void> }> {
  const dataDir = mkdtempSync(path.join(tmpdir(), 'kappa-e2e-'));
  const proc = spawn(SERVER_BIN, ['--bind', '127.0.0.1:0', '--static', STATIC_DIR, '--data-dir', dataDir, '--empty-match-timeout', '20', ...extraArgs], {
    cwd: ROOT,
    env: { ...process.env, RUST_LOG: 'info', NO_COLOR: '1' },
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  const base = await new Promise<string>((resolve, reject) => {
    let buf = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${buf}`)), 15000);
    const onData = (d: Buffer): void => {
      buf += d.toString();
      // strip ANSI colours, then find "listening: open http://127.0.0.1:PORT/"
      // eslint-disable-next-line no-control-regex -- an ANSI colour code starts with ESC (\x1b)
      const m = /http:\/\/(127\.0\.0\.1:\d+)\//.exec(buf.replace(/\x1b\[[0-9;]*m/g, ''));
      if (m !== null) {
        clearTimeout(timer);
        resolve(`http://${m[1]}`);
      }
    };
    proc.stdout?.on('data', onData);
    proc.stderr?.on('data', onData);
    proc.on('exit', (code) => reject(new Error(`server exited (${code}): ${buf}`)));
  });
  const stop = async (): Promise<void> => {
    if (proc.exitCode !== null) {
      return;
    }
    const done = new Promise<void>((r) => proc.once('exit', () => r()));
    proc.kill('SIGTERM');
    await Promise.race([done, new Promise((r) => setTimeout(r, 5000))]);
    if (proc.exitCode === null) {
      proc.kill('SIGKILL');
    }
  };
  return { base, proc, stop };
}

/** Wait until `window.__kappa` exists and has drawn a frame. */
export async function waitForHook(page: Page): Promise<void> {
  await page.waitForFunction(() => {
    const k = (window as unknown as { __kappa?: { drawCalls: number } }).__kappa;
    return k !== undefined && k.drawCalls > 0;
  }, undefined, { timeout: 20000 });
}

export function artifact(name: string): string {
  return path.join(ARTIFACTS, name);
}

/** A static file server for client/dist on a free loopback port (the bench needs no game server). */
export async function serveStatic(): Promise<{ base: string; close: () => Promise<void> }> {
  const http = await import('node:http');
  const fs = await import('node:fs/promises');
  const types: Record<string, string> = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.map': 'application/json', '.svg': 'image/svg+xml' };
  const server = http.createServer((req, res) => {
    const u = new URL(req.url ?? '/', 'http://x');
    const rel = u.pathname === '/' ? 'index.html' : u.pathname.slice(1);
    const file = path.join(STATIC_DIR, path.normalize(rel).replace(/^(\.\.[/\\])+/, ''));
    fs.readFile(file)
      .then((body) => {
        res.writeHead(200, { 'content-type': types[path.extname(file)] ?? 'application/octet-stream' });
        res.end(body);
      })
      .catch(() => {
        res.writeHead(404);
        res.end();
      });
  });
  await new Promise<void>((r) => server.listen(0, '127.0.0.1', () => r()));
  const addr = server.address();
  const port = typeof addr === 'object' && addr !== null ? addr.port : 0;
  return { base: `http://127.0.0.1:${port}`, close: () => new Promise<void>((r) => server.close(() => r())) };
}

/** The debug hook's view of a page (what the tests read). */
export interface HookSnapshot {
  entities: { id: number; kind: string; x: number; y: number; theta: number; parity: number; slot: number }[];
  drawCalls: number;
  instances: number;
  fps: number;
  mySlot: number | null;
  live: boolean;
  inMatch: boolean;
  view: { split: boolean; kappa: number; camera: string; sim: string; simKappa: number };
  shown: number[];
  webgl2: boolean;
  contextRestores: number;
}

/**
 * The debug hook's network view (`window.__kappa`), as the link spec and the link bench's
 * browser player read it: held frames, the transport used and its RTT, the snapshot gaps.
 */
export interface NetHook {
  live: boolean;
  inMatch: boolean;
  mySlot: number | null;
  heldFrames: { frames: number; held: number } | null;
  net: { transport: string; rttMs: number };
  snapshotGaps(from?: number): { count: number; p50: number | null; p99: number | null; max: number | null } | null;
}

export async function hook(page: Page): Promise<HookSnapshot> {
  return page.evaluate(() => {
    const k = (window as unknown as { __kappa: Record<string, unknown> & { entities(): unknown; shown(): unknown } }).__kappa;
    return {
      entities: k.entities(),
      drawCalls: k['drawCalls'],
      instances: k['instances'],
      fps: k['fps'],
      mySlot: k['mySlot'],
      live: k['live'],
      inMatch: k['inMatch'],
      view: k['view'],
      shown: k.shown(),
      webgl2: k['webgl2'],
      contextRestores: k['contextRestores'],
    } as never;
  });
}

export async function pixels(page: Page): Promise<{ width: number; height: number; nonBlank: number; boundary: number }> {
  return page.evaluate(() => (window as unknown as { __kappa: { pixels(): { width: number; height: number; nonBlank: number; boundary: number } } }).__kappa.pixels());
}

/** The real server a suite runs against. */
export type Server = Awaited<ReturnType<typeof startServer>>;

/**
 * A suite's server and browser: `before` its tests it checks the built binary and client, starts
 * both and hands them to `ready`; `after` them it stops both. `serverArgs` go to the server.
 */
export function serverAndBrowser(ready: (server: Server, browser: Browser) => void, serverArgs: readonly string[] = []): void {
  let server: Server | undefined;
  let browser: Browser | undefined;
  before(async () => {
    assert.ok(existsSync(SERVER_BIN), `no server binary at ${SERVER_BIN}: cargo build --release -p kappa-server`);
    assert.ok(existsSync(`${STATIC_DIR}/index.html`), 'no client/dist: npm run build -w client');
    server = await startServer(serverArgs);
    browser = await launch();
    ready(server, browser);
  });
  after(async () => {
    await browser?.close();
    await server?.stop();
  });
}

/** A suite's server, browser and the page errors its pages record (see {@link suite}). */
export interface Suite {
  /** The server (once the suite's `before` has run). */
  readonly server: Server;
  /** The browser (once the suite's `before` has run). */
  readonly browser: Browser;
  /** What `newPage(suite.browser, suite.errors, …)` pages record: a test asserts it stays empty. */
  readonly errors: string[];
}

/** {@link serverAndBrowser} for a spec file: the server and browser as one object, read in tests. */
export function suite(serverArgs: readonly string[] = []): Suite {
  let server: Server | undefined;
  let browser: Browser | undefined;
  serverAndBrowser((s, b) => {
    server = s;
    browser = b;
  }, serverArgs);
  const started = <T,>(v: T | undefined): T => {
    assert.ok(v !== undefined, 'the suite has not started (read it in a test)');
    return v;
  };
  return {
    get server() {
      return started(server);
    },
    get browser() {
      return started(browser);
    },
    errors: [],
  };
}

/** Wait until `page` is in a live match as a player (`player`) or a spectator, at most `timeout` ms. */
export async function waitLive(page: Page, player: boolean, timeout = 20000): Promise<void> {
  await waitForHook(page);
  await page.waitForFunction(
    (asPlayer) => {
      const k = (window as unknown as { __kappa: { live: boolean; inMatch: boolean; mySlot: number | null } }).__kappa;
      return k.inMatch && k.live && (asPlayer ? k.mySlot !== null : k.mySlot === null);
    },
    player,
    { timeout },
  );
}

/** The lobby's host form: the fields a test sets (left out: the form's default). */
export interface HostForm {
  surface: string;
  rocks?: boolean;
  pvp?: boolean;
  lives?: number;
  /** Spectator delay, seconds (the `#host-delay` option). */
  delay?: number;
}

/**
 * Host a match from the lobby at `base` as `name` with `form`; resolves, once the page is on
 * the match's URL, with the match's id.
 */
export async function hostFromLobby(page: Page, base: string, name: string, form: HostForm): Promise<string> {
  await page.goto(`${base}/`);
  await page.waitForSelector('#lobby');
  await page.fill('#name', name);
  await page.selectOption('#host-surface', form.surface);
  const tick = async (selector: string, on: boolean | undefined): Promise<void> => {
    if (on === true) {
      await page.check(selector);
    } else if (on === false) {
      await page.uncheck(selector);
    }
  };
  await tick('#host-rocks', form.rocks);
  await tick('#host-pvp', form.pvp);
  if (form.lives !== undefined) {
    await page.fill('#host-lives', String(form.lives));
  }
  if (form.delay !== undefined) {
    await page.selectOption('#host-delay', String(form.delay));
  }
  await page.click('#host');
  await page.waitForURL(/match=/, { timeout: 10000 });
  const id = new URL(page.url()).searchParams.get('match');
  assert.ok(id !== null && id !== '', `${name}: the lobby navigated to the match`);
  return id;
}
