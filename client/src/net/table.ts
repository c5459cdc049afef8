/**
 * References, reference tables and the `Assembler` (SPEC §4.2–§4.4, §6.4): the TypeScript mirror
 * of `kappa_net::{Reference, Table, Assembler}` on the receiver side.
 *
 * A snapshot (one or more parts) is applied to the table of its baseline (held in a bounded
 * history) or to an empty table (keyframe); residual records are decoded against the baseline
 * reference's quantized prediction; the assembled table's CRC must equal the header's. On
 * `missing-baseline`, `crc-mismatch` (and the other errors a correct server never causes) the
 * caller asks for a keyframe with `Ack 0` (`needsKeyframe`).
 */

import {
  KEYFRAME_BASELINE,
  MAX_SPEED_CODE,
  Q,
  ROCK_SIZES,
  applyHeadingResidual,
  tableCrc,
} from 'kappa-proto';
import type {
  BulletRecord,
  PlayerRecord,
  QuantizedPose,
  RockRecord,
  ShipRecord,
  Snapshot,
  SnapshotHeader,
} from 'kappa-proto';
import type { Predictor } from './predict';
import type { Reference } from './reference';

export type { RefBody, Reference } from './reference';

/** The reference table of a match at a snapshot tick. */
export interface Table {
  /** The snapshot tick T. */
  readonly tick: number;
  /** References by entity id. */
  readonly entities: ReadonlyMap<number, Reference>;
  /** Player records by slot. */
  readonly players: ReadonlyMap<number, PlayerRecord>;
  /** CRC of the canonical encoding (SPEC §6.4). */
  readonly crc: number;
  /** From the header: the newest input tick applied for this receiver's ship (0: none). */
  readonly inputAck: number;
  /** From the header: the sim state hash, or null. */
  readonly hash: bigint | null;
}

/** Why a snapshot could not be applied (`kappa_net::ApplyError`). */
export type ApplyError =
  | { readonly kind: 'missing-baseline'; readonly baseline: number }
  | { readonly kind: 'residual-without-base'; readonly id: number }
  | { readonly kind: 'part-out-of-order' }
  | { readonly kind: 'crc-mismatch'; readonly expected: number; readonly got: number | null }
  | { readonly kind: 'bad-age'; readonly id: number };

/** Whether the receiver should ask for a keyframe (`Ack 0`) after this error. */
export function needsKeyframe(e: ApplyError): boolean {
  return e.kind !== 'part-out-of-order';
}

export function describeApplyError(e: ApplyError): string {
  switch (e.kind) {
    case 'missing-baseline':
      return `delta against baseline ${e.baseline}, which is not held`;
    case 'residual-without-base':
      return `residual record for entity ${e.id} with no base`;
    case 'part-out-of-order':
      return 'snapshot part out of order';
    case 'crc-mismatch':
      return `table CRC mismatch (header ${e.expected}, assembled ${e.got ?? 'unencodable'})`;
    case 'bad-age':
      return `entity ${e.id}: age out of range`;
  }
}

/** What one part did. */
export type PushResult =
  | { readonly status: 'partial' }
  | { readonly status: 'complete'; readonly table: Table }
  | { readonly status: 'error'; readonly error: ApplyError };

/** Tables kept as baselines (4 s at 30 Hz, as `kappa_net::HISTORY`). */
export const HISTORY = 120;

interface MutableTable {
  entities: Map<number, Reference>;
  players: Map<number, PlayerRecord>;
}

interface Pending {
  readonly header: SnapshotHeader;
  readonly table: MutableTable;
  readonly nextPart: number;
}

