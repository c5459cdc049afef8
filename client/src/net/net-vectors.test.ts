// Replays shared-proto/vectors/net.json (written by `kappa-net-vectors` from real matches on
// every surface): every snapshot must assemble to exactly the server's table (integers, CRC),
// and every prediction must give the server's quantized reference exactly and its float pose
// within 1e-9. This is the proof that the browser decodes what the server means.

import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { surface as surfaceOf, isSurfaceName } from '../geom/surface';
import { decodeServerMsg, fromHex } from 'kappa-proto';
import type { Snapshot } from 'kappa-proto';
import { Predictor, constantsFromWire } from './predict';
import { Assembler } from './table';
import type { Reference } from './reference';

type Row = readonly number[];

interface Step {
  readonly tick: number;
  readonly baseline: number | null;
  readonly parts: readonly string[];
  readonly crc: number;
  readonly entities: number;
  readonly full: boolean;
  readonly set: readonly Row[];
  readonly removed: readonly number[];
  readonly players: readonly (readonly [number, number, boolean, number])[];
}

interface Prediction {
  readonly ref: Row;
  readonly tick: number;
  readonly expect: Row;
  readonly pose: readonly [number, number, number, number, number];
  readonly velocity: readonly [number, number];
}

interface Match {
  readonly surface: string;
  readonly interval: number;
  readonly tickRate: number;
  readonly constants: readonly number[];
  readonly steps: readonly Step[];
  readonly predictions: readonly Prediction[];
}

const file = JSON.parse(
  readFileSync(new URL('../../../shared-proto/vectors/net.json', import.meta.url), 'utf8'),
) as { readonly matches: readonly Match[] };

/** An entity row of the file: `[id, anchor, qx, qy, h, parity, kind, …]`. */
function rowOf(id: number, r: Reference): number[] {
  const head = [id, r.anchor, r.pose.qx, r.pose.qy, r.pose.h, r.pose.parity];
  const b = r.body;
  switch (b.kind) {
    case 'ship':
      return [...head, 0, b.slot, b.flags, b.buttons, b.ux, b.uy];
    case 'rock':
      return [...head, 1, b.size, b.speed];
    case 'bullet':
      return [...head, 2, b.owner, b.speed];
  }
}

function refOf(row: Row): Reference {
  const n = (i: number): number => row[i] as number;
  const pose = { qx: n(2), qy: n(3), h: n(4), parity: n(5) };
  switch (n(6)) {
    case 0:
      return { anchor: n(1), pose, body: { kind: 'ship', slot: n(7), flags: n(8), buttons: n(9), ux: n(10), uy: n(11) } };
    case 1:
      return { anchor: n(1), pose, body: { kind: 'rock', size: n(7), speed: n(8) } };
    default:
      return { anchor: n(1), pose, body: { kind: 'bullet', owner: n(7), speed: n(8) } };
  }
}

function predictorOf(m: Match): Predictor {
  if (!isSurfaceName(m.surface)) throw new Error(`unknown surface ${m.surface}`);
  const constants = constantsFromWire(m.constants);
  if (constants === null) throw new Error('bad constants');
  return new Predictor(surfaceOf(m.surface), m.interval, constants);
}

