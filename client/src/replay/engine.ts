/**
 * The replay engine: the simulation compiled to WebAssembly (`server/kappa-replay-wasm`, built
 * by `make wasm` into `client/public/kappa-replay.wasm`) behind a typed wrapper. `loadEngine`
 * instantiates the module from its bytes (the browser fetches them, Node reads the file);
 * `ReplayModule.open` parses a `.kreplay` and re-runs it once (checkpoints every 5 s, the
 * timeline's markers, the check of the hashes the server recorded); a `Replay` then steps,
 * seeks, hashes and hands out the wire messages a spectator of the live match would have
 * received (a Welcome and a keyframe after an open or a seek, then each interval's Events and
 * Snapshot), for the client's own protocol pipeline. `ReplayModule.openLive` does the same for a
 * spectator's live log (live-log.ts's "KLIVELOG" bytes: re-run from the revealed keys, the logged
 * hashes checked), and `Replay.extend` hands it the log again with more ticks as the match goes on
 * (the engine scans on from where it stopped; the playback runs into the new ticks).
 *
 * ABI (src/abi.rs of the crate): `kr_input(n) → address`, `kr_open(n) → handle | −1`,
 * `kr_open_live(n) → handle | −1`, `kr_extend(h, n) → ticks | −1`, `kr_error() → len`, `kr_close(h)`, `kr_step(h, n) → stepped` (with messages), `kr_run(h, n) → stepped` (without), `kr_seek(h, t) → tick`,
 * `kr_tick(h)`, `kr_hash(h) → u64`, `kr_messages(h) → len`, `kr_info(h) → len`, `kr_names(h) → len`
 * (the players' recorded names, names.ts); byte results are read at `kr_out_ptr()`.
 */

import { type NameRecord, parseNames } from './names';

/** The raw exports. */
interface Exports {
  readonly memory: WebAssembly.Memory;
  kr_input(len: number): number;
  kr_out_ptr(): number;
  kr_open(len: number): number;
  kr_open_live(len: number): number;
  kr_extend(h: number, len: number): number;
  kr_error(): number;
  kr_close(h: number): void;
  kr_step(h: number, n: number): number;
  kr_run(h: number, n: number): number;
  kr_seek(h: number, tick: number): number;
  kr_tick(h: number): number;
  kr_hash(h: number): bigint;
  kr_messages(h: number): number;
  kr_info(h: number): number;
  kr_names(h: number): number;
}

const EXPORTS = ['memory', 'kr_input', 'kr_out_ptr', 'kr_open', 'kr_open_live', 'kr_extend', 'kr_error', 'kr_close', 'kr_step', 'kr_run', 'kr_seek', 'kr_tick', 'kr_hash', 'kr_messages', 'kr_info', 'kr_names'] as const;

export type MarkerKind = 'kill' | 'wave' | 'round-start' | 'round-end';

/** A point of interest on the timeline. */
export interface Marker {
  /** The tick after whose step it happened. */
  readonly tick: number;
  readonly kind: MarkerKind;
  /** kill: the player's slot; wave, rounds: the number. */
  readonly a: number;
  /** kill: the shooter's slot (255: a rock or a ship); round-end: the winner (255: none). */
  readonly b: number;
}

/** What the engine found at open. */
export interface ReplayInfo {
  readonly surface: 'torus' | 'elliptic' | 'genus2';
  /** 16 hex digits. */
  readonly seed: string;
  readonly ticks: number;
  readonly pvp: boolean;
  readonly friendlyFire: boolean;
  readonly lives: number;
  readonly waves: boolean;
  readonly roundTicks: number;
  readonly scoreLimit: number;
  /** Slots that ever joined, ascending. */
  readonly players: readonly number[];
  readonly checkpointTicks: number;
  readonly checkpoints: number;
  /** Recorded hashes compared with the re-run. */
  readonly checks: number;
  /** The first tick whose hash differs, or null. */
  readonly firstMismatch: number | null;
  /** A spectator's live log (its `ticks` grow with `Replay.extend`). */
  readonly live: boolean;
  readonly markers: readonly Marker[];
}

function isExports(x: WebAssembly.Exports): x is WebAssembly.Exports & Exports {
  return EXPORTS.every((k) => k in x);
}

/** The instantiated module: opens replays. */
export class ReplayModule {
  private readonly x: Exports;

  constructor(x: Exports) {
    this.x = x;
  }

  /** Parse and scan `bytes`; throws an Error with the parser's reason if they are no valid replay. */
  open(bytes: Uint8Array): Replay {
    this.input(bytes);
    const h = this.x.kr_open(bytes.length);
    if (h < 0) {
      throw new Error(this.text(this.x.kr_error()));
    }
    return new Replay(this, this.x, h);
  }

  /** Open a spectator's live log (LiveLog.toBytes()); throws an Error with the reason if it is none. */
  openLive(bytes: Uint8Array): Replay {
    this.input(bytes);
    const h = this.x.kr_open_live(bytes.length);
    if (h < 0) {
      throw new Error(this.text(this.x.kr_error()));
    }
    return new Replay(this, this.x, h);
  }