/** The CRC of a table's canonical encoding (SPEC §6.4); null if a value cannot be encoded. */
export function computeTableCrc(
  p: Predictor,
  tick: number,
  entities: ReadonlyMap<number, Reference>,
): number | null {
  const ids = [...entities.keys()].sort((a, b) => a - b);
  const ships: ShipRecord[] = [];
  const rocks: RockRecord[] = [];
  const bullets: BulletRecord[] = [];
  for (const id of ids) {
    const r = entities.get(id) as Reference;
    const age = p.age(r.anchor, tick);
    const { qx, qy, h, parity } = r.pose;
    const b = r.body;
    switch (b.kind) {
      case 'ship':
        ships.push({
          id,
          slot: b.slot,
          flags: b.flags,
          buttons: b.buttons,
          age,
          mode: 'absolute',
          qx,
          qy,
          h,
          parity,
          ux: b.ux,
          uy: b.uy,
        });
        break;
      case 'rock':
        rocks.push({
          id,
          size: ROCK_SIZES[b.size] ?? 'small',
          age,
          mode: 'absolute',
          qx,
          qy,
          h,
          parity,
          speed: b.speed,
        });
        break;
      case 'bullet':
        bullets.push({ id, owner: b.owner, age, mode: 'absolute', qx, qy, h, parity, speed: b.speed });
        break;
    }
  }
  try {
    return tableCrc(ships, rocks, bullets);
  } catch {
    return null;
  }
}

function clampI16(v: number): number {
  return Math.min(32767, Math.max(-32768, v));
}

function applyPoseResidual(
  base: QuantizedPose,
  dqx: number,
  dqy: number,
  dh: number,
  parity: number,
): QuantizedPose {
  return {
    qx: Math.min(Q, Math.max(-Q, base.qx + dqx)),
    qy: Math.min(Q, Math.max(-Q, base.qy + dqy)),
    h: applyHeadingResidual(base.h, dh),
    parity,
  };
}

/** Applies snapshot parts to held tables (the receiver side of SPEC §4.2–§4.4). */
export class Assembler {
  readonly predictor: Predictor;
  /** Complete tables, ticks ascending, at most `HISTORY`. */
  private readonly held: Table[] = [];
  private pending: Pending | null = null;

  constructor(predictor: Predictor) {
    this.predictor = predictor;
  }

  /** The newest complete table. */
  latest(): Table | null {
    return this.held[this.held.length - 1] ?? null;
  }

  /** The held table of snapshot tick `tick`. */
  tableAt(tick: number): Table | null {
    // Ascending ticks: binary search.
    let lo = 0;
    let hi = this.held.length;
    while (lo < hi) {
      const mid = (lo + hi) >>> 1;
      if ((this.held[mid] as Table).tick < tick) lo = mid + 1;
      else hi = mid;
    }
    const t = this.held[lo];
    return t !== undefined && t.tick === tick ? t : null;
  }

  /** Forget every table (a new session: ticks and ids start over). */
  reset(): void {
    this.held.length = 0;
    this.pending = null;
  }

  /** Apply one snapshot part; the table when its last part has arrived. */
  push(snap: Snapshot): PushResult {
    const tick = snap.tick;
    let table: MutableTable;
    let part: number;
    const pending = this.pending;
    this.pending = null;
    if (pending !== null && pending.header.tick === tick && snap.part === pending.nextPart) {
      table = pending.table;
      part = pending.nextPart;
    } else if (snap.part !== 0) {
      return { status: 'error', error: { kind: 'part-out-of-order' } };
    } else if (snap.baseline === KEYFRAME_BASELINE) {
      table = { entities: new Map(), players: new Map() };
      part = 0;
    } else {
      const base = this.tableAt(snap.baseline);
      if (base === null) {
        return { status: 'error', error: { kind: 'missing-baseline', baseline: snap.baseline } };
      }
      table = { entities: new Map(base.entities), players: new Map(base.players) };
      part = 0;
    }
    const error = this.apply(snap, table);
    if (error !== null) {
      return { status: 'error', error };
    }
    if (snap.moreParts) {
      this.pending = { header: snap, table, nextPart: part + 1 };
      return { status: 'partial' };
    }
    const crc = computeTableCrc(this.predictor, tick, table.entities);
    if (crc !== snap.tableCrc) {
      return { status: 'error', error: { kind: 'crc-mismatch', expected: snap.tableCrc, got: crc } };
    }
    const done: Table = {
      tick,
      entities: table.entities,
      players: table.players,
      crc,
      inputAck: snap.inputAck,
      hash: snap.hash,
    };
    // Ascending order; a late older snapshot is simply not kept.
    const newest = this.latest();
    if (newest === null || newest.tick < tick) {
      if (this.held.length === HISTORY) {
        this.held.shift();
      }
      this.held.push(done);
    }
    return { status: 'complete', table: done };
  }

