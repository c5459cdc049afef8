/**
 * Time estimation for the session: the round-trip time (EWMA of Ping/Pong samples) and the
 * server's tick as a function of local time (from snapshot ticks, Pong ticks and the RTT). Pure:
 * every function takes the local time in ms (`performance.now()` in the browser).
 */

import { ARRIVAL_CLOCK_GAIN, CLOCK_SNAP_TICKS } from 'kappa-proto';

/** Weight of a new RTT sample (TCP's SRTT gain). */
export const RTT_GAIN = 1 / 8;
/** Weight of a new RTT deviation sample (TCP's RTTVAR gain). */
export const RTT_VAR_GAIN = 1 / 4;

/** Smoothed round-trip time, ms. */
export class RttEstimator {
  /** NaN before the first sample. Example: 100. */
  srttMs = Number.NaN;
  /** Mean deviation, ms. Example: 8. */
  rttVarMs = Number.NaN;
  samples = 0;

  sample(ms: number): void {
    if (!(ms >= 0) || !Number.isFinite(ms)) {
      return;
    }
    this.samples++;
    if (Number.isNaN(this.srttMs)) {
      this.srttMs = ms;
      this.rttVarMs = ms / 2;
      return;
    }
    this.rttVarMs += RTT_VAR_GAIN * (Math.abs(this.srttMs - ms) - this.rttVarMs);
    this.srttMs += RTT_GAIN * (ms - this.srttMs);
  }

  reset(): void {
    this.srttMs = Number.NaN;
    this.rttVarMs = Number.NaN;
    this.samples = 0;
  }
}

/** Gain toward an observation that says the server is further ahead than estimated. */
export const CLOCK_GAIN_UP = 0.3;
/**
 * Gain toward an observation that says it is behind: small, because a late packet (jitter)
 * also looks like that, while only an early one proves the server was that far.
 */
export const CLOCK_GAIN_DOWN = 0.02;
/** An observation this many ticks off resets the estimate (a stall, a reconnect): kappa-proto's. */
export { CLOCK_SNAP_TICKS };
/**
 * Gain of the arrival clock (session.ts `arrivalTime`), up and down alike (kappa-proto's
 * `ARRIVAL_CLOCK_GAIN`, which the bots' held-frame figure reads too): it follows the mean
 * arrival of the tables (a time constant of about 20 of them, 0.7 s at 30 Hz), not the earliest
 * one, so that the usual lateness of a table — a busy main thread handles messages up to a
 * frame late — is behind the drawn tick and not eaten out of the margin for loss.
 */
export const ARRIVAL_GAIN = ARRIVAL_CLOCK_GAIN;
/** The rendering clock runs at most this much faster or slower than real time to converge. */
export const CLOCK_MAX_SLEW = 0.05;
/** The rendering clock jumps instead of slewing when this many ticks off. */
export const CLOCK_RENDER_SNAP_TICKS = 10;

/**
 * The server tick as `offset + now/tickMs`. `observe` takes "the server was at tick T `ageMs`
 * ago"; `estimate` is the filtered value. `smoothed` is the version for rendering and input
 * timing: its offset follows the filtered one only in `advance` (called regularly), slewing by
 * at most `CLOCK_MAX_SLEW` of the elapsed time, so it is continuous and increasing in time and
 * reading it has no side effect (a frame timestamp a little older than the last `advance` is
 * fine).
 */
export class ServerClock {
  readonly tickMs: number;
  private readonly gainUp: number;
  private readonly gainDown: number;
  /** Filtered offset, ticks (NaN before the first observation). */
  private offset = Number.NaN;
  /** Offset of the rendering clock. */
  private renderOffset = Number.NaN;
  private lastAdvanceMs = Number.NaN;

  /** Gains toward a later and an earlier observation: the server clock's by default. */
  constructor(tickMs: number, gainUp = CLOCK_GAIN_UP, gainDown = CLOCK_GAIN_DOWN) {
    this.tickMs = tickMs;
    this.gainUp = gainUp;
    this.gainDown = gainDown;
  }

  get ready(): boolean {
    return !Number.isNaN(this.offset);
  }

  /** The server was at `tick` `ageMs` before `nowMs` (ageMs: the one-way delay estimate). */
  observe(tick: number, nowMs: number, ageMs: number): void {
    const sample = tick + Math.max(0, ageMs) / this.tickMs - nowMs / this.tickMs;
    if (Number.isNaN(this.offset) || Math.abs(sample - this.offset) > CLOCK_SNAP_TICKS) {
      this.offset = sample;
      return;
    }
    const gain = sample > this.offset ? this.gainUp : this.gainDown;
    this.offset += gain * (sample - this.offset);
  }

  /** The estimated server tick now (fractional; NaN before any observation). */
  estimate(nowMs: number): number {
    return this.offset + nowMs / this.tickMs;
  }

  /** Move the rendering clock toward the estimate (at most 5 % of the time since the last call). */
  advance(nowMs: number): void {
    if (Number.isNaN(this.offset)) return;
    if (Number.isNaN(this.renderOffset)) {
      this.renderOffset = this.offset;
    } else {
      const diff = this.offset - this.renderOffset;
      if (Math.abs(diff) > CLOCK_RENDER_SNAP_TICKS) {
        // A real discontinuity (a stall, a reconnect): jump.
        this.renderOffset = this.offset;
      } else {
        const dt = Math.max(0, nowMs - this.lastAdvanceMs);
        const max = (CLOCK_MAX_SLEW * dt) / this.tickMs;
        this.renderOffset += Math.min(max, Math.max(-max, diff));
      }
    }
    this.lastAdvanceMs = nowMs;
  }

  /** The rendering clock at `nowMs` (fractional ticks; NaN before any observation). */
  smoothed(nowMs: number): number {
    const o = Number.isNaN(this.renderOffset) ? this.offset : this.renderOffset;
    return o + nowMs / this.tickMs;
  }

  reset(): void {
    this.offset = Number.NaN;
    this.renderOffset = Number.NaN;
    this.lastAdvanceMs = Number.NaN;
  }
}
