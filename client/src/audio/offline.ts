/**
 * A sound rendered without speakers: the same graph (graph.ts) on an `OfflineAudioContext`, and
 * the loudness of the result. The browser test renders a fire event through it (not silent,
 * silent when muted, louder on the side it is panned to); the debug hook exposes it.
 */

import { createBank, createMaster, startSound } from './graph';
import { SOUNDS, type SoundName, soundDuration } from './sounds';
import { HERE, type Where, gainForDistance, masterGain, panForBearing } from './spatial';

export interface Loudness {
  /** RMS over both channels. */
  readonly rms: number;
  readonly rmsLeft: number;
  readonly rmsRight: number;
  /** Largest absolute sample. */
  readonly peak: number;
  readonly seconds: number;
}

/** RMS and peak of a channel set (pure). */
export function loudness(left: Float32Array, right: Float32Array, sampleRate: number): Loudness {
  let sl = 0;
  let sr = 0;
  let peak = 0;
  for (let i = 0; i < left.length; i++) {
    const l = left[i] ?? 0;
    const r = right[i] ?? 0;
    sl += l * l;
    sr += r * r;
    peak = Math.max(peak, Math.abs(l), Math.abs(r));
  }
  const n = Math.max(1, left.length);
  return { rms: Math.sqrt((sl + sr) / (2 * n)), rmsLeft: Math.sqrt(sl / n), rmsRight: Math.sqrt(sr / n), peak, seconds: left.length / sampleRate };
}

export interface OfflineOptions {
  readonly volume?: number;
  readonly muted?: boolean;
  readonly where?: Where;
  readonly sampleRate?: number;
  /** A loop (thrust) is released after this many seconds. */
  readonly holdSeconds?: number;
}

/** Render `name` offline at the given volume, mute and position; resolve with its loudness. */
export async function renderOffline(name: SoundName, opts: OfflineOptions = {}): Promise<Loudness> {
  const spec = SOUNDS[name];
  const rate = opts.sampleRate ?? 22050;
  const hold = spec.loop ? (opts.holdSeconds ?? 0.4) : 0;
  const seconds = hold + soundDuration(spec) + 0.05;
  const ctx = new OfflineAudioContext(2, Math.ceil(seconds * rate), rate);
  const bank = createBank(ctx);
  const master = createMaster(ctx, masterGain(opts.volume ?? 1, opts.muted ?? false));
  const where = opts.where ?? HERE;
  const voice = startSound(ctx, bank, master, spec, 0, panForBearing(where.bearing), gainForDistance(where.distance));
  if (spec.loop) {
    voice.release(hold);
  }
  const buf = await ctx.startRendering();
  return loudness(buf.getChannelData(0), buf.getChannelData(1), rate);
}