  /**
   * Apply the records of one part to `table`. Residuals are against the table as it was before
   * this part (the baseline plus the previous parts: a part's ids are disjoint from the others').
   */
  private apply(snap: Snapshot, table: MutableTable): ApplyError | null {
    const p = this.predictor;
    const tick = snap.tick;
    const base: ReadonlyMap<number, Reference> = new Map(table.entities);
    const interval = p.interval;
    const anchorOf = (age: number): number | null => {
      const a = tick - age * interval;
      return a >= 0 ? a : null;
    };
    for (const r of snap.ships) {
      const anchor = anchorOf(r.age);
      if (anchor === null) return { kind: 'bad-age', id: r.id };
      let pose: QuantizedPose;
      let ux: number;
      let uy: number;
      if (r.mode === 'absolute') {
        pose = { qx: r.qx, qy: r.qy, h: r.h, parity: r.parity };
        ux = r.ux;
        uy = r.uy;
      } else {
        const b = base.get(r.id);
        if (b === undefined || b.body.kind !== 'ship') return { kind: 'residual-without-base', id: r.id };
        const q = p.predictQuantized(b, anchor);
        if (q.body.kind !== 'ship') return { kind: 'residual-without-base', id: r.id };
        pose = applyPoseResidual(q.pose, r.dqx, r.dqy, r.dh, r.parity);
        ux = clampI16(q.body.ux + r.dux);
        uy = clampI16(q.body.uy + r.duy);
      }
      table.entities.set(r.id, {
        anchor,
        pose,
        body: { kind: 'ship', slot: r.slot, flags: r.flags, buttons: r.buttons, ux, uy },
      });
    }
    for (const r of snap.rocks) {
      const anchor = anchorOf(r.age);
      if (anchor === null) return { kind: 'bad-age', id: r.id };
      const m = this.bodyFrom(base, r.id, anchor, r, 'rock');
      if (m === null) return { kind: 'residual-without-base', id: r.id };
      const size = ROCK_SIZES.indexOf(r.size);
      table.entities.set(r.id, { anchor, pose: m.pose, body: { kind: 'rock', size, speed: m.speed } });
    }
    for (const r of snap.bullets) {
      const anchor = anchorOf(r.age);
      if (anchor === null) return { kind: 'bad-age', id: r.id };
      const m = this.bodyFrom(base, r.id, anchor, r, 'bullet');
      if (m === null) return { kind: 'residual-without-base', id: r.id };
      table.entities.set(r.id, { anchor, pose: m.pose, body: { kind: 'bullet', owner: r.owner, speed: m.speed } });
    }
    for (const id of snap.removed) {
      table.entities.delete(id);
    }
    for (const pr of snap.players) {
      table.players.set(pr.slot, pr);
    }
    return null;
  }

  private bodyFrom(
    base: ReadonlyMap<number, Reference>,
    id: number,
    anchor: number,
    m: RockRecord | BulletRecord,
    kind: 'rock' | 'bullet',
  ): { pose: QuantizedPose; speed: number } | null {
    if (m.mode === 'absolute') {
      return { pose: { qx: m.qx, qy: m.qy, h: m.h, parity: m.parity }, speed: m.speed };
    }
    const b = base.get(id);
    if (b === undefined || b.body.kind !== kind) return null;
    const q = this.predictor.predictQuantized(b, anchor);
    const ps = q.body.kind === 'ship' ? 0 : q.body.speed;
    return {
      pose: applyPoseResidual(q.pose, m.dqx, m.dqy, m.dh, m.parity),
      speed: Math.min(MAX_SPEED_CODE, Math.max(0, ps + m.dspeed)),
    };
  }
}
