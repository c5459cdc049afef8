/**
 * `make bench-replay`: the replay engine's figures (printed, never asserted). Two 10-minute bot
 * matches per surface — 4 bots co-op, and 8 bots PvP in 1-minute rounds with 7 lives (ships
 * fight and respawn all along: the busy case) — recorded by the native `kappa-sim`, each
 * re-simulated from the start
 * (1) natively (`kappa-sim replay`, the process's wall time), (2) by the WASM module in Node and
 * (3) by the same module in headless Chromium, in the same run; then the time of seeks to
 * random ticks (from the 5 s checkpoints) in Node and Chromium, the stepping speed with the
 * spectator's messages built (the first minute, what playback costs), and the module's size and
 * gzip size. `BENCH_MINUTES` (default 10) and `BENCH_SEEKS` (default 50) shorten it.
 *
 * Run from client/: node --import tsx ../tests/e2e/bench-replay.mts
 */

import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { gzipSync } from 'node:zlib';
import { loadEngine } from '../../client/src/replay/engine.ts';
import { ROOT, launch } from './config.mts';

const TARGET = process.env['CARGO_TARGET_DIR'] ?? path.join(ROOT, 'target');
const SIM = path.join(TARGET, 'release/kappa-sim');
const WASM = path.join(ROOT, 'client/public/kappa-replay.wasm');
const MINUTES = Number(process.env['BENCH_MINUTES'] ?? 10);
const SEEKS = Number(process.env['BENCH_SEEKS'] ?? 50);
const TICKS = Math.round(MINUTES * 60 * 60);

const SURFACES = ['torus', 'elliptic', 'genus2'] as const;
/** The matches recorded per surface (kappa-sim run flags). */
const KINDS = [
  { name: 'coop', label: '4 bots co-op', args: ['--bots', '4'] },
  { name: 'pvp', label: '8 bots PvP, 1-min rounds, 7 lives', args: ['--bots', '8', '--pvp', '--lives', '7', '--round-ticks', '3600'] },
] as const;

function pseudoRandomTicks(n: number, max: number): number[] {
  let x = 12345;
  const out: number[] = [];
  for (let i = 0; i < n; i++) {
    x = (x * 1103515245 + 12345) % 2147483648;
    out.push(x % max);
  }
  return out;
}

interface Figures {
  openMs: number;
  /** Stepping with the spectator's messages built (what playback does), ticks/s. */
  playbackTicksPerS: number;
  runMs: number;
  seekMeanMs: number;
  seekMaxMs: number;
  hash: string;
}

/** Runs in Node and, serialised, in the browser page: no imports, no closures. */
async function measure(wasm: Uint8Array, replay: Uint8Array, seeks: number[]): Promise<Figures> {
  const { instance } = await WebAssembly.instantiate(wasm, {});
  const x = instance.exports as unknown as {
    memory: WebAssembly.Memory;
    kr_input(n: number): number;
    kr_open(n: number): number;
    kr_run(h: number, n: number): number;
    kr_step(h: number, n: number): number;
    kr_messages(h: number): number;
    kr_seek(h: number, t: number): number;
    kr_hash(h: number): bigint;
  };
  const at = x.kr_input(replay.length);
  new Uint8Array(x.memory.buffer, at, replay.length).set(replay);
  let t0 = performance.now();
  const h = x.kr_open(replay.length);
  const openMs = performance.now() - t0;
  x.kr_seek(h, 0);
  t0 = performance.now();
  x.kr_run(h, 0x7fffffff);
  const runMs = performance.now() - t0;
  const hash = BigInt.asUintN(64, x.kr_hash(h)).toString(16).padStart(16, '0');
  let sum = 0;
  let max = 0;
  for (const t of seeks) {
    const s0 = performance.now();
    x.kr_seek(h, t);
    const d = performance.now() - s0;
    sum += d;
    max = Math.max(max, d);
  }
  x.kr_seek(h, 0);
  x.kr_messages(h);
  const p0 = performance.now();
  let stepped = 0;
  for (let i = 0; i < 60; i++) {
    stepped += x.kr_step(h, 60);
    x.kr_messages(h);
  }
  const playbackTicksPerS = stepped / ((performance.now() - p0) / 1000);
  return { openMs, playbackTicksPerS, runMs, seekMeanMs: sum / seeks.length, seekMaxMs: max, hash };
}

function line(where: string, f: Figures, ticks: number): string {
  const rate = (ms: number): string => `${Math.round(ticks / (ms / 1000)).toLocaleString('en')} ticks/s`;
  return `  ${where.padEnd(9)} open (scan + checkpoints) ${f.openMs.toFixed(0).padStart(5)} ms · re-simulate from the start ${f.runMs.toFixed(0).padStart(5)} ms (${rate(f.runMs)}) · seek mean ${f.seekMeanMs.toFixed(2)} ms, max ${f.seekMaxMs.toFixed(2)} ms · playback with messages ${Math.round(f.playbackTicksPerS).toLocaleString('en')} ticks/s (8× needs 480) · hash ${f.hash}`;
}

async function main(): Promise<void> {
  const wasm = readFileSync(WASM);
  await loadEngine(wasm); // the module has the exports the wrapper expects
  console.log(`kappa-replay.wasm: ${wasm.length} bytes, ${gzipSync(wasm, { level: 9 }).length} gzipped`);
  console.log(`${MINUTES}-minute bot matches, ${TICKS} ticks; ${SEEKS} seeks to random ticks`);
  const dir = mkdtempSync(path.join(tmpdir(), 'kappa-bench-replay-'));
  const browser = await launch();
  const page = await browser.newPage();
  try {
    for (const [surface, kind] of SURFACES.flatMap((s) => KINDS.map((k) => [s, k] as const))) {
      const file = path.join(dir, `${surface}-${kind.name}.kreplay`);
      execFileSync(SIM, ['run', '--surface', surface, '--seed', '1', '--ticks', String(TICKS), ...kind.args, '--record', file]);
      const bytes = readFileSync(file);
      let t0 = performance.now();
      const out = execFileSync(SIM, ['replay', file], { encoding: 'utf8' });
      const nativeMs = performance.now() - t0;
      const nativeHash = /hash ([0-9a-f]{16})/.exec(out)?.[1] ?? '?';
      const seeks = pseudoRandomTicks(SEEKS, TICKS);
      const node = await measure(wasm, bytes, seeks);
      const src = `(${measure.toString()})`;
      const chromium = await page.evaluate(
        async ([s, w, r, k]) => {
          const f = (0, eval)(s) as typeof measure;
          return f(new Uint8Array(w), new Uint8Array(r), k);
        },
        [src, [...wasm], [...bytes], seeks] as const,
      );
      t0 = performance.now();
      console.log(`${surface}, ${kind.label} (${bytes.length} bytes):`);
      console.log(`  native    re-simulate from the start ${nativeMs.toFixed(0).padStart(5)} ms (${Math.round(TICKS / (nativeMs / 1000)).toLocaleString('en')} ticks/s, process wall time) · hash ${nativeHash}`);
      console.log(line('node', node, TICKS));
      console.log(line('chromium', chromium, TICKS));
      const same = node.hash === nativeHash && chromium.hash === nativeHash;
      console.log(`  final hashes ${same ? 'identical in all three' : 'DIFFER'}`);
    }
  } finally {
    await browser.close();
  }
}

await main();