  /** Copy `bytes` into the module's input buffer. */
  input(bytes: Uint8Array): void {
    const at = this.x.kr_input(bytes.length);
    new Uint8Array(this.x.memory.buffer, at, bytes.length).set(bytes);
  }

  /** The output buffer's first `len` bytes (a copy). */
  out(len: number): Uint8Array {
    return new Uint8Array(this.x.memory.buffer, this.x.kr_out_ptr(), len).slice();
  }

  text(len: number): string {
    return new TextDecoder().decode(this.out(len));
  }
}

/** One opened replay. Ticks count steps (0: before the first). */
export class Replay {
  private infoValue: ReplayInfo;
  private namesValue: readonly NameRecord[];
  private readonly m: ReplayModule;
  private readonly x: Exports;
  private readonly h: number;
  private closed = false;

  constructor(m: ReplayModule, x: Exports, h: number) {
    this.m = m;
    this.x = x;
    this.h = h;
    this.infoValue = parseInfo(m.text(x.kr_info(h)));
    this.namesValue = parseNames(m.text(x.kr_names(h)));
  }

  /** The facts found by the scan (of a live log: so far). */
  get info(): ReplayInfo {
    return this.infoValue;
  }

  /** The players' names as the replay recorded them (none in a version 3 file or a live log). */
  get names(): readonly NameRecord[] {
    return this.namesValue;
  }

  /**
   * A live log's bytes again with more ticks (the whole log so far): the scan goes on, `info`
   * grows. Returns the ticks now covered; throws (the engine unchanged) if the bytes do not extend
   * the log held or this is a replay file.
   */
  extend(bytes: Uint8Array): number {
    const h = this.handle();
    this.m.input(bytes);
    const to = this.x.kr_extend(h, bytes.length);
    if (to < 0) {
      throw new Error(this.m.text(this.x.kr_error()));
    }
    this.infoValue = parseInfo(this.m.text(this.x.kr_info(h)));
    return to;
  }

  private handle(): number {
    if (this.closed) throw new Error('replay closed');
    return this.h;
  }

  /** The current tick. */
  get tick(): number {
    return this.x.kr_tick(this.handle());
  }

  /** The replay's length, ticks. */
  get ticks(): number {
    return this.info.ticks;
  }

  /** Step up to `n` ticks (fewer at the end); returns the ticks stepped. */
  step(n: number): number {
    return this.x.kr_step(this.handle(), Math.max(0, Math.min(n, 0x7fffffff)));
  }

  /** Step up to `n` ticks without building messages (re-simulation alone); the next snapshot is a keyframe. */
  run(n: number): number {
    return this.x.kr_run(this.handle(), Math.max(0, Math.min(n, 0x7fffffff)));
  }

  /** Stand at `tick` (clamped to 0…ticks); re-simulates at most one checkpoint interval. Returns the tick. */
  seek(tick: number): number {
    return this.x.kr_seek(this.handle(), Math.max(0, Math.min(Math.floor(tick), this.info.ticks)));
  }

  /** The state hash now, as 16 hex digits (what `kappa-sim replay FILE` prints at the end). */
  hash(): string {
    return BigInt.asUintN(64, this.x.kr_hash(this.handle())).toString(16).padStart(16, '0');
  }

  /** The encoded server messages queued since the last call, in order. */
  messages(): Uint8Array[] {
    const buf = this.m.out(this.x.kr_messages(this.handle()));
    const out: Uint8Array[] = [];
    const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
    let at = 0;
    while (at + 4 <= buf.length) {
      const n = view.getUint32(at, true);
      out.push(buf.subarray(at + 4, at + 4 + n));
      at += 4 + n;
    }
    return out;
  }

  /** Free the engine's memory. */
  close(): void {
    if (this.closed) return;
    this.closed = true;
    this.x.kr_close(this.h);
  }
}

function parseInfo(json: string): ReplayInfo {
  const raw = JSON.parse(json) as Omit<ReplayInfo, 'markers'> & { markers: [number, MarkerKind, number, number][] };
  return {
    ...raw,
    markers: raw.markers.map(([tick, kind, a, b]) => ({ tick, kind, a, b })),
  };
}

/** Instantiate the module from its bytes. */
export async function loadEngine(wasm: ArrayBuffer | Uint8Array): Promise<ReplayModule> {
  const { instance } = await WebAssembly.instantiate(new Uint8Array(wasm), {});
  const x = instance.exports;
  if (!isExports(x)) {
    throw new Error('kappa-replay.wasm lacks the kr_* exports (rebuild it: make wasm)');
  }
  return new ReplayModule(x);
}

/** Where the page finds the module (Vite copies client/public/ to the site's root). */
export const ENGINE_URL = '/kappa-replay.wasm';

/** Fetch and instantiate the module (the browser). */
export async function fetchEngine(url: string = ENGINE_URL): Promise<ReplayModule> {
  const r = await fetch(url);
  if (!r.ok) {
    throw new Error(`could not load the replay engine (${url}: HTTP ${r.status})`);
  }
  return loadEngine(await r.arrayBuffer());
}