describe('net.json', () => {
  it('covers every surface with keyframes, multi-part keyframes and deltas', () => {
    expect(file.matches.map((m) => m.surface)).toEqual(['torus', 'elliptic', 'genus2']);
    for (const m of file.matches) {
      expect(m.steps.length).toBeGreaterThan(200);
      expect(m.steps.filter((s) => s.baseline === null && s.parts.length > 1).length).toBeGreaterThanOrEqual(2);
      expect(m.steps.filter((s) => s.baseline !== null).length).toBeGreaterThan(200);
    }
  });

  for (const m of file.matches) {
    it(`${m.surface}: every snapshot assembles to the server's table`, () => {
      const asm = new Assembler(predictorOf(m));
      const expected = new Map<number, string>();
      let residuals = 0;
      for (const step of m.steps) {
        if (step.full) expected.clear();
        for (const id of step.removed) expected.delete(id);
        for (const row of step.set) expected.set(row[0] as number, JSON.stringify(row));
        let done = null;
        for (const [i, hex] of step.parts.entries()) {
          const msg = decodeServerMsg(fromHex(hex));
          expect(msg.type).toBe('Snapshot');
          const snap = msg as Snapshot;
          expect(snap.baseline).toBe(step.baseline ?? 0xffff_ffff);
          residuals += [...snap.ships, ...snap.rocks, ...snap.bullets].filter((r) => r.mode === 'residual').length;
          const res = asm.push(snap);
          if (res.status === 'error') {
            throw new Error(`${m.surface} tick ${step.tick} part ${i}: ${JSON.stringify(res.error)}`);
          }
          expect(res.status).toBe(i + 1 < step.parts.length ? 'partial' : 'complete');
          if (res.status === 'complete') done = res.table;
        }
        if (done === null) throw new Error(`tick ${step.tick}: no table`);
        expect(done.tick).toBe(step.tick);
        expect(done.crc).toBe(step.crc);
        expect(done.entities.size).toBe(step.entities);
        const got = [...done.entities].sort(([a], [b]) => a - b).map(([id, r]) => JSON.stringify(rowOf(id, r)));
        const want = [...expected].sort(([a], [b]) => a - b).map(([, s]) => s);
        expect(got).toEqual(want);
        const players = [...done.players.values()].map((p) => [p.slot, p.lives, p.alive, p.score]);
        expect(players).toEqual(step.players);
      }
      // The deltas did exercise the residual path (prediction-based decoding).
      expect(residuals).toBeGreaterThan(100);
    });

    it(`${m.surface}: predictions equal Rust's (integers exactly, floats within 1e-9)`, () => {
      const p = predictorOf(m);
      expect(m.predictions.length).toBeGreaterThan(100);
      let worst = 0;
      for (const c of m.predictions) {
        const r = refOf(c.ref);
        const id = c.ref[0] as number;
        expect(rowOf(id, p.predictQuantized(r, c.tick)), `ref ${JSON.stringify(c.ref)} at ${c.tick}`).toEqual(c.expect);
        const f = p.predict(r, c.tick);
        const got = [f.pose.alpha.re, f.pose.alpha.im, f.pose.beta.re, f.pose.beta.im];
        for (let i = 0; i < 4; i++) {
          const d = Math.abs((got[i] as number) - (c.pose[i] as number));
          worst = Math.max(worst, d);
          if (!(d <= 1e-9)) {
            throw new Error(`ref ${JSON.stringify(c.ref)} at ${c.tick}: pose[${i}] ${got[i]} vs ${c.pose[i]}, diff ${d} > 1e-9`);
          }
        }
        expect(f.pose.parity).toBe(c.pose[4]);
        expect(Math.abs(f.velocity.re - c.velocity[0])).toBeLessThanOrEqual(1e-9);
        expect(Math.abs(f.velocity.im - c.velocity[1])).toBeLessThanOrEqual(1e-9);
      }
      expect(worst).toBeLessThanOrEqual(1e-9);
    });
  }
});

describe('Assembler error paths on real snapshots', () => {
  const m = file.matches[2] as Match;
  const decode = (hex: string): Snapshot => decodeServerMsg(fromHex(hex)) as Snapshot;

  it('rejects a corrupted CRC and a missing baseline (both: ask for a keyframe)', () => {
    const asm = new Assembler(predictorOf(m));
    const first = m.steps[0] as Step;
    for (const hex of first.parts) asm.push(decode(hex));
    const delta = m.steps.find((s) => s.baseline === first.tick) as Step;
    const snap = decode(delta.parts[0] as string);
    const bad = asm.push({ ...snap, tableCrc: (snap.tableCrc + 1) >>> 0 });
    expect(bad).toMatchObject({ status: 'error', error: { kind: 'crc-mismatch', expected: (snap.tableCrc + 1) >>> 0, got: snap.tableCrc } });
    const missing = asm.push({ ...snap, baseline: first.tick - 2 });
    expect(missing).toEqual({ status: 'error', error: { kind: 'missing-baseline', baseline: first.tick - 2 } });
    // The right one still applies.
    expect(asm.push(snap).status).toBe('complete');
  });

  it('rejects a part out of order and a residual without a base', () => {
    const asm = new Assembler(predictorOf(m));
    const first = m.steps[0] as Step;
    expect(first.parts.length).toBe(2);
    expect(asm.push(decode(first.parts[1] as string))).toEqual({ status: 'error', error: { kind: 'part-out-of-order' } });
    for (const hex of first.parts) asm.push(decode(hex));
    const withResidual = m.steps.find((s) => s.baseline !== null && decode(s.parts[0] as string).rocks.some((r) => r.mode === 'residual')) as Step;
    const snap = decode(withResidual.parts[0] as string);
    // Against an empty baseline (a keyframe would not allow residuals; here: another table).
    const asm2 = new Assembler(predictorOf(m));
    const empty = { ...snap, baseline: 0xffff_ffff, ships: [], bullets: [], removed: [] };
    const res = asm2.push(empty);
    expect(res.status).toBe('error');
    expect(res.status === 'error' ? res.error.kind : '').toBe('residual-without-base');
  });

  it('keeps the newest HISTORY tables as baselines', () => {
    const asm = new Assembler(predictorOf(m));
    for (const step of m.steps) for (const hex of step.parts) asm.push(decode(hex));
    const ticks = m.steps.map((s) => s.tick);
    expect(asm.latest()?.tick).toBe(ticks.at(-1));
    expect(asm.tableAt(ticks.at(-120) as number)).not.toBeNull();
    expect(asm.tableAt(ticks.at(-121) as number)).toBeNull();
  });
});
