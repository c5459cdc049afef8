/**
 * What a player sends and for which tick (SPEC §3), without sockets or clocks:
 * - `targetLead`, `InputLead`: how many ticks ahead of the estimated server tick inputs are
 *   generated: RTT/2 + `INPUT_MARGIN_TICKS`, approached at a bounded slew so input timing stays
 *   smooth when the RTT estimate moves.
 * - `InputQueue`: the buttons held and latched, one input per tick up to a target tick, the run
 *   not yet acknowledged (repeated in every `Input`, at most `MAX_INPUTS_PER_MESSAGE`) and the
 *   history prediction replays (`INPUT_HISTORY_TICKS`).
 * The session (`session.ts`) owns one of each and decides when they run.
 */

import { MAX_INPUTS_PER_MESSAGE } from 'kappa-proto';
import type { Input } from 'kappa-proto';

/** Inputs are sent this many ticks earlier than RTT/2 alone asks (jitter margin). */
export const INPUT_MARGIN_TICKS = 2;
/** The lead assumed before the first RTT sample: 100 ms of RTT. */
export const DEFAULT_RTT_MS = 100;
/** The lead changes by at most this many ticks per tick (smooth input timing). */
export const LEAD_MAX_SLEW = 0.05;
/** Input buttons kept for client-side prediction, ticks. */
export const INPUT_HISTORY_TICKS = 512;

/** One input not yet acknowledged by the server. */
export interface PendingInput {
  readonly tick: number;
  readonly buttons: number;
}

/** The lead the session aims for, ticks: RTT/2 (`DEFAULT_RTT_MS` before a sample) + margin. */
export function targetLead(srttMs: number, tickRate: number): number {
  const rtt = Number.isNaN(srttMs) ? DEFAULT_RTT_MS : srttMs;
  return rtt / 2 / (1000 / tickRate) + INPUT_MARGIN_TICKS;
}

/** The input lead, ticks: NaN until `start`, then moved toward `targetLead` by `advance`. */
export class InputLead {
  private ticks = Number.NaN;
  private lastMs = Number.NaN;

  /** The lead now, ticks (NaN before `start` and after `reset`). */
  get value(): number {
    return this.ticks;
  }

  /** Jump to `ticks` (a Welcome: the first estimate of the connection). */
  start(ticks: number, nowMs: number): void {
    this.ticks = ticks;
    this.lastMs = nowMs;
  }

  /** The connection is gone: no lead until the next `start`. */
  reset(): void {
    this.ticks = Number.NaN;
  }

  /**
   * Move toward `targetLead(srttMs, tickRate)`, by at most `LEAD_MAX_SLEW` ticks per tick of the
   * time since the last call.
   */
  advance(nowMs: number, srttMs: number, tickRate: number): void {
    if (Number.isNaN(this.ticks)) return;
    const dt = Math.max(0, nowMs - this.lastMs);
    this.lastMs = Math.max(this.lastMs, nowMs);
    const max = (LEAD_MAX_SLEW * dt) / (1000 / tickRate);
    const diff = targetLead(srttMs, tickRate) - this.ticks;
    this.ticks += Math.min(max, Math.max(-max, diff));
  }
}

/** The player's buttons and the inputs generated from them. */
export class InputQueue {
  private held = 0;
  private latched = 0;
  private seq = 0;
  private lastTick: number | null = null;
  private unacked: PendingInput[] = [];
  private readonly history = new Map<number, number>();

  /** The buttons held from now on (bits: 0 left, 1 right, 2 thrust, 3 fire). */
  setButtons(bits: number): void {
    this.held = bits & 0x0f;
    this.latched |= this.held;
  }

  /** Buttons pressed briefly: they count for the next input tick even if released before it. */
  press(bits: number): void {
    this.latched |= bits & 0x0f;
  }

  /** The buttons held now (the likely input of the ticks not yet sent). */
  get buttons(): number {
    return this.held | this.latched;
  }

  /** The buttons generated for `tick`, or null if none (prediction history). */
  inputAt(tick: number): number | null {
    return this.history.get(tick) ?? null;
  }

  /** The newest tick an input was generated for (null: none since the last `reset`). */
  get newestTick(): number | null {
    return this.lastTick;
  }

  /** Inputs not yet acknowledged (oldest first). */
  get pending(): readonly PendingInput[] {
    return this.unacked;
  }

  /** The server has applied every input up to `inputAck` (0: none yet). */
  acknowledge(inputAck: number): void {
    if (inputAck > 0) {
      this.unacked = this.unacked.filter((i) => i.tick > inputAck);
    }
  }

  /** A new connection: forget the inputs of the old one (the buttons and `seq` carry on). */
  reset(): void {
    this.unacked = [];
    this.lastTick = null;
    this.history.clear();
  }

  /**
   * Generate the inputs up to tick `target` (at most `MAX_INPUTS_PER_MESSAGE` new ones) and
   * return the `Input` that carries them with the unacknowledged run; null if `target` has none
   * (already generated).
   */
  generate(target: number): Input | null {
    const last = this.lastTick;
    if (last !== null && target <= last) return null;
    const first = last === null ? target : Math.max(last + 1, target - MAX_INPUTS_PER_MESSAGE + 1);
    if (last === null || first !== last + 1) {
      // A gap (first input, or a stall): the repeated run must be consecutive.
      this.unacked = [];
    }
    for (let t = first; t <= target; t++) {
      const b = this.held | this.latched;
      this.latched = 0;
      this.seq = (this.seq + 1) >>> 0;
      this.unacked.push({ tick: t, buttons: b });
      this.history.set(t, b);
    }
    this.lastTick = target;
    if (this.unacked.length > MAX_INPUTS_PER_MESSAGE) {
      this.unacked = this.unacked.slice(this.unacked.length - MAX_INPUTS_PER_MESSAGE);
    }
    for (const t of this.history.keys()) {
      if (t > target - INPUT_HISTORY_TICKS) break;
      this.history.delete(t);
    }
    return {
      type: 'Input',
      seq: this.seq,
      tick: target,
      buttons: this.unacked.map((i) => i.buttons),
    };
  }
}
