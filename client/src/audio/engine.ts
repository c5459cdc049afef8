/**
 * The game's sound: one `SoundEngine` per page. It owns the `AudioContext` (created and resumed
 * only from `unlock()`, which the app calls on the first keydown/pointerdown, as browsers
 * require), the master gain (volume 0 … 1, mute), the shared noise buffer, a bounded pool of
 * one-shot voices (the oldest dropped past {@link MAX_VOICES}) and the thrust loop.
 *
 * Callers say where a sound comes from by bearing and distance from the listener's ship
 * (spatial.ts); the engine knows no geometry. The event API for the match's server events:
 * `rockDestroyed(size, where)`, `shipExploded(where)`, `waveStarted()`, `roundOver()`; for the
 * local ship: `fire()` and `setThrust(on)`. Before `unlock()` (or without Web Audio) every call is
 * a no-op.
 */

import { type Bank, type Voice, createBank, createMaster, startSound } from './graph';
import { SOUNDS, type SoundName, rockSound } from './sounds';
import { HERE, type Where, gainForDistance, masterGain, panForBearing } from './spatial';
import { VoicePool } from './voices';

/** One-shot voices sounding at once, at most. */
export const MAX_VOICES = 12;
/** Time constant of a volume change, seconds (no zipper noise). */
const VOLUME_SMOOTHING = 0.015;

interface Live {
  readonly ctx: AudioContext;
  readonly bank: Bank;
  readonly master: GainNode;
}

export interface SoundEngineOptions {
  readonly volume: number;
  readonly muted: boolean;
  /** How to make the context (tests and browsers without Web Audio: return null). */
  readonly createContext?: () => AudioContext | null;
  readonly maxVoices?: number;
}

function defaultContext(): AudioContext | null {
  return typeof AudioContext === 'function' ? new AudioContext({ latencyHint: 'interactive' }) : null;
}

export class SoundEngine {
  private live: Live | null = null;
  private readonly pool: VoicePool<Voice>;
  private thrust: Voice | null = null;
  private thrustWanted = false;
  private volumeValue: number;
  private mutedValue: boolean;
  private readonly createContext: () => AudioContext | null;
  /** One-shots started and dropped (for the debug hook). */
  played = 0;
  dropped = 0;

  constructor(opts: SoundEngineOptions) {
    this.volumeValue = opts.volume;
    this.mutedValue = opts.muted;
    this.createContext = opts.createContext ?? defaultContext;
    this.pool = new VoicePool<Voice>(opts.maxVoices ?? MAX_VOICES);
  }

  /** Create (first call) or resume the context. Call from a user gesture's handler. */
  unlock(): void {
    if (this.live === null) {
      let ctx: AudioContext | null;
      try {
        ctx = this.createContext();
      } catch {
        ctx = null; // no audio device or a blocked context: the game plays silent
      }
      if (ctx === null) {
        return;
      }
      this.live = { ctx, bank: createBank(ctx), master: createMaster(ctx, masterGain(this.volumeValue, this.mutedValue)) };
    }
    const { ctx } = this.live;
    if (ctx.state === 'suspended') {
      ctx.resume().then(
        () => this.syncThrust(),
        () => undefined,
      );
    }
    this.syncThrust();
  }

  /**
   * Pause the sound while the page is hidden (frames stop, so a held thrust would drone on) and
   * resume it when shown. Nothing plays while paused.
   */
  setPaused(paused: boolean): void {
    const ctx = this.live?.ctx;
    if (ctx === undefined || ctx.state === 'closed') {
      return;
    }
    if (paused && ctx.state === 'running') {
      ctx.suspend().catch(() => undefined);
    } else if (!paused && ctx.state === 'suspended') {
      ctx.resume().catch(() => undefined);
    }
  }

  /** Whether a context exists and is running. */
  get running(): boolean {
    return this.live !== null && this.live.ctx.state === 'running';
  }

  get volume(): number {
    return this.volumeValue;
  }

  get muted(): boolean {
    return this.mutedValue;
  }

  /** The master gain now applied (0 when muted). */
  get gain(): number {
    return masterGain(this.volumeValue, this.mutedValue);
  }

  /** One-shot voices sounding at once, at most. */
  get maxVoices(): number {
    return this.pool.max;
  }

  /** Voices sounding now (one-shots). */
  get voices(): number {
    if (this.live !== null) {
      this.pool.prune(this.live.ctx.currentTime);
    }
    return this.pool.size;
  }

  setVolume(volume: number): void {
    this.volumeValue = Math.max(0, Math.min(1, Number.isFinite(volume) ? volume : 0));
    this.applyGain();
  }

  setMuted(muted: boolean): void {
    this.mutedValue = muted;
    this.applyGain();
  }

  private applyGain(): void {
    if (this.live !== null) {
      const { ctx, master } = this.live;
      master.gain.setTargetAtTime(this.gain, ctx.currentTime, VOLUME_SMOOTHING);
    }
    this.syncThrust();
  }

  /** Play a one-shot from `where`. Returns whether it was started. */
  play(name: SoundName, where: Where = HERE): boolean {
    const live = this.live;
    const spec = SOUNDS[name];
    if (live === null || live.ctx.state !== 'running' || spec.loop || this.gain === 0) {
      return false;
    }
    const gain = gainForDistance(where.distance);
    if (gain <= 0) {
      return false;
    }
    const now = live.ctx.currentTime;
    this.dropped += this.pool.makeRoom(now);
    this.pool.admit(startSound(live.ctx, live.bank, live.master, spec, now, panForBearing(where.bearing), gain), now);
    this.played += 1;
    return true;
  }

  /** The local ship fired. */
  fire(): boolean {
    return this.play('fire');
  }

  /** A rock of `size` (0 small, 1 medium, 2 large) was destroyed at `where`. */
  rockDestroyed(size: number, where: Where): boolean {
    return this.play(rockSound(size), where);
  }

  /** A ship exploded at `where` (the own ship: {@link HERE}). */
  shipExploded(where: Where): boolean {
    return this.play('shipExplosion', where);
  }

  waveStarted(): boolean {
    return this.play('waveStarted');
  }

  roundOver(): boolean {
    return this.play('roundOver');
  }

  /** The thrust loop: on while the thrust button is held (and the ship is alive). */
  setThrust(on: boolean): void {
    this.thrustWanted = on;
    this.syncThrust();
  }

  /** Whether the thrust loop sounds now. */
  get thrusting(): boolean {
    return this.thrust !== null;
  }

  private syncThrust(): void {
    const want = this.thrustWanted && this.running && this.gain > 0;
    const live = this.live;
    if (want && this.thrust === null && live !== null) {
      this.thrust = startSound(live.ctx, live.bank, live.master, SOUNDS.thrust, live.ctx.currentTime, 0, 1);
    } else if (!want && this.thrust !== null) {
      this.thrust.release();
      this.thrust = null;
    }
  }

  /** Stop everything and close the context. */
  dispose(): void {
    this.pool.clear();
    this.thrust?.stop();
    this.thrust = null;
    void this.live?.ctx.close().catch(() => undefined);
    this.live = null;
  }
}
